"""The digitising logic without a browser: views, full-resolution reads, clicks, files."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from yawkit.digitise import (
    CentrelineDraft,
    read_view,
    view_window,
    write_centerline_csv,
    zoom_limits,
)
from yawkit.io.georef import Georef, read_world_file
from yawkit.io.tables import read_xy_csv

# a rotated, north-up-mirrored world file with UTM-size offsets (A, D, B, E, C, F)
A, D, B, E, C, F = 0.004, 0.001, 0.001, -0.004, 540200.0, 5549880.0
GEOREF = Georef(A, D, B, E, C, F, source="test")


def _needs_ipympl():
    # find_spec, not importorskip: `import ipympl` switches matplotlib's backend
    if importlib.util.find_spec("ipympl") is None:
        pytest.skip("ipympl is not installed")


def test_pixel_click_goes_to_world_by_the_world_file_equations():
    draft = CentrelineDraft(GEOREF, "unused")
    col, row = 1234.5, 678.25
    x, y = draft.add_pixel("FR", col, row)
    # DESIGN.md: X = A col + B row + C, Y = D col + E row + F (pixel centres)
    assert x == pytest.approx(A * col + B * row + C, abs=1e-9)
    assert y == pytest.approx(D * col + E * row + F, abs=1e-9)
    np.testing.assert_allclose(draft.pixels("FR"), [[col, row]], atol=1e-6)


def test_add_undo_clear_keep_travel_order_per_wheel():
    draft = CentrelineDraft(GEOREF, "unused")
    for i in range(4):
        draft.add("FL", 10.0 + i, 20.0)
    draft.add("RR", 1.0, 2.0)
    assert draft.undo("FL") == (13.0, 20.0)
    np.testing.assert_array_equal(draft.xy("FL")[:, 0], [10.0, 11.0, 12.0])  # click order
    assert draft.xy("RR").shape == (1, 2)  # other wheels untouched
    draft.clear("FL")
    assert draft.xy("FL").shape == (0, 2)
    assert draft.undo("FL") is None
    assert draft.status("RR") == "RR: 1 points, 0.00 m"
    with pytest.raises(ValueError, match="wheel: must be one of"):
        draft.add("XX", 0.0, 0.0)
    with pytest.raises(ValueError, match="finite"):
        draft.add("FL", float("nan"), 0.0)


def test_written_file_is_read_back_by_the_case_reader(tmp_path):
    draft = CentrelineDraft(GEOREF, tmp_path / "lines")
    pts = [(540229.21534, 5549866.34981), (540230.90581, 5549865.88502), (540232.99, 5549865.4)]
    for p in pts:
        draft.add("FR", *p)
    path = draft.write("FR")
    assert path == tmp_path / "lines" / "centerline_FR.csv"
    assert path.read_text().splitlines()[0] == "x,y"
    np.testing.assert_allclose(read_xy_csv(path), pts, atol=1e-5)  # 0.01 mm in the file
    # the status line's length is the polyline length
    seg = np.hypot(*np.diff(np.array(pts), axis=0).T).sum()
    assert draft.status("FR") == f"FR: 3 points, {seg:.2f} m"


def test_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "centerline_FL.csv"
    write_centerline_csv(path, [[0.0, 0.0], [1.0, 1.0]])
    before = path.read_bytes()
    with pytest.raises(ValueError, match="at least 2 points"):
        write_centerline_csv(path, [[5.0, 5.0]])
    with pytest.raises(ValueError, match="NaN"):
        write_centerline_csv(path, [[5.0, 5.0], [np.nan, 1.0]])
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["centerline_FL.csv"]


def test_written_file_replaces_the_old_one_whole(tmp_path):
    path = tmp_path / "centerline_FL.csv"
    write_centerline_csv(path, np.arange(20.0).reshape(10, 2))
    write_centerline_csv(path, [[0.0, 0.0], [1.0, 1.0]])
    np.testing.assert_array_equal(read_xy_csv(path), [[0.0, 0.0], [1.0, 1.0]])


def test_view_window_is_clipped_to_the_photo():
    shape = (1000, 2000)
    # limits in pixel-centre coordinates, rows reversed as imshow shows them
    assert view_window((-0.5, 1999.5), (999.5, -0.5), shape) == (0, 0, 2000, 1000)
    assert view_window((99.5, 199.5), (349.5, 299.5), shape) == (100, 300, 100, 50)
    assert view_window((-300.0, 10.2), (50.0, -20.0), shape) == (0, 0, 11, 51)
    assert view_window((3000.0, 3100.0), (10.0, 0.0), shape)[2] == 0  # off the photo


def test_zoom_keeps_the_point_under_the_cursor():
    xlim, ylim = (0.0, 1000.0), (500.0, 0.0)
    nx, ny = zoom_limits(xlim, ylim, 2.0, about=(250.0, 100.0))
    assert nx[1] - nx[0] == pytest.approx(500.0) and ny[0] - ny[1] == pytest.approx(250.0)
    # the fixed point keeps its relative position in the view
    assert (250.0 - nx[0]) / (nx[1] - nx[0]) == pytest.approx(0.25)
    assert (100.0 - ny[1]) / (ny[0] - ny[1]) == pytest.approx(0.2)
    with pytest.raises(ValueError, match="zoom factor"):
        zoom_limits(xlim, ylim, 0.0)


class _Recorder:
    """A raster source that records the windows asked for (like RasterSource)."""

    def __init__(self, image):
        self.image = image
        self.shape = image.shape[:2]
        self.calls = []

    def read_window(self, col0, row0, ncols, nrows, grey=True):
        self.calls.append((col0, row0, ncols, nrows, grey))
        return self.image[row0 : row0 + nrows, col0 : col0 + ncols]


def test_zoomed_view_is_read_at_full_resolution_and_only_its_window():
    rng = np.random.default_rng(1)
    photo = rng.integers(0, 255, size=(3000, 4000, 3), dtype=np.uint8)
    window = view_window(
        *zoom_limits((-0.5, 3999.5), (2999.5, -0.5), 8.0, (1000.0, 700.0)), photo.shape
    )
    src = _Recorder(photo)
    img, step, extent = read_view(src, window, max_px=900)
    c0, r0, nc, nr = window
    assert step == 1 and max(nc, nr) <= 900
    np.testing.assert_array_equal(img, photo[r0 : r0 + nr, c0 : c0 + nc])  # pixel for pixel
    assert src.calls == [(c0, r0, nc, nr, False)]  # only the zoomed window, in colour
    assert extent == (c0 - 0.5, c0 + nc - 0.5, r0 + nr - 0.5, r0 - 0.5)


def test_whole_photo_view_is_decimated_to_the_display_size():
    photo = np.zeros((3000, 4000), np.uint8)
    photo[:, 2000:] = 200  # the right half bright: decimation keeps the mean of a block
    img, step, extent = read_view(photo, (0, 0, 4000, 3000), max_px=900)
    assert step == 5 and img.shape == (600, 800)
    assert img[:, :400].max() == 0 and img[:, 400:].min() == 200
    assert extent == (-0.5, 3999.5, 2999.5, -0.5)


def test_overview_serves_a_zoomed_out_view_without_a_full_read():
    photo = np.arange(4000 * 3000, dtype=np.uint32).reshape(3000, 4000) % 251
    photo = photo.astype(np.uint8)
    src = _Recorder(photo)
    overview = (photo[::4, ::4].copy(), 4)
    img, step, extent = read_view(src, (400, 800, 3600, 2200), max_px=900, overview=overview)
    assert src.calls == []  # nothing read at full resolution
    assert step == 4 and max(img.shape) <= 900
    assert extent[0] == 400 - 0.5 and extent[3] == 800 - 0.5
    # zoomed in past the overview's step: the full-resolution window again
    read_view(src, (400, 800, 800, 600), max_px=900, overview=overview)
    assert src.calls == [(400, 800, 800, 600, False)]


def test_sample_world_file_click_round_trip(tmp_path):
    """A click on the sample photo lands on the sample's clicked centreline point."""
    from yawkit import samples

    case = samples.passat_step_steer()
    georef = read_world_file(case.parent / "orthophoto.jgw")
    xy = read_xy_csv(case.parent / "centerline_FR.csv")
    draft = CentrelineDraft(georef, tmp_path)
    for col, row in georef.world_to_pixel(xy):
        draft.add_pixel("FR", col, row)
    np.testing.assert_allclose(read_xy_csv(draft.write("FR")), xy, atol=2e-5)


