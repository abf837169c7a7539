"""``yawkit marks``: files written, JSON summary, one-line errors with exit code 2."""

import json
import math

import cv2
import numpy as np
import pytest

from yawkit.cli import main
from yawkit.io.dxf import read_dxf_polylines
from yawkit.io.georef import Georef, write_world_file
from yawkit.io.markset_csv import read_striations_csv, write_wheeltrack_csv
from yawkit.marks.synthetic import circle_track

TIRE = """
[geometry]
r0 = 0.317
[vertical]
c_R = 265000.0
[tread]
width = 0.195
n_blocks = 60
"""
R, V, DUR = 20.0, 8.0, 0.4


@pytest.fixture
def case(tmp_path):
    tr = circle_track(R, V, math.radians(15), 22.0, 4000.0, duration=DUR, centre=(5e5, 5.5e6))
    wheels = write_wheeltrack_csv(tr, tmp_path / "wheels.csv")
    tire = tmp_path / "tire.toml"
    tire.write_text(TIRE)
    return tmp_path, wheels, tire


def run(capsys, *argv):
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse rejects a flag: exit 2 as well
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def test_marks_writes_dxf_csv_and_json(capsys, case):
    tmp, wheels, tire = case
    code, out, _ = run(capsys, "marks", wheels, "--tire", tire, "--out", tmp / "out", "--json")
    assert code == 0
    d = json.loads(out)
    s = d["wheels"]["FR"]
    assert set(s) == {"n_striations", "mark_length", "t_first", "t_last"}
    # the centreline is a circle of radius sqrt(R^2 + (L_y/2)^2 + R L_y cos(alpha))
    rc = math.sqrt(R**2 + 0.0975**2 + R * 0.195 * math.cos(math.radians(15)))
    assert s["mark_length"] == pytest.approx(rc * V / R * DUR, rel=1e-3)
    assert (s["t_first"], s["t_last"]) == (0.0, DUR)
    assert d["p_percent"] == 95.0
    layers = read_dxf_polylines(tmp / "out" / "marks.dxf")
    assert len(layers["STRIATIONS_FR"]) == s["n_striations"]
    csv = read_striations_csv(tmp / "out" / "striations.csv")
    assert csv["stripe"].nunique() == s["n_striations"]


def test_marks_with_photo_writes_overlay(capsys, case):
    tmp, wheels, tire = case
    img = tmp / "photo.png"
    cv2.imwrite(str(img), np.full((1500, 1500, 3), 110, np.uint8))
    world = tmp / "photo.pgw"
    write_world_file(world, Georef(0.03, 0.0, 0.0, -0.03, 5e5 - 22.0, 5.5e6 + 22.0))
    code, out, _ = run(
        capsys,
        "marks",
        wheels,
        "--tire",
        tire,
        "--out",
        tmp / "o",
        "--photo",
        img,
        "--world",
        world,
    )
    assert code == 0 and "overlay.png" in out
    assert cv2.imread(str(tmp / "o" / "overlay.png")) is not None


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--p-percent", "150"], "argument --p-percent: must lie in [0, 100] %, got 150.0"),
        (["--world", "x.pgw"], "--world goes with --photo"),
        (["--photo", "x.png"], "x.png: image not found"),
        (["--mu", "-1"], "argument --mu: must lie in (0.05, 1.5], got -1.0"),
        (["--mu", "0"], "argument --mu: must lie in (0.05, 1.5], got 0.0"),
    ],
)
def test_marks_bad_arguments_exit_2(capsys, case, extra, message):
    tmp, wheels, tire = case
    code, _, err = run(capsys, "marks", wheels, "--tire", tire, "--out", tmp / "o", *extra)
    assert code == 2
    assert message in err and len(err.strip().splitlines()) == 1


def test_marks_bad_files_exit_2(capsys, case):
    tmp, wheels, tire = case
    bad = tmp / "bad.toml"
    bad.write_text("[geometry]\nr0 = 0.3\n")
    code, _, err = run(capsys, "marks", wheels, "--tire", bad, "--out", tmp / "o")
    assert code == 2 and "bad.toml: [vertical]: missing section" in err
    broken = tmp / "w.csv"
    broken.write_text(wheels.read_text().replace(",FR,", ",ZZ,"))
    code, _, err = run(capsys, "marks", broken, "--tire", tire, "--out", tmp / "o")
    assert code == 2 and "w.csv: column wheel has unknown" in err
