"""Report figures (matplotlib, no pyplot state): profiles, slips, path, comparison."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

WHEEL_COLOURS = {"FL": "tab:blue", "FR": "tab:red", "RL": "tab:green", "RR": "tab:orange"}


def robust_limits(
    values, lower: float = 2.0, upper: float = 98.0, pad: float = 0.1
) -> tuple[float, float]:
    """Axis limits from percentiles of the finite values, so one outlier cannot set the scale.

    Parameters
    ----------
    values : array_like or sequence of array_like
        The plotted values (NaN and inf ignored).
    lower, upper : float
        Percentiles spanned [%].
    pad : float
        Margin added on each side, as a share of the span [-].

    Returns
    -------
    (float, float)
        Lower and upper limit; (-1, 1) when no value is finite, and a span of at
        least 1e-9 (or 2 % of the level) when all values are equal.
    """
    parts = values if isinstance(values, (list, tuple)) else [values]
    v = np.concatenate([np.ravel(np.asarray(x, float)) for x in parts]) if parts else np.array([])
    v = v[np.isfinite(v)]
    if not v.size:
        return -1.0, 1.0
    lo, hi = (float(x) for x in np.percentile(v, [lower, upper]))
    span = hi - lo
    if span <= 0.0:
        span = max(abs(lo) * 0.02, 1e-9)
        return lo - span, hi + span
    return lo - pad * span, hi + pad * span


def mark_outliers(ax, s, y, limits, colour) -> int:
    """Draw finite points beyond ``limits`` as triangles at the edge; return their count."""
    s, y = np.asarray(s, float), np.asarray(y, float)
    lo, hi = limits
    n = 0
    finite = np.isfinite(y)  # inf is no value to plot, NaN a station not measured
    for edge, mask, marker in ((hi, finite & (y > hi), "^"), (lo, finite & (y < lo), "v")):
        if mask.any():
            ax.plot(s[mask], np.full(mask.sum(), edge), ls="none", marker=marker, ms=4,
                    color=colour, clip_on=False)  # fmt: skip
            n += int(mask.sum())
    return n


def _robust_axis(ax, series) -> None:
    """Robust y limits for ``ax`` from (s, y, colour) series; out-of-range points marked."""
    limits = robust_limits([y for _, y, _ in series])
    ax.set_ylim(*limits)
    n = sum(mark_outliers(ax, s, y, limits, c) for s, y, c in series)
    if n:
        ax.text(0.99, 0.02, f"{n} point(s) beyond the axis, marked at its edge",
                transform=ax.transAxes, ha="right", va="bottom", fontsize=7)  # fmt: skip


def _band(ax, s, y, sd, colour, label):
    ax.plot(s, y, color=colour, lw=1.2, label=label)
    ax.fill_between(s, y - 2 * sd, y + 2 * sd, color=colour, alpha=0.2, lw=0)


def profiles_figure(tables: dict) -> Figure:
    """theta(s) and S(s) per measured mark, with +-2 SD bands and the simulated values.

    Parameters
    ----------
    tables : dict of str -> DataFrame
        Per wheel: columns ``s_m, theta_deg, theta_sd_deg, S_m, S_sd_m`` and,
        when compared, ``theta_sim_deg, S_sim_m``.
    """
    fig = Figure(figsize=(9, 6.5), layout="constrained")
    ax_t, ax_s = fig.subplots(2, 1, sharex=True)
    theta, pitch = [], []
    for wheel, t in tables.items():
        c = WHEEL_COLOURS.get(wheel, "k")
        _band(ax_t, t.s_m, t.theta_deg, t.theta_sd_deg, c, f"{wheel} measured")
        _band(ax_s, t.s_m, t.S_m * 1e3, t.S_sd_m * 1e3, c, f"{wheel} measured")
        theta.append((t.s_m, t.theta_deg, c))
        pitch.append((t.s_m, t.S_m * 1e3, c))
        if "theta_sim_deg" in t:
            ax_t.plot(t.s_m, t.theta_sim_deg, color=c, ls="--", lw=1, label=f"{wheel} simulated")
            ax_s.plot(t.s_m, t.S_sim_m * 1e3, color=c, ls="--", lw=1, label=f"{wheel} simulated")
            theta.append((t.s_m, t.theta_sim_deg, c))
            pitch.append((t.s_m, t.S_sim_m * 1e3, c))
    _robust_axis(ax_t, theta)
    _robust_axis(ax_s, pitch)
    ax_t.set_ylabel("striation angle theta [deg]")
    ax_s.set_ylabel("striation pitch S [mm]")
    ax_s.set_xlabel("station s along the mark [m]")
    ax_t.legend(fontsize=7, ncol=2)
    ax_t.grid(alpha=0.3)
    ax_s.grid(alpha=0.3)
    ax_t.set_title("Measured (band: +-2 SD) and simulated striations")
    return fig


def slips_figure(tables: dict) -> Figure:
    """alpha(s) and s_x(s) inverted from the measured striations (eqs. 9-12)."""
    fig = Figure(figsize=(9, 6.5), layout="constrained")
    ax_a, ax_x = fig.subplots(2, 1, sharex=True)
    alpha, sx = [], []
    for wheel, t in tables.items():
        c = WHEEL_COLOURS.get(wheel, "k")
        if "alpha_deg" not in t:
            continue
        _band(ax_a, t.s_m, t.alpha_deg, t.alpha_sd_deg, c, wheel)
        _band(ax_x, t.s_m, t.s_x, t.s_x_sd, c, wheel)
        alpha.append((t.s_m, t.alpha_deg, c))
        sx.append((t.s_m, t.s_x, c))
    _robust_axis(ax_a, alpha)
    _robust_axis(ax_x, sx)
    ax_a.set_ylabel("slip angle alpha [deg]")
    ax_x.set_ylabel("longitudinal slip s_x [-]\n(> 0 braking, 1 locked)")
    ax_x.set_xlabel("station s along the mark [m]")
    ax_x.axhline(0, color="k", lw=0.5)
    for ax in (ax_a, ax_x):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    ax_a.set_title("Slips from the measured marks (band: +-2 SD)")
    return fig


def simulation_figure(body, wheels) -> Figure:
    """Vehicle path in plan and the wheel slips against time from the simulation."""
    fig = Figure(figsize=(9, 9), layout="constrained")
    ax_p = fig.add_subplot(2, 1, 1)
    ax_a = fig.add_subplot(4, 1, 3)
    ax_x = fig.add_subplot(4, 1, 4, sharex=ax_a)
    ax_p.plot(body.x, body.y, "k-", lw=1, label="CG path")
    for w, g in wheels.groupby("wheel", sort=False):
        c = WHEEL_COLOURS.get(w, None)
        ax_p.plot(g.xQ, g.yQ, lw=0.6, color=c, label=f"{w} contact point")
        ax_a.plot(g.t, np.degrees(g.alpha), lw=0.8, color=c, label=w)
        ax_x.plot(g.t, g.sx, lw=0.8, color=c, label=w)
    # the car's outline every second
    step = max(round(1.0 / max(float(np.median(np.diff(body.t))), 1e-6)), 1)
    for _, r in body.iloc[::step].iterrows():
        c, s = np.cos(r.yaw), np.sin(r.yaw)
        box = np.array([[2.4, 0.9], [2.4, -0.9], [-2.3, -0.9], [-2.3, 0.9], [2.4, 0.9]])
        xy = box @ np.array([[c, s], [-s, c]]) + [r.x, r.y]
        ax_p.plot(xy[:, 0], xy[:, 1], color="0.6", lw=0.5)
    ax_p.set_aspect("equal")
    ax_p.set_xlabel("x [m]")
    ax_p.set_ylabel("y [m]")
    ax_p.legend(fontsize=7)
    ax_p.set_title("Simulated vehicle path (body outline every 1 s)")
    ax_a.set_ylabel("alpha [deg]")
    ax_x.set_ylabel("s_x [-]")
    ax_x.set_xlabel("t [s]")
    ax_x.set_ylim(-0.5, 1.05)
    for ax in (ax_a, ax_x):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=4)
    return fig
