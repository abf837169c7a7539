"""Simulated striations over the georeferenced photo of the real marks (matplotlib).

The photo is shown in its own pixel grid and the MarkSet (metres in {I}) is
mapped onto it through the world file, so rotated world files work too. The
simulated striations are drawn in one colour over the real marks, with a
legend and a scale bar in every panel, plus zoomed close-ups at chosen times
or stations along a mark, as in the reference paper's Figure 11.

Built for redraws: :class:`MarkOverlay` creates the figure once and
:meth:`MarkOverlay.set_markset` only replaces the data of a few Line2D
artists (all striations of all wheels are one NaN-separated path per panel),
so a widget can re-run the deposition and redraw within the interactive
budget. The figure is a plain :class:`matplotlib.figure.Figure` (no pyplot
state); it shows in Jupyter and saves to PNG.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

from yawkit.contracts.tables import MarkSet
from yawkit.io.georef import Georef

STRIATION_COLOUR = "#ff2a2a"
BORDER_COLOUR = "#ffd400"


def nice_length(span: float) -> float:
    """A 1-2-5 length near a quarter of ``span`` [m], for a scale bar."""
    if not (np.isfinite(span) and span > 0):
        return 1.0
    target = span / 4.0
    base = 10.0 ** np.floor(np.log10(target))
    for m in (5.0, 2.0, 1.0):
        if m * base <= target:
            return float(m * base)
    return float(base)


def _length_label(length: float) -> str:
    return f"{length * 100:g} cm" if length < 1.0 else f"{length:g} m"


def _scale_bar(ax, length: float, data_per_m: float, alpha: float = 0.5) -> AnchoredSizeBar:
    """A white scale bar of ``length`` metres in the lower left of ``ax``.

    ``data_per_m`` converts metres to the axes' data units (1/pixel size for
    a panel in pixels, 1 for one in world coordinates).
    """
    bar = AnchoredSizeBar(
        ax.transData,
        length * data_per_m,
        _length_label(length),
        loc="lower left",
        pad=0.4,
        color="white",
        frameon=True,
        size_vertical=0,
        fontproperties={"size": "small"},
    )
    bar.patch.set_facecolor("black")
    bar.patch.set_alpha(alpha)
    ax.add_artist(bar)
    return bar


def closeup_centres(
    markset: MarkSet,
    times: Sequence[float] = (),
    stations: Sequence[float] = (),
    wheel: str | None = None,
) -> tuple[np.ndarray, list[str]]:
    """World points and titles for close-ups at chosen times or stations.

    Parameters
    ----------
    markset : MarkSet
    times : sequence of float
        Times [s]: the centreline point of ``wheel`` at each time.
    stations : sequence of float
        Distances along the mark of ``wheel`` [m].
    wheel : str, optional
        Default: the wheel with the longest mark.

    Returns
    -------
    centres : (n, 2) ndarray
        World points [m].
    titles : list of str
    """
    if wheel is None:
        lengths = {w: s["mark_length"] for w, s in markset.summary().items()}
        if not lengths or max(lengths.values()) <= 0:
            raise ValueError("the MarkSet has no mark to centre a close-up on")
        wheel = max(lengths, key=lengths.get)
    pts, titles = [], []
    for t in times:
        pts.append(markset.position_at(wheel, float(t)))
        titles.append(f"t = {float(t):g} s ({wheel})")
    for s in stations:
        pts.append(markset.position_at_station(wheel, float(s)))
        titles.append(f"station {float(s):g} m ({wheel})")
    return np.array(pts, float).reshape(-1, 2), titles


class MarkOverlay:
    """A figure of a MarkSet over a georeferenced photo, with close-ups.

    Parameters
    ----------
    image : ndarray
        (H, W) grey or (H, W, 3) BGR photo (as :func:`yawkit.io.images.read_image` gives).
    georef : Georef
        World file of the photo (conformal).
    markset : MarkSet, optional
        Drawn at once; replace it later with :meth:`set_markset`.
    closeups : (n, 2) array_like, optional
        World points [m] at the centre of each close-up panel.
    closeup_titles : sequence of str, optional
    closeup_size : float
        Side of a close-up window [m].
    view : {"marks", "photo"} or (xmin, xmax, ymin, ymax)
        Main panel: the MarkSet's extent with a margin, the whole photo, or
        a world box [m].
    colour, border_colour : str
        Colour of the simulated striations and of the mark borders.
    figsize : (float, float)
        Inches.
    dpi : float
    title : str
    max_display_px : int
        Longest side [px] of the photo part a panel shows; larger parts are
        decimated once (cv2.INTER_AREA), so that a redraw stays fast.
    """

    def __init__(
        self,
        image: np.ndarray,
        georef: Georef,
        markset: MarkSet | None = None,
        *,
        closeups=None,
        closeup_titles: Sequence[str] | None = None,
        closeup_size: float = 2.0,
        view="marks",
        colour: str = STRIATION_COLOUR,
        border_colour: str = BORDER_COLOUR,
        figsize=(10.0, 8.0),
        dpi: float = 100.0,
        title: str = "Simulated striations over the photo",
        max_display_px: int = 2000,
    ) -> None:
        georef.check_conformal()
        self.georef = georef
        self._inv = np.linalg.inv(georef.matrix)
        self.pixel_size = georef.pixel_size
        self.image = _display_image(image)
        self.max_display_px = int(max_display_px)
        self.view = view
        self.closeup_size = float(closeup_size)
        centres = np.zeros((0, 2)) if closeups is None else np.asarray(closeups, float)
        centres = centres.reshape(-1, 2)
        n = len(centres)
        self.fig = Figure(figsize=figsize, dpi=dpi, layout="constrained")
        FigureCanvasAgg(self.fig)
        if n:
            gs = self.fig.add_gridspec(2, n, height_ratios=(2.2, 1.0))
            self.ax = self.fig.add_subplot(gs[0, :])
            self.closeup_axes = [self.fig.add_subplot(gs[1, i]) for i in range(n)]
        else:
            self.ax = self.fig.add_subplot(1, 1, 1)
            self.closeup_axes = []
        self.axes = [self.ax, *self.closeup_axes]
        self._striation_lines, self._border_lines, self._scalebars = [], [], []
        self._photos = []
        for ax in self.axes:
            self._photos.append(
                ax.imshow(np.zeros((1, 1, 4), np.uint8), interpolation="antialiased")
            )
            (b,) = ax.plot([], [], color=border_colour, lw=0.8, alpha=0.9)
            (s,) = ax.plot([], [], color=colour, lw=0.7)
            self._border_lines.append(b)
            self._striation_lines.append(s)
            ax.set_xticks([])
            ax.set_yticks([])
            self._scalebars.append(None)
        self.ax.set_title(title)
        self.ax.legend(
            handles=[
                Line2D([], [], color=colour, lw=1.5, label="simulated striations"),
                Line2D([], [], color=border_colour, lw=1.5, label="simulated mark borders"),
                Patch(facecolor="0.5", label="photo: real marks"),
            ],
            loc="upper right",
            fontsize="small",
            framealpha=0.8,
        )
        self.markset = None
        if markset is not None:
            self.set_markset(markset)
        elif view != "marks":
            self._frame_main(None)
        self.set_closeups(centres, closeup_titles)

    # -- coordinates -------------------------------------------------------

    def to_pixel(self, xy) -> np.ndarray:
        """(N, 2) world [m] -> (N, 2) pixel (col, row); NaN rows stay NaN."""
        p = np.asarray(xy, float).reshape(-1, 2)
        return (p - self.georef.origin) @ self._inv.T

    # -- updates -----------------------------------------------------------

    def set_markset(self, markset: MarkSet) -> None:
        """Replace the drawn MarkSet (the artists are reused, not re-created)."""
        first = self.markset is None
        self.markset = markset
        stri = self.to_pixel(markset.nan_joined(kind="striations"))
        bord = self.to_pixel(markset.nan_joined(kind="borders"))
        for s, b in zip(self._striation_lines, self._border_lines, strict=True):
            s.set_data(stri[:, 0], stri[:, 1])
            b.set_data(bord[:, 0], bord[:, 1])
        if first:
            self._frame_main(markset)

    def set_closeups(self, centres, titles: Sequence[str] | None = None) -> None:
        """Move the close-up panels to new world centres [m]."""
        centres = np.asarray(centres, float).reshape(-1, 2)
        if len(centres) != len(self.closeup_axes):
            raise ValueError(
                f"this overlay has {len(self.closeup_axes)} close-up panels, got "
                f"{len(centres)} centres"
            )
        titles = list(titles) if titles is not None else [""] * len(centres)
        half = 0.5 * self.closeup_size / self.pixel_size
        for i, (ax, c, ttl) in enumerate(zip(self.closeup_axes, centres, titles, strict=True)):
            col, row = self.to_pixel(c)[0]
            ax.set_xlim(col - half, col + half)
            ax.set_ylim(row + half, row - half)
            self._show_photo(i + 1, (col - half, col + half, row - half, row + half))
            ax.set_title(ttl, fontsize="small")
            self._set_scalebar(i + 1, self.closeup_size)

    def _frame_main(self, markset: MarkSet | None) -> None:
        h, w = self.image.shape[:2]
        if isinstance(self.view, str) and self.view == "marks" and markset is not None:
            pts = np.concatenate(
                [markset.nan_joined(kind="borders"), markset.nan_joined(kind="striations")]
            )
            pts = self.to_pixel(pts[np.isfinite(pts).all(axis=1)])
        elif isinstance(self.view, str):
            if self.view not in ("marks", "photo"):
                raise ValueError(f"view must be 'marks', 'photo' or a box, got {self.view!r}")
            pts = np.array([[-0.5, -0.5], [w - 0.5, h - 0.5]])
        else:
            x0, x1, y0, y1 = (float(v) for v in self.view)
            pts = self.to_pixel([[x0, y0], [x1, y0], [x0, y1], [x1, y1]])
        if len(pts) == 0:
            pts = np.array([[-0.5, -0.5], [w - 0.5, h - 0.5]])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        margin = 0.08 * max(hi - lo) + 1.0
        self.ax.set_xlim(lo[0] - margin, hi[0] + margin)
        self.ax.set_ylim(hi[1] + margin, lo[1] - margin)
        self._show_photo(0, (lo[0] - margin, hi[0] + margin, lo[1] - margin, hi[1] + margin))
        span_m = (hi[0] - lo[0] + 2 * margin) * self.pixel_size
        self._set_scalebar(0, nice_length(span_m) * 4.0)

    def _show_photo(self, index: int, window) -> None:
        """Give panel ``index`` the part of the photo under ``window`` (col0, col1,
        row0, row1) [px], decimated to at most ``max_display_px`` a side.

        Drawing then resamples a small array instead of the whole photo on
        every redraw; the extent keeps the full-resolution pixel coordinates.
        """
        h, w = self.image.shape[:2]
        c0, c1, r0, r1 = window
        c0, r0 = max(int(np.floor(c0)), 0), max(int(np.floor(r0)), 0)
        c1, r1 = min(int(np.ceil(c1)) + 1, w), min(int(np.ceil(r1)) + 1, h)
        art = self._photos[index]
        if c1 <= c0 or r1 <= r0:
            art.set_visible(False)
            return
        crop = self.image[r0:r1, c0:c1]
        f = max(1, int(np.ceil(max(crop.shape[:2]) / self.max_display_px)))
        if f > 1:
            hs, ws = crop.shape[0] // f, crop.shape[1] // f
            crop = cv2.resize(crop[: hs * f, : ws * f], (ws, hs), interpolation=cv2.INTER_AREA)
        # RGBA uint8: matplotlib then neither colour-maps nor adds alpha on each draw
        code = cv2.COLOR_GRAY2RGBA if crop.ndim == 2 else cv2.COLOR_RGB2RGBA
        art.set_data(cv2.cvtColor(np.ascontiguousarray(crop), code))
        art.set_extent(
            (c0 - 0.5, c0 + crop.shape[1] * f - 0.5, r0 + crop.shape[0] * f - 0.5, r0 - 0.5)
        )
        art.set_visible(True)

    def _set_scalebar(self, index: int, span_m: float) -> None:
        ax = self.axes[index]
        old = self._scalebars[index]
        if old is not None:
            old.remove()
        self._scalebars[index] = _scale_bar(ax, nice_length(span_m), 1.0 / self.pixel_size)

    # -- output ------------------------------------------------------------

    def draw(self) -> None:
        """Render the figure (what a redraw costs)."""
        self.fig.canvas.draw()

    def save(self, path, dpi: float | None = None) -> Path:
        """Write the figure as PNG (or any format matplotlib knows by suffix)."""
        path = Path(path)
        try:
            self.fig.savefig(path, dpi=dpi or self.fig.dpi)
        except OSError as exc:
            raise ValueError(f"{path}: cannot write the overlay ({exc})") from None
        return path


def _display_image(image: np.ndarray) -> np.ndarray:
    """Photo as uint8 RGB (or grey) for imshow; BGR -> RGB, 16 bit -> 8 bit."""
    img = np.asarray(image)
    if img.ndim not in (2, 3) or (img.ndim == 3 and img.shape[2] not in (3, 4)):
        raise ValueError(f"image must be (H, W) grey or (H, W, 3) colour, got shape {img.shape}")
    if img.ndim == 3:
        img = img[:, :, 2::-1]  # BGR(A) -> RGB
    if img.dtype == np.uint16:
        img = (img >> 8).astype(np.uint8)
    elif img.dtype != np.uint8:
        img = (np.clip(img.astype(float), 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
    return np.ascontiguousarray(img)


def overlay_png(
    markset: MarkSet,
    image: np.ndarray,
    georef: Georef,
    path,
    times: Sequence[float] = (),
    stations: Sequence[float] = (),
    wheel: str | None = None,
    closeup_size: float = 2.0,
    dpi: float = 150.0,
) -> Path:
    """Write a MarkSet over a photo as PNG, with close-ups at ``times`` or ``stations``."""
    centres, titles = (
        closeup_centres(markset, times, stations, wheel)
        if (len(times) or len(stations))
        else (None, None)
    )
    ov = MarkOverlay(
        image, georef, markset, closeups=centres, closeup_titles=titles, closeup_size=closeup_size
    )
    return ov.save(path, dpi=dpi)


# ---------------------------------------------------------------------------
# Map figures for a report: world coordinates, grid, north arrow, scale bar
# ---------------------------------------------------------------------------

#: colour of the measured (refined) centrelines in map figures
MEASURED_COLOUR = "#00e5ff"
#: print resolution of raster map figures [dpi]
PRINT_DPI = 300


def _photo_corners(georef: Georef, shape) -> np.ndarray:
    """(4, 2) world corners of a photo of ``shape`` (outer pixel edges), in ring order."""
    h, w = shape[:2]
    px = [[-0.5, -0.5], [w - 0.5, -0.5], [w - 0.5, h - 0.5], [-0.5, h - 0.5]]
    return georef.pixel_to_world(px)


def _show_world_image(ax, image: np.ndarray, georef: Georef, clip):
    """imshow in world coordinates through the georeference (any rotation)."""
    from matplotlib.transforms import Affine2D

    h, w = image.shape[:2]
    m = np.array([[georef.A, georef.B, georef.C], [georef.D, georef.E, georef.F], [0, 0, 1.0]])
    art = ax.imshow(
        _display_image(image),
        extent=(-0.5, w - 0.5, h - 0.5, -0.5),
        transform=Affine2D(m) + ax.transData,
        interpolation="antialiased",
        zorder=0,
    )
    art.set_clip_path(clip)
    return art


def _map_axes_style(ax, crs: str | None, scale_span: float, north: bool = True) -> None:
    """Grid with units, a scale bar and (optionally) a north arrow on a world-frame axes."""
    from matplotlib.ticker import ScalarFormatter

    ax.set_aspect("equal")
    for axis in (ax.xaxis, ax.yaxis):
        fmt = ScalarFormatter(useOffset=False)
        fmt.set_scientific(False)
        axis.set_major_formatter(fmt)
    ax.grid(True, color="white", lw=0.4, alpha=0.6)
    ax.tick_params(labelsize="x-small")
    for label in ax.get_xticklabels():
        label.set_rotation(30)
    _scale_bar(ax, nice_length(scale_span), 1.0, alpha=0.6)
    if north:
        # the plan frame's +y is grid north (the CRS's, not true north)
        ax.annotate(
            "N",
            xy=(0.95, 0.95),
            xytext=(0.95, 0.80),
            xycoords="axes fraction",
            ha="center",
            va="center",
            color="white",
            fontsize="medium",
            fontweight="bold",
            arrowprops={"arrowstyle": "-|>", "color": "white", "lw": 1.5},
            bbox={"boxstyle": "round", "fc": "black", "alpha": 0.5, "lw": 0},
        )


def map_figure(
    image: np.ndarray,
    georef: Georef,
    markset: MarkSet | None = None,
    measured: dict | None = None,
    *,
    closeups=(),
    closeup_size: float = 2.0,
    raster=None,
    raster_georef: Georef | None = None,
    crs: str | None = None,
    title: str = "Measured and simulated yaw marks",
    figsize=(11.69, 8.27),
) -> Figure:
    """A map figure fit to print: the photo in world coordinates with both kinds of marks.

    The main panel shows the photo (an overview is fine) in the plan frame,
    clipped to the photo's outline, with a coordinate grid labelled in metres
    (and the CRS), a north arrow (grid north), a scale bar, the measured
    (refined) centrelines beside the simulated striations and borders, a
    wheel label at the start of each measured mark, and a lettered box for
    each close-up. The close-up panels below carry the same letters, their own
    scale bars and, with ``raster``, the photo at full resolution.

    Parameters
    ----------
    image : ndarray
        (H, W) or (H, W, 3) BGR photo or overview.
    georef : Georef
        Its georeference (of the overview, when it is one).
    markset : MarkSet, optional
        The simulated marks.
    measured : dict of str -> MeasureResult, optional
        The measured marks by wheel.
    closeups : (n, 2) array_like
        World centres of the close-ups [m].
    closeup_size : float
        Side of a close-up [m].
    raster : RasterSource, optional
        The full photo, read by windows for the close-ups.
    raster_georef : Georef, optional
        The full photo's georeference (default: ``raster.georef``).
    crs : str, optional
        Shown in the axis labels.
    title : str
    figsize : (float, float)
        Inches (default A4 landscape).

    Returns
    -------
    Figure
        Save with :func:`save_map_figure` (PDF/SVG, or raster at 300 dpi).
    """
    from matplotlib.patches import Polygon, Rectangle

    georef.check_conformal()
    # more pixels than the print resolution only cost time: decimate to it
    k = int(max(image.shape[:2]) // (max(figsize) * PRINT_DPI)) + 1
    if k > 1:
        h, w = image.shape[0] // k, image.shape[1] // k
        image = cv2.resize(image[: h * k, : w * k], (w, h), interpolation=cv2.INTER_AREA)
        georef = georef.decimated(k)
    centres = np.asarray(closeups, float).reshape(-1, 2)
    n = len(centres)
    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    if n:
        gs = fig.add_gridspec(2, n, height_ratios=(2.4, 1.0))
        ax = fig.add_subplot(gs[0, :])
        cax = [fig.add_subplot(gs[1, i]) for i in range(n)]
    else:
        ax, cax = fig.add_subplot(1, 1, 1), []
    corners = _photo_corners(georef, image.shape)
    outline = Polygon(corners, closed=True, transform=ax.transData, fill=False)
    _show_world_image(ax, image, georef, outline)

    def near(xy, box):
        """Points outside ``box`` (x0, y0, x1, y1) as NaN: a close-up draws only its part."""
        if box is None:
            return xy
        out = (xy[:, 0] < box[0]) | (xy[:, 0] > box[2]) | (xy[:, 1] < box[1]) | (xy[:, 1] > box[3])
        xy = xy.copy()
        xy[out] = np.nan
        return xy

    def draw(target, clip, box=None):
        lines = []
        if markset is not None:
            b = near(markset.nan_joined(kind="borders"), box)
            s = near(markset.nan_joined(kind="striations"), box)
            lines.extend(target.plot(b[:, 0], b[:, 1], color=BORDER_COLOUR, lw=0.7))
            # thousands of stripes on the overview: drawn at the print resolution in a
            # PDF/SVG (rasterized), as vectors in the close-ups
            lines.extend(target.plot(s[:, 0], s[:, 1], color=STRIATION_COLOUR, lw=0.5,
                                     rasterized=box is None))  # fmt: skip
        for res in (measured or {}).values():
            curve = res.centerline.curve
            xy = near(curve.world(np.linspace(0.0, curve.length, 400)), box)
            lines.extend(target.plot(xy[:, 0], xy[:, 1], color=MEASURED_COLOUR, lw=1.0, ls="--"))
        for ln in lines:
            ln.set_clip_path(clip)

    draw(ax, outline)
    for wheel, res in (measured or {}).items():
        x, y = res.centerline.curve.world([0.0])[0]
        ax.annotate(
            wheel,
            (x, y),
            xytext=(-6, 6),
            textcoords="offset points",
            ha="right",
            color="white",
            fontsize="small",
            fontweight="bold",
            bbox={"boxstyle": "round", "fc": "black", "alpha": 0.6, "lw": 0},
        )
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    unit = f" ({crs})" if crs and len(crs) < 40 else ""
    ax.set_xlabel(f"x, easting [m]{unit}", fontsize="small")
    ax.set_ylabel(f"y, northing [m]{unit}", fontsize="small")
    ax.set_title(title)
    _map_axes_style(ax, crs, float(np.max(hi - lo)))
    ax.legend(
        handles=[
            Line2D([], [], color=MEASURED_COLOUR, lw=1.5, ls="--", label="measured centreline"),
            Line2D([], [], color=STRIATION_COLOUR, lw=1.5, label="simulated striations"),
            Line2D([], [], color=BORDER_COLOUR, lw=1.5, label="simulated mark borders"),
        ],
        loc="upper left",
        fontsize="x-small",
        framealpha=0.8,
    )
    half = 0.5 * closeup_size
    full_geo = raster_georef or (raster.georef if raster is not None else None)
    for i, (c, a) in enumerate(zip(centres, cax, strict=True)):
        letter = chr(ord("A") + i)
        ax.add_patch(
            Rectangle(c - half, closeup_size, closeup_size, fill=False, ec="white", lw=1.2)
        )
        ax.text(c[0] - half, c[1] + half, f" {letter}", color="white", fontsize="small",
                fontweight="bold", va="bottom")  # fmt: skip
        if raster is not None and full_geo is not None:
            box = c + half * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]])
            win, wgeo = raster.window_around(box, 0.0, full_geo, grey=False)
            clip_c = Polygon(_photo_corners(wgeo, win.shape), closed=True, transform=a.transData)
            _show_world_image(a, win, wgeo, clip_c)
        else:
            clip_c = Polygon(corners, closed=True, transform=a.transData)
            _show_world_image(a, image, georef, clip_c)
        draw(a, clip_c, (c[0] - 2 * half, c[1] - 2 * half, c[0] + 2 * half, c[1] + 2 * half))
        a.set_xlim(c[0] - half, c[0] + half)
        a.set_ylim(c[1] - half, c[1] + half)
        a.set_title(f"{letter}: ({c[0]:.1f}, {c[1]:.1f})", fontsize="small")
        _map_axes_style(a, crs, closeup_size, north=False)
        a.set_xticklabels([])
        a.set_yticklabels([])
    return fig


def save_map_figure(fig: Figure, path, dpi: float = PRINT_DPI) -> Path:
    """Save a map figure: PDF and SVG as vectors (the photo embedded), raster at >= 300 dpi."""
    path = Path(path)
    # no creation date: the same inputs give the same bytes
    meta = {".pdf": {"CreationDate": None}, ".svg": {"Date": None}}.get(path.suffix.lower())
    try:
        fig.savefig(path, dpi=max(float(dpi), PRINT_DPI), metadata=meta)
    except OSError as exc:
        raise ValueError(f"{path}: cannot write the figure ({exc})") from None
    return path
