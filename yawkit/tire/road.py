"""The tire on the road the analyst measured: mu means what was measured (issue 11, section 2).

A tire file's characteristic (Rill's TMeasy) was measured on some surface; its
``mu0`` names that surface's friction. Rill scales the force maxima, the
sliding forces and their slips by mu/mu0 for another road (*Road Vehicle
Dynamics*, sec. 3.3, different road surfaces; :func:`yawkit.tire.tmeasy.load_dependent`).
With the shipped files that scaling does not give the road's mu: their mu0 =
1.1 is F_xM/F_z at F_z,nom, while the degressive load law and the lateral
maximum put the model's peak F_M/F_z at a car's static wheel load near 1.03,
so an entered mu = 0.95 gave a peak of 0.89-0.92.

:func:`scale_to_road` re-references the characteristic: mu0 becomes the
characteristic's own friction at the static wheel load (its peak F_M/F_z, or
its sliding F_S/F_z for a skid or drag-sled value), so that the model run with
the road's mu reaches exactly that mu at the static load (Rill's mu/mu0 law
then scales the characteristic to it). Away from the static load the load law
keeps its shape: more load, a little less friction.
"""

from __future__ import annotations

import math

import numpy as np

from yawkit.tire.params import TireParams, pack_tires
from yawkit.tire.tmeasy import load_dependent

MU_KINDS: tuple[str, ...] = ("peak", "sliding")


def friction_ratio(tire: TireParams, Fz, kind: str = "peak") -> np.ndarray:
    """The characteristic's own friction F/F_z at a wheel load, on its mu0 surface.

    ``"peak"``: max(F_xM, F_yM) / F_z, the largest force ratio of the pure
    longitudinal and lateral characteristics (the combined characteristic of
    TMeasy interpolates between them, so it never exceeds it). ``"sliding"``:
    F_xS / F_z, the locked-wheel (skid test, drag sled) friction. Rill's load
    laws (:func:`yawkit.tire.tmeasy.load_dependent`) without friction scaling.

    Parameters
    ----------
    tire : TireParams
    Fz : float or ndarray
        Wheel load [N], > 0.
    kind : {"peak", "sliding"}

    Returns
    -------
    ndarray
        F/F_z [-].
    """
    if kind not in MU_KINDS:
        raise ValueError(f"mu_kind must be 'peak' or 'sliding', got {kind!r}")
    Fz = np.atleast_1d(np.asarray(Fz, float))
    if not np.all(np.isfinite(Fz) & (Fz > 0)):
        raise ValueError(f"Fz_static: wheel loads must be positive [N], got {Fz.tolist()}")
    Q, _ = load_dependent(pack_tires([tire] * Fz.size), Fz)  # eq. Rill load laws
    Fx_M, Fx_S, Fy_M = Q[1], Q[2], Q[4]  # rows dFx0, Fx_M, Fx_S, dFy0, Fy_M, Fy_S
    F = np.maximum(Fx_M, Fy_M) if kind == "peak" else Fx_S
    return F / Fz


def scale_to_road(tire: TireParams, mu: float, kind: str = "peak", Fz_static=None) -> TireParams:
    """The tire re-referenced so that a run on the road mu reaches mu at the static load.

    Sets mu0 to the characteristic's own friction at ``Fz_static``
    (:func:`friction_ratio`); the vehicle models then scale the
    characteristic by mu/mu0 (Rill), so the peak F_M/F_z (``"peak"``) or the
    sliding F_S/F_z (``"sliding"``) at the static load equals mu. Nothing else
    changes: slopes, slips at zero friction scaling, the load laws.

    Parameters
    ----------
    tire : TireParams
        The tire as its file gives it.
    mu : float
        The road friction the analyst measured [-], > 0 (the maneuver's mu).
    kind : {"peak", "sliding"}
        What was measured: the peak friction (e.g. a braking deceleration
        meter at the ABS limit) or the sliding friction (a skid test with
        locked wheels or a drag sled).
    Fz_static : float, optional
        Static wheel load [N]; default the tire's F_z,nom.

    Returns
    -------
    TireParams
    """
    if isinstance(mu, bool) or not (isinstance(mu, (int, float)) and math.isfinite(mu) and mu > 0):
        raise ValueError(f"mu: the road friction must be a positive number, got {mu!r}")
    Fz = tire.Fz_nom if Fz_static is None else Fz_static
    ratio = float(friction_ratio(tire, Fz, kind)[0])
    return tire.replace(mu0=ratio)
