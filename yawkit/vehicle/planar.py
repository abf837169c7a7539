r"""Fast model: planar chassis (x, y, yaw), 4 wheel spins, quasi-static load transfer.

A cross-check of the full model and a quick first look; it runs on the same
TMeasy tires (steady-state forces, :func:`yawkit.tire.tmeasy.steady_forces`)
and produces the same WheelTrack.

State vector (12): x, y of the CG in {I}, yaw psi, the body-axis velocities
u, v of the CG, yaw rate r, the wheel spins Omega_i, and the filtered
accelerations a_x^f, a_y^f that set the load transfer.

Equations (Newton-Euler for a rigid body in the plane; Rill, *Road Vehicle
Dynamics*, ch. 10, or Milliken & Milliken, *Race Car Vehicle Dynamics*, ch. 5,
the four-wheel "double-track" model)::

    m (du/dt - r v) = sum_i F_bx,i - F_aero
    m (dv/dt + r u) = sum_i F_by,i
    I_z dr/dt       = sum_i (x_i F_by,i - y_i F_bx,i + M_z,i)
    Theta_w dOmega_i/dt = M_G,i + M_B,i(Omega_i) - r_s,i F_x,i + M_y,i
    da^f/dt = (a - a^f) / tau
    dx/dt = u cos psi - v sin psi,  dy/dt = u sin psi + v cos psi,  dpsi/dt = r

with the wheel forces turned into body axes by the steer angle delta_i,
F_bx = F_x cos(delta) - F_y sin(delta), F_by = F_x sin(delta) + F_y cos(delta),
and the wheel velocities v_x = (u - r y_i) cos(delta) + (v + r x_i) sin(delta),
v_y = -(u - r y_i) sin(delta) + (v + r x_i) cos(delta). The wheel loads are
quasi-static (:func:`yawkit.vehicle.params.quasi_static_loads`) in the
accelerations a^f, which follow the body accelerations a = (du/dt - r v,
dv/dt + r u) with the lag tau (the load transfer builds up through the roll
and pitch motion that this model does not have; the lag also breaks the
algebraic loop loads -> forces -> accelerations -> loads).

The loaded and dynamic radii are linear in F_z (evaluated by the tire's
contact geometry at two loads), camber is the static camber, and toe the
static toe. The road is flat.

Numerics: :meth:`PlanarModel.evaluate` works on batches of k states (the
Jacobians and the output pass) with wheel-major per-wheel arrays (4, k);
:meth:`PlanarModel.rhs1`, the same equations on plain floats, is the
right-hand side of a single state that the integrator calls at every step.
"""

from __future__ import annotations

import math

import numpy as np

from yawkit.tire import tmeasy
from yawkit.vehicle import _tires
from yawkit.vehicle.maneuver import (
    OMEGA_BRAKE,
    BodyObs,
    Maneuver,
    brake_torque,
    maneuver_inputs,
)
from yawkit.vehicle.params import (
    SIDE,
    VehicleParams,
    load_transfer,
    steer_angles,
    wheel_positions,
)
from yawkit.vehicle.result import body_outputs

N_STATE = 12
#: time constant of the load transfer [s]
TAU_LOAD = 0.05


