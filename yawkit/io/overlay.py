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
        length = nice_length(span_m)
        bar = AnchoredSizeBar(
            ax.transData,
            length / self.pixel_size,
            _length_label(length),
            loc="lower left",
            pad=0.4,
            color="white",
            frameon=True,
            size_vertical=0,
            fontproperties={"size": "small"},
        )
        bar.patch.set_facecolor("black")
        bar.patch.set_alpha(0.5)
        ax.add_artist(bar)
        self._scalebars[index] = bar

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
