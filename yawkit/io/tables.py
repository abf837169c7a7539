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


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def read_xy_csv(path, columns: tuple[str, str] = ("x", "y"), min_points: int = 2) -> np.ndarray:
    """Read an ``x,y`` point list from CSV.

    A header with the two column names is used when present (case-insensitive,
    ``x_m``/``y_m`` accepted too); otherwise the first two columns are taken.

    Parameters
    ----------
    path : str or Path
        CSV file.
    columns : tuple of str
        Preferred column names.
    min_points : int
        Fewest points accepted.

    Returns
    -------
    (N, 2) ndarray
        The points, as float64.

    Raises
    ------
    ValueError
        If the file is missing, unreadable, has NaN or non-numeric cells, or
        has fewer than ``min_points`` rows. The message names the file.
    """
    path = Path(path)
    df = read_csv_checked(path, "point list (CSV)")
    lower = {str(c).strip().lower(): c for c in df.columns}
    picked = None
    for names in (columns, tuple(f"{c}_m" for c in columns)):
        if all(n in lower for n in names):
            picked = df[[lower[n] for n in names]]
            break
    expected = f"expected columns {','.join(columns)}" + (
        " (or col,row with pixels = true)" if tuple(columns) == ("x", "y") else ""
    )
    if picked is None:
        header = [str(c).strip() for c in df.columns]
        if not all(_is_number(c) for c in header[:2]):
            # a header row, but not the one expected
            raise ValueError(f"{path}: {expected}, got {','.join(header)}")
        # no header at all: read again without one, first two columns
        df = pd.read_csv(path, header=None, skipinitialspace=True)
        if df.shape[1] < 2:
            raise ValueError(f"{path}: needs two columns: {expected}")
        picked = df.iloc[:, :2]
    pts = numeric_columns(picked, path).to_numpy(float)
    bad = ~np.isfinite(pts).all(axis=1)
    if bad.any():
        rows = ", ".join(str(i + 1) for i in np.flatnonzero(bad)[:5])
        raise ValueError(f"{path}: NaN or empty cells in data row(s) {rows}")
    if len(pts) < min_points:
        raise ValueError(f"{path}: needs at least {min_points} points, got {len(pts)}")
    return pts
