"""Tests of yawkit.critical_speed against hand computations and closed forms."""

import math

import numpy as np
import pytest

from yawkit import critical_speed as csf

FT, INCH = 0.3048, 0.0254


def test_eq1_hand_computed():
    # mu = 0.8, r = 50 m, standard gravity g = 9.80665: v = sqrt(392.266) = 19.80571 m/s
    assert float(csf.critical_speed(0.8, 50.0)) == pytest.approx(19.80571, abs=1e-5)
    # paper's g = 9.8: sqrt(0.8*9.8*50) = sqrt(392) = 19.79899
    assert float(csf.critical_speed(0.8, 50.0, g=9.8)) == pytest.approx(19.79899, abs=1e-5)


def test_radius_from_chord_hand_computed():
    # C = 20 m, M = 1.2 m: 400/9.6 + 0.6 = 42.26667 m
    assert float(csf.radius_from_chord(20.0, 1.2)) == pytest.approx(42.26667, abs=1e-5)
    # a semicircle: C = 2r, M = r
    assert float(csf.radius_from_chord(10.0, 5.0)) == pytest.approx(5.0)


def test_middle_ordinate_error_closed_form():
    # 40 ft chord, sigma_M = 1 in. dv/v = |dr/dM| sigma_M / (2 r), dr/dM = 1/2 - C^2/(8 M^2).
    # M = 6 in: r = 4803 in, dr/dM = -799.5, dv/v = 799.5/(2*4803) = 8.323 %
    # M = 12 in: r = 2406 in, dr/dM = -199.5... (C^2/8M^2 = 200) -> 199.5/(2*2406) = 4.146 %
    for m_in, rel in ((6.0, 799.5 / (2 * 4803)), (12.0, 199.5 / (2 * 2406))):
        est = csf.speed_from_chord(40 * FT, m_in * INCH, 0.8, sd_middle_ordinate=1 * INCH)
        assert est.speed_sd / est.speed == pytest.approx(rel, rel=1e-9)


def test_chord_and_mu_error_closed_form():
    # sigma_C alone: dr/dC = C/(4M); sigma_mu alone: dv/v = sigma_mu/(2 mu)
    est = csf.speed_from_chord(20.0, 1.0, 0.8, sd_chord=0.1)
    r = 20.0**2 / 8 + 0.5
    assert est.radius_sd == pytest.approx(20.0 / 4 * 0.1)
    assert est.speed_sd / est.speed == pytest.approx(0.5 * 0.5 / r)
    est = csf.speed_from_chord(20.0, 1.0, 0.8, sd_mu=0.08)
    assert est.speed_sd / est.speed == pytest.approx(0.05)


def test_circle_fit_noisy_known_circle_utm_offsets():
    rng = np.random.default_rng(42)
    center = np.array([512_345.6, 5_432_101.2])  # UTM-like offsets
    r = 45.0
    ang = np.linspace(0.2, 0.2 + 25.0 / r, 60)  # a 25 m arc
    pts = center + r * np.column_stack([np.cos(ang), np.sin(ang)])
    pts += rng.normal(0, 0.01, pts.shape)
    fit = csf.fit_circle(pts)
    assert fit.radius == pytest.approx(r, abs=3 * fit.radius_sd + 0.05)
    assert fit.radius_sd < 1.0
    assert np.linalg.norm(fit.center - center) < 1.0
    assert fit.rms == pytest.approx(0.01, rel=0.3)


def test_speed_from_polyline_20m_chord():
    r = 60.0
    ang = np.linspace(0, 40.0 / r, 200)
    pts = np.column_stack([r * np.sin(ang), r - r * np.cos(ang)])
    est = csf.speed_from_polyline(pts, mu=0.8)
    # the segment's interpolated end points sit on 0.2 m polyline chords, whose
    # sagitta 0.2^2/(8 r) = 8e-5 m bounds how far the fit can move
    assert est.radius == pytest.approx(r, rel=1e-4)
    assert est.speed == pytest.approx(math.sqrt(0.8 * 9.80665 * r), rel=1e-4)
    seg = csf.chord_segment(pts, 20.0, 5.0)
    length = np.hypot(*np.diff(seg, axis=0).T).sum()
    assert length == pytest.approx(20.0, rel=1e-3)


@pytest.mark.parametrize(
    "call",
    [
        lambda: csf.critical_speed(-0.1, 10),
        lambda: csf.radius_from_chord(10, 0),
        lambda: csf.radius_from_chord(10, 6),
        lambda: csf.fit_circle([[0, 0], [1, 1]]),
        lambda: csf.fit_circle([[0, 0], [1, 1], [2, 2], [3, 3]]),
        lambda: csf.fit_circle([[0, 0], [1, np.nan], [2, 1]]),
        lambda: csf.chord_segment([[0, 0], [1, 0], [2, 0]], 20.0),
    ],
)
def test_bad_input_raises(call):
    with pytest.raises(ValueError):
        call()
