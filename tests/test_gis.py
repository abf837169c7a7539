"""GIS layers (GeoPackage, GeoJSON) reopened by GDAL: layers, CRS, geometry, attributes.

The reference for every value is the table or MarkSet that was written: a
round trip through GDAL must return it at survey-sized (UTM) offsets.
"""

import json
import math

import numpy as np
import pandas as pd
import pyogrio
import pytest
import shapely
from pyproj import CRS

from yawkit.io.gis import markset_layers, station_layer, trajectory_layer, write_layers
from yawkit.marks import Tread, deposit_marks
from yawkit.marks.synthetic import circle_track

CENTRE = (540_212.345, 5_549_873.61)


@pytest.fixture(scope="module")
def marks():
    track = circle_track(
        30.0, 10.0, math.radians(12), 28.0, 4000.0, duration=0.3, wheel="FR", centre=CENTRE
    )
    return deposit_marks(track, Tread.uniform(0.317, 265e3, 0.195, 60))


@pytest.fixture(scope="module")
def stations():
    n = 5
    return {
        "FR": pd.DataFrame(
            {
                "s_m": np.arange(n) * 0.1,
                "x_m": CENTRE[0] + np.arange(n) * 0.1,
                "y_m": CENTRE[1] + 0.5,
                "theta_deg": [80.0, 81.0, np.nan, 82.0, 83.0],
                "theta_sd_deg": 0.3,
                "S_m": 0.041,
                "S_sd_m": 0.0004,
                "alpha_deg": 8.0,
                "alpha_sd_deg": 0.4,
                "s_x": 0.05,
                "s_x_sd": 0.01,
                "quality": 0.9,
                "reason": ["", "", "no_stripes", "", ""],
                "branch_ambiguous": False,  # not a GIS field
            }
        )
    }


def test_geopackage_layers_crs_and_values(marks, stations, tmp_path):
    body = pd.DataFrame({"t": [0.0, 0.1, 0.2], "x": [0.0, 1.0, 2.0], "y": [5.0, 5.5, 6.5]})
    body["x"] += CENTRE[0]
    body["y"] += CENTRE[1]
    layers = {"stations": station_layer(stations), **markset_layers(marks)}
    layers["trajectory"] = trajectory_layer(body)
    files = write_layers(layers, tmp_path, "EPSG:32634")
    gpkg = files["yawkit.gpkg"]
    names = [n for n, _ in pyogrio.list_layers(gpkg)]
    assert set(names) == {
        "stations",
        "simulated_striations",
        "simulated_borders",
        "simulated_centrelines",
        "trajectory",
    }
    for name in names:
        info = pyogrio.read_info(gpkg, layer=name)
        assert CRS.from_user_input(info["crs"]).to_epsg() == 32634
        assert info["features"] == len(layers[name])
    meta, _, geom, fields = pyogrio.raw.read(gpkg, layer="stations")
    pts = shapely.get_coordinates(shapely.from_wkb(geom))
    st = stations["FR"]
    np.testing.assert_allclose(pts, st[["x_m", "y_m"]], atol=1e-9)
    f = dict(zip(meta["fields"], fields, strict=True))
    np.testing.assert_array_equal(f["theta_deg"], st["theta_deg"])
    assert list(f["reason"]) == list(st["reason"]) and set(f["wheel"]) == {"FR"}
    assert "branch_ambiguous" not in f
    # the striations: one line per stripe, vertices as deposited
    meta, _, geom, fields = pyogrio.raw.read(gpkg, layer="simulated_striations")
    f = dict(zip(meta["fields"], fields, strict=True))
    lines = shapely.from_wkb(geom)
    st = marks.striations
    assert len(lines) == st.groupby(["wheel", "stripe"]).ngroups > 10
    first = st[(st.wheel == "FR") & (st.stripe == f["stripe"][0])][["x", "y"]].to_numpy()
    np.testing.assert_allclose(shapely.get_coordinates(lines[0]), first, atol=1e-9)
    t = marks.stripes.set_index("stripe").loc[f["stripe"][0]]
    assert f["t_start"][0] == t["t_start"] and f["k"][0] == t["k"]


def test_geojson_carries_the_crs(marks, stations, tmp_path):
    files = write_layers({"stations": station_layer(stations)}, tmp_path, "EPSG:32634")
    data = json.loads(files["stations.geojson"].read_text())
    assert CRS.from_user_input(data["crs"]["properties"]["name"]).to_epsg() == 32634
    xy = np.array([f["geometry"]["coordinates"] for f in data["features"]])
    np.testing.assert_allclose(xy, stations["FR"][["x_m", "y_m"]], atol=1e-6)


def test_same_inputs_same_bytes_and_local_frame(stations, tmp_path):
    a = write_layers({"stations": station_layer(stations)}, tmp_path / "a", None)
    b = write_layers({"stations": station_layer(stations)}, tmp_path / "b", None)
    assert a["yawkit.gpkg"].read_bytes() == b["yawkit.gpkg"].read_bytes()
    assert pyogrio.read_info(a["yawkit.gpkg"], layer="stations")["crs"] is None
    # rewriting in place replaces, it does not append
    again = write_layers({"stations": station_layer(stations)}, tmp_path / "a", None)
    assert pyogrio.read_info(again["yawkit.gpkg"], layer="stations")["features"] == 5