# ipympl's Toolbar passes its canvas on to traitlets (ipympl 0.10 with traitlets 5)
@pytest.mark.filterwarnings("ignore:Passing unrecognized arguments:DeprecationWarning")
def test_widget_click_adds_a_point_where_clicked_and_saves(tmp_path):
    """The ipympl widget: a mouse event on the axes adds the world point under it."""
    _needs_ipympl()
    from matplotlib.backend_bases import MouseEvent

    from yawkit.digitise import DigitiseWidget

    photo = np.full((800, 1200, 3), 90, np.uint8)
    wid = DigitiseWidget(photo, GEOREF, tmp_path, max_px=600)
    wid.zoom(4.0, about=(300.0, 200.0))  # 300 x 200 px shown: full resolution
    assert wid._step == 1 and "full resolution" in wid.status.value
    wid.wheel.value = "RL"
    wid.fig.canvas.draw()
    for col, row in ((280.0, 190.0), (320.0, 210.0)):
        x, y = wid.ax.transData.transform((col, row))  # display pixels of that photo pixel
        MouseEvent("button_press_event", wid.canvas, x, y, button=1)._process()
    expected = GEOREF.pixel_to_world([[280.0, 190.0], [320.0, 210.0]])
    np.testing.assert_allclose(wid.draft.xy("RL"), expected, atol=1e-6)
    assert wid.draft.xy("FL").shape == (0, 2)
    path = wid.save()
    assert path == tmp_path / "centerline_RL.csv" and "saved" in wid.status.value
    np.testing.assert_allclose(read_xy_csv(path), expected, atol=1e-5)
    wid.undo_button.click()
    assert len(wid.draft.xy("RL")) == 1
    assert wid.save() is None and "not saved" in wid.status.value  # one point is no line


def test_the_click_tool_leaves_the_users_backend_alone():
    """ipympl's import calls matplotlib.use(); the user's backend must survive it."""
    import subprocess
    import sys

    _needs_ipympl()
    code = (
        "import matplotlib; matplotlib.use('svg'); import matplotlib.pyplot as plt\n"
        "from yawkit.digitise import _ipympl_canvas\n"
        "_ipympl_canvas()\n"
        "print(matplotlib.get_backend(), type(plt.figure().canvas).__module__)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["svg", "matplotlib.backends.backend_svg"]
