"""Case files: one TOML file with relative paths, validated with clear messages.

Layout (every path is relative to the case file)::

    [case]                      free-text metadata, all optional
    id = "2021-0042"
    analyst = "A. N. Analyst"
    date = "2021-07-17"
    description = "..."

    [photo]
    image = "orthophoto.jpg"
    world = "orthophoto.jgw"    # or: scale_points = "scale.csv" (col,row,distance_m)

    [[marks]]                   # one table per measured mark
    wheel = "FR"                # FL, FR, RL, RR
    centerline = "centerline_FR.csv"   # clicked x,y world points in travel order
    pixels = false              # true: the centreline is in pixel col,row
    turn = "left"               # optional; inferred from curvature when absent
    tread_pitch = 0.031         # optional T [m]; default: the tire's mean pitch
    tread_pitch_sd = 0.0005     # optional SD of T [m]
    step = 0.1                  # optional station step [m]

    [vehicle]  file = "vehicle.toml"
    [tire]     file = "tire.toml"
    [maneuver] ...              # see yawkit.vehicle.simulate (v0_km_h, steer_deg, ...)
    [road]     mu = 0.95, mu_sd = 0.05 (optional)

    [deposition]                # the mark model, eq. (18)
    p_percent = 95

    [analysis]                  # all optional
    model = "full"              # or "fast"
    csf_chord = 20.0            # chord of the critical-speed circle fit [m]
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from yawkit.io.tomlio import load_toml

WHEELS = ("FL", "FR", "RL", "RR")
_TOP = {
    "case",
    "photo",
    "marks",
    "vehicle",
    "tire",
    "maneuver",
    "road",
    "deposition",
    "analysis",
    "reconstruct",  # validated by yawkit.contracts.reconstruct
    "evidence",
}


@dataclass(frozen=True)
class MarkSpec:
    """One measured mark of a case."""

    wheel: str
    centerline: Path
    pixels: bool = False
    turn: str | None = None
    tread_pitch: float | None = None
    tread_pitch_sd: float = 0.0
    step: float = 0.1

    def tread_pitch_or(self, default: float) -> float:
        """The mark's own T [m], or ``default`` when the case gives none."""
        return self.tread_pitch if self.tread_pitch is not None else default


@dataclass(frozen=True)
class CaseFile:
    """A validated case file, paths resolved."""

    path: Path
    meta: dict[str, str]
    image: Path
    world: Path | None
    scale_points: Path | None
    marks: tuple[MarkSpec, ...]
    mu: float
    mu_sd: float
    p_percent: float
    model: str = "full"
    csf_chord: float = 20.0
    raw: dict = field(default_factory=dict, repr=False)

    def input_files(self) -> dict[str, Path]:
        """Every input file of the case by role, for the reproducibility block."""
        files = {"case": self.path, "photo": self.image}
        if self.world is not None:
            files["world file"] = self.world
        if self.scale_points is not None:
            files["scale points"] = self.scale_points
        for m in self.marks:
            files[f"centreline {m.wheel}"] = m.centerline
        for sec in ("vehicle", "tire"):
            files[sec] = self.path.parent / str(self.raw[sec]["file"])
        return files


def _err(where: str, key: str, problem: str) -> ValueError:
    return ValueError(f"{where}: {key}: {problem}")


def _table(data: dict, key: str, where: str, required: bool = True) -> dict:
    val = data.get(key)
    if val is None:
        if required:
            raise _err(where, f"[{key}]", "missing section")
        return {}
    if not isinstance(val, dict):
        raise _err(where, f"[{key}]", "must be a table")
    return val


