"""The pieces of the Section 5 mark model against their definitions (Wach & Zębala 2021).

Sources: eqs. (13), (14), (18), (21), (22), (25), (26) and Codes 1-5 of the
reference paper, evaluated independently here (brute force or by hand), and
physics limits (empty patch, straight border y_e = 0).
"""

import math

import numpy as np
import pandas as pd
import pytest

from yawkit.marks import (
    Tread,
    advance_alpha0,
    block_offsets,
    contact_blocks,
    deposit_marks,
    lateral_offset,
    mark_condition,
    tread_from_mapping,
    uniform_pitches,
    validate_wheeltrack,
)
from yawkit.marks.synthetic import circle_track

R0, C_R, WIDTH = 0.317, 265e3, 0.195
TWO_PI = 2 * math.pi


def test_uniform_pitch_and_block_angles():
    d = uniform_pitches(R0, 64)
    assert d.shape == (64,)
    assert d[0] == pytest.approx(TWO_PI * R0 / 64)  # eq. (13)
    # eq. (14): alpha_k = alpha_0 + k d / r0 = 2 pi k / n
    np.testing.assert_allclose(block_offsets(d, R0), TWO_PI * np.arange(64) / 64, atol=1e-12)


def test_non_uniform_offsets_follow_the_sequence():
    seq = np.array([0.03, 0.04, 0.05] * 10)
    r0 = seq.sum() / TWO_PI
    off = block_offsets(seq, r0)
    # block k+1 is d_k / r0 ahead of block k (eq. 14 with d_k from B_k to B_k+1)
    np.testing.assert_allclose(np.diff(off), seq[:-1] / r0, rtol=1e-12)


@pytest.mark.parametrize(
    ("pitches", "message"),
    [
        ([0.03, 0.04, 0.05], "add up to"),  # not once round the tire
        ([0.1] * 19 + [-0.1], "positive"),
        ([], "at least one"),
    ],
)
def test_bad_pitch_sequence(pitches, message):
    with pytest.raises(ValueError, match=message):
        Tread(R0, C_R, WIDTH, np.array(pitches, float))


def brute_force_contact(alpha0, a1, a2, offsets):
    """Codes 2 and 3 as the paper writes them, block by block."""
    n = len(offsets)
    alpha = [(alpha0 + o) % TWO_PI for o in offsets]  # eq. (14)
    inside = [k for k in range(n) if a1 <= alpha[k] <= a2]
    if not inside:
        return -1, -1, 0
    # the run of blocks in contact: the one whose predecessor is outside starts it
    first = next(k for k in inside if (k - 1) % n not in inside)
    last = next(k for k in inside if (k + 1) % n not in inside)
    return first, last, len(inside)


def test_contact_blocks_match_codes_2_and_3_with_wrap_around():
    rng = np.random.default_rng(1)
    d = uniform_pitches(R0, 60) * (1 + 0.2 * np.sin(np.arange(60)))
    d *= TWO_PI * R0 / d.sum()
    off = block_offsets(d, R0)
    a0 = rng.uniform(0, TWO_PI, 2000)
    a1 = np.full_like(a0, math.acos(0.15 / (2 * R0)))
    a2 = np.full_like(a0, math.pi / 2 + math.asin(0.15 / (2 * R0)))
    kf, kl, cnt, _, _ = contact_blocks(a0, a1, a2, off)
    wrapped = 0
    for i in range(a0.size):
        exp = brute_force_contact(a0[i], a1[i], a2[i], off)
        assert (kf[i], kl[i], cnt[i]) == exp
        wrapped += exp[0] > exp[1]
    assert wrapped > 0  # some draws put blocks n-1 and 0 in the patch together


