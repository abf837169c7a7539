"""The WheelTrack contract (DESIGN.md): what any vehicle simulation hands to the mark model.

A long-format pandas DataFrame, one row per time step per wheel, with the
columns of :data:`WHEELTRACK_COLUMNS` (SI units, radians). It is independent
of the simulator, so the mark model works with our simulator, the kinematic
import from measured motion, or another program's output.
"""

from __future__ import annotations

import re
from collections.abc import Iterable

import numpy as np
import pandas as pd

from yawkit.constants import WHEELS

#: Every column of the contract, in the order of DESIGN.md.
WHEELTRACK_COLUMNS: tuple[str, ...] = (
    "t",
    "wheel",
    "xQ",
    "yQ",
    "zQ",
    "exx",
    "exy",
    "exz",
    "eyx",
    "eyy",
    "eyz",
    "omega",
    "r0",
    "rs",
    "rd",
    "Fx",
    "Fy",
    "Fz",
    "mu",
    "camber",
    "ye",
    "vx",
    "vy",
    "sx",
    "alpha",
)

#: Columns the mark model reads; they must be finite. (sx and alpha may be NaN,
#: e.g. at standstill, because the model does not use them.)
MARK_INPUT_COLUMNS: tuple[str, ...] = tuple(
    c for c in WHEELTRACK_COLUMNS if c not in ("wheel", "rd", "Fx", "vx", "vy", "sx", "alpha")
)

#: Wheel ids of a car; other vehicles use ``A<axle><L|R>``, e.g. ``A3L``.
CAR_WHEELS: tuple[str, ...] = WHEELS
_AXLE_WHEEL = re.compile(r"^A[1-9][0-9]?[LR]$")

# |e| of the contact-frame unit vectors may deviate from 1 by this much.
UNIT_TOL = 1e-3


def is_wheel_id(name: str) -> bool:
    """True for FL, FR, RL, RR and axle ids ``A1L`` ... ``A99R``."""
    return name in CAR_WHEELS or bool(_AXLE_WHEEL.match(name))


def validate_wheeltrack(
    track: pd.DataFrame,
    source: str = "WheelTrack",
    finite: Iterable[str] = MARK_INPUT_COLUMNS,
) -> pd.DataFrame:
    """Check a WheelTrack and return it with clean dtypes.

    Checks: every column of :data:`WHEELTRACK_COLUMNS` is present; the
    ``finite`` columns are numeric and finite; wheel ids are known (see
    :func:`is_wheel_id`); t rises strictly within each wheel; e_x and e_y are
    unit vectors.

    Parameters
    ----------
    track : DataFrame
        The WheelTrack.
    source : str
        Name used in messages (a file name, say).
    finite : iterable of str
        Columns that must hold finite numbers.

    Returns
    -------
    DataFrame
        The same rows, ``wheel`` as str and the numeric columns as float64,
        sorted stably by wheel (in order of first appearance) and kept in time
        order within each wheel.

    Raises
    ------
    ValueError
        Naming ``source``, the column and the first offending row.
    """
    if not isinstance(track, pd.DataFrame):
        raise ValueError(f"{source}: a WheelTrack is a pandas DataFrame, got {type(track)}")
    missing = [c for c in WHEELTRACK_COLUMNS if c not in track.columns]
    if missing:
        raise ValueError(f"{source}: missing WheelTrack column(s) {', '.join(missing)}")
    if len(track) == 0:
        raise ValueError(f"{source}: the WheelTrack has no rows")
    out = track.copy()
    if out["wheel"].isna().any():
        row = int(np.flatnonzero(out["wheel"].isna().to_numpy())[0])
        raise ValueError(f"{source}: column wheel is empty in data row {row + 1}")
    out["wheel"] = out["wheel"].astype(str).str.strip()
    for col in WHEELTRACK_COLUMNS:
        if col == "wheel":
            continue
        values = pd.to_numeric(out[col], errors="coerce")
        bad_text = values.isna() & out[col].notna()
        if bad_text.any():
            row = int(np.flatnonzero(bad_text.to_numpy())[0])
            raise ValueError(
                f"{source}: column {col} has a non-numeric value {out[col].iloc[row]!r} "
                f"in data row {row + 1}"
            )
        out[col] = values.astype(float)
    for col in finite:
        bad = ~np.isfinite(out[col].to_numpy())
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            raise ValueError(
                f"{source}: column {col} has NaN or infinite values ({int(bad.sum())} rows, "
                f"first in data row {row + 1})"
            )
    unknown = sorted({w for w in out["wheel"].unique() if not is_wheel_id(w)})
    if unknown:
        raise ValueError(
            f"{source}: column wheel has unknown wheel id(s) {unknown}; use FL, FR, RL, RR "
            "or A<axle><L|R> (e.g. A3L)"
        )
    order = {w: i for i, w in enumerate(out["wheel"].unique())}
    out = out.iloc[np.argsort(out["wheel"].map(order).to_numpy(), kind="stable")]
    out = out.reset_index(drop=True)
    wheel = out["wheel"].to_numpy()
    t = out["t"].to_numpy()
    same = wheel[1:] == wheel[:-1]
    bad_t = same & ~(np.diff(t) > 0)
    if bad_t.any():
        row = int(np.flatnonzero(bad_t)[0]) + 1
        raise ValueError(
            f"{source}: column t must rise strictly within each wheel; wheel {wheel[row]} "
            f"goes from t = {t[row - 1]:g} s to t = {t[row]:g} s"
        )
    for axis, cols in (("e_x", ("exx", "exy", "exz")), ("e_y", ("eyx", "eyy", "eyz"))):
        norm = np.linalg.norm(out[list(cols)].to_numpy(), axis=1)
        bad = np.abs(norm - 1.0) > UNIT_TOL
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            raise ValueError(
                f"{source}: columns {', '.join(cols)} must form a unit vector {axis}; "
                f"|{axis}| = {norm[row]:.6g} in wheel {wheel[row]} at t = {t[row]:g} s"
            )
    return out


def wheel_ids(track: pd.DataFrame) -> list[str]:
    """Wheel ids in order of first appearance."""
    return [str(w) for w in pd.unique(track["wheel"])]
