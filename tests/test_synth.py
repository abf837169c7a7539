"""Synthetic striated-mark orthophotos (yawkit.imaging.synth).

The ground truth must obey the striation geometry of the reference paper
(Wach & Zebala 2021): S sin(theta) = T sin(phi) (eq. 11), phi = theta + alpha
(eq. 12), s_x = tan(alpha)/tan(phi) (eq. 9); for free rolling theta = 90 deg -
alpha and S = T/cos(alpha) (the velocity triangle with s_x = 0). The
rasteriser must put world geometry where the world file says.
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from yawkit.imaging import synth
from yawkit.io.georef import Georef, read_world_file
from yawkit.io.images import read_image

SMALL = synth.CaseSpec(
    name="small",
    pixel_size=0.004,
    length=2.0,
    radius=20.0,
    radius_end=20.0,
    alpha_deg=(8.0, 10.0),
    s_x=(0.1, 0.15),
    n_clicks=6,
    margin=0.2,
    seed=3,
)


def test_generator_is_deterministic():
    a = synth.make_case(SMALL)
    b = synth.make_case(SMALL)
    assert np.array_equal(a.image, b.image)
    assert np.array_equal(a.clicks, b.clicks)
    c = synth.make_case(SMALL, seed=4)
    assert not np.array_equal(a.image, c.image)


def test_truth_obeys_eqs_9_to_12():
    case = synth.make_case(SMALL)
    t = case.truth
    th, a, phi = (np.radians(t[k].to_numpy()) for k in ("theta_deg", "alpha_deg", "phi_deg"))
    T = SMALL.T
    assert np.allclose(phi, th + a, atol=1e-12)  # eq. (12)
    assert np.allclose(t["S_m"] * np.sin(th), T * np.sin(phi), rtol=1e-12)  # eq. (11)
    assert np.allclose(t["s_x"], np.tan(a) / np.tan(phi), rtol=1e-9)  # eq. (9)
    # the specified slips are laid out linearly along the mark
    assert t["alpha_deg"].iloc[0] == pytest.approx(8.0)
    assert t["s_x"].iloc[-1] == pytest.approx(0.15)


def test_free_rolling_closed_form():
    spec = replace(SMALL, s_x=(0.0, 0.0), alpha_deg=(5.0, 5.0))
    t = synth.make_case(spec).truth
    assert np.allclose(t["theta_deg"], 85.0, atol=1e-9)
    assert np.allclose(t["S_m"], spec.T / math.cos(math.radians(5.0)), rtol=1e-12)


def test_stripes_follow_the_truth_pitch():
    case = synth.make_case(SMALL)
    # the pitch sequence has mean exactly 1 over a revolution, so over the
    # whole mark the mean spacing is the truth S within the sequence's
    # leftover of a partial revolution and the jitter
    spacing = np.diff(case.stripe_s).mean()
    assert spacing == pytest.approx(case.truth["S_m"].mean(), rel=0.03)


def test_pitch_sequence():
    rng = np.random.default_rng(0)
    ratios = (0.8, 0.9, 1.0, 1.1, 1.2)
    seq = synth.pitch_sequence(rng, 64, ratios, (2, 5))
    assert len(seq) == 64
    assert seq.mean() == pytest.approx(1.0, abs=1e-12)
    # every value is one of the pitch classes, rescaled by one common factor
    f = seq[0] / min(ratios, key=lambda r: abs(r - seq[0]))
    assert np.allclose(np.min(np.abs(seq[:, None] / f - np.array(ratios)[None, :]), axis=1), 0)
    assert len(np.unique(np.round(seq, 12))) >= 3


def test_world_file_with_large_offsets(tmp_path):
    case = synth.make_case(replace(SMALL, rotation_deg=25.0))
    g = case.georef
    g.check_conformal()
    assert g.pixel_size == pytest.approx(0.004, rel=1e-12)
    assert g.C > 1e5 and g.F > 1e6  # UTM-like easting / northing
    # columns run at 25 deg
    assert math.degrees(math.atan2(g.D, g.A)) == pytest.approx(25.0, abs=1e-9)
    paths = case.write(tmp_path)
    g2 = read_world_file(paths["world"])
    assert (g2.A, g2.D, g2.B, g2.E, g2.C, g2.F) == pytest.approx((g.A, g.D, g.B, g.E, g.C, g.F))
    img = read_image(paths["image"])
    assert img.shape == case.image.shape[:2]
    # the clicked centreline lies within click_max of the true centreline
    off = case.truth_at(case.clicks)["offset_m"].abs()
    assert off.max() <= SMALL.click_max + 1e-4


def test_rasteriser_draws_in_world_coordinates():
    # a rotated 2 mm canvas; a 10 mm wide line between two world points
    s, a = 0.002, math.radians(30.0)
    g = Georef(s * math.cos(a), s * math.sin(a), s * math.sin(a), -s * math.cos(a), 5e5, 5.5e6)
    canvas = synth.Canvas.blank(g, (200, 300), value=0.5)
    p0 = g.pixel_to_world([[50.0, 100.0]])[0]
    p1 = g.pixel_to_world([[250.0, 100.0]])[0]  # along image row 100
    synth.draw_polylines(canvas, [np.array([p0, p1])], width=0.010, darkness=0.4)
    alb = canvas.albedo
    # fully covered on the line: albedo 0.5 * (1 - 0.4)
    assert alb[100, 150] == pytest.approx(0.3, abs=1e-6)
    # the line is 5 px wide: 2 px off is still covered, 4 px off untouched
    assert alb[102, 150] == pytest.approx(0.3, abs=1e-6)
    assert alb[104, 150] == pytest.approx(0.5, abs=1e-6)
    # beyond the end points nothing happens
    assert alb[100, 258] == pytest.approx(0.5, abs=1e-6)
    # painting instead of darkening
    synth.draw_polylines(canvas, [np.array([p0, p1])], width=0.010, darkness=1.0, value=0.9)
    assert alb[100, 150] == pytest.approx(0.9, abs=1e-6)


def test_band_rasteriser_width():
    g = Georef(0.002, 0.0, 0.0, -0.002, 5e5, 5.5e6)
    canvas = synth.Canvas.blank(g, (200, 400), value=0.5)
    # a straight band along row 100 (world y constant), 0.1 m = 50 px wide
    y = g.pixel_to_world([[0.0, 100.0]])[0, 1]
    xs = g.pixel_to_world([[20.0, 100.0], [380.0, 100.0]])[:, 0]
    line = np.column_stack([np.linspace(xs[0], xs[1], 50), np.full(50, y)])
    synth.draw_band(canvas, line, 0.1, 0.2)
    col = canvas.albedo[:, 200]
    assert col[100] == pytest.approx(0.4, abs=1e-6)
    assert col[100 + 23] == pytest.approx(0.4, abs=1e-6)
    assert col[100 - 23] == pytest.approx(0.4, abs=1e-6)
    assert col[100 + 27] == pytest.approx(0.5, abs=1e-6)
    assert col[100 - 27] == pytest.approx(0.5, abs=1e-6)


def test_degrade_outputs():
    rng = np.random.default_rng(0)
    rad = np.full((64, 80), 0.4, np.float32)
    grey = synth.degrade(rad, rng, jpeg_quality=80)
    assert grey.dtype == np.uint8 and grey.shape == (64, 80)
    assert abs(float(grey.mean()) - 0.4 * 255) < 2.0
    col = synth.degrade(rad, rng, jpeg_quality=None, color=True)
    assert col.shape == (64, 80, 3)


def test_presets_cover_the_benchmark_matrix():
    specs = synth.PRESETS.values()
    assert len(specs) >= 8
    assert {s.turn for s in specs} == {"left", "right"}
    sx = [s.s_x for s in specs]
    assert any(a > 0 for a, _ in sx) and any(a < 0 for a, _ in sx) and any(a == 0 for a, _ in sx)
    assert min(s.pixel_size for s in specs) == 0.001 and max(s.pixel_size for s in specs) == 0.005
    assert {s.difficulty for s in specs} >= {"clean", "moderate", "hard"}
    with pytest.raises(ValueError, match="unknown"):
        synth.make_case("nope")


def test_track_source_truth_follows_the_velocity_triangle():
    # a wheel on a steady circle, alpha = 12 deg, braked: s_x = (v_x - r_d omega)/v_x = 0.1
    import math

    from yawkit.marks.synthetic import circle_track
    from yawkit.slip import striations_from_slips

    alpha, speed, rd, r0 = math.radians(12.0), 12.0, 0.305, 0.317
    vx = speed * math.cos(alpha)
    omega = vx * (1 - 0.1) / rd
    track = circle_track(30.0, speed, alpha, omega, 4000.0, duration=1.0, r0=r0, rd=rd)
    spec = synth.CaseSpec(name="circle", T=0.032, pitch_ratios=(1.0,), jitter=0.0, seed=3)
    case = synth.make_case(spec, source=synth.TrackSource(track, "FR", (0.1, 0.9)))
    # eqs. (9)-(12) with the imprint pitch T r_d / r0 (DESIGN.md, print kinematics)
    n_blocks = round(2 * math.pi * r0 / 0.032)
    T = 2 * math.pi * r0 / n_blocks
    theta, S = striations_from_slips(alpha, 0.1, T, rd / r0)
    tr = case.truth.iloc[len(case.truth) // 2]
    assert tr.theta_deg == pytest.approx(math.degrees(float(theta)), abs=0.05)
    assert tr.S_m == pytest.approx(float(S), rel=2e-3)
    # the drawn stripes lie S apart along the mark
    assert np.mean(np.diff(np.sort(case.stripe_s))) == pytest.approx(float(S), rel=5e-3)
    # a locked wheel prints no striations
    locked = circle_track(30.0, speed, alpha, 0.0, 4000.0, duration=1.0, r0=r0, rd=rd)
    case = synth.make_case(spec, source=synth.TrackSource(locked, "FR", (0.1, 0.9)))
    assert len(case.stripe_s) == 0 and not np.isfinite(case.truth.S_m).any()
