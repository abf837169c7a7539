"""Striations <-> wheel slips: eqs. (9)-(12) of the reference paper.

Reference paper: W. Wach, J. Zębala, *Striated Tire Yaw Marks - Modeling and
Validation*, Energies 2021, 14, 4309 (after Beauchamp et al., SAE 2015-01-1435).

Conventions (see DESIGN.md):

* ``theta`` is the angle from the forward tangent of the mark to the striation
  line, measured toward the outside of the curve, in [0, pi).
* ``S`` is the striation pitch along the mark [m]; ``T`` the tread shoulder block
  pitch on the tire circumference [m].
* ``phi`` is the direction of the slip velocity against the wheel's longitudinal
  axis; ``alpha`` >= 0 the slip angle between wheel heading and mark tangent.
* ``s_x = tan(alpha) / tan(phi)`` (eq. 9): 0 free rolling, > 0 braking, 1 locked,
  < 0 driven. This is minus the ISO slip of eq. (6). ``s_y = tan(alpha)``.

Geometry behind eq. (11): the wheel-centre velocity ``v`` (along the mark), the
circumferential velocity ``r*omega*e_x`` and the slip velocity ``v_s`` form a
triangle ``v = r*omega*e_x + v_s``. The angle between ``v`` and ``v_s`` is theta,
the angle between ``e_x`` and ``v_s`` is phi, so the law of sines gives
``S*sin(theta) = T*sin(phi)`` with ``S/T = v/(r*omega)``. Inverting for phi has
two solutions: ``phi = asin(q)`` (braking or free rolling, phi <= 90 deg) and
``phi = pi - asin(q)`` (driving, phi > 90 deg), with ``q = S*sin(theta)/T``.

Imprint pitch. A shoulder block prints at the patch, not at the unloaded radius
r0 where T is measured: eq. (11) holds with the imprint pitch T r_p / r0, r_p
the radius the blocks cross the patch at (:mod:`yawkit.marks.deposition`).
With the consistent print kinematics (the default of
:func:`yawkit.marks.deposit_marks`) r_p is the tire model's dynamic rolling
radius r_d ~ r0 - dz/3 (Rill), so the imprint pitch is about 0.98 T for the
paper's 205/55 R16 at F_z = 4.7 kN (r_d/r0 = 0.981), times 1 + d_y kappa for
the outer shoulder on a mark of curvature kappa. With the paper's literal
eq. (22) (``kinematics="paper"``) it is r_eff = r_s (cot a't - cot a''t) /
(a''t - a't) ~ r0 - (2/3) dz, about 0.96 T there (0.962). Near free rolling a
few per cent in the pitch moves alpha by several degrees, so pass
``imprint_scale = r_p / r0`` (:func:`yawkit.marks.imprint_scale` computes it
for either kinematics; the case workflow applies it at each wheel's static
load). The default 1.0 is the paper's eq. (11) exactly.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np
import pandas as pd

from yawkit.constants import TREAD_PITCH_RANGE_M

Branch = Literal["braking", "driving"]
BRANCHES: tuple[str, ...] = ("braking", "driving")

HALF_PI = 0.5 * np.pi

# Reason codes for values that cannot be computed. "" means the value is valid.
REASONS = {
    "": "valid",
    "theta_out_of_range": "theta outside [0 deg, 180 deg)",
    "S_not_positive": "striation pitch S is not positive",
    "T_not_positive": "tread pitch T is not positive",
    "not_finite": "an input is NaN or infinite",
    "S_sin_theta_over_T": "S*sin(theta)/T > 1: outside the domain of eq. (11)",
    "alpha_out_of_range": "slip angle alpha outside [0 deg, 90 deg) on this branch",
    "s_x_indeterminate": "theta = 0 and alpha = 0: s_x = 0/0 is indeterminate",
}


@dataclass(frozen=True)
class SlipResult:
    """Slips from a striated mark.

    Attributes
    ----------
    alpha, phi : ndarray
        Slip angle and slip-velocity direction [rad].
    s_x, s_y : ndarray
        Longitudinal slip (eq. 9, braking > 0) and lateral slip tan(alpha) [-].
    branch : str
        Branch of eq. (11) used, ``"braking"`` or ``"driving"``.
    ambiguous : ndarray of bool
        True where both branches give a physically valid alpha in [0, 90 deg).
    reason : ndarray of str
        Empty where valid, otherwise a key of :data:`REASONS`.
    """

    alpha: np.ndarray
    phi: np.ndarray
    s_x: np.ndarray
    s_y: np.ndarray
    branch: str
    ambiguous: np.ndarray
    reason: np.ndarray

    def to_frame(self) -> pd.DataFrame:
        """Table with SI columns and ``*_deg`` companions for the angles."""
        return pd.DataFrame(
            {
                "alpha_deg": np.degrees(np.atleast_1d(self.alpha)),
                "phi_deg": np.degrees(np.atleast_1d(self.phi)),
                "s_x": np.atleast_1d(self.s_x),
                "s_y": np.atleast_1d(self.s_y),
                "ambiguous": np.atleast_1d(self.ambiguous),
                "reason": np.atleast_1d(self.reason),
            }
        )


def _check_branch(branch: str) -> None:
    if branch not in BRANCHES:
        raise ValueError(f"branch must be 'braking' or 'driving', got {branch!r}")


def _phi_from_q(q: np.ndarray, branch: str) -> np.ndarray:
    """Eq. (11) rearranged: sin(phi) = q, on the chosen branch."""
    base = np.arcsin(np.clip(q, -1.0, 1.0))
    return base if branch == "braking" else np.pi - base


def _sx_from_angles(alpha: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Eq. (9), s_x = tan(alpha)/tan(phi), written as tan(alpha)*cos(phi)/sin(phi).

    The cos/sin form is finite at phi = 90 deg (free rolling, s_x = 0).
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.tan(alpha) * np.cos(phi) / np.sin(phi)


def _domain_reason(theta, S, T, imprint_scale):
    """Reason code per element for inputs outside the domain of eq. (11)."""
    theta, S, T = np.broadcast_arrays(
        np.asarray(theta, float), np.asarray(S, float), np.asarray(T, float)
    )
    reason = np.full(theta.shape, "", dtype="<U24")
    finite = np.isfinite(theta) & np.isfinite(S) & np.isfinite(T)
    reason[~finite] = "not_finite"
    with np.errstate(invalid="ignore"):
        reason[(reason == "") & ((theta < 0) | (theta >= np.pi))] = "theta_out_of_range"
        reason[(reason == "") & (S <= 0)] = "S_not_positive"
        reason[(reason == "") & (T <= 0)] = "T_not_positive"
        q = S * np.sin(theta) / (T * imprint_scale)
        # q = 1 exactly is free rolling; forgive round-off of a few ulps above it
        q = np.where((q > 1.0) & (q <= 1.0 + 1e-12), 1.0, q)
        reason[(reason == "") & (q > 1.0)] = "S_sin_theta_over_T"
    return theta, S, T, q, reason


def _alpha_valid(alpha: np.ndarray) -> np.ndarray:
    # A tiny negative alpha is rounding at free rolling/locking, not a different answer.
    return (alpha >= -1e-12) & (alpha < HALF_PI)


def slips_from_striations(
    theta,
    S,
    T,
    branch: Branch = "braking",
    imprint_scale: float = 1.0,
) -> SlipResult:
    """Slip angle and slips from a striation angle and pitch, eqs. (11), (12), (9), (10).

    Parameters
    ----------
    theta : float or ndarray
        Striation angle to the forward mark tangent, toward the outside of the
        curve [rad], in [0, pi).
    S : float or ndarray
        Striation pitch measured along the mark [m].
    T : float or ndarray
        Tread shoulder block pitch measured on the tire [m].
    branch : {"braking", "driving"}
        Branch of eq. (11): ``"braking"`` takes phi <= 90 deg (braking or free
        rolling), ``"driving"`` takes phi > 90 deg.
    imprint_scale : float
        Ratio of the imprint pitch to T: r_d/r0 (about 0.98) for marks of the
        consistent print kinematics, r_eff/r0 (about 0.96) for the paper's
        literal eq. (22) (see the module notes).
        1.0 reproduces the paper.

    Returns
    -------
    SlipResult
        alpha = asin(S sin(theta)/T) - theta (eq. 11), phi = alpha + theta
        (eq. 12), s_x = tan(alpha)/tan(phi) (eq. 9), s_y = s_x tan(phi) =
        tan(alpha) (eq. 10). Scalars in give 0-d arrays out.

    Raises
    ------
    ValueError
        For scalar inputs outside the domain (the message names the input).
        Array inputs instead give NaN and a reason code per element.
    """
    _check_branch(branch)
    if not (np.isfinite(imprint_scale) and imprint_scale > 0):
        raise ValueError(f"imprint_scale must be positive, got {imprint_scale!r}")
    scalar = np.ndim(theta) == 0 and np.ndim(S) == 0 and np.ndim(T) == 0
    theta, S, T, q, reason = _domain_reason(theta, S, T, imprint_scale)

    other = "driving" if branch == "braking" else "braking"
    phi = _phi_from_q(q, branch)  # eq. (11) as sin(phi) = q
    alpha = phi - theta  # eq. (12)
    alpha_other = _phi_from_q(q, other) - theta
    in_domain = reason == ""
    ok = _alpha_valid(alpha)
    ambiguous = in_domain & ok & _alpha_valid(alpha_other)
    reason[in_domain & ~ok] = "alpha_out_of_range"
    alpha = np.where(ok, np.maximum(alpha, 0.0), alpha)

    s_x = _sx_from_angles(alpha, phi)  # eq. (9)
    s_y = np.tan(alpha)  # eq. (10): s_y = s_x tan(phi) = tan(alpha)
    reason[(reason == "") & (phi == 0.0)] = "s_x_indeterminate"

    bad = reason != ""
    # theta = 0 with alpha = 0 still fixes alpha and phi; only s_x is undefined.
    angle_bad = bad & (reason != "s_x_indeterminate")
    alpha = np.where(angle_bad, np.nan, alpha)
    phi = np.where(angle_bad, np.nan, phi)
    s_x = np.where(bad, np.nan, s_x)
    s_y = np.where(angle_bad, np.nan, s_y)

    if scalar and reason.item() not in ("", "s_x_indeterminate"):
        raise ValueError(_scalar_message(reason.item(), theta, S, T, imprint_scale))
    return SlipResult(alpha, phi, s_x, s_y, branch, ambiguous, reason)


def _scalar_message(code, theta, S, T, imprint_scale) -> str:
    th = float(np.degrees(theta))
    if code == "theta_out_of_range":
        return f"theta = {th:g} deg is outside [0, 180) deg"
    if code == "S_not_positive":
        return f"striation pitch S = {float(S):g} m must be positive"
    if code == "T_not_positive":
        return f"tread pitch T = {float(T):g} m must be positive"
    if code == "not_finite":
        return f"inputs must be finite: theta={th}, S={float(S)}, T={float(T)}"
    if code == "S_sin_theta_over_T":
        q = float(S * np.sin(theta) / (T * imprint_scale))
        return (
            f"S*sin(theta)/T = {q:.4g} > 1 (theta = {th:g} deg, S = {float(S):g} m, "
            f"T = {float(T):g} m): outside the domain of eq. (11)"
        )
    return f"theta = {th:g} deg, S = {float(S):g} m, T = {float(T):g} m: {REASONS[code]}"


def slips_direct(alpha, theta) -> SlipResult:
    """Slips when the wheel's orientation to the mark is known (the direct variant).

    For a non-steered rear wheel whose heading is fixed by matching the other
    wheels to their marks, alpha is measured directly and the striation angle
    theta gives phi = alpha + theta (eq. 12); s_x follows from eq. (9) and
    s_y = tan(alpha) from eq. (10). S and T are not needed.

    Parameters
    ----------
    alpha : float or ndarray
        Slip angle: wheel heading to the mark tangent [rad], in [0, pi/2).
    theta : float or ndarray
        Striation angle to the mark tangent [rad], in [0, pi).

    Returns
    -------
    SlipResult
        ``branch`` is ``"direct"``; ``ambiguous`` is all False, because phi
        is measured, not inferred.
    """
    scalar = np.ndim(alpha) == 0 and np.ndim(theta) == 0
    alpha, theta = np.broadcast_arrays(np.asarray(alpha, float), np.asarray(theta, float))
    reason = np.full(alpha.shape, "", dtype="<U24")
    reason[~(np.isfinite(alpha) & np.isfinite(theta))] = "not_finite"
    with np.errstate(invalid="ignore"):
        reason[(reason == "") & ((theta < 0) | (theta >= np.pi))] = "theta_out_of_range"
        reason[(reason == "") & ~_alpha_valid(alpha)] = "alpha_out_of_range"
        phi = alpha + theta  # eq. (12)
        reason[(reason == "") & (phi >= np.pi)] = "alpha_out_of_range"
        reason[(reason == "") & (phi == 0.0)] = "s_x_indeterminate"
    s_x = _sx_from_angles(alpha, phi)  # eq. (9)
    s_y = np.tan(alpha)  # eq. (10)
    bad = reason != ""
    angle_bad = bad & (reason != "s_x_indeterminate")
    if scalar and reason.item() not in ("", "s_x_indeterminate"):
        raise ValueError(
            f"alpha = {float(np.degrees(alpha)):g} deg, theta = "
            f"{float(np.degrees(theta)):g} deg: {REASONS[reason.item()]}"
        )
    return SlipResult(
        np.where(angle_bad, np.nan, alpha),
        np.where(angle_bad, np.nan, phi),
        np.where(bad, np.nan, s_x),
        np.where(angle_bad, np.nan, s_y),
        "direct",
        np.zeros(alpha.shape, bool),
        reason,
    )


def striations_from_slips(alpha, s_x, T, imprint_scale: float = 1.0):
    """Striation angle and pitch from the slips: the exact inverse of eqs. (9)-(12).

    phi follows from eq. (9) as tan(phi) = tan(alpha)/s_x, taken in (0, pi) so
    that s_x < 0 (driving) gives phi > 90 deg; theta = phi - alpha (eq. 12);
    S = T sin(phi)/sin(theta) (eq. 11). Equivalently S = T/(cos(alpha)(1 - s_x)),
    the ratio of wheel-centre speed to circumferential speed.

    Parameters
    ----------
    alpha : float or ndarray
        Slip angle [rad], in (0, pi/2).
    s_x : float or ndarray
        Longitudinal slip, braking positive [-], at most 1 (locked).
    T : float or ndarray
        Tread shoulder block pitch [m].
    imprint_scale : float
        Ratio of the imprint pitch to T (see the module notes).

    Returns
    -------
    theta : ndarray
        Striation angle [rad]; 0 for a locked wheel.
    S : ndarray
        Striation pitch along the mark [m]; inf for a locked wheel.

    Raises
    ------
    ValueError
        If alpha is outside (0, pi/2), s_x > 1 or T <= 0 (scalar or array).
    """
    alpha, s_x, T = np.broadcast_arrays(
        np.asarray(alpha, float), np.asarray(s_x, float), np.asarray(T, float)
    )
    if np.any(~np.isfinite(alpha)) or np.any((alpha <= 0) | (alpha >= HALF_PI)):
        raise ValueError("alpha must lie in (0, 90) deg")
    if np.any(~np.isfinite(s_x)) or np.any(s_x > 1.0):
        raise ValueError("s_x must be finite and at most 1 (locked wheel)")
    if np.any(~(T > 0)):
        raise ValueError("tread pitch T must be positive")
    phi = np.arctan2(np.tan(alpha), s_x)  # eq. (9), phi in (0, pi) since tan(alpha) > 0
    theta = phi - alpha  # eq. (12)
    with np.errstate(divide="ignore"):
        S = T * imprint_scale * np.sin(phi) / np.sin(theta)  # eq. (11)
    S = np.where(theta <= 0.0, np.inf, S)
    theta = np.maximum(theta, 0.0)
    return theta, S


# ---------------------------------------------------------------------------
# Uncertainty
# ---------------------------------------------------------------------------

OUTPUTS = ("alpha", "phi", "s_x", "s_y")


def _jacobian_striations(theta, S, T, branch, imprint_scale):
    """Partial derivatives of (alpha, phi, s_x, s_y) w.r.t. (theta, S, T).

    From eq. (11): phi = asin(q) (or pi - asin(q)), q = S sin(theta)/(T k);
    alpha = phi - theta; s_x = tan(alpha)/tan(phi); s_y = tan(alpha).
    Each entry has the broadcast shape of the inputs; dphi -> inf as q -> 1.
    """
    sign = 1.0 if branch == "braking" else -1.0
    q = S * np.sin(theta) / (T * imprint_scale)
    with np.errstate(divide="ignore", invalid="ignore"):
        dasin = 1.0 / np.sqrt(1.0 - q * q)
        dphi = {
            "theta": sign * dasin * S * np.cos(theta) / (T * imprint_scale),
            "S": sign * dasin * np.sin(theta) / (T * imprint_scale),
            "T": -sign * dasin * q / T,
        }
        phi = _phi_from_q(q, branch)
        alpha = phi - theta
        dsx_dalpha = 1.0 / (np.cos(alpha) ** 2 * np.tan(phi))
        dsx_dphi = -np.tan(alpha) / np.sin(phi) ** 2
        dsy_dalpha = 1.0 / np.cos(alpha) ** 2
    jac = {}
    for var in ("theta", "S", "T"):
        dalpha = dphi[var] - (1.0 if var == "theta" else 0.0)
        jac["alpha", var] = dalpha
        jac["phi", var] = dphi[var]
        jac["s_x", var] = dsx_dalpha * dalpha + dsx_dphi * dphi[var]
        jac["s_y", var] = dsy_dalpha * dalpha
    return jac


def slip_uncertainty_linear(
    theta,
    S,
    T,
    sd_theta=0.0,
    sd_S=0.0,
    sd_T=0.0,
    branch: Branch = "braking",
    imprint_scale: float = 1.0,
) -> dict[str, np.ndarray]:
    """First-order (GUM) standard uncertainties of alpha, phi, s_x and s_y.

    Propagates independent standard uncertainties of theta [rad], S [m] and
    T [m] through the analytic partial derivatives of eqs. (11), (12), (9)
    and (10). Near phi -> 90 deg the derivative of asin diverges and the SD
    goes to infinity: the inversion is badly conditioned there, and the result
    says so rather than hiding it.

    Returns
    -------
    dict
        ``{"alpha": sd, "phi": sd, "s_x": sd, "s_y": sd}`` ([rad] for angles).
    """
    _check_branch(branch)
    theta, S, T, sd_theta, sd_S, sd_T = np.broadcast_arrays(
        *(np.asarray(a, float) for a in (theta, S, T, sd_theta, sd_S, sd_T))
    )
    jac = _jacobian_striations(theta, S, T, branch, imprint_scale)
    sds = {"theta": sd_theta, "S": sd_S, "T": sd_T}
    out = {}
    for name in OUTPUTS:
        with np.errstate(invalid="ignore"):
            var = sum(np.where(sds[v] == 0, 0.0, (jac[name, v] * sds[v]) ** 2) for v in sds)
        out[name] = np.sqrt(var)
    return out


def slip_uncertainty_direct_linear(alpha, theta, sd_alpha=0.0, sd_theta=0.0):
    """First-order uncertainties for :func:`slips_direct` (eqs. 12, 9, 10).

    Returns
    -------
    dict
        SDs of ``alpha``, ``phi``, ``s_x`` and ``s_y``.
    """
    alpha, theta, sd_alpha, sd_theta = np.broadcast_arrays(
        *(np.asarray(a, float) for a in (alpha, theta, sd_alpha, sd_theta))
    )
    phi = alpha + theta
    with np.errstate(divide="ignore", invalid="ignore"):
        dsx_dalpha = 1.0 / (np.cos(alpha) ** 2 * np.tan(phi)) - np.tan(alpha) / np.sin(phi) ** 2
        dsx_dtheta = -np.tan(alpha) / np.sin(phi) ** 2
    return {
        "alpha": np.abs(sd_alpha) + 0.0 * theta,
        "phi": np.hypot(sd_alpha, sd_theta),
        "s_x": np.hypot(dsx_dalpha * sd_alpha, dsx_dtheta * sd_theta),
        "s_y": np.abs(sd_alpha / np.cos(alpha) ** 2),
    }


@dataclass(frozen=True)
class MonteCarloSummary:
    """Monte Carlo summary of one scalar input case.

    Attributes
    ----------
    mean, sd, lo95, hi95 : dict of str -> float
        Mean, standard deviation and the 2.5 % / 97.5 % quantiles of each
        output, over the samples that fell inside the domain.
    out_of_domain : float
        Fraction of samples for which eq. (11) had no valid answer [-].
    n : int
        Number of samples drawn.
    """

    mean: dict
    sd: dict
    lo95: dict
    hi95: dict
    out_of_domain: float
    n: int


def _summarise(samples: dict, valid: np.ndarray, n: int) -> MonteCarloSummary:
    mean, sd, lo, hi = {}, {}, {}, {}
    for name in OUTPUTS:
        # s_x alone may be indeterminate where theta = 0; take its own finite samples
        v = samples[name][valid & np.isfinite(samples[name])]
        if v.size >= 2:
            mean[name] = float(np.mean(v))
            sd[name] = float(np.std(v, ddof=1))
            lo[name], hi[name] = (float(x) for x in np.quantile(v, [0.025, 0.975]))
        else:
            mean[name] = sd[name] = lo[name] = hi[name] = float("nan")
    return MonteCarloSummary(mean, sd, lo, hi, float(1.0 - valid.mean()), n)


def slip_uncertainty_mc(
    theta: float,
    S: float,
    T: float,
    sd_theta: float = 0.0,
    sd_S: float = 0.0,
    sd_T: float = 0.0,
    branch: Branch = "braking",
    imprint_scale: float = 1.0,
    n: int = 100_000,
    seed: int = 0,
) -> MonteCarloSummary:
    """Monte Carlo uncertainty of alpha, phi, s_x and s_y (GUM Supplement 1).

    Draws ``n`` independent normal samples of theta, S and T (vectorised,
    seeded) and pushes them through :func:`slips_from_striations`. Samples that
    leave the domain of eq. (11) are counted, not silently dropped: near
    phi -> 90 deg a large fraction of them does, and ``out_of_domain`` shows it.

    Returns
    -------
    MonteCarloSummary
    """
    rng = np.random.default_rng(seed)
    th = theta + sd_theta * rng.standard_normal(n)
    ss = S + sd_S * rng.standard_normal(n)
    tt = T + sd_T * rng.standard_normal(n)
    res = slips_from_striations(th, ss, tt, branch=branch, imprint_scale=imprint_scale)
    valid = (res.reason == "") | (res.reason == "s_x_indeterminate")
    samples = {name: getattr(res, name) for name in OUTPUTS}
    return _summarise(samples, valid, n)


def slip_uncertainty_direct_mc(
    alpha: float,
    theta: float,
    sd_alpha: float = 0.0,
    sd_theta: float = 0.0,
    n: int = 100_000,
    seed: int = 0,
) -> MonteCarloSummary:
    """Monte Carlo uncertainty for the direct variant (:func:`slips_direct`)."""
    rng = np.random.default_rng(seed)
    aa = alpha + sd_alpha * rng.standard_normal(n)
    th = theta + sd_theta * rng.standard_normal(n)
    res = slips_direct(aa, th)
    valid = (res.reason == "") | (res.reason == "s_x_indeterminate")
    return _summarise({name: getattr(res, name) for name in OUTPUTS}, valid, n)


# ---------------------------------------------------------------------------
# Sensitivity (Beauchamp et al., SAE 2016-01-1468)
# ---------------------------------------------------------------------------


def theta_vs_sx_table(alphas, s_x_values) -> pd.DataFrame:
    """Striation angle theta against s_x for given slip angles.

    Uses the forward relation of :func:`striations_from_slips` (eqs. 9, 12):
    theta = atan2(tan(alpha), s_x) - alpha. T does not enter theta.

    Parameters
    ----------
    alphas : sequence of float
        Slip angles [rad].
    s_x_values : sequence of float
        Longitudinal slips, braking positive, at most 1 [-].

    Returns
    -------
    DataFrame
        Columns ``alpha_deg, s_x, theta_deg``; one row per pair.
    """
    a, s = np.meshgrid(np.asarray(alphas, float), np.asarray(s_x_values, float), indexing="ij")
    theta, _ = striations_from_slips(a, s, 1.0)
    return pd.DataFrame(
        {
            "alpha_deg": np.degrees(a).ravel(),
            "s_x": s.ravel(),
            "theta_deg": np.degrees(theta).ravel(),
        }
    )


def theta_spread(alpha):
    """Swing of the striation angle between free rolling and lock-up [rad].

    Free rolling (s_x = 0) gives theta = 90 deg - alpha; lock-up (s_x = 1)
    gives theta = 0; so the spread is 90 deg - alpha: about 85 deg at
    alpha = 5 deg and 5 deg at alpha = 85 deg (Beauchamp et al., SAE
    2016-01-1468). Computed from the forward relation at both ends.

    Parameters
    ----------
    alpha : float or ndarray
        Slip angle [rad].
    """
    free, _ = striations_from_slips(alpha, 0.0, 1.0)
    locked, _ = striations_from_slips(alpha, 1.0, 1.0)
    return free - locked


# ---------------------------------------------------------------------------
# Plain words, sensitivity to T and a Monte Carlo per station
# ---------------------------------------------------------------------------

#: A station is ill-conditioned when a change of T by +-3 % or by its SD flips
#: the branch, leaves the domain of eq. (11), or moves alpha by more than this.
ILL_CONDITIONED_ALPHA_DEG = 5.0
#: The relative changes of T of the sensitivity table (besides +-1 SD).
T_CHANGES = (-0.03, 0.03)


def auto_branch(theta, S, T, imprint_scale: float = 1.0):
    """Slips on the branch of eq. (11) that fits, braking where both do.

    Parameters
    ----------
    theta, S, T : float or ndarray
        As in :func:`slips_from_striations` (broadcast together).
    imprint_scale : float
        Imprint pitch / T.

    Returns
    -------
    alpha, phi, s_x : ndarray
        On the chosen branch [rad], [rad], [-]; NaN where neither fits.
    branch : ndarray of str
        ``"braking"``, ``"driving"`` or ``""`` (neither).
    ambiguous : ndarray of bool
        Both branches fit.
    reason : ndarray of str
        The braking branch's reason where neither fits, else "".
    """
    th, ss, tt = np.broadcast_arrays(*(np.asarray(a, float) for a in (theta, S, T)))
    res = {b: slips_from_striations(th, ss, tt, b, imprint_scale) for b in BRANCHES}
    ok = {b: res[b].reason == "" for b in BRANCHES}
    drive = ~ok["braking"] & ok["driving"]
    branch = np.where(ok["braking"], "braking", np.where(drive, "driving", ""))
    pick = {k: np.where(drive, getattr(res["driving"], k), getattr(res["braking"], k)) for k in (
        "alpha", "phi", "s_x")}  # fmt: skip
    none = branch == ""
    for k in pick:
        pick[k] = np.where(none, np.nan, pick[k])
    reason = np.where(none, res["braking"].reason, "")
    return pick["alpha"], pick["phi"], pick["s_x"], branch, ok["braking"] & ok["driving"], reason


def sensitivity_to_pitch(
    theta, S, T: float, T_sd: float = 0.0, imprint_scale: float = 1.0, changes=T_CHANGES
) -> pd.DataFrame:
    """How alpha and s_x move when T changes by -+ its SD and by -+3 %.

    Near free rolling (phi -> 90 deg) eq. (11) is badly conditioned: a few per
    cent in T move alpha by degrees, and can push the station out of the
    domain of the braking branch onto the driving one (an issue-11 example:
    T + 4 % turned 3.8 deg of braking into 46 deg of "driving"). Each
    station is inverted on the branch that fits (:func:`auto_branch`) with T
    at its nominal value, at T -+ T_sd and at T (1 + c) for each change c.

    Parameters
    ----------
    theta, S : (N,) ndarray
        Striation angle [rad] and pitch [m] per station.
    T, T_sd : float
        Tread pitch and its SD [m].
    imprint_scale : float
        Imprint pitch / T.
    changes : sequence of float
        Relative changes of T [-].

    Returns
    -------
    DataFrame
        ``alpha_deg, s_x, branch`` at the nominal T; for each case ``tag`` in
        ``T-sd, T+sd, T-3%, T+3%``: ``alpha_deg[tag]``, ``s_x[tag]``,
        ``branch[tag]``; ``dalpha_max_deg`` (largest |change| of alpha, inf
        where a case leaves the domain), ``ds_x_max``, ``branch_flips`` (a
        case changes or loses the branch) and ``ill_conditioned``
        (``branch_flips`` or ``dalpha_max_deg`` > :data:`ILL_CONDITIONED_ALPHA_DEG`).
    """
    theta = np.atleast_1d(np.asarray(theta, float))
    S = np.atleast_1d(np.asarray(S, float))
    a0, _, sx0, b0, _, _ = auto_branch(theta, S, T, imprint_scale)
    out = {"alpha_deg": np.degrees(a0), "s_x": sx0, "branch": b0}
    cases = []
    if T_sd > 0:
        cases += [("T-sd", T - T_sd), ("T+sd", T + T_sd)]
    cases += [(f"T{100 * c:+.0f}%", T * (1.0 + c)) for c in changes]
    da = np.zeros(len(theta))
    dsx = np.zeros(len(theta))
    flips = np.zeros(len(theta), bool)
    for tag, Tc in cases:
        a, _, sx, b, _, _ = auto_branch(theta, S, Tc, imprint_scale)
        out[f"alpha_deg[{tag}]"] = np.degrees(a)
        out[f"s_x[{tag}]"] = sx
        out[f"branch[{tag}]"] = b
        with np.errstate(invalid="ignore"):
            d = np.where(np.isfinite(a), np.abs(np.degrees(a - a0)), np.inf)
            da = np.fmax(da, d)
            dsx = np.fmax(dsx, np.where(np.isfinite(sx), np.abs(sx - sx0), np.inf))
        flips |= b != b0
    valid = b0 != ""
    out["dalpha_max_deg"] = np.where(valid, da, np.nan)
    out["ds_x_max"] = np.where(valid, dsx, np.nan)
    out["branch_flips"] = valid & flips
    out["ill_conditioned"] = valid & (flips | (da > ILL_CONDITIONED_ALPHA_DEG))
    return pd.DataFrame(out)


def slips_mc_stations(
    theta,
    S,
    theta_sd,
    S_sd,
    T: float,
    T_sd: float = 0.0,
    imprint_scale: float = 1.0,
    n: int = 2000,
    seed: int = 0,
) -> pd.DataFrame:
    """Monte Carlo of every station with the uncertainty of T, on the branch that fits.

    Draws ``n`` normal samples of theta, S and T per station (GUM Supplement
    1; T is one tire, so one draw of T per sample is shared by all stations)
    and inverts each with :func:`auto_branch`, so that a sample may switch
    branch where the station is ill-conditioned; the spread then shows it,
    where the first-order SD of the chosen branch does not.

    Parameters
    ----------
    theta, S, theta_sd, S_sd : (N,) ndarray
        Measured values and SDs [rad], [m].
    T, T_sd : float
        Tread pitch and its SD [m].
    imprint_scale : float
        Imprint pitch / T.
    n : int
        Samples per station.
    seed : int
        Seed of the generator (results are reproducible).

    Returns
    -------
    DataFrame
        ``alpha_mc_sd_deg, alpha_lo95_deg, alpha_hi95_deg, s_x_mc_sd, s_x_lo95,
        s_x_hi95`` over the samples that fit a branch, ``other_branch_fraction``
        (samples on the other branch than the nominal station's) and
        ``out_of_domain_fraction`` (samples that fit neither).
    """
    theta = np.atleast_1d(np.asarray(theta, float))
    S = np.atleast_1d(np.asarray(S, float))
    theta_sd = np.nan_to_num(np.broadcast_to(np.asarray(theta_sd, float), theta.shape))
    S_sd = np.nan_to_num(np.broadcast_to(np.asarray(S_sd, float), S.shape))
    rng = np.random.default_rng(seed)
    m = len(theta)
    th = theta[:, None] + theta_sd[:, None] * rng.standard_normal((m, n))
    ss = S[:, None] + S_sd[:, None] * rng.standard_normal((m, n))
    tt = T + T_sd * rng.standard_normal((1, n))
    a, _, sx, b, _, _ = auto_branch(th, ss, tt, imprint_scale)
    _, _, _, b0, _, _ = auto_branch(theta, S, T, imprint_scale)
    fit = b != ""
    nfit = fit.sum(axis=1)
    enough = (nfit >= 20) & (b0 != "")

    def q(x, p):
        with np.errstate(invalid="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN rows stay NaN
            return np.where(enough, np.nanquantile(np.where(fit, x, np.nan), p, axis=1), np.nan)

    def sd(x):
        xm = np.where(fit, x, np.nan)
        with np.errstate(invalid="ignore"):
            mean = np.nansum(np.nan_to_num(xm), axis=1) / np.maximum(nfit, 1)
            var = np.nansum(np.nan_to_num(xm - mean[:, None]) ** 2, axis=1) / np.maximum(
                nfit - 1, 1
            )
        return np.where(enough, np.sqrt(var), np.nan)

    other = fit & (b != b0[:, None])
    return pd.DataFrame(
        {
            "alpha_mc_sd_deg": np.degrees(sd(a)),
            "alpha_lo95_deg": np.degrees(q(a, 0.025)),
            "alpha_hi95_deg": np.degrees(q(a, 0.975)),
            "s_x_mc_sd": sd(sx),
            "s_x_lo95": q(sx, 0.025),
            "s_x_hi95": q(sx, 0.975),
            "other_branch_fraction": np.where(b0 != "", other.sum(axis=1) / n, np.nan),
            "out_of_domain_fraction": 1.0 - nfit / n,
        }
    )


def reason_text(
    slip_reason,
    branch,
    ambiguous,
    q=None,
    alpha_other_deg=None,
    ill_conditioned=None,
    measure_text=None,
) -> np.ndarray:
    """Plain words per station: what the inversion did, or why it could not.

    Parameters
    ----------
    slip_reason : (N,) array of str
        Codes of :data:`REASONS` ("" where inverted) or ``"no_measurement"``.
    branch : (N,) array of str
        Branch used ("" where not inverted).
    ambiguous : (N,) array of bool
        Both branches fit.
    q : (N,) ndarray, optional
        S sin(theta) / T_imprint, quoted when it exceeds 1.
    alpha_other_deg : (N,) ndarray, optional
        alpha on the other branch, quoted where ambiguous.
    ill_conditioned : (N,) array of bool, optional
        From :func:`sensitivity_to_pitch`.
    measure_text : (N,) array of str, optional
        Why theta or S could not be measured, in words.

    Returns
    -------
    (N,) ndarray of str
    """
    code = np.atleast_1d(np.asarray(slip_reason, str))
    n = len(code)
    branch = np.broadcast_to(np.asarray(branch, str), (n,))
    amb = np.broadcast_to(np.asarray(ambiguous, bool), (n,))
    out = []
    for i in range(n):
        c = code[i]
        if c == "no_measurement":
            why = "" if measure_text is None else str(measure_text[i])
            out.append(f"not measured: {why}" if why else "not measured")
            continue
        if c == "S_sin_theta_over_T":
            qi = float(q[i]) if q is not None else float("nan")
            out.append(
                f"not inverted: S sin(theta)/T = {qi:.3f} > 1, no slip angle fits eq. (11); "
                "S is too long for T at this theta (T too small, or S or theta off)"
            )
            continue
        if c == "alpha_out_of_range":
            out.append("not inverted: neither branch of eq. (11) gives alpha in [0, 90) deg")
            continue
        if c:
            out.append(f"not inverted: {REASONS.get(c, c)}")
            continue
        words = "braking or free rolling" if branch[i] == "braking" else "driven"
        if amb[i]:
            other = ""
            if alpha_other_deg is not None:
                other = f" (alpha {float(alpha_other_deg[i]):.1f} deg)"
            other_name = "driving" if branch[i] == "braking" else "braking"
            s = f"{branch[i]} branch ({words}); ambiguous: the {other_name} branch also fits{other}"
        else:
            s = f"{branch[i]} branch ({words}), the only one that fits"
        if ill_conditioned is not None and bool(ill_conditioned[i]):
            s += (
                "; ill-conditioned: T -+ 3 % (or -+ its SD) flips the branch or moves "
                f"alpha by more than {ILL_CONDITIONED_ALPHA_DEG:g} deg"
            )
        out.append(s)
    return np.array(out, dtype=object)


def sensitivity_summary(
    theta, S, T: float, T_sd: float = 0.0, imprint_scale: float = 1.0, changes=T_CHANGES
) -> pd.DataFrame:
    """One mark's answer for T -+ its SD and -+ 3 %: a row per value of T.

    Built on :func:`sensitivity_to_pitch`. For the nominal T and each change
    it gives the T used [mm], the median alpha [deg] and s_x over the stations
    that fit a branch, how many fit, how many on the driving branch, and how
    many changed branch against the nominal T.

    Parameters
    ----------
    theta, S : (N,) ndarray
        Striation angle [rad] and pitch [m] per station.
    T, T_sd : float
        Tread pitch and its SD [m].
    imprint_scale : float
        Imprint pitch / T.
    changes : sequence of float
        Relative changes of T [-].

    Returns
    -------
    DataFrame
        ``T_case, T_mm, alpha_median_deg, s_x_median, inverted, driving,
        branch_changed``.
    """
    sens = sensitivity_to_pitch(theta, S, T, T_sd, imprint_scale, changes)
    cases = [("T", T, "")]
    if T_sd > 0:
        cases += [("T-sd", T - T_sd, "[T-sd]"), ("T+sd", T + T_sd, "[T+sd]")]
    cases += [(f"T{100 * c:+.0f}%", T * (1 + c), f"[T{100 * c:+.0f}%]") for c in changes]
    rows = []
    for tag, Tc, suffix in cases:
        a = sens[f"alpha_deg{suffix}"].to_numpy(float)
        sx = sens[f"s_x{suffix}"].to_numpy(float)
        b = sens[f"branch{suffix}"].to_numpy(str)
        ok = np.isfinite(a)
        rows.append(
            {
                "T_case": tag,
                "T_mm": 1e3 * Tc,
                "alpha_median_deg": float(np.median(a[ok])) if ok.any() else np.nan,
                "s_x_median": float(np.median(sx[ok & np.isfinite(sx)]))
                if (ok & np.isfinite(sx)).any()
                else np.nan,
                "inverted": int(ok.sum()),
                "driving": int((b == "driving").sum()),
                "branch_changed": int((b != sens.branch.to_numpy(str)).sum()),
            }
        )
    return pd.DataFrame(rows)


def check_pitch_metres(
    value: float, name: str = "T", limits: tuple[float, float] = TREAD_PITCH_RANGE_M
) -> float:
    """Refuse a pitch that cannot be in metres (e.g. 32.65 for a 32.65 mm pitch).

    Parameters
    ----------
    value : float
        The pitch as given [m].
    name : str
        The input's name, for the message (a flag or a key).
    limits : (float, float)
        The plausible range [m]: :data:`yawkit.constants.TREAD_PITCH_RANGE_M` for a
        tread pitch T (the default), :data:`yawkit.constants.STRIATION_PITCH_RANGE_M`
        for a striation pitch S.

    Returns
    -------
    float
        ``value``, when it lies within ``limits``.

    Raises
    ------
    ValueError
        One line naming the input: "looks like millimetres" from 1 up (with
        the value in metres to give instead), else the plausible range.
    """
    v = float(value)
    lo, hi = limits
    if not np.isfinite(v) or v <= 0:
        raise ValueError(f"{name} = {value!r}: a pitch must be a positive number of metres")
    if v >= 1.0:
        raise ValueError(
            f"{name} = {v:g} looks like millimetres: give the pitch in metres "
            f"({v / 1000:g} for {v:g} mm)"
        )
    if not lo <= v <= hi:
        raise ValueError(
            f"{name} = {v:g} m is not a plausible pitch: expected {lo:g} to {hi:g} m "
            f"({lo * 1e3:g} to {hi * 1e3:g} mm)"
        )
    return v
