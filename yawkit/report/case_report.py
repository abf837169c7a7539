"""The case report: a :class:`~yawkit.report.ReportDoc` built from a CaseAnalysis.

:func:`write_case_report` runs every step of the analysis and writes
``report.html``, ``report.pdf``, ``marks.dxf``, ``measurements.csv`` and
``simulation/{body,wheels}.csv`` into one folder. The same inputs give the
same content (the PDF carries no timestamp).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from yawkit.constants import KMH
from yawkit.report.document import ReportDoc, Section, reproducibility_block
from yawkit.report.figures import profiles_figure, simulation_figure, slips_figure

METHOD = [
    "Measurement. Each clicked centreline is refined to the mark's centre from its two "
    "borders, located at sub-pixel precision along normals, and smoothed with a spline. "
    "The mark is straightened into a band at equal arc length (cv2.remap), and at every "
    "station the striation angle theta (from the forward tangent toward the outside of "
    "the curve) and the striation pitch S along the mark are estimated from the band, "
    "each with a standard uncertainty. Stations that cannot be measured are kept as NaN "
    "with a reason.",
    "Inversion (Wach & Zebala 2021, after Beauchamp et al.): alpha = asin(S sin(theta)/T) "
    "- theta (eq. 11), phi = alpha + theta (eq. 12), s_x = tan(alpha)/tan(phi) (eq. 9), "
    "s_y = s_x tan(phi) = tan(alpha) (eq. 10). s_x is 0 for a free-rolling wheel, "
    "positive when braking, 1 when locked and negative when driven. Uncertainties are "
    "propagated to first order from those of theta, S and T. A block prints while it "
    "crosses the contact patch at the tire's dynamic rolling radius r_d = (2 r0 + r_s)/3 "
    "(Rill), so the imprint pitch is T r_d/r0, taken at each wheel's static load; T in "
    "eq. (11) is scaled by that factor (about 0.98; with the paper's literal eq. 22, "
    "kinematics = paper, r_eff/r0 of about 0.96).",
    "Critical speed: v = sqrt(mu g r) (eq. 1), r from a least-squares circle fitted to "
    "the measured centreline over the stated chord from the start of the mark, times "
    "sqrt(mean sin theta) (the share of the sliding friction across the path) and "
    "1.041, the mean ratio of actual to CSF speed in 29 tests (Amirault & MacInnis, SAE "
    "2009-01-0103); the 95 % interval combines mu_sd, the fit, the chord choice and the "
    "method's 6.3 % scatter, and the marks are combined without shrinking shared terms.",
    "Simulation: a vehicle model on TMeasy tires (Rill) with the case's maneuver; the "
    "striated marks are deposited by the shoulder blocks at the outer border of the "
    "contact patch (Section 5: eqs. 13-26), where |F_y| >= p%/100 mu F_z (eq. 18).",
    "Comparison: at each measured station the simulated striations of the same wheel "
    "give theta_sim (median chord angle) and S_sim (mean spacing) over a 0.5 m window, "
    "and the path offset is the distance from the measured centreline to the simulated "
    "mark centreline (positive toward the outside).",
]

STATION_COLUMNS = [
    "s_m", "theta_deg", "theta_sd_deg", "S_m", "S_sd_m", "alpha_deg", "alpha_sd_deg",
    "alpha_lo95_deg", "alpha_hi95_deg", "s_x", "s_x_sd", "branch", "branch_ambiguous",
    "ill_conditioned", "quality", "reason", "slip_reason", "reason_text",
]  # fmt: skip

SPEED_COLUMNS = [
    "wheel", "chord_m", "radius_m", "csf_speed_km_h", "lateral_share", "speed_km_h",
    "speed_km_h_lo95", "speed_km_h_hi95", "mu_sd_pct", "fit_sd_pct", "chord_sd_pct",
    "lateral_sd_pct", "method_sd_pct", "spread_sd_pct", "reason",
]  # fmt: skip


def findings_section(case) -> Section:
    """Page 1: the speed at the start of the marks with its interval, and what the marks say.

    The speed sentence names the combined estimate and its 95 % interval and
    says what the interval includes (``critical_speed().attrs["sentence"]``);
    the inversion sentence says per mark how many stations could be inverted,
    how many are ambiguous or ill-conditioned, and the commonest reason why not.
    """
    csf = case.critical_speed()
    summary = case.slip_summary()
    paras = []
    allrow = csf[csf.wheel == "all"]
    if len(allrow):
        r = allrow.iloc[0]
        marks = csf[(csf.wheel != "all") & np.isfinite(csf.speed_km_h)]
        per_mark = ", ".join(
            f"{m.wheel} {m.speed_km_h:.1f} ({m.speed_km_h_lo95:.1f}-{m.speed_km_h_hi95:.1f})"
            for m in marks.itertuples()
        )
        paras.append(
            f"Speed at the start of the marks: {r.speed_km_h:.1f} km/h, 95 % interval "
            f"{r.speed_km_h_lo95:.1f} to {r.speed_km_h_hi95:.1f} km/h, from the critical-speed "
            f"formula (eq. 1) over the first {case.file.csf_chord:g} m of {len(marks)} marks "
            f"combined. Per mark [km/h]: {per_mark}."
        )
        paras.append(csf.attrs.get("sentence", ""))
    else:
        paras.append("No mark gave a critical-speed estimate: " + "; ".join(csf.reason))
    for row in summary.itertuples():
        text = f"{row.wheel} mark: {row.inverted} of {row.stations} stations inverted to slips"
        if row.inverted:
            text += (
                f" ({row.braking} on the braking branch, {row.driving} driving; "
                f"{row.ambiguous} ambiguous, where the other branch also fits; "
                f"{row.ill_conditioned} ill-conditioned, where T -+ 3 % flips the branch "
                f"or moves alpha by more than 5 deg)"
            )
        if row.inverted < row.stations and row.main_reason:
            text += f". Most of the rest: {row.main_reason}"
        paras.append(text + ".")
    return Section(
        "Findings",
        paras,
        [
            ("Speed at the start of the marks (95 % interval)", _present(csf, SPEED_COLUMNS)),
            ("Stations inverted per mark", summary),
        ],
    )


def _present(df: pd.DataFrame, columns: list[str]) -> pd.DataFrame:
    return df[[c for c in columns if c in df]]


def _median(values) -> float:
    """Median of the finite values; NaN (no warning) when there are none."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    return float(np.median(v)) if v.size else float("nan")


