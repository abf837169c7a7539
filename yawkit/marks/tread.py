"""Tread shoulder blocks: pitch (eq. 13) and angular positions (eq. 14).

Reference paper: W. Wach, J. Zębala, *Striated Tire Yaw Marks - Modeling and
Validation*, Energies 2021, 14, 4309, Section 5 and Appendix A (Code 1).

Index convention. ``d_k`` is the arc length from block ``B_k`` to ``B_{k+1}``
(``d_{n-1}`` closes the circle back to ``B_0``), as the paper's Figure 5a
defines it. Eq. (14) is then ``alpha_k = alpha_{k-1} + d_{k-1} / r0``; the
paper prints ``d_k`` there, which would leave ``d_0`` unused and need a
``d_n`` that does not exist, so we read it with the definition above.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from yawkit.contracts.base import validate
from yawkit.contracts.schema import TreadSchema

TWO_PI = 2.0 * np.pi


def uniform_pitches(r0: float, n_blocks: int) -> np.ndarray:
    """Uniform shoulder block pitch, eq. (13) of the reference paper.

    Parameters
    ----------
    r0 : float
        Unloaded tire radius [m].
    n_blocks : int
        Number of shoulder blocks round the circumference [-], at least 1.

    Returns
    -------
    (n_blocks,) ndarray
        d_k = 2 pi r0 / n [m].
    """
    if isinstance(n_blocks, bool) or int(n_blocks) != n_blocks or n_blocks < 1:
        raise ValueError(f"n_blocks must be a positive integer, got {n_blocks!r}")
    if not (np.isfinite(r0) and r0 > 0):
        raise ValueError(f"r0 must be a positive radius [m], got {r0!r}")
    return np.full(int(n_blocks), TWO_PI * r0 / int(n_blocks))  # eq. (13)


def block_offsets(pitches, r0: float) -> np.ndarray:
    """Angle of every block ahead of block 0, eq. (14) of the reference paper.

    alpha_k - alpha_0 = sum_{j<k} d_j / r0 (Code 1, read with the index
    convention of the module notes).

    Parameters
    ----------
    pitches : (n,) array_like
        Pitches d_k [m].
    r0 : float
        Unloaded tire radius [m].

    Returns
    -------
    (n,) ndarray
        Offsets [rad], increasing from 0, all below 2 pi.
    """
    d = np.asarray(pitches, float)
    offsets = np.concatenate(([0.0], np.cumsum(d[:-1]) / r0))  # eq. (14)
    return offsets


def repeating_pitches(r0: float, mean_pitch: float, pattern=(1.0,)) -> np.ndarray:
    """A pitch sequence of a repeating pattern that closes round the tire.

    The number of blocks is n = round(2 pi r0 / mean_pitch); the relative
    lengths ``pattern`` repeat over the n blocks and are scaled so that the
    pitches sum to the circumference 2 pi r0 (eq. 14 must close). A pattern
    of one element gives the uniform pitch of eq. (13).

    Parameters
    ----------
    r0 : float
        Unloaded radius [m].
    mean_pitch : float
        Wanted mean pitch [m]; the result's mean is 2 pi r0 / n.
    pattern : sequence of float
        Relative pitch lengths (positive), e.g. (0.85, 1.0, 1.15).

    Returns
    -------
    (n,) ndarray
        Pitches d_k [m].
    """
    rel = np.asarray(pattern, float)
    if rel.ndim != 1 or rel.size == 0 or not np.all(np.isfinite(rel) & (rel > 0)):
        raise ValueError(f"pitch pattern must be positive numbers, got {pattern!r}")
    circumference = 2.0 * np.pi * r0
    if not (np.isfinite(mean_pitch) and 0 < mean_pitch <= circumference / 8):
        raise ValueError(f"mean pitch must lie in (0, 2 pi r0 / 8] m, got {mean_pitch!r}")
    n = max(int(np.rint(circumference / mean_pitch)), 8)
    seq = np.resize(rel, n)
    return seq * (circumference / seq.sum())


def check_pitches(pitches, r0: float, source: str = "pitch_sequence") -> np.ndarray:
    """Validate a pitch sequence once round the tire.

    The pitches must be positive and add up to the circumference 2 pi r0
    within half the smallest pitch; otherwise the gap from the last block back
    to block 0 would not be a pitch of the sequence. Nothing is rescaled.

    Raises
    ------
    ValueError
        Naming ``source`` and what is wrong.
    """
    d = np.asarray(pitches, float)
    if d.ndim != 1 or d.size < 1:
        raise ValueError(f"{source}: needs a flat list of at least one pitch [m]")
    if not np.all(np.isfinite(d)) or np.any(d <= 0):
        raise ValueError(f"{source}: pitches must be positive and finite [m], got {d.tolist()}")
    circ = TWO_PI * r0
    if abs(d.sum() - circ) > 0.5 * d.min():
        raise ValueError(
            f"{source}: the {d.size} pitches add up to {d.sum():.4f} m, but the "
            f"circumference 2 pi r0 is {circ:.4f} m; give the whole sequence once round the tire"
        )
    return d


@dataclass(frozen=True)
class Tread:
    """What the mark model needs to know about the tire.

    Attributes
    ----------
    r0 : float
        Unloaded radius [m].
    c_R : float
        Radial stiffness [N/m] (eqs. 15, 17).
    width : float
        Tread width L_b [m] (eq. 16).
    pitches : (n,) ndarray
        Shoulder block pitches d_k [m], once round the tire (eqs. 13, 14).
    """

    r0: float
    c_R: float
    width: float
    pitches: np.ndarray

    def __post_init__(self) -> None:
        for name in ("r0", "c_R", "width"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float, np.floating)) and np.isfinite(v) and v > 0):
                raise ValueError(f"tread: {name} must be a positive number, got {v!r}")
        d = check_pitches(self.pitches, self.r0)
        d.setflags(write=False)
        object.__setattr__(self, "pitches", d)

    @classmethod
    def uniform(cls, r0: float, c_R: float, width: float, n_blocks: int) -> Tread:
        """Tread with n equal pitches, eq. (13)."""
        return cls(r0, c_R, width, uniform_pitches(r0, n_blocks))

    @property
    def n_blocks(self) -> int:
        """Number of shoulder blocks [-]."""
        return int(self.pitches.size)

    @property
    def offsets(self) -> np.ndarray:
        """(n,) angles of the blocks ahead of block 0 [rad], eq. (14)."""
        return block_offsets(self.pitches, self.r0)

    def with_pitches(self, pitches: Sequence[float]) -> Tread:
        """Copy with another pitch sequence (e.g. from a widget slider)."""
        return Tread(self.r0, self.c_R, self.width, np.asarray(pitches, float))


def tread_from_mapping(data: Mapping, source: str = "tire file") -> Tread:
    """Tread from a parsed tire TOML file.

    Reads ``[geometry] r0`` [m], ``[vertical] c_R`` [N/m], ``[tread] width``
    [m] and either ``[tread] n_blocks`` (uniform, eq. 13) or ``[tread]
    pitch_sequence`` (list of d_k [m]). The file is validated by
    :class:`yawkit.contracts.schema.TreadSchema`: the other tables of a tire
    file may be there and are checked too, so a typo is never ignored.

    Raises
    ------
    ValueError
        One line naming ``source``, the key and the problem (with its range).
    """
    spec = validate(TreadSchema, dict(data), str(source))
    r0, c_R, tread = spec.geometry.r0, spec.vertical.c_R, spec.tread
    try:
        if tread.n_blocks is not None:
            return Tread.uniform(r0, c_R, tread.width, tread.n_blocks)
        return Tread(r0, c_R, tread.width, np.asarray(tread.pitch_sequence, float))
    except ValueError as exc:
        raise ValueError(f"{source}: [tread] {exc}") from None
