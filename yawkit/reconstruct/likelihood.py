"""The likelihood of the evidence, robust to bad stations, with a model-discrepancy term.

Each evidence term is a residual z = (measured - predicted) / (sd * k), with
its own SD and a discrepancy factor k per evidence type (:data:`TYPES`).
The terms are independent Student-t with ``nu`` degrees of freedom
(``[reconstruct] student_nu``, default 4): a station where the measurement
failed (a stone, a shadow) then pulls the fit with a bounded force, while
good stations behave as Gaussian.

Model discrepancy. The measured SDs say how well theta and S were read from
the photo, not how well the model can reproduce them: a fast model, a tire
that is not the car's, and a mark centreline that is not the contact point
leave smooth residuals along a mark, correlated from station to station.
:func:`discrepancy_scales` estimates, per evidence type, the factor
k = max(1, s_robust) * sqrt((1 + rho) / (1 - rho)) from the best-fit
residuals: s_robust is their robust scale about zero (1.4826 median |z|,
so that a bias counts) and rho their lag-1 autocorrelation along the
marks, so that N correlated stations count as
about N (1 - rho)/(1 + rho) independent ones (an AR(1) effective sample
size). The posterior is then sampled with these factors fixed.
"""

from __future__ import annotations

import math

import numpy as np

from yawkit.reconstruct.forward import Prediction, Problem

#: evidence types, each with its own discrepancy factor
TYPES = ("theta", "S", "path", "start", "rest", "heading", "pass")
#: floors of the SDs: no measurement is better than this [rad], [-] relative
THETA_SD_MIN = math.radians(0.2)
S_SD_REL_MIN = 0.003
#: residual given to a term the model cannot predict (e.g. never marks)
Z_MISSING = 8.0


def residuals(problem: Problem, pred: Prediction) -> dict[str, np.ndarray]:
    """Normalised residuals z per evidence type, discrepancy factors applied.

    Parameters
    ----------
    problem : Problem
    pred : Prediction
        From :func:`yawkit.reconstruct.forward.predict`, with ``ok``.

    Returns
    -------
    dict of str -> ndarray
        For ``theta``, ``S`` and ``path`` the stations of all marks in
        order (NaN where the station has no measured value); one entry per
        mark for ``start``; the rest position, heading and pass points.
    """
    spec = problem.space.spec
    k = {t: float(problem.scales.get(t, 1.0)) for t in TYPES}
    out = {t: [] for t in TYPES}
    for mark in problem.marks:
        p = pred.marks[mark.wheel]
        sd_t = np.maximum(mark.theta_sd, THETA_SD_MIN)
        z_t = (mark.theta - p["theta"]) / (sd_t * k["theta"])
        sd_s = np.maximum(mark.S_sd, S_SD_REL_MIN * np.abs(mark.S))
        z_s = (mark.S - p["S"]) / (sd_s * k["S"])
        # a measured station the simulated theta cannot reach (undefined slip)
        z_t = np.where(np.isfinite(mark.theta) & ~np.isfinite(z_t), Z_MISSING, z_t)
        z_s = np.where(np.isfinite(mark.S) & ~np.isfinite(z_s), Z_MISSING, z_s)
        out["theta"].append(z_t)
        out["S"].append(z_s)
        out["path"].append(p["offset"] / (spec.path_sd_m * k["path"]))
        gap = p["start_gap"]
        out["start"].append(
            [gap / (spec.start_sd_m * k["start"]) if np.isfinite(gap) else Z_MISSING]
        )
    ev = problem.evidence
    if ev.rest is not None:
        xr, yr, yawr = pred.rest
        out["rest"].append(
            [
                (xr - ev.rest.x) / (ev.rest.sd_m * k["rest"]),
                (yr - ev.rest.y) / (ev.rest.sd_m * k["rest"]),
            ]
        )
        if ev.rest.heading_deg is not None:
            d = math.remainder(yawr - math.radians(ev.rest.heading_deg), 2 * math.pi)
            out["heading"].append([d / (math.radians(ev.rest.heading_sd_deg) * k["heading"])])
    for p, d in zip(ev.pass_points, [] if pred.pass_dist is None else pred.pass_dist, strict=False):
        out["pass"].append([d / (p.sd_m * k["pass"])])
    return {
        t: np.concatenate([np.asarray(v, float) for v in out[t]]) if out[t] else np.zeros(0)
        for t in TYPES
    }


def student_t_logpdf(z: np.ndarray, nu: float) -> np.ndarray:
    """Log density of a standard Student-t with nu degrees of freedom (up to a constant)."""
    return -0.5 * (nu + 1.0) * np.log1p(z * z / nu)


def log_likelihood(problem: Problem, pred: Prediction) -> float:
    """Sum of the Student-t log densities of every finite residual."""
    if not pred.ok:
        return -math.inf
    nu = problem.space.spec.student_nu
    total = 0.0
    for z in residuals(problem, pred).values():
        z = z[np.isfinite(z)]
        total += float(np.sum(student_t_logpdf(z, nu)))
    return total


def robust_residual_vector(problem: Problem, pred: Prediction) -> np.ndarray:
    """Residuals r with sum(r^2) = -2 log-likelihood, for a least-squares solver.

    r = sign(z) sqrt((nu + 1) log(1 + z^2 / nu)); NaN terms (no measured
    value) are 0.
    """
    nu = problem.space.spec.student_nu
    z = np.concatenate(list(residuals(problem, pred).values()))
    z = np.where(np.isfinite(z), z, 0.0)
    return np.sign(z) * np.sqrt((nu + 1.0) * np.log1p(z * z / nu))


def _lag1(z: np.ndarray) -> float:
    z = z[np.isfinite(z)]
    if len(z) < 4:
        return 0.0
    d = z - np.median(z)
    den = float(np.sum(d * d))
    return float(np.sum(d[1:] * d[:-1]) / den) if den > 0 else 0.0


def discrepancy_scales(problem: Problem, pred: Prediction, rho_max: float = 0.9) -> dict:
    """Model-discrepancy factors per evidence type from the best-fit residuals.

    See the module docstring: k = max(1, 1.4826 median|z|) sqrt((1+rho)/(1-rho))
    with rho the lag-1 autocorrelation along each mark (pooled, clipped to
    [0, rho_max]). Types with fewer than 4 terms keep k = 1.
    """
    base = problem.with_scales({})
    z_all = residuals(base, pred)
    out = {}
    for t in ("theta", "S", "path"):
        z = z_all[t]
        zf = z[np.isfinite(z)]
        if len(zf) < 4:
            out[t] = 1.0
            continue
        # per mark lag-1 correlation, weighted by the mark's station count
        rhos, wts, i = [], [], 0
        for mark in problem.marks:
            zm = z[i : i + mark.n]
            i += mark.n
            rhos.append(_lag1(zm))
            wts.append(np.isfinite(zm).sum())
        rho = float(np.clip(np.average(rhos, weights=np.maximum(wts, 1)), 0.0, rho_max))
        # about zero, not the median: a bias is model error too
        s = 1.4826 * float(np.median(np.abs(zf)))
        out[t] = max(1.0, s) * math.sqrt((1.0 + rho) / (1.0 - rho))
    return out