def pattern_text(pattern) -> str:
    """The simulated pitch sequence in words: "uniform" or its relative lengths."""
    if not pattern:
        return "uniform"
    return "repeating " + " / ".join(f"{float(v):.2f}" for v in pattern) + " (relative to T)"


def _inputs_table(case) -> pd.DataFrame:
    cf, s = case.file, case.settings
    sim = case.sim_case
    rows = [
        ("case file", cf.path.name),
        ("photo", f"{cf.image.name} ({case.georef().pixel_size * 1e3:.2f} mm/px)"),
        ("georeference", (cf.world or cf.scale_points or cf.image).name),
        ("CRS", case.crs or "none given (a local frame in metres)"),
        ("vehicle", getattr(sim.vehicle, "name", "")),
        ("tire", f"{sim.tire.name} ({sim.tire.size})"),
        ("simulated tread pitch [mm]", f"{case.tread_pitch * 1e3:.2f}"),
        ("simulated pitch pattern", pattern_text(s.pitch_pattern)),
        ("initial speed [km/h]", f"{s.v0 * KMH:.1f}"),
        ("road mu [-]", f"{s.mu:g} (SD {cf.mu_sd:g})"),
        ("p% of eq. (18)", f"{s.p_percent:g}"),
        ("vehicle model", cf.model),
    ]
    for m in cf.marks:
        T = m.tread_pitch_or(case.tread_pitch)
        rows.append(
            (f"mark {m.wheel}", f"{m.centerline.name}, T = {T * 1e3:.2f} mm, step {m.step:g} m")
        )
    return pd.DataFrame(rows, columns=["input", "value"])


