"""yawkit demo end to end: the files appear and the PDF holds the expected parts."""

import contextlib
import hashlib
import io
import json

import pandas as pd
import pypdf
import pytest

from yawkit import samples
from yawkit.cli import main


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo")
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert main(["demo", "--out", str(out), "--json"]) == 0
    files = json.loads(printed.getvalue())
    assert set(files) >= {"report.html", "report.pdf", "marks.dxf", "measurements.csv"}
    return out


def test_demo_writes_every_file(demo):
    for name in (
        "report.html",
        "report.pdf",
        "marks.dxf",
        "measurements.csv",
        "simulation/body.csv",
        "simulation/wheels.csv",
    ):
        assert (demo / name).is_file() and (demo / name).stat().st_size > 0, name


def test_pdf_has_tables_figures_and_input_hashes(demo):
    reader = pypdf.PdfReader(demo / "report.pdf")
    text = "".join(p.extract_text() for p in reader.pages).replace("\n", " ")
    for needle in (
        "Case inputs",
        "Stations of the FR mark",
        "Critical-speed estimate per mark",
        "RMS differences per mark",
        "eq. (11)",
        "eq. (18)",
        "Reproducibility",
        "yawkit version",
    ):
        assert needle in text, needle
    case = samples.passat_step_steer()
    photo = case.parent / "orthophoto.jpg"
    digest = hashlib.sha256(photo.read_bytes()).hexdigest()
    assert digest in text.replace(" ", "")
    # the overlay, the profiles, the slips and the path are embedded as images
    assert sum(len(p.images) for p in reader.pages) >= 4


def test_measurements_table_keeps_every_station(demo):
    m = pd.read_csv(demo / "measurements.csv")
    assert set(m.wheel) == {"FL", "FR", "RL", "RR"}
    for col in (
        "s_m",
        "x_m",
        "y_m",
        "theta_deg",
        "S_m",
        "theta_sd_deg",
        "S_sd_m",
        "alpha_deg",
        "s_x",
        "theta_sim_deg",
        "reason",
    ):
        assert col in m.columns, col
    # unmeasurable stations stay with a reason; measured ones have none
    bad = m.theta_deg.isna()
    assert (m.reason[bad].fillna("") != "").all()


def test_same_inputs_same_report(demo, tmp_path):
    assert main(["demo", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "report.pdf").read_bytes() == (demo / "report.pdf").read_bytes()
    assert (tmp_path / "measurements.csv").read_text() == (demo / "measurements.csv").read_text()


def test_report_bad_case_exits_2(tmp_path, capsys):
    bad = tmp_path / "case.toml"
    bad.write_text("[photo]\nimage = 'missing.jpg'\n")
    assert main(["report", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "case.toml" in err and "error" in err


def test_first_page_states_the_speed_interval_and_the_inversion_counts(demo):
    import re

    page1 = pypdf.PdfReader(demo / "report.pdf").pages[0].extract_text().replace("\n", " ")
    m = re.search(
        r"Speed at the start of the marks: ([0-9.]+) km/h, 95 % interval ([0-9.]+) to ([0-9.]+)",
        page1,
    )
    assert m, page1[:500]
    v, lo, hi = (float(x) for x in m.groups())
    # the sample's truth initial speed, stated in its case.toml: 54.0 km/h
    assert lo < v < hi and lo <= 54.0 <= hi
    assert "The 95 % interval includes" in page1 and "SAE 2009-01-0103" in page1
    # every mark says how many of its stations could be inverted
    for wheel in ("FL", "FR", "RL", "RR"):
        assert re.search(rf"{wheel} mark: \d+ of \d+ stations inverted", page1), wheel
    html = (demo / "report.html").read_text()
    assert html.index("Findings") < html.index("Case inputs")
    assert "reason_text" in html and "Sensitivity of the RR mark to T" in html
