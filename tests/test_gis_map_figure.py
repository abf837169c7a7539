"""Map figures fit to print: world axes with units, north arrow, scale bar, lettered close-ups."""

import math
from types import SimpleNamespace

import numpy as np
import pypdf
import pytest
from matplotlib.image import AxesImage
from matplotlib.patches import Rectangle
from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

from yawkit.imaging.centerline import Curve
from yawkit.io.georef import Georef
from yawkit.io.overlay import map_figure, save_map_figure
from yawkit.io.raster import open_raster, write_geotiff
from yawkit.marks import Tread, deposit_marks
from yawkit.marks.synthetic import circle_track

CENTRE = (540_212.0, 5_549_873.0)
PX = 0.01  # 1 cm pixels


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    track = circle_track(
        30.0, 10.0, math.radians(12), 28.0, 4000.0, duration=0.3, wheel="FR", centre=CENTRE
    )
    marks = deposit_marks(track, Tread.uniform(0.317, 265e3, 0.195, 60))
    line = marks.polylines("FR", "centreline")[0]
    origin = np.round(line[0])
    measured = {
        "FR": SimpleNamespace(centerline=SimpleNamespace(curve=Curve(line - origin, origin)))
    }
    # a 12 m x 8 m photo whose upper-left corner is 2 m left of and 2 m above the marks
    b = marks.nan_joined(kind="borders")
    x0, y1 = np.floor(np.nanmin(b[:, 0])) - 2.0, np.ceil(np.nanmax(b[:, 1])) + 2.0
    geo = Georef(PX, 0.0, 0.0, -PX, x0 + PX / 2, y1 - PX / 2)
    img = np.full((800, 1200, 3), 90, np.uint8)
    tif = write_geotiff(tmp_path_factory.mktemp("map") / "o.tif", img, geo, "EPSG:32634")
    return marks, measured, tif, geo, (x0, y1)


def test_map_figure_parts(scene, tmp_path):
    marks, measured, tif, geo, (x0, y1) = scene
    with open_raster(tif) as src:
        ov, k = src.overview(300)  # the main panel from an overview
        centres = [marks.polylines("FR", "centreline")[0][i] for i in (10, -10)]
        fig = map_figure(
            ov,
            geo.decimated(k),
            marks,
            measured,
            closeups=centres,
            closeup_size=1.0,
            raster=src,
            crs="EPSG:32634",
            figsize=(6, 4),
        )
    ax, ca, cb = fig.axes[:3]
    # clipped to the photo: the axes end at its outer pixel edges
    # (the overview drops the photo's last k - 1 pixels: 1200 // k * k of them remain)
    assert ax.get_xlim() == pytest.approx((x0, x0 + 1200 // k * k * PX))
    assert ax.get_ylim() == pytest.approx((y1 - 800 // k * k * PX, y1))
    assert "[m]" in ax.get_xlabel() and "EPSG:32634" in ax.get_ylabel()
    assert ax.xaxis.get_gridlines()[0].get_visible()
    assert any(t.get_text() == "N" for t in ax.texts)  # north arrow
    assert sum(isinstance(a, AnchoredSizeBar) for a in ax.artists) == 1
    assert any(t.get_text() == "FR" for t in ax.texts)  # wheel label
    boxes = [p for p in ax.patches if isinstance(p, Rectangle)]
    assert len(boxes) == 2 and {t.get_text().strip() for t in ax.texts} >= {"A", "B"}
    assert ca.get_title().startswith("A:") and cb.get_title().startswith("B:")
    # the close-ups show the photo at full resolution: 1 m at 1 cm/px
    (img,) = [a for a in ca.get_children() if isinstance(a, AxesImage)]
    assert all(100 <= n <= 103 for n in img.get_array().shape[:2])
    assert sum(isinstance(a, AnchoredSizeBar) for a in ca.artists) == 1
    # a vector PDF of the figure's size and a 300 dpi PNG
    pdf = save_map_figure(fig, tmp_path / "map.pdf")
    box = pypdf.PdfReader(pdf).pages[0].mediabox
    assert (float(box.width), float(box.height)) == pytest.approx((6 * 72, 4 * 72), abs=1)
    png = save_map_figure(fig, tmp_path / "map.png", dpi=150)  # raised to 300
    import cv2

    h, w = cv2.imread(str(png)).shape[:2]
    assert (w, h) == pytest.approx((6 * 300, 4 * 300), abs=2)


def test_map_figure_same_inputs_same_bytes(scene, tmp_path):
    marks, measured, _, geo, _ = scene
    paths = []
    for name in ("a.pdf", "b.pdf"):
        fig = map_figure(np.full((80, 120), 90, np.uint8), geo.decimated(10), marks, measured,
                         crs="EPSG:32634", figsize=(6, 4))  # fmt: skip
        paths.append(save_map_figure(fig, tmp_path / name))
    assert paths[0].read_bytes() == paths[1].read_bytes()