def build_case_report(case) -> ReportDoc:
    """Run the analysis steps of ``case`` (a CaseAnalysis) and lay out the report."""
    inverted = case.slips()
    csf = case.critical_speed()
    sim = case.simulation()
    markset = case.markset()
    tables, rms = case.comparison()
    cf = case.file
    meta = {"case id": cf.meta.get("id", cf.path.stem)}
    meta.update({k: v for k, v in cf.meta.items() if k != "id"})

    measured = [
        (f"Stations of the {w} mark", t[[c for c in STATION_COLUMNS if c in t]])
        for w, t in inverted.items()
    ]
    summary = pd.DataFrame(
        [
            {
                "wheel": w,
                "stations": len(t),
                "measured": int(np.isfinite(t.theta_deg).sum()),
                "theta_median_deg": _median(t.theta_deg),
                "S_median_mm": _median(t.S_m * 1e3),
                "alpha_median_deg": _median(t.alpha_deg),
                "s_x_median": _median(t.s_x),
            }
            for w, t in inverted.items()
        ]
    )
    marks_summary = pd.DataFrame([{"wheel": w, **d} for w, d in markset.summary().items()]).rename(
        columns={"mark_length": "mark_length_m", "t_first": "t_first_s", "t_last": "t_last_s"}
    )
    ov = case.overlay(closeups=_closeup_points(tables), closeup_size=1.5)
    ov.draw()
    sensitivity = [
        (f"Sensitivity of the {w} mark to T (alpha and s_x medians)", d)
        for w, d in case.pitch_sensitivity().items()
    ]
    sections = [
        findings_section(case),
        Section("Inputs", [], [("Case inputs", _inputs_table(case))]),
        Section("Method", METHOD),
        Section(
            "Measured striations and slips",
            [
                "theta, S and the slips inverted from them per station, with standard "
                "uncertainties (SD). NaN marks a station that could not be measured or "
                "inverted; reason (measurement) and slip_reason are codes, reason_text says "
                "it in words, with the branch of eq. (11) and whether the other branch also "
                "fits (ambiguous). alpha_sd_deg is the first-order SD widened to the Monte "
                "Carlo SD with the SD of T where that is larger; alpha_lo95/hi95 are the Monte "
                "Carlo 95 % bounds, in which samples may change branch. ill_conditioned: T -+ 3 "
                "% (or -+ its SD) flips the branch or moves alpha by more than 5 deg.",
                "The sensitivity tables give, for each mark, the median alpha and s_x and the "
                "stations inverted with T at its value, -+ its SD and -+ 3 %. Near free rolling "
                "a few per cent in T can move alpha by degrees or turn braking into driving.",
            ],
            [
                ("Summary per mark (medians over measured stations)", summary),
                *sensitivity,
                *measured,
            ],
            [
                ("theta(s) and S(s), measured and simulated", profiles_figure(tables)),
                ("Slip angle and longitudinal slip from the marks", slips_figure(inverted)),
            ],
        ),
        Section(
            "Critical speed",
            [
                "Eq. (1) with the road friction coefficient of the case, the radius of a "
                "circle fitted over the chord from the start of each mark, the lateral share "
                "of the friction (mean sin theta over the chord: sliding friction opposes the "
                "slip velocity, which the striations show), and the mean bias of the method "
                "against crash tests. " + csf.attrs.get("sentence", ""),
            ],
            [("Critical-speed estimate per mark", csf)],
        ),
        Section(
            "Simulation and simulated marks",
            [sim_summary_text(sim)],
            [("Striations deposited per wheel", marks_summary)],
            [
                ("Vehicle path and wheel slips", simulation_figure(sim.body, sim.wheels)),
                ("Simulated striations over the photo, with close-ups", ov.fig),
            ],
        ),
        Section(
            "Comparison of measured and simulated marks",
            [
                "RMS over stations where both values exist; theta in degrees, S in metres "
                "and relative to the measured S, the path offset in metres.",
                *miss_notes(rms),
            ],
            [("RMS differences per mark", rms)],
        ),
    ]
    params = {
        "p_percent": case.settings.p_percent,
        "mu": case.settings.mu,
        "v0_m_s": case.settings.v0,
        "tread_pitch_m": case.tread_pitch,
        "pitch_pattern": pattern_text(case.settings.pitch_pattern),
        "model": cf.model,
    }
    repro = reproducibility_block(cf.input_files(), params)
    return ReportDoc(f"Yaw mark analysis - {meta['case id']}", meta, sections, repro)


