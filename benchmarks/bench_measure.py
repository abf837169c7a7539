"""Benchmark of ``yawkit measure`` on generated striated-mark orthophotos.

Each case of :data:`yawkit.imaging.synth.PRESETS` is rendered (seeded),
written to a temporary folder as image + world file + clicked centreline,
and measured from those files with ``yawkit.imaging.measure.measure``
(image decode included, turn inferred). The stations are compared with the
generator's ground truth at the nearest point of the true centreline.

Figures per case: coverage (measured / visible stations), median and 90th
percentile of |d theta| and |dS|/S, the share of stations whose error is
within 1 and 2 reported SDs (ideal 68 % / 95 %), false measurements inside
gaps, wall time and (with ``--memory``) the peak traced memory of the
measurement, and the signed median of S/S_true - 1 and of d theta (the bias;
target |S bias| <= 0.3 %, issue 11). The ``track_*`` cases are printed from a
vehicle run's wheel kinematics (:class:`yawkit.imaging.synth.TrackSource`),
one of them a locked wheel's smooth mark. Targets (issue 3), for the moderate
(and clean) cases: median
|d theta| <= 0.5 deg, 90 % <= 1.5 deg; median |dS|/S <= 1 %, 90 % <= 3 %;
coverage >= 90 %. Speed: a 20 m mark on a ~7000 x 1000 px image at 3 mm/px
in <= 5 s wall.

Usage::

    python benchmarks/bench_measure.py [--cases a,b] [--markdown] [--memory] [--repeat N]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
import tracemalloc
from dataclasses import replace
from pathlib import Path

import numpy as np

from yawkit.imaging import synth
from yawkit.imaging.measure import measure

TARGETS = {"theta_med": 0.5, "theta_p90": 1.5, "S_med": 1.0, "S_p90": 3.0, "coverage": 0.9}
S_BIAS_TARGET = 0.3  # |median of S/S_true - 1| [%] (issue 11)


def _track_cases() -> dict:
    """Marks printed from a vehicle run's wheel kinematics (:class:`synth.TrackSource`).

    A prescribed yaw (``yaw_manoeuvre_track``) at three longitudinal slips; the
    tire has 62 blocks in five pitch classes laid in runs of 3-8 (or a uniform
    pitch), an appearance the estimator was not tuned on; a locked wheel leaves a
    smooth mark (its stations must all be NaN, ``no_striations``).
    """
    from yawkit.marks.synthetic import yaw_manoeuvre_track

    five = (0.8, 0.9, 1.0, 1.1, 1.2)
    base = synth.CaseSpec(name="track", pixel_size=0.003, T=0.032, n_clicks=12, run_length=(3, 8))
    out = {}
    for name, s_x, wheel, t_range, kw in (
        ("track_free_FL_5pitch", 0.05, "FL", (2.0, 2.6), {"pitch_ratios": five, "seed": 21}),
        ("track_free_FL_uniform", 0.05, "FL", (2.0, 2.6), {"pitch_ratios": (1.0,), "seed": 21}),
        ("track_brake_FR_5pitch", 0.2, "FR", (3.0, 3.7), {"pitch_ratios": five, "seed": 22}),
        ("track_drive_RL_5pitch_blur", -0.1, "RL", (6.0, 7.0),
         {"pitch_ratios": five, "blur_px": 1.1, "texture": 0.14, "jpeg_quality": 80, "seed": 23}),
        ("track_locked_FL", 1.0, "FL", (2.0, 2.6), {"seed": 24}),
    ):  # fmt: skip
        spec = replace(base, name=name, **kw)
        out[name] = (spec, synth.TrackSource(yaw_manoeuvre_track(s_x=s_x), wheel, t_range))
    return out


TRACK_CASES = _track_cases()


def _make(name: str):
    if name in TRACK_CASES:
        spec, source = TRACK_CASES[name]
        return synth.make_case(spec, source=source)
    return synth.make_case(name)


def run_case(name: str, folder: Path, repeat: int = 1, memory: bool = False) -> dict:
    case = _make(name)
    paths = case.write(folder, name)
    times = []
    res = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = measure(paths["image"], paths["world"], paths["centerline"], tread_pitch=case.spec.T)
        times.append(time.perf_counter() - t0)
    peak = np.nan
    if memory:
        tracemalloc.start()
        measure(paths["image"], paths["world"], paths["centerline"])
        peak = tracemalloc.get_traced_memory()[1] / 2**20
        tracemalloc.stop()
    tb = res.table
    tr = case.truth_at(tb[["x_m", "y_m"]].to_numpy())
    vis = tr["visible"].to_numpy() > 0.5
    ok = (tb["reason"] == "").to_numpy()
    m = ok & vis
    dth = np.abs(tb["theta_deg"].to_numpy() - tr["theta_deg"].to_numpy())[m]
    rS = (tb["S_m"].to_numpy() / tr["S_m"].to_numpy() - 1.0)[m] * 100.0
    dS = np.abs(rS)
    locked = not np.isfinite(tr["S_m"].to_numpy()).any()
    smooth_ok = float(np.mean(tb["reason"].to_numpy() == "no_striations")) if locked else np.nan
    zt = dth / tb["theta_sd_deg"].to_numpy()[m]
    zs = dS / (100.0 * tb["S_sd_m"].to_numpy()[m] / tr["S_m"].to_numpy()[m])
    da = np.abs(tb["alpha_deg"].to_numpy() - tr["alpha_deg"].to_numpy())[m]
    dsx = np.abs(tb["s_x"].to_numpy() - tr["s_x"].to_numpy())[m]
    h, w = case.image.shape[:2]

    def q(x, p):
        x = x[np.isfinite(x)]
        return float(np.percentile(x, p)) if x.size else float("nan")

    return {
        "case": name,
        "difficulty": case.spec.difficulty,
        "px_mm": 1000 * case.spec.pixel_size,
        "length_m": case.spec.length,
        "image": f"{w}x{h}",
        "turn_ok": res.turn == case.spec.turn,
        "stations": int(vis.sum()),
        "coverage": float(m.sum() / max(vis.sum(), 1)),
        "theta_med": q(dth, 50),
        "theta_p90": q(dth, 90),
        "S_med": q(dS, 50),
        "S_p90": q(dS, 90),
        "S_bias": q(rS, 50),
        "dtheta_bias": q((tb["theta_deg"].to_numpy() - tr["theta_deg"].to_numpy())[m], 50),
        "no_striations": smooth_ok,
        "z1_theta": float(np.mean(zt < 1)) if zt.size else np.nan,
        "z2_theta": float(np.mean(zt < 2)) if zt.size else np.nan,
        "z1_S": float(np.mean(zs < 1)) if zs.size else np.nan,
        "z2_S": float(np.mean(zs < 2)) if zs.size else np.nan,
        "alpha_med": q(da, 50),
        "sx_med": q(dsx, 50),
        "gap_false": int((ok & ~vis).sum()),
        "time_s": float(np.median(times)),
        "peak_MiB": peak,
    }


COLUMNS = [
    ("case", "{}", "case"),
    ("difficulty", "{}", "level"),
    ("px_mm", "{:.0f}", "mm/px"),
    ("length_m", "{:.1f}", "L [m]"),
    ("image", "{}", "image [px]"),
    ("coverage", "{:.0%}", "coverage"),
    ("theta_med", "{:.2f}", "|dθ| med [°]"),
    ("theta_p90", "{:.2f}", "|dθ| p90 [°]"),
    ("S_med", "{:.2f}", "|dS|/S med [%]"),
    ("S_p90", "{:.2f}", "|dS|/S p90 [%]"),
    ("S_bias", "{:+.2f}", "S bias med [%]"),
    ("dtheta_bias", "{:+.2f}", "θ bias med [°]"),
    ("no_striations", "{:.0%}", "smooth: no_striations"),
    ("z1_theta", "{:.0%}", "θ in 1σ/2σ"),
    ("z1_S", "{:.0%}", "S in 1σ/2σ"),
    ("alpha_med", "{:.2f}", "|dα| med [°]"),
    ("sx_med", "{:.3f}", "|ds_x| med"),
    ("gap_false", "{}", "gap false"),
    ("time_s", "{:.2f}", "time [s]"),
    ("peak_MiB", "{:.0f}", "peak [MiB]"),
]


def passes(r: dict) -> bool:
    if np.isfinite(r["no_striations"]):  # a smooth mark: nothing may be measured
        return r["no_striations"] >= 0.95 and r["coverage"] == 0.0
    return (
        abs(r["S_bias"]) <= S_BIAS_TARGET
        and r["theta_med"] <= TARGETS["theta_med"]
        and r["theta_p90"] <= TARGETS["theta_p90"]
        and r["S_med"] <= TARGETS["S_med"]
        and r["S_p90"] <= TARGETS["S_p90"]
        and r["coverage"] >= TARGETS["coverage"]
    )


def fmt(r: dict, key: str, f: str) -> str:
    v = r[key]
    if key == "z1_theta":
        return f"{r['z1_theta']:.0%}/{r['z2_theta']:.0%}"
    if key == "z1_S":
        return f"{r['z1_S']:.0%}/{r['z2_S']:.0%}"
    if isinstance(v, float) and not np.isfinite(v):
        return "-"
    return f.format(v)


def table(rows: list[dict], markdown: bool) -> str:
    heads = [c[2] for c in COLUMNS] + ["targets"]
    body = []
    for r in rows:
        verdict = "met" if passes(r) else "MISSED"
        if r["difficulty"] == "hard":
            verdict = "(hard: reported)"
        body.append([fmt(r, k, f) for k, f, _ in COLUMNS] + [verdict])
    if markdown:
        heads = [h.replace("|", "\\|") for h in heads]
        out = ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
        out += ["| " + " | ".join(b) + " |" for b in body]
        return "\n".join(out)
    widths = [max(len(h), *(len(b[i]) for b in body)) for i, h in enumerate(heads)]
    line = "  ".join(h.ljust(w) for h, w in zip(heads, widths, strict=True))
    out = [line, "-" * len(line)]
    out += ["  ".join(c.ljust(w) for c, w in zip(b, widths, strict=True)) for b in body]
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", help="comma-separated preset names (default: all)")
    ap.add_argument("--markdown", action="store_true", help="print a markdown table")
    ap.add_argument("--memory", action="store_true", help="also trace peak memory (slower)")
    ap.add_argument("--repeat", type=int, default=1, help="timing repeats (median)")
    args = ap.parse_args(argv)
    names = args.cases.split(",") if args.cases else [*synth.PRESETS, *TRACK_CASES]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            print(f"... {name}", file=sys.stderr, flush=True)
            rows.append(run_case(name, Path(tmp), args.repeat, args.memory))
    print(table(rows, args.markdown))
    print("\n(SD coverage: share of stations whose error is within 1 / 2 reported SDs)")
    mod = [r for r in rows if r["difficulty"] != "hard"]
    # pooled SD coverage over all cases (ideal 68 % / 95 %)
    print(
        f"\nmoderate/clean cases meeting every target: {sum(passes(r) for r in mod)}/{len(mod)}; "
        f"turn inferred correctly: {sum(r['turn_ok'] for r in rows)}/{len(rows)}"
    )
    striated = [r for r in rows if not np.isfinite(r["no_striations"])]
    biases = [r["S_bias"] for r in striated if np.isfinite(r["S_bias"])]
    if biases:
        print(
            f"median of S/S_true - 1 per striated case: {min(biases):+.2f} .. {max(biases):+.2f} %"
            f" (median {np.median(biases):+.2f} %; target +-{S_BIAS_TARGET} %)"
        )
    for r in rows:
        if np.isfinite(r["no_striations"]):
            print(f"{r['case']}: {r['no_striations']:.0%} of the stations no_striations")
    for key, label in (("theta", "theta"), ("S", "S")):
        z1 = np.mean([r[f"z1_{key}"] for r in rows])
        z2 = np.mean([r[f"z2_{key}"] for r in rows])
        print(f"SD coverage of the true {label} error, mean over cases: {z1:.0%} / {z2:.0%}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
