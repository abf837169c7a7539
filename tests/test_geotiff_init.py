"""`yawkit init`: a case template from an orthophoto that loads once the clicks exist."""

import shutil
from pathlib import Path

import numpy as np
import pytest

from yawkit.case import load_georef
from yawkit.case_file import load_case, load_case_file
from yawkit.cli import main
from yawkit.io.case_init import builtin_files
from yawkit.io.georef import Georef, read_world_file
from yawkit.io.raster import write_geotiff

SAMPLE = Path(__file__).resolve().parents[1] / "sample_data" / "passat_step_steer"
# 5 mm pixels, UTM 34N offsets, north up
GEO = Georef(0.005, 0.0, 0.0, -0.005, 540100.0025, 5549900.9975, source="test")


def click(case_dir, wheels=("FL", "FR", "RL", "RR")):
    for w in wheels:
        (case_dir / f"centerline_{w}.csv").write_text("x,y\n540100.5,5549900.5\n540101,5549900.4\n")


def test_init_from_geotiff_loads_once_clicked(tmp_path, capsys):
    (tmp_path / "survey").mkdir()
    img = np.zeros((200, 300), np.uint8)
    photo = write_geotiff(tmp_path / "survey" / "ortho.tif", img, GEO, "EPSG:32634")
    case_dir = tmp_path / "case"
    assert main(["init", str(case_dir), "--photo", str(photo), "--wheels", "FR,RR"]) == 0
    text = (case_dir / "case.toml").read_text()
    assert 'image = "../survey/ortho.tif"' in text and 'crs = "EPSG:32634"' in text
    assert "world =" not in text and "ASSUMED" in text
    with pytest.raises(ValueError, match=r"centerline_FR\.csv"):
        load_case_file(case_dir / "case.toml")  # not clicked yet
    click(case_dir, ("FR", "RR"))
    cf = load_case_file(case_dir / "case.toml")
    assert cf.crs == "EPSG:32634" and [m.wheel for m in cf.marks] == ["FR", "RR"]
    g = load_georef(cf)
    assert (g.A, g.E, g.C, g.F) == pytest.approx((GEO.A, GEO.E, GEO.C, GEO.F), abs=1e-9)
    sim = load_case(case_dir / "case.toml")  # the maneuver parses too
    # the start position is the photo's centre, pixel (149.5, 99.5)
    assert (sim.maneuver.x0, sim.maneuver.y0) == pytest.approx(
        (540100.0025 + 149.5 * 0.005, 5549900.9975 - 99.5 * 0.005), abs=1e-3
    )
    veh = builtin_files("vehicles")["vw_passat_b5_2003"]
    assert (case_dir / "vehicle.toml").read_bytes() == veh.read_bytes()


def test_init_jpeg_finds_its_world_file(tmp_path):
    for name in ("orthophoto.jpg", "orthophoto.jgw"):
        shutil.copy(SAMPLE / name, tmp_path / name)
    case_dir = tmp_path / "c"
    tire = builtin_files("tires")["passenger_205_55_r16"]
    argv = ["init", str(case_dir), "--photo", str(tmp_path / "orthophoto.jpg"), "--tire", str(tire)]
    assert main(argv) == 0
    click(case_dir)
    cf = load_case_file(case_dir / "case.toml")
    assert cf.world == case_dir / "../orthophoto.jgw" and cf.crs is None
    g, ref = load_georef(cf), read_world_file(tmp_path / "orthophoto.jgw")
    assert (g.A, g.D, g.B, g.E, g.C, g.F) == (ref.A, ref.D, ref.B, ref.E, ref.C, ref.F)
    assert (case_dir / "tire.toml").read_bytes() == tire.read_bytes()


def test_init_refuses_without_georeference_or_over_a_case(tmp_path, capsys):
    shutil.copy(SAMPLE / "orthophoto.jpg", tmp_path / "p.jpg")
    assert main(["init", str(tmp_path / "c"), "--photo", str(tmp_path / "p.jpg")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "JPEG image without an embedded georeference" in err[0]
    world = ["--world", str(SAMPLE / "orthophoto.jgw")]
    assert main(["init", str(tmp_path / "c"), "--photo", str(tmp_path / "p.jpg"), *world]) == 0
    assert main(["init", str(tmp_path / "c"), "--photo", str(tmp_path / "p.jpg"), *world]) == 2
    assert "exists already" in capsys.readouterr().err
    # an analyst's own vehicle file in the folder is never overwritten
    (tmp_path / "e").mkdir()
    (tmp_path / "e" / "vehicle.toml").write_text("# mine\n")
    assert main(["init", str(tmp_path / "e"), "--photo", str(tmp_path / "p.jpg"), *world]) == 2
    assert "vehicle.toml: exists already" in capsys.readouterr().err
    assert (tmp_path / "e" / "vehicle.toml").read_text() == "# mine\n"
    assert (
        main(
            [
                "init",
                str(tmp_path / "d"),
                "--photo",
                str(tmp_path / "p.jpg"),
                *world,
                "--vehicle",
                "bus",
            ]
        )
        == 2
    )
    assert "neither a file nor a built-in vehicle" in capsys.readouterr().err