def test_wrap_around_run_spans_last_and_first_block():
    n = 60
    off = TWO_PI * np.arange(n) / n
    a1, a2 = math.pi / 2 - 0.2, math.pi / 2 + 0.2
    # put block 0 at pi/2: blocks 59, 0 and 1 are within +-0.2 rad (step 0.105 rad)
    kf, kl, cnt, _, _ = contact_blocks(np.array([math.pi / 2]), [a1], [a2], off)
    assert (kf[0], kl[0], cnt[0]) == (n - 1, 1, 3)


def test_alpha0_advances_by_omega_h_and_wraps():
    t = np.arange(0, 5.0, 1e-3)
    a = advance_alpha0(t, np.full(t.size, 50.0))  # ~40 revolutions
    assert a.min() >= 0 and a.max() < TWO_PI
    np.testing.assert_allclose(a, np.mod(50.0 * t, TWO_PI), atol=1e-9)  # Code 5
    b = advance_alpha0(t, np.full(t.size, -50.0), alpha0=1.0)  # rolling backwards
    np.testing.assert_allclose(b, np.mod(1.0 - 50.0 * t, TWO_PI), atol=1e-9)


def test_mark_condition_eq_18():
    Fz, mu = 4000.0, 0.9
    Fy = np.array([0.94, 0.95, 0.96, -0.95, -0.94, 1.0]) * mu * Fz
    np.testing.assert_array_equal(
        mark_condition(Fy, Fz, mu, 95.0), [False, True, True, True, False, True]
    )
    # p% = 100: only at the friction limit, never below it
    np.testing.assert_array_equal(
        mark_condition(Fy, Fz, mu, 100.0), [False, False, False, False, False, True]
    )
    assert not mark_condition(0.0, 0.0, mu, 0.0)  # no load, no mark


def ramp_track(turn="left", p_ratio=(0.90, 1.00), duration=0.5, **kw):
    tr = circle_track(
        30.0, 10.0, math.radians(10), 10.0 / 0.31, 4000.0, duration=duration, turn=turn, **kw
    )
    sign = 1.0 if turn == "left" else -1.0
    ratio = np.linspace(*p_ratio, len(tr))
    tr["Fy"] = sign * ratio * tr["mu"] * tr["Fz"]
    return tr, ratio


@pytest.mark.parametrize("p", [95.0, 100.0])
def test_eq_18_switches_marks_at_the_force_ratio(p):
    tr, ratio = ramp_track()
    tread = Tread.uniform(R0, C_R, WIDTH, 60)
    marks = deposit_marks(tr, tread, p_percent=p)
    on = marks.state["deposit"].to_numpy()
    np.testing.assert_array_equal(on, ratio >= p / 100.0)
    t_on = tr["t"].to_numpy()[ratio >= p / 100.0]
    if p == 100.0:
        assert len(marks.striations) == 0  # F_y < mu F_z everywhere but the last step
    else:
        # striations only at steps where eq. (18) holds; the blocks already in the
        # patch when it starts to hold begin striations at once
        assert set(marks.striations["t"]) <= set(t_on)
        assert marks.striations["t"].min() == t_on.min()


@pytest.mark.parametrize(
    ("turn", "shoulder", "sign"), [("left", "right", -1), ("right", "left", 1)]
)
def test_sign_of_fy_picks_the_outer_shoulder(turn, shoulder, sign):
    # Code 4: F_y > 0 (left turn) -> right shoulder, r_B = r_Q + d_x e_x - d_y e_y
    tr, _ = ramp_track(turn, (1.0, 1.0), ye=0.0)
    marks = deposit_marks(tr, Tread.uniform(R0, C_R, WIDTH, 60))
    assert set(marks.stripes["shoulder"]) == {shoulder}
    pts = marks.striations.merge(tr[["t", "xQ", "yQ", "eyx", "eyy"]], on="t")
    lateral = (pts["x"] - pts["xQ"]) * pts["eyx"] + (pts["y"] - pts["yQ"]) * pts["eyy"]
    # y_e = 0: straight border, d_y = L_y / 2 for every block (eq. 25 with rho -> inf)
    np.testing.assert_allclose(lateral, sign * WIDTH / 2, atol=1e-9)