def _number(table: dict, key: str, where: str, default=None, lo=None, hi=None) -> float:
    if key not in table:
        if default is None:
            raise _err(where, key, "missing")
        return float(default)
    v = table[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise _err(where, key, f"must be a number, got {v!r}")
    v = float(v)
    if v != v or (lo is not None and v < lo) or (hi is not None and v > hi):
        raise _err(where, key, f"{v:g} is outside [{lo}, {hi}]")
    return v


def _existing(base: Path, value, where: str, key: str) -> Path:
    if not isinstance(value, str) or not value:
        raise _err(where, key, "must be a file path (string)")
    p = Path(value)
    p = p if p.is_absolute() else base / p
    if not p.is_file():
        raise _err(where, key, f"file not found: {p}")
    return p


def load_case_file(path) -> CaseFile:
    """Read and validate a case file.

    Raises
    ------
    ValueError
        Naming the file, the key and the problem (missing section, wrong type,
        value out of range, file not found, unknown section).
    """
    path = Path(path)
    data = load_toml(path)
    where = str(path)
    base = path.parent
    unknown = set(data) - _TOP
    if unknown:
        raise _err(
            where, ", ".join(sorted(unknown)), f"unknown section(s); expected {sorted(_TOP)}"
        )

    meta = {str(k): str(v) for k, v in _table(data, "case", where, required=False).items()}
    photo = _table(data, "photo", where)
    image = _existing(base, photo.get("image"), where, "photo.image")
    if ("world" in photo) == ("scale_points" in photo):
        raise _err(where, "[photo]", "give exactly one of world = ... or scale_points = ...")
    world = _existing(base, photo["world"], where, "photo.world") if "world" in photo else None
    scale = (
        _existing(base, photo["scale_points"], where, "photo.scale_points")
        if "scale_points" in photo
        else None
    )

    marks_raw = data.get("marks", [])
    if not isinstance(marks_raw, list) or not marks_raw:
        raise _err(where, "[[marks]]", "at least one mark table is needed")
    marks = []
    for i, m in enumerate(marks_raw):
        w = f"{where}: marks[{i}]"
        if not isinstance(m, dict):
            raise ValueError(f"{w}: must be a table")
        wheel = m.get("wheel")
        if wheel not in WHEELS:
            raise _err(w, "wheel", f"must be one of {WHEELS}, got {wheel!r}")
        turn = m.get("turn")
        if turn is not None and turn not in ("left", "right"):
            raise _err(w, "turn", f"must be 'left' or 'right', got {turn!r}")
        pixels = m.get("pixels", False)
        if not isinstance(pixels, bool):
            raise _err(w, "pixels", "must be true or false")
        pitch = _number(m, "tread_pitch", w, lo=1e-3, hi=0.5) if "tread_pitch" in m else None
        marks.append(
            MarkSpec(
                wheel=wheel,
                centerline=_existing(base, m.get("centerline"), w, "centerline"),
                pixels=pixels,
                turn=turn,
                tread_pitch=pitch,
                tread_pitch_sd=_number(m, "tread_pitch_sd", w, 0.0, lo=0.0, hi=0.1),
                step=_number(m, "step", w, 0.1, lo=1e-3, hi=5.0),
            )
        )
    if len({m.wheel for m in marks}) != len(marks):
        raise _err(where, "[[marks]]", "each wheel may have one mark only")

    for sec in ("vehicle", "tire"):
        _existing(base, _table(data, sec, where).get("file"), where, f"{sec}.file")
    _table(data, "maneuver", where)
    road = _table(data, "road", where)
    dep = _table(data, "deposition", where, required=False)
    ana = _table(data, "analysis", where, required=False)
    model = ana.get("model", "full")
    if model not in ("full", "fast"):
        raise _err(where, "analysis.model", f"must be 'full' or 'fast', got {model!r}")
    return CaseFile(
        path=path,
        meta=meta,
        image=image,
        world=world,
        scale_points=scale,
        marks=tuple(marks),
        mu=_number(road, "mu", f"{where}: [road]", lo=0.05, hi=2.0),
        mu_sd=_number(road, "mu_sd", f"{where}: [road]", 0.0, lo=0.0, hi=1.0),
        p_percent=_number(dep, "p_percent", f"{where}: [deposition]", 95.0, lo=0.0, hi=100.0),
        model=model,
        csf_chord=_number(ana, "csf_chord", f"{where}: [analysis]", 20.0, lo=1.0, hi=500.0),
        raw=data,
    )