class PlanarModel:
    """The 12-state planar vehicle model (see the module docstring).

    Parameters
    ----------
    vehicle : VehicleParams
    tire : TireParams or sequence of 4
    maneuver : Maneuver
    tau_load : float
        Time constant of the load transfer [s].
    """

    n_state = N_STATE
    #: states per vectorised call of the output pass
    output_chunk = 4000

    def __init__(
        self, vehicle: VehicleParams, tire, maneuver: Maneuver, tau_load: float = TAU_LOAD
    ) -> None:
        if maneuver.road is not None:
            raise ValueError("road: the fast (planar) model runs on a flat road only")
        if tau_load <= 0:
            raise ValueError(f"tau_load: must be > 0, got {tau_load}")
        self.vp = vehicle
        self.man = maneuver
        self.mu = maneuver.mu
        self.tau = tau_load
        self.tires = _tires.TireSet(tire)
        self.P = self.tires.P
        pos = wheel_positions(vehicle)
        self.xw = pos[0]
        self.yw = pos[1]
        self.m = vehicle.mass
        self.Iz = vehicle.inertia[2]
        self.Jw = vehicle.per_wheel("wheel_inertia")
        self.inv_Jw = 1.0 / self.Jw
        self.toe = -SIDE * vehicle.per_wheel("toe")
        # camber of the tire against the road normal (sin = e_yR . e_n), see full.py
        self.camber = -SIDE * vehicle.per_wheel("camber")
        self.sin_camber = np.sin(self.camber)
        # quasi-static loads F_z = Fz0 + c_x a_x + c_y a_y (clipped at 0)
        self.Fz0, self.c_ax, self.c_ay = load_transfer(vehicle)
        self._brake = bool(np.any(maneuver.brake.values != 0.0))
        self._aero = (
            0.5 * vehicle.air_density * vehicle.cd_area
            if vehicle.aero and vehicle.cd_area > 0
            else 0.0
        )
        self._radii()
        # per-wheel constants of the single-state right-hand side (rhs1), floats
        P = self.P
        cols = (
            self.xw,
            self.yw,
            self.toe,
            self.Fz0,
            self.c_ax,
            self.c_ay,
            self.F0,
            self.rs0,
            self.rs1,
            self.rd0,
            self.rd1,
            self.sin_camber,
            P.v_N,
            P.L_coef,
            P.R_B0,
            P.fR_r0,
            self.inv_Jw,
        )
        self._wheel_floats = [tuple(float(c[j]) for c in cols) for j in range(4)]
        self._laws_floats = tmeasy.law_coefficients(P, self.mu)
        # the same as (4, 1) columns for the vectorised, wheel-major evaluate
        names = ("xw", "yw", "toe", "Fz0", "c_ax", "c_ay", "F0", "rs0", "rs1", "rd0", "rd1")
        names += ("sin_camber", "inv_Jw", "y_gamma")
        self._col = {name: np.asarray(getattr(self, name), float).reshape(4, 1) for name in names}
        self._col["inv_c_y"] = (1.0 / P.c_y).reshape(4, 1)
        self._col["camber"] = self.camber.reshape(4, 1)

    def _radii(self) -> None:
        """r_s, r_d and the camber offset y_gamma as linear functions of F_z."""
        loads = self.vp.static_loads()
        e = np.zeros((8, 3))
        e[:, 1] = np.tile(np.cos(self.camber), 2)
        e[:, 2] = np.tile(self.sin_camber, 2)
        dz = _tires.static_deflection(self.tires, np.concatenate([loads, 1.5 * loads]))
        r_O = np.zeros((8, 3))
        r_O[:, 2] = (np.tile(self.tires.r0, 2) - dz) * e[:, 1]
        cg = _tires.contact_frame(
            self.tires, 2, r_O, e, None
        )  # at the static load and 1.5 times it
        Fz = _tires.vertical_force(self.tires, 2, cg.dz, 0.0)
        f0, f1 = Fz[:4], Fz[4:]
        self.rs0, self.rd0, self.F0 = cg.r_s[:4], cg.r_d[:4], f0
        self.rs1 = (cg.r_s[4:] - cg.r_s[:4]) / (f1 - f0)
        self.rd1 = (cg.r_d[4:] - cg.r_d[:4]) / (f1 - f0)
        self.y_gamma = cg.y_gamma[:4]

    def initial_state(self) -> np.ndarray:
        """Rolling straight at v0 along yaw0."""
        man = self.man
        y = np.zeros(N_STATE)
        y[0], y[1], y[2] = man.x0, man.y0, man.yaw0
        y[3] = man.v0
        # each wheel free rolling at its own r_d, its rolling resistance carried
        y[6:10] = _tires.coasting_spin(
            self.tires, np.full(4, man.v0), self.rd0, self.rs0, self.F0, self.mu
        )[0]
        return y

    def evaluate(self, t, Y: np.ndarray, outputs: bool = False, rates: bool = True):
        """Right-hand side for a batch of states, Y of shape (k, 12).

        Returns dY (k, 12), and with ``outputs`` also a dict of body and
        per-wheel quantities. Per-wheel arrays are wheel-major, (4, k). With
        ``rates=False`` (only with ``outputs``) dY is None and the moments and
        wheel-spin rates that only it needs are skipped.
        """
        k = Y.shape[0]
        c = self._col
        psi = Y[:, 2]
        u = Y[:, 3]
        v = Y[:, 4]
        r = Y[:, 5]
        Om = Y[:, 6:10].T
        obs = None if self.man.driver is None else BodyObs(t, Y[:, 0], Y[:, 1], psi, u, v, r)
        dH, MG, MB = maneuver_inputs(self.man, t, obs)
        MG = MG[:, None] if MG.ndim == 1 else MG.T
        dl, dr = steer_angles(self.vp, dH)
        if isinstance(dl, float):
            delta = np.array([[dl], [dr], [0.0], [0.0]]) + c["toe"]
            cd, sd = np.cos(delta), np.sin(delta)
        else:  # the rear wheels keep their static toe
            delta = np.empty((4, k))
            delta[0] = dl
            delta[1] = dr
            delta[0:2] += c["toe"][0:2]
            delta[2:4] = c["toe"][2:4]
            cd = np.empty((4, k))
            sd = np.empty((4, k))
            np.cos(delta[0:2], out=cd[0:2])
            np.sin(delta[0:2], out=sd[0:2])
            cd[2:4] = np.cos(c["toe"][2:4])
            sd[2:4] = np.sin(c["toe"][2:4])
        wx = u - r * c["yw"]  # wheel velocity in body axes
        wy = v + r * c["xw"]
        vx = wx * cd + wy * sd
        vy = wy * cd - wx * sd
        # eq. (load transfer), quasi-static in the filtered accelerations
        Fz = np.maximum(c["Fz0"] + c["c_ax"] * Y[:, 10] + c["c_ay"] * Y[:, 11], 0.0)
        dF = Fz - c["F0"]
        rs = c["rs0"] + c["rs1"] * dF
        rd = c["rd0"] + c["rd1"] * dF
        vs = np.empty((2, 4, k))
        vs[0] = vx - rd * Om  # sliding velocity, eqs. (4), (5)
        vs[1] = vy
        rates = rates or not outputs
        (Fx, Fy), Mz, My = _tires.steady_wheel_forces(
            self.tires, self.mu, Fz, vs, Om, rd, r + Om * c["sin_camber"], c["sin_camber"], rates
        )
        Fbx = Fx * cd - Fy * sd
        Fby = Fx * sd + Fy * cd
        X = Fbx.sum(0)
        if self._aero:
            X = X - self._aero * np.hypot(u, v) * u
        ax = X / self.m  # du/dt - r v
        ay = Fby.sum(0) / self.m  # dv/dt + r u
        dY = None
        cp, sp = np.cos(psi), np.sin(psi)
        if rates:
            Nz = (c["xw"] * Fby - c["yw"] * Fbx + Mz).sum(0)
            dY = np.empty_like(Y)
            dY[:, 0] = u * cp - v * sp
            dY[:, 1] = u * sp + v * cp
            dY[:, 2] = r
            dY[:, 3] = ax + r * v
            dY[:, 4] = ay - r * u
            dY[:, 5] = Nz / self.Iz
            T = MG - rs * Fx + My
            if self._brake:
                T = T + brake_torque(MB[:, None] if MB.ndim == 1 else MB.T, Om)
            dY[:, 6:10] = (T * c["inv_Jw"]).T
            dY[:, 10] = (ax - Y[:, 10]) / self.tau
            dY[:, 11] = (ay - Y[:, 11]) / self.tau
        if not outputs:
            return dY
        n = 4 * k
        delta = np.broadcast_to(delta, (4, k))
        # contact points and frames in {I}; cos, sin of psi + delta
        ca = (cp * cd - sp * sd).T
        sa = (sp * cd + cp * sd).T
        ye = Fy * c["inv_c_y"] + c["y_gamma"]  # steady lateral deflection
        yeT = ye.T
        vals = (delta, Om, rs, rd, Fx, Fy, Fz, c["camber"], ye, vx, vy)
        keys = ("delta", "omega", "rs", "rd", "Fx", "Fy", "Fz", "camber", "ye", "wvx", "wvy")
        out = body_outputs(
            (Y[:, 0], Y[:, 1], self.vp.cg_height),
            (0.0, 0.0, psi),
            (u, v, 0.0),
            (0.0, 0.0, r),
            (ax, ay, 0.0),
            r,
            np.broadcast_to(dH, (k,)),
        )
        out |= dict(zip(keys, vals, strict=True)) | {
            "xQ": ((Y[:, 0] + cp * c["xw"] - sp * c["yw"]).T - yeT * sa).reshape(n),
            "yQ": ((Y[:, 1] + sp * c["xw"] + cp * c["yw"]).T + yeT * ca).reshape(n),
            "zQ": 0.0,
            "exx": ca.reshape(n),
            "exy": sa.reshape(n),
            "exz": 0.0,
            "eyx": -sa.reshape(n),
            "eyy": ca.reshape(n),
            "eyz": 0.0,
            "travel": 0.0,
        }
        return dY, out

    def f_batch(self, t, Y):
        """``evaluate`` without outputs, for the integrator."""
        return self.evaluate(t, Y)

    def rhs1(self, t: float, y: np.ndarray) -> np.ndarray:
        """The right-hand side of one state, ``evaluate(t, y[None])[0]``, on Python floats.

        The same equations as :meth:`evaluate` (module docstring; TMeasy by
        :func:`yawkit.tire.tmeasy.steady_core_scalar`), wheel by wheel: for a
        single state plain float arithmetic is several times faster than
        numpy calls on four-element arrays. LSODA calls it for every step;
        the Jacobians and the outputs use the vectorised :meth:`evaluate`.
        """
        man = self.man
        if man.driver is not None:
            return self.evaluate(t, y[None])[0]
        _, _, psi, u, v, r, *Om, axf, ayf = y.tolist()
        MG = man.drive(t)
        MB = man.brake(t)
        dl, dr = steer_angles(self.vp, man.steer(t))
        steer = (dl, dr, 0.0, 0.0)
        cols = self._wheel_floats
        X = Yf = Nz = 0.0
        dOm = [0.0] * 4
        for j in range(4):
            xw, yw, toe, _, _, _, F0, rs0, rs1, rd0, rd1, sin_c, v_N, L_c, R_B0, fR_r0, iJ = cols[j]
            delta = steer[j] + toe
            cd = math.cos(delta)
            sd = math.sin(delta)
            wx = u - r * yw  # wheel velocity in body axes
            wy = v + r * xw
            vx = wx * cd + wy * sd
            vy = wy * cd - wx * sd
            fz = max(cols[j][3] + cols[j][4] * axf + cols[j][5] * ayf, 0.0)  # eq. (load transfer)
            dF = fz - F0
            rs = rs0 + rs1 * dF
            rd = rd0 + rd1 * dF
            om = Om[j]
            abs_w = abs(om)
            inv = 1.0 / (rd * abs_w + v_N)  # eq. Rill slips, 1/(r_D |Omega| + v_N)
            L = L_c * math.sqrt(fz)  # eq. (15)
            R_B = L * (1.0 / 6.0) + R_B0  # eq. Rill bore radius
            vr = rd * om
            Fx, Fy, M_B, nL, *_ = tmeasy.steady_core_scalar(
                tmeasy.load_laws_scalar(self._laws_floats[j], fz),
                fz,
                -(vx - vr) * inv,
                -vy * inv,
                (-0.5 * L * abs_w * sin_c) * inv,
                -R_B * (r + om * sin_c) * inv,
                R_B,
            )
            Mz = M_B - nL * L * Fy  # eq. Rill M_S = -n F_y
            My = -fR_r0 * fz * vr / (abs(vr) + v_N)  # eq. Rill rolling resistance
            Fbx = Fx * cd - Fy * sd
            Fby = Fx * sd + Fy * cd
            X += Fbx
            Yf += Fby
            Nz += xw * Fby - yw * Fbx + Mz
            T = MG[j] - rs * Fx + My
            if self._brake:
                T += -MB[j] * min(max(om / OMEGA_BRAKE, -1.0), 1.0)  # brake_torque
            dOm[j] = T * iJ
        if self._aero:
            X = X - self._aero * math.hypot(u, v) * u
        ax = X / self.m
        ay = Yf / self.m
        c, s = math.cos(psi), math.sin(psi)
        return np.array(
            [
                u * c - v * s,
                u * s + v * c,
                r,
                ax + r * v,
                ay - r * u,
                Nz / self.Iz,
                *dOm,
                (ax - axf) / self.tau,
                (ay - ayf) / self.tau,
            ]
        )

    def at_rest(self, t, Y, v_rest: float = 0.05, r_rest: float = 0.02):
        """True where the speed and yaw rate are below the rest limits."""
        return (np.hypot(Y[:, 3], Y[:, 4]) < v_rest) & (np.abs(Y[:, 5]) < r_rest)

    def tolerances(self):
        """Absolute tolerances per state for LSODA."""
        return np.array([1e-4, 1e-4, 1e-5, 1e-4, 1e-4, 1e-5, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3])
