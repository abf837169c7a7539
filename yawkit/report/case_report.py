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
    "propagated to first order from those of theta, S and T. A block prints at the "
    "loaded contact patch, so the imprint pitch is T r_eff/r0 with r_eff = r_s (cot a't - "
    "cot a''t)/(a''t - a't) (eqs. 17, 19, 20, 22), taken at each wheel's static load; "
    "T in eq. (11) is scaled by that factor (about 0.96).",
    "Critical speed: v = sqrt(mu g r) (eq. 1), r from a least-squares circle fitted to "
    "the measured centreline over the stated chord.",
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
    "s_x", "s_x_sd", "quality", "reason",
]  # fmt: skip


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
        ("georeference", (cf.world or cf.scale_points).name),
        ("vehicle", getattr(sim.vehicle, "name", "")),
        ("tire", f"{sim.tire.name} ({sim.tire.size})"),
        ("simulated tread pitch [mm]", f"{case.tread_pitch * 1e3:.2f}"),
        ("simulated pitch pattern", pattern_text(s.pitch_pattern)),
        ("initial speed [km/h]", f"{s.v0 * 3.6:.1f}"),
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
    sections = [
        Section("Inputs", [], [("Case inputs", _inputs_table(case))]),
        Section("Method", METHOD),
        Section(
            "Measured striations and slips",
            [
                "theta, S and the slips inverted from them per station, with standard "
                "uncertainties (SD). NaN marks a station that could not be measured; the "
                "reason column says why."
            ],
            [("Summary per mark (medians over measured stations)", summary), *measured],
            [
                ("theta(s) and S(s), measured and simulated", profiles_figure(tables)),
                ("Slip angle and longitudinal slip from the marks", slips_figure(inverted)),
            ],
        ),
        Section(
            "Critical speed",
            ["Eq. (1) with the road friction coefficient of the case."],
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
                "and relative to the measured S, the path offset in metres."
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


def sim_summary_text(sim) -> str:
    """One sentence on the simulated run."""
    s = sim.summary()
    return (
        f"{s['model']} model: initial speed {s['initial_speed'] * 3.6:.1f} km/h, yaw angle "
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
    from yawkit.io.dxf import write_markset_dxf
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
        "marks.dxf": write_markset_dxf(case.markset(), out / "marks.dxf"),
    }
    files["measurements.csv"] = out / "measurements.csv"
    measurements.to_csv(files["measurements.csv"], index=False)
    files["simulation/body.csv"], files["simulation/wheels.csv"] = sim.to_csv(out / "simulation")
    return files