def miss_notes(rms: pd.DataFrame) -> list[str]:
    """One sentence per mark that the simulation misses or does not print."""
    notes = []
    for r in rms.itertuples():
        reason = getattr(r, "reason", "")
        if reason == "no_simulated_mark_nearby":
            notes.append(
                f"The simulated {r.wheel} mark misses the measured one: its nearest "
                f"striation lies {r.miss_m:.2f} m from the measured centreline (more than "
                "0.5 m), so theta, S and the path offset cannot be compared there (NaN); "
                "the simulated maneuver does not yet match the evidence."
            )
        elif reason == "no_simulated_mark":
            notes.append(
                f"The simulation printed no striations for the {r.wheel} wheel, so its "
                "measured mark cannot be compared (NaN)."
            )
    return notes


def sim_summary_text(sim) -> str:
    """One sentence on the simulated run."""
    s = sim.summary()
    return (
        f"{s['model']} model: initial speed {s['initial_speed'] * KMH:.1f} km/h, yaw angle "
        f"at rest {np.degrees(s['final_yaw']):.0f} deg, travel {s['travel_distance']:.1f} m "
        f"in {s['duration']:.2f} s."
    )


def _closeup_points(tables: dict, n: int = 3) -> np.ndarray:
    """World points of close-ups: quartiles of the first measured mark."""
    t = next(iter(tables.values()))
    idx = np.linspace(0, len(t) - 1, n + 2)[1:-1].round().astype(int)
    return t[["x_m", "y_m"]].to_numpy(float)[idx]


def write_case_report(case, out_dir) -> dict[str, Path]:
    """Write the report, the DXF and the CSVs of a case into ``out_dir``.

    Returns
    -------
    dict of str -> Path
        The files written, by kind.
    """
    from yawkit.io.dxf import vehicle_outline, write_case_dxf
    from yawkit.io.gis import write_case_gis
    from yawkit.io.trajectory import write_trajectory_csv
    from yawkit.report.html import write_html
    from yawkit.report.pdf import write_pdf

    out = Path(out_dir)
    (out / "simulation").mkdir(parents=True, exist_ok=True)
    doc = build_case_report(case)
    tables, _ = case.comparison()
    measurements = pd.concat([t.assign(wheel=w) for w, t in tables.items()], ignore_index=True)
    measurements = measurements[["wheel", *[c for c in measurements if c != "wheel"]]]
    sim = case.simulation()
    files = {
        "report.html": write_html(doc, out / "report.html"),
        "report.pdf": write_pdf(doc, out / "report.pdf"),
        "marks.dxf": write_case_dxf(
            out / "marks.dxf",
            case.markset(),
            case.measurements(),
            sim.body,
            vehicle_outline(case.file.vehicle, case.file.tire),
            photo=case.file.image,
            georef=case.georef(),
            photo_size=(case.raster().width, case.raster().height),
            date=case.file.meta.get("date"),
        ),
    }
    files.update({f"gis/{k}": v for k, v in write_case_gis(case, out / "gis").items()})
    files["measurements.csv"] = out / "measurements.csv"
    measurements.to_csv(files["measurements.csv"], index=False)
    files["simulation/body.csv"], files["simulation/wheels.csv"] = sim.to_csv(out / "simulation")
    traj = write_trajectory_csv(sim.body, out / "simulation" / "trajectory.csv")
    files["simulation/trajectory.csv"] = traj
    return files
