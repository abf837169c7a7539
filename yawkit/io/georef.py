"""Georeference of an orthophoto: world files and two-point scaling.

World file (.jgw/.pgw/.tfw/.wld): six lines A, D, B, E, C, F with
X = A*col + B*row + C and Y = D*col + E*row + F, where (col, row) is a pixel
*centre* and (C, F) is the centre of the upper-left pixel (DESIGN.md).

Angles may only be measured through a conformal (similarity) mapping: square
pixels, no shear, any rotation. Anything else is refused with a clear error.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

# Relative tolerance on M^T M = s^2 I: 1e-6 keeps angles true to ~1e-4 deg.
CONFORMAL_RTOL = 1e-6


@dataclass(frozen=True)
class Georef:
    """Affine pixel-centre -> world mapping of a world file.

    Attributes
    ----------
    A, D, B, E, C, F : float
        World-file terms in file order A, D, B, E, C, F.
    source : str
        Where it came from (a file name or "scale points"), for messages.
    """

    A: float
    D: float
    B: float
    E: float
    C: float
    F: float
    source: str = ""

    @property
    def matrix(self) -> np.ndarray:
        """(2, 2) linear part [[A, B], [D, E]] [m/px]."""
        return np.array([[self.A, self.B], [self.D, self.E]])

    @property
    def origin(self) -> np.ndarray:
        """(2,) world position of the upper-left pixel centre [m]."""
        return np.array([self.C, self.F])

    @property
    def pixel_size(self) -> float:
        """Ground size of one pixel [m]; requires a conformal mapping."""
        self.check_conformal()
        return float(np.sqrt(abs(np.linalg.det(self.matrix))))

    @property
    def mirrored(self) -> bool:
        """True for the usual north-up image, whose rows run south (det < 0)."""
        return bool(np.linalg.det(self.matrix) < 0)

    def check_conformal(self) -> None:
        """Raise ValueError unless pixels are square and unsheared."""
        m = self.matrix
        if not np.all(np.isfinite(m)) or abs(np.linalg.det(m)) == 0:
            raise ValueError(f"{self.source or 'georeference'}: degenerate world file terms")
        g = m.T @ m
        s2 = 0.5 * (g[0, 0] + g[1, 1])
        if abs(g[0, 0] - g[1, 1]) > CONFORMAL_RTOL * s2:
            raise ValueError(
                f"{self.source or 'georeference'}: pixels are not square "
                f"({np.sqrt(g[0, 0]):.6g} m x {np.sqrt(g[1, 1]):.6g} m); angles would be distorted"
            )
        if abs(g[0, 1]) > CONFORMAL_RTOL * s2:
            raise ValueError(
                f"{self.source or 'georeference'}: the world file has shear; "
                "angles would be distorted"
            )

    def pixel_to_world(self, colrow) -> np.ndarray:
        """(N, 2) pixel centres (col, row) -> (N, 2) world (x, y) [m]."""
        p = np.atleast_2d(np.asarray(colrow, float))
        return p @ self.matrix.T + self.origin

    def world_to_pixel(self, xy) -> np.ndarray:
        """(N, 2) world (x, y) [m] -> (N, 2) pixel (col, row), sub-pixel."""
        p = np.atleast_2d(np.asarray(xy, float))
        return np.linalg.solve(self.matrix, (p - self.origin).T).T

    def shifted(self, col0: float, row0: float) -> Georef:
        """The Georef of a window whose first pixel is pixel (col0, row0) of this one."""
        c, f = self.pixel_to_world([col0, row0])[0]
        return Georef(self.A, self.D, self.B, self.E, c, f, source=self.source)

    def decimated(self, k: int) -> Georef:
        """The Georef of an overview in which pixel i covers pixels [k i, k i + k).

        The overview pixel's centre is the mean of the centres it covers,
        (k - 1)/2 pixels in from the corner pixel's centre.
        """
        c, f = self.pixel_to_world([0.5 * (k - 1), 0.5 * (k - 1)])[0]
        return Georef(k * self.A, k * self.D, k * self.B, k * self.E, c, f, source=self.source)


def read_world_file(path) -> Georef:
    """Read a world file, checking it has six finite numbers.

    Raises
    ------
    ValueError
        If the file is missing or malformed; the message names the file.
    """
    from yawkit.io.raster import refuse_image

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: world file not found")
    refuse_image(path, "world file")
    try:
        text = path.read_text(encoding="utf-8", errors="strict")
    except (UnicodeDecodeError, OSError) as exc:
        raise ValueError(f"{path}: unreadable world file ({exc})") from None
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    if len(lines) != 6:
        raise ValueError(f"{path}: a world file has 6 numbers, one per line; found {len(lines)}")
    try:
        vals = [float(ln) for ln in lines]
    except ValueError:
        raise ValueError(f"{path}: world file lines must be numbers: {lines}") from None
    if not all(np.isfinite(vals)):
        raise ValueError(f"{path}: world file has non-finite numbers")
    g = Georef(*vals, source=str(path))
    if np.linalg.det(g.matrix) == 0:
        raise ValueError(f"{path}: world file terms A, B, D, E are degenerate (zero area pixels)")
    return g


def write_world_file(path, georef: Georef) -> None:
    """Write a world file in A, D, B, E, C, F order, full precision."""
    vals = (georef.A, georef.D, georef.B, georef.E, georef.C, georef.F)
    Path(path).write_text("\n".join(repr(float(v)) for v in vals) + "\n")


def georef_from_scale_points(p1, p2, distance: float, source: str = "scale points") -> Georef:
    """Georeference from two image points a known distance apart.

    The frame is x along columns and y against rows (north-up convention),
    with the upper-left pixel centre at (0, 0): X = s*col, Y = -s*row.

    Parameters
    ----------
    p1, p2 : (2,) array_like
        Pixel positions (col, row) of the two points.
    distance : float
        True distance between them [m].
    """
    d_px = float(np.hypot(*(np.asarray(p2, float) - np.asarray(p1, float))))
    if not np.isfinite(distance) or distance <= 0:
        raise ValueError(f"{source}: distance must be positive, got {distance}")
    if not np.isfinite(d_px) or d_px < 1.0:
        raise ValueError(f"{source}: the two points must be at least 1 px apart")
    s = distance / d_px
    return Georef(s, 0.0, 0.0, -s, 0.0, 0.0, source=source)


def read_scale_points(path) -> Georef:
    """Two-point scaling from a small CSV: ``col,row`` rows for the two points
    and a ``distance_m`` column (given on either row).

    Example::

        col,row,distance_m
        120.5,880.0,5.000
        1910.0,902.5,
    """
    from yawkit.io.tables import numeric_columns, read_csv_checked

    path = Path(path)
    df = read_csv_checked(path, "scale-points file")
    cols = {c.strip().lower(): c for c in df.columns}
    if not {"col", "row", "distance_m"} <= set(cols) or len(df) != 2:
        raise ValueError(f"{path}: needs columns col,row,distance_m and exactly two rows")
    num = numeric_columns(df[[cols["col"], cols["row"], cols["distance_m"]]], path)
    pts = num.iloc[:, :2].to_numpy(float)
    dist = num.iloc[:, 2].dropna()
    if not np.all(np.isfinite(pts)) or dist.empty:
        raise ValueError(f"{path}: NaN in the points or no distance_m given")
    return georef_from_scale_points(pts[0], pts[1], float(dist.iloc[0]), source=str(path))