def test_eq_25_against_the_paper_form():
    # d_y = L_y/2 - sqrt(rho^2 - d_x^2) + rho, rho = (|y_e| + r0^2/|y_e|)/2 (eqs. 21, 25)
    for ye in (0.002, 0.01, -0.03, 0.2):
        rho = 0.5 * (abs(ye) + R0**2 / abs(ye))
        for dx in (-0.07, 0.0, 0.03, 0.08):
            exp = WIDTH / 2 - math.sqrt(rho**2 - dx**2) + rho
            kappa = 2 * abs(ye) / (ye**2 + R0**2)
            assert float(lateral_offset(dx, WIDTH, kappa)) == pytest.approx(exp, abs=1e-12)


def test_empty_patch_leaves_no_mark():
    tr, _ = ramp_track(p_ratio=(1.0, 1.0))
    tr["Fz"] = 0.0
    tr["Fy"] = 0.0
    marks = deposit_marks(tr, Tread.uniform(R0, C_R, WIDTH, 60), p_percent=0.0)
    assert len(marks.striations) == 0 and len(marks.borders) == 0
    st = marks.state
    assert (st["n_contact"] == 0).all() and (st["k_first"] == -1).all()
    assert (st["k_last"] == -1).all() and not st["deposit"].any()


def test_patch_shorter_than_a_pitch_is_empty_at_times():
    # 8 blocks: 0.785 rad apart; F_z = 2000 N gives a patch of ~0.34 rad, so at
    # most one block is in it and at some steps none
    tr, _ = ramp_track(p_ratio=(1.0, 1.0))
    tr["Fz"] = 2000.0
    tr["Fy"] = 0.9 * 2000.0
    marks = deposit_marks(tr, Tread.uniform(R0, C_R, WIDTH, 8))
    n = marks.state["n_contact"].to_numpy()
    assert set(np.unique(n)) == {0, 1}
    empty = n == 0
    assert (marks.state["k_first"].to_numpy()[empty] == -1).all()
    assert not np.isin(marks.striations["t"], marks.state["t"][empty]).any()


def test_mark_length_is_the_centreline_arc():
    # centreline: Q + (L_y/2) at alpha from the outward radial (right shoulder of a
    # left turn), a circle of radius sqrt(R^2 + (L_y/2)^2 + R L_y cos(alpha))
    R, v, a, dur = 30.0, 10.0, math.radians(10), 0.5
    tr = circle_track(R, v, a, v / 0.31, 4000.0, duration=dur)
    marks = deposit_marks(tr, Tread.uniform(R0, C_R, WIDTH, 60))
    rc = math.sqrt(R**2 + (WIDTH / 2) ** 2 + R * WIDTH * math.cos(a))
    s = marks.summary()["FR"]
    assert s["mark_length"] == pytest.approx(rc * v / R * dur, rel=1e-4)
    assert (s["t_first"], s["t_last"]) == (0.0, 0.5)


def test_mu_as_a_function_of_position():
    # mu(x, y) (paper: mu = mu(x, y)): a slippery patch for x < 0 only
    tr, _ = ramp_track(p_ratio=(1.0, 1.0))
    tr["Fy"] = 0.5 * tr["Fz"]  # 0.5 = 0.95 * 0.526: marks where mu <= 0.526
    tread = Tread.uniform(R0, C_R, WIDTH, 60)
    marks = deposit_marks(tr, tread, mu=lambda x, y: np.where(x < 0, 0.4, 0.9))
    np.testing.assert_array_equal(marks.state["deposit"], tr["xQ"] < 0)
    assert len(deposit_marks(tr, tread, mu=0.9).striations) == 0
    assert len(deposit_marks(tr, tread, mu=0.5).stripes) > 0


