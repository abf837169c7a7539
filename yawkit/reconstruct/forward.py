"""The forward model of a reconstruction: a parameter vector in, the evidence it predicts out.

One evaluation simulates the maneuver (:func:`yawkit.vehicle.simulate`,
normally on the fast model), and reads from the WheelTrack, at the measured
stations of every mark:

* the path offset of the wheel's contact point from the measured centreline
  (positive toward the outside of the curve);
* the striation angle theta and pitch S the wheel prints there, by the print
  kinematics of DESIGN.md (:func:`print_kinematics`), without depositing
  every block;
* the time at which the wheel passes the first station (the mark's start
  time) and the along-path gap between that station and the point where the
  simulated wheel begins to mark (eq. 18, or a locked wheel);

and, from the body motion, the rest position and heading and the closest
approach to each pass point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from yawkit.contracts.reconstruct import EvidenceSpec
from yawkit.reconstruct.params import ParameterSpace, maneuver_from_vector

#: longitudinal slip above which a wheel counts as locked and prints a skid mark
S_X_LOCKED = 0.95
#: integrator steps allowed per output interval of a candidate run
MAX_STEPS = 400


def print_kinematics(alpha, s_x, T_imprint):
    """The striation angle and pitch a wheel prints, from its slips.

    DESIGN.md "Print kinematics": with consistent kinematics a printing
    block slides along the tire's slip velocity, so the inverse of eqs.
    (9)-(12) of the reference paper holds at every instant:
    tan(phi) = tan(alpha)/s_x (eq. 9, phi in (0, pi)), theta = phi - alpha
    (eq. 12) and S = T_imprint sin(phi)/sin(theta) (eq. 11), which equals
    T_imprint / (cos(alpha) (1 - s_x)).

    Unlike :func:`yawkit.slip.striations_from_slips` it takes whole
    WheelTrack columns and never raises: theta is NaN where the slips are
    NaN or alpha = s_x = 0 (the direction is undefined), 0 with S = inf for a
    locked wheel (s_x >= 1).

    Parameters
    ----------
    alpha : ndarray
        Slip angle [rad], >= 0 (WheelTrack convention).
    s_x : ndarray
        Longitudinal slip, braking positive [-].
    T_imprint : float or ndarray
        Imprint pitch, T times the imprint scale [m].

    Returns
    -------
    theta : ndarray
        Striation angle [rad], in [0, pi).
    S : ndarray
        Striation pitch along the mark [m].
    """
    alpha = np.abs(np.asarray(alpha, float))
    s_x = np.asarray(s_x, float)
    with np.errstate(invalid="ignore", divide="ignore"):
        phi = np.arctan2(np.tan(alpha), s_x)  # eq. (9)
        theta = phi - alpha  # eq. (12)
        S = np.asarray(T_imprint, float) / (np.cos(alpha) * (1.0 - s_x))  # eq. (11)
    undefined = (alpha == 0) & (s_x == 0)
    locked = s_x >= 1.0
    theta = np.where(undefined, np.nan, np.where(locked, 0.0, np.maximum(theta, 0.0)))
    S = np.where(undefined, np.nan, np.where(locked, np.inf, S))
    return theta, S


def marking(Fy, Fz, mu, s_x, p_percent: float) -> np.ndarray:
    """Where a wheel leaves a mark: eq. (18) of the reference paper, or locked.

    |F_y| >= p% mu F_z (:func:`yawkit.marks.deposition.mark_condition`); a
    locked wheel (s_x >= 0.95) prints a skid mark whatever eq. (18) says.
    """
    from yawkit.marks.deposition import mark_condition

    with np.errstate(invalid="ignore"):
        return mark_condition(Fy, Fz, mu, p_percent) | (np.asarray(s_x) >= S_X_LOCKED)


@dataclass(frozen=True)
class MarkEvidence:
    """One measured mark, thinned to the stations the likelihood uses.

    Attributes
    ----------
    wheel : str
    xy : (N, 2) ndarray
        Stations in travel order, in {I} [m].
    theta, theta_sd : (N,) ndarray
        Measured striation angle and its SD [rad]; NaN where not measured.
    S, S_sd : (N,) ndarray
        Measured striation pitch and its SD [m]; NaN where not measured.
    turn : {"left", "right"}
    tread_pitch : float
        T measured on the tire [m].
    tread_pitch_sd : float
        Its SD [m].
    imprint_scale : float
        Imprint pitch over T at the static load.
    """

    wheel: str
    xy: np.ndarray
    theta: np.ndarray
    theta_sd: np.ndarray
    S: np.ndarray
    S_sd: np.ndarray
    turn: str
    tread_pitch: float
    tread_pitch_sd: float = 0.0
    imprint_scale: float = 1.0

    @property
    def n(self) -> int:
        return len(self.xy)


@dataclass(frozen=True)
class Problem:
    """Everything one forward evaluation needs (picklable for the workers).

    Attributes
    ----------
    vehicle, tire
        Vehicle and tire parameters (the tire scaled by mu/mu0 through the
        maneuver's mu).
    marks : tuple of MarkEvidence
    evidence : EvidenceSpec
    space : ParameterSpace
    p_percent : float
        p% of eq. (18).
    scales : dict of str -> float
        Model-discrepancy factors on the SDs of each evidence type
        (``theta, S, path, start, rest, pass``); 1 when absent.
    """

    vehicle: object
    tire: object
    marks: tuple
    evidence: EvidenceSpec
    space: ParameterSpace
    p_percent: float
    scales: dict = field(default_factory=dict)

    def with_scales(self, scales: dict) -> Problem:
        from dataclasses import replace

        return replace(self, scales=dict(scales))


@dataclass
class Prediction:
    """What one parameter vector predicts (see the module docstring).

    ``marks`` maps each wheel to a dict of (N,) arrays ``t, s_path, offset,
    theta, S, sx, marking`` at the stations, and the floats ``start_gap`` [m] and
    ``t_start`` [s]; ``body`` is the simulated body table.
    """

    ok: bool
    reason: str
    marks: dict
    body: object = None
    wheels: object = None
    maneuver: object = None
    rest: tuple | None = None
    pass_dist: np.ndarray | None = None


def simulate_vector(problem: Problem, x, model: str = "fast", dt_out: float | None = None):
    """Simulate the maneuver of a parameter vector; returns (maneuver, SimResult).

    As :func:`yawkit.vehicle.simulate`, with a cap of :data:`MAX_STEPS`
    integrator steps per output interval: a candidate of the search that
    makes the model that stiff (a wheel chattering at lock) fails fast
    instead of stalling the search.
    """
    from yawkit.vehicle._integrate import integrate
    from yawkit.vehicle.result import SimResult
    from yawkit.vehicle.simulate import make_model, model_tables

    man = maneuver_from_vector(problem.space, x)
    dt = problem.space.spec.dt_s if dt_out is None else dt_out
    mdl = make_model(problem.vehicle, problem.tire, man, model)
    t, Y, stats = integrate(
        mdl.f_batch,
        mdl.initial_state(),
        man.t_end,
        dt,
        mdl.at_rest,
        atol=mdl.tolerances(),
        max_steps=MAX_STEPS,
        tcrit=man.knots(),
        f_single=getattr(mdl, "rhs1", None),
        label=f"reconstruct ({model})",
    )
    body, wheels = model_tables(mdl, t, Y, mdl.tires.r0, man.mu)
    return man, SimResult(body, wheels, model, stats, {"maneuver": man.name})


def _wheel_arrays(wheels, wheel: str, t_min: float) -> dict:
    rows = wheels[(wheels["wheel"] == wheel) & (wheels["t"] >= t_min)]
    return {k: rows[k].to_numpy(float) for k in ("t", "xQ", "yQ", "alpha", "sx", "Fy", "Fz", "mu")}


def predict_mark(w: dict, mark: MarkEvidence, pitch_scale: float, p_percent: float) -> dict:
    """The evidence one wheel's simulated track predicts at a mark's stations."""
    from yawkit.marks.compare import project_onto_polyline

    path = np.column_stack([w["xQ"], w["yQ"]])
    seg = np.hypot(*np.diff(path, axis=0).T)
    s_path = np.concatenate([[0.0], np.cumsum(seg)])
    keep = np.concatenate([[True], seg > 1e-9])  # the car may stop: drop repeats
    path, s_path = path[keep], s_path[keep]
    t = w["t"][keep]
    s_proj, off = project_onto_polyline(path, s_path, mark.xy)
    # beyond an end of the simulated path: the distance to that end
    beyond = ~np.isfinite(s_proj)
    if np.any(beyond):
        d0 = np.hypot(*(mark.xy[beyond] - path[0]).T)
        d1 = np.hypot(*(mark.xy[beyond] - path[-1]).T)
        off[beyond] = np.minimum(d0, d1)
        s_proj[beyond] = np.where(d0 < d1, 0.0, s_path[-1])
    sign = -1.0 if mark.turn == "left" else 1.0  # positive toward the outside
    ts = np.interp(s_proj, s_path, t)
    T_imp = mark.tread_pitch * pitch_scale * mark.imprint_scale
    theta_all, S_all = print_kinematics(w["alpha"][keep], w["sx"][keep], T_imp)
    mk = marking(w["Fy"][keep], w["Fz"][keep], w["mu"][keep], w["sx"][keep], p_percent)
    theta = np.interp(ts, t, theta_all)
    sx = np.interp(ts, t, w["sx"][keep])
    S = np.interp(ts, t, np.where(np.isfinite(S_all), S_all, 1e3))
    idx = np.clip(np.searchsorted(t, ts), 0, len(t) - 1)
    # along-path gap from where the simulated wheel begins to mark to the first station
    first = np.flatnonzero(mk)
    s_first = float(s_proj[0])
    gap = (s_path[first[0]] - s_first) if len(first) else math.nan
    return {
        "t": ts,
        "s_path": s_proj,
        "offset": sign * off,
        "theta": theta,
        "S": S,
        "sx": sx,
        "marking": mk[idx],
        "start_gap": float(gap),
        "t_start": float(ts[0]),
    }


def predict(problem: Problem, x, model: str = "fast", dt_out: float | None = None) -> Prediction:
    """Simulate a parameter vector and read the evidence it predicts.

    Never raises for a vector inside the bounds: a run that fails returns
    ``ok=False`` with the reason.
    """
    x = np.asarray(x, float)
    try:
        man, run = simulate_vector(problem, x, model, dt_out)
    except (ValueError, RuntimeError, ArithmeticError) as exc:
        return Prediction(False, f"simulation failed: {exc}", {})
    lead = problem.space.spec.lead_s
    pitch_scale = float(x[problem.space.index("pitch_scale")])
    marks = {}
    for mark in problem.marks:
        w = _wheel_arrays(run.wheels, mark.wheel, lead - 0.05)
        if len(w["t"]) < 3:
            return Prediction(False, f"the run ends before the {mark.wheel} mark", {})
        marks[mark.wheel] = predict_mark(w, mark, pitch_scale, problem.p_percent)
    body = run.body
    rest = (float(body.x.iloc[-1]), float(body.y.iloc[-1]), float(body.yaw.iloc[-1]))
    pd_ = None
    if problem.evidence.pass_points:
        bx, by = body.x.to_numpy(), body.y.to_numpy()
        pd_ = np.array([np.min(np.hypot(bx - p.x, by - p.y)) for p in problem.evidence.pass_points])
    return Prediction(True, "", marks, body, run.wheels, man, rest, pd_)
