"""ipywidgets front end of a case: sliders, the live overlay, the comparison numbers.

Every widget action goes through a plain function that a notebook (or a test)
can call without widgets: :func:`apply_settings` changes the settings and
returns the comparison numbers, :func:`overlay_png` renders the overlay. The
CSS classes (``yawkit-pitch``, ``yawkit-p-percent``, ``yawkit-mu``,
``yawkit-speed``, ``yawkit-overlay``, ``yawkit-numbers``,
``yawkit-report-button``, ``yawkit-case``) let the browser test find them.
"""

from __future__ import annotations

import io
from pathlib import Path

from yawkit.constants import KMH

#: Relative pitch lengths offered for a non-uniform shoulder (3 pitch classes).
PITCH_PATTERNS = {
    "uniform": None,
    "3-pitch sequence (0.85 / 1.00 / 1.15)": (0.85, 1.0, 1.15),
}


def apply_settings(
    case,
    tread_pitch: float | None = None,
    pattern: tuple[float, ...] | None = None,
    p_percent: float | None = None,
    mu: float | None = None,
    v0: float | None = None,
):
    """Change a case's settings and return its comparison summary.

    Only what the change invalidates is recomputed (the case's cache): the
    pitch, pattern and p% re-run the deposition; mu and v0 also re-simulate.

    Parameters
    ----------
    case : CaseAnalysis
    tread_pitch : float, optional
        Mean shoulder block pitch [m].
    pattern : tuple of float, optional
        Relative pitch lengths of a repeating sequence (None: uniform).
    p_percent : float, optional
        p% of eq. (18) [%].
    mu : float, optional
        Road friction coefficient [-].
    v0 : float, optional
        Initial speed [m/s].

    Returns
    -------
    DataFrame
        RMS of theta, S and the path offset per mark (``compare_marks``).
    """
    changes = {"pitch_pattern": pattern}
    if tread_pitch is not None:
        changes["tread_pitch"] = float(tread_pitch)
    elif pattern is not None:
        changes["tread_pitch"] = case.tread_pitch
    for key, value in (("p_percent", p_percent), ("mu", mu), ("v0", v0)):
        if value is not None:
            changes[key] = float(value)
    case.update(**changes)
    return case.comparison()[1]


def overlay_png(case, dpi: float = 70.0) -> bytes:
    """PNG bytes of the case's overlay figure (simulated marks over the photo)."""
    ov = case.overlay()
    buf = io.BytesIO()
    ov.fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def numbers_html(rms) -> str:
    """The comparison numbers as a small HTML table."""
    rows = "".join(
        f"<tr><td>{r.wheel}</td><td>{r.theta_rms_deg:.2f}</td>"
        f"<td>{100 * r.S_rms_rel:.1f}</td><td>{1e3 * r.offset_rms_m:.0f}</td>"
        f"<td>{r.n_theta}</td></tr>"
        for r in rms.itertuples()
    )
    return (
        "<table><tr><th>mark</th><th>RMS &theta; [deg]</th><th>RMS S [%]</th>"
        f"<th>RMS offset [mm]</th><th>stations</th></tr>{rows}</table>"
    )


class CaseDashboard:
    """Sliders for tread pitch, pitch pattern, p%, mu and initial speed.

    Parameters
    ----------
    case : CaseAnalysis
    report_dir : str or Path
        Where the report button writes.
    """

    def __init__(self, case, report_dir="yawkit-report"):
        import ipywidgets as w

        self.case = case
        self.report_dir = Path(report_dir)
        s = case.settings
        t_mm = case.tread_pitch * 1e3
        # a uniform pitch closes round the tire only as 2 pi r0 / n: steps of
        # 0.5 mm move n by about one block (at T ~ 31 mm, r0 ~ 0.32 m)
        style = {"description_width": "initial"}
        self.pitch = w.FloatSlider(
            value=round(t_mm, 1), min=round(0.7 * t_mm), max=round(1.3 * t_mm), step=0.5,
            description="tread pitch T [mm]", continuous_update=False, style=style,
        )  # fmt: skip
        self.pattern = w.Dropdown(
            options=list(PITCH_PATTERNS), value="uniform", description="pitch", style=style
        )
        self.p_percent = w.FloatSlider(
            value=s.p_percent, min=50.0, max=100.0, step=1.0, description="p% (eq. 18)",
            continuous_update=False, style=style,
        )  # fmt: skip
        self.mu = w.FloatSlider(
            value=s.mu, min=0.3, max=1.2, step=0.01, description="road mu",
            continuous_update=False, style=style,
        )  # fmt: skip
        self.speed = w.FloatSlider(
            value=round(s.v0 * KMH, 1), min=max(5.0, round(0.5 * s.v0 * KMH)),
            max=round(1.5 * s.v0 * KMH), step=0.5, description="initial speed [km/h]",
            continuous_update=False, style=style,
        )  # fmt: skip
        self.image = w.Image(format="png", layout=w.Layout(width="900px"))
        self.numbers = w.HTML()
        self.status = w.Label()
        self.report_button = w.Button(description="Write report", icon="file")
        case_id = case.file.meta.get("id", case.path.stem)
        self.case_label = w.Label(f"case: {case_id} ({case.path.name})")
        for widget, cls in (
            (self.pitch, "yawkit-pitch"),
            (self.p_percent, "yawkit-p-percent"),
            (self.mu, "yawkit-mu"),
            (self.speed, "yawkit-speed"),
            (self.image, "yawkit-overlay"),
            (self.numbers, "yawkit-numbers"),
            (self.report_button, "yawkit-report-button"),
            (self.case_label, "yawkit-case"),
            (self.status, "yawkit-status"),
        ):
            widget.add_class(cls)
        for widget in (self.pitch, self.pattern, self.p_percent, self.mu, self.speed):
            widget.observe(self._changed, names="value")
        self.report_button.on_click(self._report)
        self._changed()
        self.box = w.VBox(
            [
                self.case_label,
                w.HBox([self.pitch, self.pattern]),
                w.HBox([self.p_percent, self.mu, self.speed]),
                self.image,
                self.numbers,
                w.HBox([self.report_button, self.status]),
            ]
        )

    def _changed(self, change=None) -> None:
        self.status.value = "updating..."
        rms = apply_settings(
            self.case,
            tread_pitch=self.pitch.value * 1e-3,
            pattern=PITCH_PATTERNS[self.pattern.value],
            p_percent=self.p_percent.value,
            mu=self.mu.value,
            v0=self.speed.value / KMH,
        )
        self.image.value = overlay_png(self.case)
        self.numbers.value = numbers_html(rms)
        self.status.value = ""

    def _report(self, button=None) -> None:
        from yawkit.io.output import Outputs
        from yawkit.report.case_report import write_case_report

        self.status.value = "writing the report..."
        try:  # the same safe output as `yawkit report`: no input, no foreign folder, no links
            with Outputs(self.case.file.input_files().values()) as outs:
                stage = outs.folder(self.report_dir, "report folder")
                files = write_case_report(self.case, stage)
        except (ValueError, OSError) as exc:
            self.status.value = f"report not written: {exc}"
            return
        html = self.report_dir / Path(files["report.html"]).relative_to(stage)
        self.status.value = f"wrote {html} and {len(files) - 1} more files"

    def _ipython_display_(self):
        from IPython.display import display

        display(self.box)


__all__ = ["PITCH_PATTERNS", "CaseDashboard", "apply_settings", "numbers_html", "overlay_png"]
