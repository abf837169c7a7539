"""Report layout: robust profile limits, reading units, numbered figures, no blank page."""

import numpy as np
import pandas as pd
import pypdf
from matplotlib.figure import Figure

from yawkit.report import ReportDoc, Section, write_pdf
from yawkit.report.case_report import number_figures, reading_units
from yawkit.report.figures import mark_outliers, robust_limits


def test_one_outlier_does_not_set_the_axis():
    # theta about 20 deg with one 300 deg outlier and NaNs (unmeasured stations)
    y = np.r_[np.linspace(15.0, 25.0, 200), 300.0, np.nan, np.inf]
    lo, hi = robust_limits(y)
    assert 10.0 < lo < 15.0 and 25.0 < hi < 30.0
    # several series pool; the outlier is drawn at the upper edge
    lo2, hi2 = robust_limits([y, np.linspace(-5.0, 5.0, 50)])
    assert lo2 < -4.0 and hi2 < 30.0
    fig = Figure()
    ax = fig.add_subplot()
    assert mark_outliers(ax, np.arange(y.size), y, (lo, hi), "k") == 1
    (edge,) = ax.lines
    assert edge.get_ydata()[0] == hi


def test_limits_of_degenerate_data():
    assert robust_limits(np.full(5, np.nan)) == (-1.0, 1.0)
    lo, hi = robust_limits(np.full(5, 0.5))
    assert lo < 0.5 < hi


def test_reading_units_mm_km_h_deg():
    df = pd.DataFrame({"s_m": [1.0], "S_m": [0.0321], "S_sd_m": [0.0005], "v_m_s": [10.0],
                       "yaw_rad": [np.pi / 2], "wheel": ["FR"]})  # fmt: skip
    out = reading_units(df)
    assert list(out.columns) == ["s_m", "S_mm", "S_sd_mm", "v_km_h", "yaw_deg", "wheel"]
    assert abs(out.S_mm.iloc[0] - 32.1) < 1e-9 and abs(out.S_sd_mm.iloc[0] - 0.5) < 1e-12
    assert abs(out.v_km_h.iloc[0] - 36.0) < 1e-12 and abs(out.yaw_deg.iloc[0] - 90.0) < 1e-12


def test_figures_are_numbered_in_order():
    secs = [
        Section("a", figures=[("map", Figure())]),
        Section("b", figures=[("x", Figure()), ("y", Figure())]),
    ]
    assert number_figures(secs) == {"map": 1, "x": 2, "y": 3}
    assert [c for c, _ in secs[1].figures] == ["Figure 2 — x", "Figure 3 — y"]


def _text_beyond_footer(page, title):
    lines = [ln.strip() for ln in page.extract_text().splitlines() if ln.strip()]
    return [ln for ln in lines if not ln.startswith(f"{title} - page")]


def test_no_blank_page_when_a_section_ends_at_the_page_foot(tmp_path):
    # paragraphs of every length up to a page and more: some end right at the foot
    for n in (50, 51, 52, 53, 54):
        paras = [f"line {i}" for i in range(n)] + ["", ""]  # empty paragraphs at the end
        doc = ReportDoc("T", {}, [Section("s", paras)], {"k": "v"})
        reader = pypdf.PdfReader(write_pdf(doc, tmp_path / f"r{n}.pdf"))
        for page in reader.pages:
            assert _text_beyond_footer(page, "T"), n
