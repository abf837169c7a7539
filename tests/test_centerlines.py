"""Centrelines from CSV (',', ';', tab, decimal commas), GeoJSON and DXF, with CRS checks."""

import json
import shutil
from pathlib import Path

import ezdxf
import numpy as np
import pytest

from yawkit.io.centerlines import centerline_format, read_centerline

PTS = np.array([[540212.125, 5549873.5], [540213.25, 5549874.0], [540214.5, 5549874.75]])
SAMPLE = Path(__file__).resolve().parents[1] / "sample_data" / "passat_step_steer"


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize(
    ("header", "sep", "decimal"),
    [
        ("x,y", ",", "."),
        ("x;y", ";", ","),  # a spreadsheet with decimal commas
        ("X ; Y", " ; ", "."),
        ("x\ty", "\t", ","),
        ("x_m,y_m", ",", "."),
        (None, ",", "."),  # no header
    ],
)
def test_csv_dialects(tmp_path, header, sep, decimal):
    rows = [sep.join(repr(float(v)).replace(".", decimal) for v in p) for p in PTS]
    text = "\n".join(([header] if header else []) + rows) + "\n"
    np.testing.assert_array_equal(read_centerline(write(tmp_path, "cl.csv", text)), PTS)


def test_wrong_header_names_the_expected_one(tmp_path):
    p = write(tmp_path, "cl.csv", "east,north\n1,2\n3,4\n")
    with pytest.raises(ValueError) as exc:
        read_centerline(p)
    msg = str(exc.value)
    assert "expected columns x,y (world) or col,row (pixels), got 'east,north'" in msg
    assert str(p) in msg and "\n" not in msg


def test_pixel_file_read_as_world_says_so(tmp_path):
    p = write(tmp_path, "cl.csv", "col,row\n10,20\n30,40\n")
    with pytest.raises(ValueError, match="set pixels = true"):
        read_centerline(p)
    np.testing.assert_array_equal(read_centerline(p, pixels=True), [[10, 20], [30, 40]])


def test_non_numeric_cell_names_the_row(tmp_path):
    p = write(tmp_path, "cl.csv", "x,y\n1,2\n3,abc\n5,6\n")
    with pytest.raises(ValueError, match=r"column y, data row 2: expected a number, got .abc.$"):
        read_centerline(p)


def geojson(coords_by_wheel, crs=None):
    feats = [
        {
            "type": "Feature",
            "properties": {"wheel": w},
            "geometry": {"type": "LineString", "coordinates": np.asarray(c).tolist()},
        }
        for w, c in coords_by_wheel.items()
    ]
    data = {"type": "FeatureCollection", "features": feats}
    if crs:
        data["crs"] = {"type": "name", "properties": {"name": crs}}
    return json.dumps(data)


def test_geojson_with_crs(tmp_path):
    p = write(tmp_path, "cl.geojson", geojson({"FR": PTS}, "urn:ogc:def:crs:EPSG::32634"))
    assert centerline_format(p) == "geojson"
    np.testing.assert_array_equal(read_centerline(p, crs="EPSG:32634"), PTS)
    with pytest.raises(ValueError, match="CRS EPSG:32634 is not the photo's EPSG:32633"):
        read_centerline(p, crs="EPSG:32633")


def test_geojson_picks_the_wheel(tmp_path):
    p = write(tmp_path, "marks.json", geojson({"FL": PTS + 1.0, "FR": PTS}))
    np.testing.assert_array_equal(read_centerline(p, wheel="FR"), PTS)
    np.testing.assert_array_equal(read_centerline(p, wheel="fl"), PTS + 1.0)
    with pytest.raises(ValueError, match="2 lines and 0 with the property wheel = 'RR'"):
        read_centerline(p, wheel="RR")


def test_geojson_bare_geometry_with_z(tmp_path):
    coords = np.c_[PTS, np.zeros(len(PTS))]
    p = write(
        tmp_path, "cl.geojson", json.dumps({"type": "LineString", "coordinates": coords.tolist()})
    )
    np.testing.assert_array_equal(read_centerline(p), PTS)


def test_dxf_polylines_by_layer_and_wheel(tmp_path):
    doc = ezdxf.new("R2010")
    msp = doc.modelspace()
    msp.add_lwpolyline(PTS.tolist(), format="xy", dxfattribs={"layer": "MARK_FR"})
    msp.add_polyline3d(np.c_[PTS + 2.0, np.ones(3)].tolist(), dxfattribs={"layer": "FL"})
    msp.add_line((0, 0), (1, 1), dxfattribs={"layer": "MARK_FR"})  # not a polyline
    p = tmp_path / "clicks.dxf"
    doc.saveas(p)
    assert centerline_format(p) == "dxf"
    np.testing.assert_allclose(read_centerline(p, wheel="FR"), PTS)
    np.testing.assert_allclose(read_centerline(p, wheel="FL"), PTS + 2.0)
    np.testing.assert_allclose(read_centerline(p, layer="mark_fr"), PTS)
    with pytest.raises(ValueError, match="layers with polylines: FL, MARK_FR"):
        read_centerline(p)


def test_an_image_as_centreline_is_one_plain_message(tmp_path):
    p = tmp_path / "cl.csv"
    shutil.copy(SAMPLE / "orthophoto.jpg", p)
    with pytest.raises(ValueError, match="this is a JPEG image, not a centreline file"):
        read_centerline(p)
