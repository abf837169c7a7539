"""Reading small tables (CSV) with errors that name the file and the problem."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd


def read_csv_checked(path, what: str = "file") -> pd.DataFrame:
    """Read a CSV into a DataFrame; a missing or unparsable file is a ValueError
    whose message names the file.

    Parameters
    ----------
    path : str or Path
    what : str
        What the file is, for the message ("scale-points file", ...).
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: {what} not found")
    from yawkit.io.raster import refuse_image

    refuse_image(path, f"{what} (CSV text)")
    try:
        return pd.read_csv(path, skipinitialspace=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not a readable CSV ({exc})") from None


def numeric_columns(df: pd.DataFrame, path) -> pd.DataFrame:
    """The columns of ``df`` as numbers; text in a cell is a ValueError naming the
    file, the column and the data row (empty cells stay NaN for the caller).
    """
    num = df.apply(pd.to_numeric, errors="coerce")
    text = (num.isna() & df.notna()).to_numpy()
    if text.any():
        r, c = np.argwhere(text)[0]
        raise ValueError(
            f"{path}: column {df.columns[c]}, data row {r + 1}: expected a number, "
            f"got {df.iat[r, c]!r}"
        )
    return num


def csv_dialect(path) -> tuple[str, str]:
    """Separator and decimal mark of a small CSV from its first line of text.

    A ``;`` (or tab) separated file is what a spreadsheet with a decimal comma
    writes, so its numbers may use ``,`` as the decimal mark.

    Returns
    -------
    sep, decimal : str
    """
    with open(path, encoding="utf-8-sig", errors="replace") as fh:
        first = next((ln for ln in fh if ln.strip()), "")
    for sep in (";", "\t"):
        if sep in first:
            return sep, ","
    return ",", "."


def _is_number(text) -> bool:
    try:
        float(str(text).strip())
    except ValueError:
        return False
    return True


def read_xy_csv(
    path,
    columns: tuple[str, str] = ("x", "y"),
    min_points: int = 2,
    expected: str | None = None,
) -> np.ndarray:
    """Read a two-column point list from CSV.

    Separators ``,``, ``;`` and tab are recognised from the first line; with
    ``;`` or tab a decimal comma is accepted. A header must name the two
    columns (case-insensitive, ``x_m``/``y_m`` accepted too); a file whose
    first row is all numbers has no header and its first two columns are taken.

    Parameters
    ----------
    path : str or Path
        CSV file.
    columns : tuple of str
        The column names.
    min_points : int
        Fewest points accepted.
    expected : str, optional
        What the header should be, for the message (default ``"x,y"``).

    Returns
    -------
    (N, 2) ndarray
        The points, as float64.

    Raises
    ------
    ValueError
        If the file is missing, unreadable, has a header without the columns
        (the message names the expected and the found header), NaN or
        non-numeric cells, or fewer than ``min_points`` rows. The message
        names the file.
    """
    path = Path(path)
    read_csv_checked(path, "point list (CSV)")  # existence, image refusal, readable at all
    sep, dec = csv_dialect(path)
    expected = expected or f"columns {columns[0]},{columns[1]}"
    try:
        raw = pd.read_csv(path, sep=sep, header=None, dtype=str, skipinitialspace=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not a readable CSV ({exc})") from None
    first = [str(c).strip() for c in raw.iloc[0]] if len(raw) else []
    if first and all(_is_number(c.replace(dec, ".")) for c in first if c):
        if raw.shape[1] < 2:
            raise ValueError(f"{path}: expected {expected}, got one column")
        picked = raw.iloc[:, :2]
    else:
        lower = {c.lower(): i for i, c in enumerate(first)}
        idx = None
        for names in (columns, tuple(f"{c}_m" for c in columns)):
            if all(n in lower for n in names):
                idx = [lower[n] for n in names]
                break
        if idx is None:
            raise ValueError(f"{path}: expected {expected}, got {','.join(first)!r}")
        picked = raw.iloc[1:, idx]
    text = picked.apply(lambda c: c.str.strip().str.replace(dec, ".", regex=False))
    text.columns = list(columns)
    pts = numeric_columns(text.replace("", np.nan), path).to_numpy(float)
    bad = ~np.isfinite(pts).all(axis=1)
    if bad.any():
        rows = ", ".join(str(i + 1) for i in np.flatnonzero(bad)[:5])
        raise ValueError(f"{path}: NaN, empty or non-numeric cells in data row(s) {rows}")
    if len(pts) < min_points:
        raise ValueError(f"{path}: needs at least {min_points} points, got {len(pts)}")
    return pts


def read_maneuver_table(path) -> dict:
    """The columns of a maneuver CSV as float arrays, keyed by (stripped) header.

    The columns are described in :func:`yawkit.vehicle.maneuver.maneuver_tables`,
    which turns them into time tables.

    Raises
    ------
    ValueError
        Naming the file (and the column and row of a text cell).
    """
    path = Path(path)
    df = read_csv_checked(path, "maneuver table")
    df.columns = [str(c).strip() for c in df.columns]
    if "t" not in df.columns:
        raise ValueError(f"{path}: needs a column t [s], got {','.join(df.columns)!r}")
    num = numeric_columns(df, path)
    return {c: num[c].to_numpy(float) for c in num.columns}
