"""Critical speed from the radius of a yaw mark: eq. (1) of the reference paper.

v = sqrt(mu * g * r) (eq. 1; the paper takes g = 9.8 m/s^2). The radius comes
either from a chord C and middle ordinate M, r = C^2/(8 M) + M/2 (the circle
through the chord's ends and its midpoint offset), or from a least-squares
circle fit to a surveyed mark polyline over a chosen chord length (20 m by
default, after Amirault & MacInnis, SAE 2009-01-0103).

The uncertainty analysis follows the first-order propagation used in SAE J2969
style critical-speed error analyses: independent standard uncertainties of mu,
C and M (or of the fitted points) give the SD of r and of v.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import optimize

from yawkit.constants import KMH, G

G_DEFAULT = G  # standard gravity [m/s^2]; the paper uses 9.8


def critical_speed(mu, radius, g: float = G_DEFAULT):
    """Critical speed, eq. (1): v = sqrt(mu * g * r).

    Parameters
    ----------
    mu : float or ndarray
        Tire-road friction coefficient [-].
    radius : float or ndarray
        Mark radius [m].
    g : float
        Gravitational acceleration [m/s^2].

    Returns
    -------
    float or ndarray
        Speed [m/s].
    """
    mu = np.asarray(mu, float)
    radius = np.asarray(radius, float)
    if np.any(~(mu > 0)):
        raise ValueError(f"mu must be positive, got {mu}")
    if np.any(~(radius > 0)):
        raise ValueError(f"radius must be positive, got {radius}")
    if not g > 0:
        raise ValueError(f"g must be positive, got {g}")
    return np.sqrt(mu * g * radius)  # eq. (1)


def radius_from_chord(chord, middle_ordinate):
    """Radius of the circle through a chord's ends and its middle ordinate.

    r = C^2/(8 M) + M/2, from (r - M)^2 + (C/2)^2 = r^2.

    Parameters
    ----------
    chord : float or ndarray
        Chord length C [m].
    middle_ordinate : float or ndarray
        Middle ordinate M, the offset of the arc from the chord's midpoint [m].
    """
    c = np.asarray(chord, float)
    m = np.asarray(middle_ordinate, float)
    if np.any(~(c > 0)):
        raise ValueError(f"chord must be positive, got {c}")
    if np.any(~(m > 0)):
        raise ValueError(f"middle ordinate must be positive, got {m}")
    if np.any(m > c / 2):
        raise ValueError("middle ordinate must not exceed half the chord (a semicircle)")
    return c * c / (8.0 * m) + m / 2.0


@dataclass(frozen=True)
class SpeedEstimate:
    """Critical-speed estimate with first-order standard uncertainties.

    Attributes
    ----------
    radius, radius_sd : float
        Radius and its SD [m].
    speed, speed_sd : float
        Critical speed and its SD [m/s].
    """

    radius: float
    radius_sd: float
    speed: float
    speed_sd: float

    @property
    def speed_km_h(self) -> float:
        """Speed [km/h]."""
        return self.speed * KMH

    def to_dict(self) -> dict:
        """SI values with ``*_sd`` companions, plus ``speed_km_h``."""
        return {
            "radius_m": self.radius,
            "radius_m_sd": self.radius_sd,
            "speed_m_s": self.speed,
            "speed_m_s_sd": self.speed_sd,
            "speed_km_h": self.speed_km_h,
            "speed_km_h_sd": self.speed_sd * KMH,
        }


def _speed_with_radius(mu, sd_mu, radius, sd_radius, g) -> SpeedEstimate:
    """Propagate SDs of mu and r through eq. (1): (dv/v)^2 = (dmu/2mu)^2 + (dr/2r)^2."""
    v = float(critical_speed(mu, radius, g))
    rel = np.hypot(sd_mu / (2.0 * mu), sd_radius / (2.0 * radius))
    return SpeedEstimate(float(radius), float(sd_radius), v, float(v * rel))


def speed_from_chord(
    chord: float,
    middle_ordinate: float,
    mu: float,
    sd_chord: float = 0.0,
    sd_middle_ordinate: float = 0.0,
    sd_mu: float = 0.0,
    g: float = G_DEFAULT,
) -> SpeedEstimate:
    """Critical speed from chord and middle ordinate, with uncertainty.

    dr/dC = C/(4 M) and dr/dM = 1/2 - C^2/(8 M^2) propagate the SDs of C and M
    to r; eq. (1) then gives dv/v = dr/(2 r) (+) dmu/(2 mu).

    Parameters
    ----------
    chord, middle_ordinate : float
        C and M [m].
    mu : float
        Friction coefficient [-].
    sd_chord, sd_middle_ordinate, sd_mu : float
        Standard uncertainties of C [m], M [m] and mu [-].
    g : float
        Gravitational acceleration [m/s^2].
    """
    r = float(radius_from_chord(chord, middle_ordinate))
    dr_dc = chord / (4.0 * middle_ordinate)
    dr_dm = 0.5 - chord**2 / (8.0 * middle_ordinate**2)
    sd_r = float(np.hypot(dr_dc * sd_chord, dr_dm * sd_middle_ordinate))
    return _speed_with_radius(mu, sd_mu, r, sd_r, g)


@dataclass(frozen=True)
class CircleFit:
    """Least-squares circle through plan points.

    Attributes
    ----------
    center : (2,) ndarray
        Circle centre in the frame of the input points [m].
    radius, radius_sd : float
        Radius and its standard uncertainty from the fit residuals [m].
    rms : float
        RMS of the geometric residuals [m].
    n : int
        Number of points used.
    """

    center: np.ndarray
    radius: float
    radius_sd: float
    rms: float
    n: int


def _as_points(points) -> np.ndarray:
    p = np.asarray(points, float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"points must have shape (N, 2), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("points contain NaN or infinite values")
    if len(p) < 3:
        raise ValueError(f"a circle fit needs at least 3 points, got {len(p)}")
    return p


def fit_circle(points) -> CircleFit:
    """Geometric least-squares circle fit.

    An algebraic (Kasa) fit gives the start: x^2 + y^2 + D x + E y + F = 0 is
    linear in (D, E, F). scipy's ``least_squares`` then minimises the
    geometric residuals |p_i - c| - r. The radius SD comes from the Jacobian at
    the solution, scaled by the residual variance.

    Parameters
    ----------
    points : (N, 2) ndarray
        Plan coordinates [m]; large offsets (UTM) are handled by centring.
    """
    p = _as_points(points)
    origin = p.mean(axis=0)
    q = p - origin  # work near the origin so that UTM offsets lose no precision
    a = np.column_stack([q[:, 0], q[:, 1], np.ones(len(q))])
    b = -(q[:, 0] ** 2 + q[:, 1] ** 2)
    (d, e, f), _, rank, _ = np.linalg.lstsq(a, b, rcond=None)
    span = float(np.ptp(q, axis=0).max())
    if rank < 3 or span == 0.0:
        raise ValueError("points are collinear or coincident: no circle fits (straight mark?)")
    c0 = np.array([-d / 2.0, -e / 2.0])
    r0 = np.sqrt(max(c0 @ c0 - f, 0.0))
    if not np.isfinite(r0) or r0 <= 0:
        raise ValueError("points are collinear or degenerate: no circle fits")

    def residuals(x):
        return np.hypot(q[:, 0] - x[0], q[:, 1] - x[1]) - x[2]

    sol = optimize.least_squares(residuals, np.array([c0[0], c0[1], r0]), method="lm")
    res = sol.fun
    dof = max(len(q) - 3, 1)
    s2 = float(res @ res) / dof
    try:
        cov = np.linalg.inv(sol.jac.T @ sol.jac) * s2
        r_sd = float(np.sqrt(max(cov[2, 2], 0.0)))
    except np.linalg.LinAlgError:
        r_sd = float("inf")
    return CircleFit(sol.x[:2] + origin, float(abs(sol.x[2])), r_sd, float(np.sqrt(s2)), len(q))


def chord_segment(points, chord_length: float = 20.0, start: float = 0.0) -> np.ndarray:
    """The part of a polyline that spans ``chord_length`` of arc from ``start``.

    Parameters
    ----------
    points : (N, 2) ndarray
        Mark polyline in travel order [m].
    chord_length : float
        Arc length to keep [m]; 20 m by default (Amirault & MacInnis).
    start : float
        Arc-length station at which the segment starts [m].

    Returns
    -------
    (K, 2) ndarray
        The vertices inside [start, start + chord_length], with the end points
        interpolated onto the bounds.
    """
    p = _as_points(points)
    if not chord_length > 0:
        raise ValueError(f"chord length must be positive, got {chord_length}")
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
    end = start + chord_length
    if start < 0 or end > s[-1] + 1e-9:
        raise ValueError(
            f"chord {start:g}..{end:g} m lies outside the polyline (length {s[-1]:.3f} m)"
        )
    inner = (s > start) & (s < end)
    ends = (
        [np.interp(start, s, p[:, i]) for i in range(2)],
        [np.interp(end, s, p[:, i]) for i in range(2)],
    )
    return np.vstack([ends[0], p[inner], ends[1]])


def speed_from_polyline(
    points,
    mu: float,
    sd_mu: float = 0.0,
    chord_length: float = 20.0,
    start: float = 0.0,
    g: float = G_DEFAULT,
) -> SpeedEstimate:
    """Critical speed from a circle fitted to a mark polyline over a chord.

    Parameters
    ----------
    points : (N, 2) ndarray
        Mark polyline in travel order [m].
    mu, sd_mu : float
        Friction coefficient and its SD [-].
    chord_length, start : float
        Arc length of the fitted part and its starting station [m].
    g : float
        Gravitational acceleration [m/s^2].
    """
    fit = fit_circle(chord_segment(points, chord_length, start))
    return _speed_with_radius(mu, sd_mu, fit.radius, fit.radius_sd, g)
