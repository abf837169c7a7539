"""The case steps: the inversion uses the imprint scale of each wheel's static load."""

import math

import numpy as np
import pytest

from yawkit import samples, slip
from yawkit.case import CaseAnalysis, imprint_scales


def _closed_form_scale(Fz, r0, c_R):
    # eqs. (15), (17), (19), (20), (22): dz = Fz/c_R, L_x = 2 sqrt(r0 dz),
    # beta = asin(L_x / 2 r0), r_eff = r_s tan(beta)/beta
    dz = Fz / c_R
    beta = math.asin(math.sqrt(r0 * dz) / r0)
    return (r0 - dz) * math.tan(beta) / beta / r0


def test_imprint_scales_closed_form():
    case = CaseAnalysis(samples.passat_step_steer())
    tire = case.sim_case.tire
    vehicle = case.sim_case.vehicle
    # Table 1: RR carries 350 kg at rest (the vehicle tests check the loads to 1 %)
    paper = imprint_scales(vehicle, tire, "paper")
    assert paper["RR"] == pytest.approx(
        _closed_form_scale(350 * 9.80665, tire.r0, tire.c_R), rel=2e-3
    )
    assert 0.94 < paper["FR"] < paper["RR"] < 1.0  # more load, more deflection
    # consistent kinematics: r_d / r0 = 1 - dz / (3 r0), a third of the deflection
    scales = imprint_scales(vehicle, tire)
    assert scales["RR"] == pytest.approx(1.0 - 350 * 9.80665 / tire.c_R / (3 * tire.r0), abs=3e-3)
    assert paper["FR"] < scales["FR"] < scales["RR"] < 1.0


def test_slips_step_applies_the_scale():
    case = CaseAnalysis(samples.passat_step_steer())
    t = case.slips()["RR"]
    mark = next(m for m in case.file.marks if m.wheel == "RR")
    scale = imprint_scales(case.sim_case.vehicle, case.sim_case.tire)["RR"]
    i = int(np.flatnonzero(np.isfinite(t.alpha_deg.to_numpy()))[len(t) // 2])
    ref = slip.slips_from_striations(
        math.radians(t.theta_deg[i]), t.S_m[i], mark.tread_pitch, t.branch[i], scale
    )
    assert t.alpha_deg[i] == pytest.approx(math.degrees(float(ref.alpha)), abs=1e-9)