def test_bad_settings_are_refused():
    tr, _ = ramp_track()
    tread = Tread.uniform(R0, C_R, WIDTH, 60)
    with pytest.raises(ValueError, match="p_percent"):
        deposit_marks(tr, tread, p_percent=120)
    with pytest.raises(ValueError, match="mu"):
        deposit_marks(tr, tread, mu=-1.0)
    with pytest.raises(ValueError, match="radii"):
        deposit_marks(tr, tread, radii="guess")
    tr["Fz"] = 1e6  # deflection 3.8 m > r0
    with pytest.raises(ValueError, match="deflection"):
        deposit_marks(tr, tread)


def test_track_radii_option_uses_r0_minus_rs():
    # radii="track": dz = r0 - rs from the WheelTrack in eq. (15)
    tr, _ = ramp_track(p_ratio=(1.0, 1.0))
    tr["rs"] = R0 - 0.02
    marks = deposit_marks(tr, Tread.uniform(R0, C_R, WIDTH, 60), radii="track")
    np.testing.assert_allclose(marks.state["Lx"], 2 * math.sqrt(R0 * 0.02))


# ---------------------------------------------------------------------------
# WheelTrack validation and the tire file keys
# ---------------------------------------------------------------------------


def good_track():
    return circle_track(30.0, 10.0, 0.1, 30.0, 4000.0, duration=0.01)


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda d: d.drop(columns=["Fz"]), "missing WheelTrack column.*Fz"),
        (lambda d: d.assign(omega=np.nan), "column omega has NaN"),
        (lambda d: d.assign(wheel="XX"), "unknown wheel id.*XX"),
        (lambda d: d.assign(t=d["t"][::-1].to_numpy()), "column t must rise"),
        (lambda d: d.assign(mu="wet"), "column mu has a non-numeric"),
        (lambda d: d.assign(exx=2.0), "unit vector e_x"),
        (lambda d: d.iloc[:0], "no rows"),
    ],
)
def test_wheeltrack_validation_names_the_column(mutate, message):
    with pytest.raises(ValueError, match=message):
        validate_wheeltrack(mutate(good_track()), source="run.csv")


def test_wheeltrack_validation_accepts_nan_slips_and_truck_axles():
    tr = good_track().assign(sx=np.nan, wheel="A3L")
    out = validate_wheeltrack(pd.concat([tr, good_track()]))
    assert list(pd.unique(out["wheel"])) == ["A3L", "FR"]


def test_tread_from_tire_file_keys():
    data = {"geometry": {"r0": R0}, "vertical": {"c_R": C_R}, "tread": {"width": WIDTH}}
    with pytest.raises(ValueError, match="exactly one of n_blocks or pitch_sequence"):
        tread_from_mapping(data, "t.toml")
    data["tread"]["n_blocks"] = 64
    assert tread_from_mapping(data).n_blocks == 64
    data["tread"]["n_blocks"] = 6.5
    with pytest.raises(ValueError, match=r"t\.toml: tread\.n_blocks: must be an integer"):
        tread_from_mapping(data, "t.toml")
    del data["tread"]["n_blocks"]
    data["tread"]["pitch_sequence"] = [TWO_PI * R0 / 50] * 50
    assert tread_from_mapping(data).n_blocks == 50
    del data["vertical"]
    with pytest.raises(ValueError, match=r"t\.toml: \[vertical\]: missing section"):
        tread_from_mapping(data, "t.toml")


def test_shipped_tire_files_give_a_tread():
    # the tire files in yawkit/data/tires carry the keys the mark model reads
    from importlib import resources

    from yawkit.io.tomlio import load_toml

    files = sorted(
        p
        for p in resources.files("yawkit").joinpath("data/tires").iterdir()
        if p.name.endswith(".toml")
    )
    assert files
    for f in files:
        tread = tread_from_mapping(load_toml(f), source=f.name)
        assert tread.pitches.sum() == pytest.approx(TWO_PI * tread.r0)
