"""CSV files of the mark model: MarkSet striations out and in, WheelTracks in and out.

Striation CSV: one row per vertex with the columns ``wheel, stripe, k, t, x, y``
(t [s], x, y [m] in {I}; 6 decimals, i.e. 1 µs and 1 µm).

WheelTrack CSV: the long-format table of DESIGN.md, one row per time step per
wheel, columns named as there (SI units, radians). Reading validates it and
every error names the file and the column.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from yawkit.contracts.tables import (
    MARK_INPUT_COLUMNS,
    STRIATION_COLUMNS,
    WHEELTRACK_COLUMNS,
    MarkSet,
    validate_wheeltrack,
)

FLOAT_FORMAT = "%.6f"


def _read_csv(path: Path, what: str) -> pd.DataFrame:
    if not path.is_file():
        raise ValueError(f"{path}: {what} file not found")
    try:
        df = pd.read_csv(path, skipinitialspace=True, dtype={"wheel": str})
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not a readable CSV ({exc})") from None
    df.columns = [str(c).strip() for c in df.columns]
    return df


def write_striations_csv(markset: MarkSet, path) -> Path:
    """Write the striation vertices: ``wheel, stripe, k, t, x, y``."""
    path = Path(path)
    try:
        markset.striations[list(STRIATION_COLUMNS)].to_csv(
            path, index=False, float_format=FLOAT_FORMAT
        )
    except OSError as exc:
        raise ValueError(f"{path}: cannot write CSV ({exc})") from None
    return path


def read_striations_csv(path) -> pd.DataFrame:
    """Read a striation CSV written by :func:`write_striations_csv`.

    Returns
    -------
    DataFrame
        Columns ``wheel, stripe, k, t, x, y``.

    Raises
    ------
    ValueError
        For a missing column, NaN or non-numeric values, naming file and column.
    """
    path = Path(path)
    df = _read_csv(path, "striation CSV")
    missing = [c for c in STRIATION_COLUMNS if c not in df.columns]
    if missing:
        raise ValueError(f"{path}: missing column(s) {', '.join(missing)}")
    df = df[list(STRIATION_COLUMNS)].copy()
    for col in STRIATION_COLUMNS[1:]:
        values = pd.to_numeric(df[col], errors="coerce").to_numpy(float)
        bad = ~np.isfinite(values)
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            raise ValueError(f"{path}: column {col} has NaN or non-numeric data in row {row + 1}")
        df[col] = values
    df["stripe"] = df["stripe"].astype(int)
    df["k"] = df["k"].astype(int)
    return df


def write_wheeltrack_csv(track: pd.DataFrame, path) -> Path:
    """Write a WheelTrack (validated first) with the DESIGN.md columns in order."""
    path = Path(path)
    tr = validate_wheeltrack(track, source=str(path), finite=("t",))
    try:
        tr[list(WHEELTRACK_COLUMNS)].to_csv(path, index=False)
    except OSError as exc:
        raise ValueError(f"{path}: cannot write CSV ({exc})") from None
    return path


def read_wheeltrack_csv(path, finite=MARK_INPUT_COLUMNS) -> pd.DataFrame:
    """Read and validate a WheelTrack CSV (e.g. ``wheels.csv`` of ``yawkit simulate``).

    Parameters
    ----------
    path : str or Path
    finite : iterable of str
        Columns that must be finite (default: those the mark model reads).

    Raises
    ------
    ValueError
        Missing columns, NaN, non-numeric values, unknown wheel ids or
        non-rising t; the message names the file and the column.
    """
    path = Path(path)
    return validate_wheeltrack(_read_csv(path, "WheelTrack CSV"), source=str(path), finite=finite)
