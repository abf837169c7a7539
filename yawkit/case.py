"""The case workflow: a case file in, the analysis steps in order, results cached.

Steps (each a plain function of its inputs, callable alone from a notebook):

1. :func:`measure_marks` - theta(s), S(s) along every clicked mark (``yawkit.measure``);
2. :func:`invert_marks` - alpha, phi, s_x, s_y per station (eqs. 9-12, ``yawkit.slip``);
3. :func:`critical_speeds` - eq. (1) from a circle fitted to each measured mark;
4. :func:`simulate_case` - the vehicle on TMeasy tires (``yawkit.vehicle``);
5. :func:`deposit_case` - the striations of Section 5 (``yawkit.marks``);
6. :meth:`CaseAnalysis.overlay` - the simulated marks over the photo;
7. :func:`compare_marks` - measured against simulated theta, S and path, with RMS.

:class:`CaseAnalysis` wires them together and caches each result under the
settings it depends on, so that moving the tread-pitch or p% slider re-runs
only the deposition and what follows it, and the mu or speed slider re-runs
the simulation too. It holds no algorithm of its own.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from yawkit.io.case_file import CaseFile, load_case_file

Progress = Callable[[str], None]


@dataclass(frozen=True)
class Settings:
    """What the sliders move.

    Attributes
    ----------
    tread_pitch : float or None
        Mean shoulder block pitch T [m]; None keeps the tire file's pitches.
    pitch_pattern : tuple of float or None
        Relative pitch lengths of a non-uniform sequence, repeated round the
        tire (e.g. (0.85, 1.0, 1.15)); None for a uniform pitch.
    p_percent : float
        p% of eq. (18) [%].
    mu : float
        Road friction coefficient [-].
    v0 : float
        Initial speed [m/s].
    """

    tread_pitch: float | None
    pitch_pattern: tuple[float, ...] | None
    p_percent: float
    mu: float
    v0: float


def _quiet(_msg: str) -> None:
    pass


# ---------------------------------------------------------------------------
# The steps
# ---------------------------------------------------------------------------


def load_georef(cf: CaseFile):
    """The photo's georeference: its world file or its two scale points."""
    from yawkit.io.georef import read_scale_points, read_world_file

    return read_world_file(cf.world) if cf.world is not None else read_scale_points(cf.scale_points)


def measure_marks(cf: CaseFile, image=None, progress: Progress = _quiet) -> dict:
    """Step 1: measure every mark of the case (no inversion yet).

    Returns
    -------
    dict of str -> MeasureResult
        Keyed by wheel id.
    """
    from yawkit.imaging.measure import measure
    from yawkit.io.images import read_image

    georef = load_georef(cf)
    img = read_image(cf.image) if image is None else image
    out = {}
    for m in cf.marks:
        progress(f"measuring the {m.wheel} mark ({m.centerline.name})")
        out[m.wheel] = measure(img, georef, m.centerline, turn=m.turn, step=m.step, pixels=m.pixels)
    return out


def imprint_scales(vehicle, tire) -> dict[str, float]:
    """Imprint pitch / T per wheel at the static wheel load (see :mod:`yawkit.slip`).

    r_eff/r0 from eqs. (15), (17), (19), (20) with the tire's r0 and c_R and
    the static load of each wheel; the load transfer of a yaw changes it by
    well under 1 %.
    """
    from yawkit.marks import imprint_scale
    from yawkit.vehicle.params import quasi_static_loads

    loads = quasi_static_loads(vehicle, 0.0, 0.0)
    return {
        w: float(imprint_scale(fz, tire.r0, tire.c_R))
        for w, fz in zip(("FL", "FR", "RL", "RR"), loads, strict=True)
    }


def invert_marks(
    measured: dict, cf: CaseFile, tread_pitch: float, scales: dict[str, float] | None = None
):
    """Step 2: slips per station from the measured theta and S (eqs. 9-12).

    Parameters
    ----------
    measured : dict of str -> MeasureResult
    cf : CaseFile
        A mark's own ``tread_pitch`` and ``tread_pitch_sd`` win over the argument.
    tread_pitch : float
        T [m] for marks that give none.
    scales : dict of str -> float, optional
        Imprint pitch / T per wheel (:func:`imprint_scales`); 1 when omitted.

    Returns
    -------
    dict of str -> DataFrame
        The measurement table with ``alpha_deg, phi_deg, s_x, s_y`` and SDs.
    """
    from yawkit.imaging.measure import slips_table

    out = {}
    for m in cf.marks:
        t = measured[m.wheel].table
        T = m.tread_pitch_or(tread_pitch)
        imprint_scale = 1.0 if scales is None else scales[m.wheel]
        slips = slips_table(
            np.radians(t.theta_deg.to_numpy()),
            t.S_m.to_numpy(),
            np.radians(t.theta_sd_deg.to_numpy()),
            t.S_sd_m.to_numpy(),
            T,
            m.tread_pitch_sd,
            "auto",
            imprint_scale,
        )
        out[m.wheel] = pd.concat([t, slips], axis=1)
    return out


def critical_speeds(measured: dict, cf: CaseFile, mu: float, mu_sd: float) -> pd.DataFrame:
    """Step 3: critical-speed estimate per mark, eq. (1), from a circle fit.

    The circle is fitted to the measured centreline stations over
    ``cf.csf_chord`` metres from the start of the mark (or the whole mark
    when it is shorter).
    """
    from yawkit.critical_speed import speed_from_polyline

    rows = []
    for wheel, res in measured.items():
        xy = res.table[["x_m", "y_m"]].to_numpy(float)
        # the polyline through the stations is a little shorter than the arc
        length = float(np.hypot(*np.diff(xy, axis=0).T).sum())
        chord = min(cf.csf_chord, length)
        try:
            est = speed_from_polyline(xy, mu, mu_sd, chord_length=chord)
            rows.append({"wheel": wheel, "chord_m": chord, **est.to_dict(), "reason": ""})
        except ValueError as exc:
            rows.append(
                {
                    "wheel": wheel,
                    "chord_m": chord,
                    "radius_m": math.nan,
                    "speed_m_s": math.nan,
                    "speed_km_h": math.nan,
                    "reason": str(exc),
                }
            )
    return pd.DataFrame(rows)


def simulate_case(sim_case, settings: Settings, model: str, progress: Progress = _quiet):
    """Step 4: simulate the case's maneuver with the slider's mu and v0."""
    from yawkit.vehicle import simulate

    man = dataclasses.replace(sim_case.maneuver, v0=settings.v0, mu=settings.mu)
    progress(f"simulating ({model} model, v0 = {settings.v0 * 3.6:.1f} km/h, mu = {settings.mu:g})")
    return simulate(sim_case.vehicle, sim_case.tire, man, model, sim_case.dt_out)


def case_tread(tire, settings: Settings):
    """The tread the deposition uses: the tire's, or the slider's pitch."""
    from yawkit.marks.tread import Tread, repeating_pitches

    base = Tread(tire.r0, tire.c_R, tire.width, np.asarray(tire.pitches, float))
    if settings.tread_pitch is None:
        return base
    return base.with_pitches(
        repeating_pitches(base.r0, settings.tread_pitch, settings.pitch_pattern or (1.0,))
    )


def deposit_case(sim, tread, settings: Settings):
    """Step 5: deposit the striated marks of the simulated run (Section 5)."""
    from yawkit.marks import deposit_marks

    return deposit_marks(sim.wheels, tread, p_percent=settings.p_percent)


def compare_marks(inverted: dict, measured: dict, markset) -> tuple[dict, pd.DataFrame]:
    """Step 7: simulated theta, S and path offset at the measured stations, and RMS.

    Returns
    -------
    tables : dict of str -> DataFrame
        Per wheel: the measured station table joined with ``theta_sim_deg,
        S_sim_m, offset_m, n_sim``.
    summary : DataFrame
        One row per wheel: RMS of theta [deg], S [m and relative] and the
        path offset [m], with the station counts.
    """
    from yawkit.marks.compare import rms_summary, simulated_at_stations

    tables, rows = {}, []
    for wheel, table in inverted.items():
        res = measured[wheel]
        stations = table[["x_m", "y_m"]].to_numpy(float)
        sim = simulated_at_stations(markset, wheel, stations, res.turn)
        joined = pd.concat([table, sim.drop(columns="s_m")], axis=1)
        tables[wheel] = joined
        rows.append({"wheel": wheel, **rms_summary(table, sim)})
    return tables, pd.DataFrame(rows)


# ---------------------------------------------------------------------------
# The orchestrator
# ---------------------------------------------------------------------------


class CaseAnalysis:
    """A case with its steps cached under the settings each depends on.

    Parameters
    ----------
    path : str or Path
        The case TOML file.
    progress : callable, optional
        Called with one line of text per step (e.g. ``print`` to stderr).
    """

    def __init__(self, path, progress: Progress | None = None):
        from yawkit.vehicle.simulate import load_case

        self.path = Path(path)
        self.file = load_case_file(self.path)
        self.sim_case = load_case(self.path)
        self.progress = progress or _quiet
        tire = self.sim_case.tire
        self.settings = Settings(
            tread_pitch=None,
            pitch_pattern=None,
            p_percent=self.file.p_percent,
            mu=self.file.mu,
            v0=self.sim_case.maneuver.v0,
        )
        self.default_tread_pitch = float(np.mean(tire.pitches))
        # fixed by the vehicle and tire of the case: computed once
        self.imprint_scales = imprint_scales(self.sim_case.vehicle, tire)
        self._memo: dict[str, tuple[object, object]] = {}

    # -- settings --------------------------------------------------------
    def update(self, **changes) -> Settings:
        """Change settings (tread_pitch, pitch_pattern, p_percent, mu, v0)."""
        self.settings = dataclasses.replace(self.settings, **changes)
        return self.settings

    @property
    def tread_pitch(self) -> float:
        """The mean pitch T in use [m]."""
        return self.settings.tread_pitch or self.default_tread_pitch

    def _cached(self, step: str, key, compute):
        hit = self._memo.get(step)
        if hit is not None and hit[0] == key:
            return hit[1]
        value = compute()
        self._memo[step] = (key, value)
        return value

    # -- steps -----------------------------------------------------------
    def image(self):
        from yawkit.io.images import read_image

        return self._cached("image", (), lambda: read_image(self.file.image, grey=False))

    def georef(self):
        return self._cached("georef", (), lambda: load_georef(self.file))

    def measurements(self) -> dict:
        import cv2

        def run():
            img = self.image()
            grey = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY) if img.ndim == 3 else img
            return measure_marks(self.file, grey, self.progress)

        return self._cached("measure", (), run)

    def slips(self) -> dict:
        T = self.tread_pitch
        return self._cached(
            "invert",
            (T,),
            lambda: invert_marks(self.measurements(), self.file, T, self.imprint_scales),
        )

    def critical_speed(self) -> pd.DataFrame:
        mu = self.settings.mu
        return self._cached(
            "csf",
            (mu,),
            lambda: critical_speeds(self.measurements(), self.file, mu, self.file.mu_sd),
        )

    def simulation(self):
        s = self.settings
        return self._cached(
            "simulate",
            (s.mu, s.v0),
            lambda: simulate_case(self.sim_case, s, self.file.model, self.progress),
        )

    def markset(self):
        s = self.settings
        key = (s.mu, s.v0, s.tread_pitch, s.pitch_pattern, s.p_percent)

        def run():
            self.progress(
                f"depositing marks (p% = {s.p_percent:g}, T = {self.tread_pitch * 1e3:.1f} mm)"
            )
            return deposit_case(self.simulation(), case_tread(self.sim_case.tire, s), s)

        return self._cached("deposit", key, run)

    def comparison(self) -> tuple[dict, pd.DataFrame]:
        s = self.settings
        key = (s.mu, s.v0, s.tread_pitch, s.pitch_pattern, s.p_percent)
        return self._cached(
            "compare", key, lambda: compare_marks(self.slips(), self.measurements(), self.markset())
        )

    def overlay(self, **kwargs):
        """The overlay figure (:class:`yawkit.io.overlay.MarkOverlay`), updated in place."""
        from yawkit.io.overlay import MarkOverlay

        ms = self.markset()
        ov = self._memo.get("overlay", (None, None))[1]
        if ov is None:
            kwargs.setdefault("view", "photo")
            ov = MarkOverlay(self.image(), self.georef(), ms, **kwargs)
            self._memo["overlay"] = (id(ms), ov)
        elif self._memo["overlay"][0] != id(ms):
            ov.set_markset(ms)
            self._memo["overlay"] = (id(ms), ov)
        return ov

    def run_all(self) -> None:
        """Run every step once, in order (progress lines on the way)."""
        self.measurements()
        self.slips()
        self.critical_speed()
        self.simulation()
        self.markset()
        self.comparison()


# ---------------------------------------------------------------------------
# The reconstruction (issue 12): evidence from the measured marks, the map
# function from the caller (serial or dask.distributed, see yawkit.cli)
# ---------------------------------------------------------------------------


def reconstruction_problem(case: CaseAnalysis, spec=None, evidence=None):
    """The reconstruction problem of a case: its measured marks as evidence.

    Parameters
    ----------
    case : CaseAnalysis
    spec, evidence : ReconstructSpec, EvidenceSpec, optional
        Default: the case file's ``[reconstruct]`` and ``[evidence]`` tables.
    """
    from yawkit.contracts.reconstruct import reconstruct_tables
    from yawkit.reconstruct import make_problem, mark_evidence

    if spec is None or evidence is None:
        s, e = reconstruct_tables(case.file.raw, str(case.path))
        spec, evidence = spec or s, evidence or e
    measured = case.measurements()
    marks = []
    for m in case.file.marks:
        res = measured[m.wheel]
        marks.append(
            mark_evidence(
                res.table,
                m.wheel,
                res.turn,
                m.tread_pitch_or(case.default_tread_pitch),
                m.tread_pitch_sd,
                case.imprint_scales[m.wheel],
                spec.station_step_m,
            )
        )
    sc = case.sim_case
    return make_problem(
        sc.vehicle,
        sc.tire,
        marks,
        spec,
        evidence,
        case.file.mu,
        case.file.mu_sd,
        case.file.p_percent,
    )


def reconstruct_case(case: CaseAnalysis, map_fn=None, seed: int = 0, progress=None, **kw):
    """Reconstruct the maneuver of a case (see :func:`yawkit.reconstruct.reconstruct`)."""
    from yawkit.reconstruct import reconstruct, serial_map

    problem = reconstruction_problem(case)
    return reconstruct(problem, map_fn or serial_map, seed, progress or (lambda *a: None), **kw)


class dask_map:
    """A map function over a dask.distributed client (results in input order).

    Parameters
    ----------
    client : distributed.Client
    """

    def __init__(self, client):
        self.client = client

    def __call__(self, fn, items: list) -> list:
        futures = self.client.map(fn, items, pure=False)
        return self.client.gather(futures)


class evaluation_map:
    """Context manager giving the reconstruction's map function.

    ``workers`` <= 1 and no ``scheduler``: the serial map. Otherwise a
    dask.distributed ``LocalCluster`` of ``workers`` single-threaded
    processes, or the cluster at ``scheduler`` (``tcp://HOST:8786``).
    Model evaluations are deterministic and every random draw happens in
    the caller, so the result does not depend on the choice.
    """

    def __init__(self, workers: int = 1, scheduler: str | None = None):
        self.workers = int(workers)
        self.scheduler = scheduler
        self._client = self._cluster = None

    def __enter__(self):
        from yawkit.reconstruct import serial_map

        if self.scheduler is None and self.workers <= 1:
            return serial_map
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise ImportError(
                "--workers/--scheduler need dask.distributed: pip install 'yawkit[reconstruct]'"
            ) from None
        if self.scheduler is not None:
            self._client = Client(self.scheduler)
        else:
            self._cluster = LocalCluster(
                n_workers=self.workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                silence_logs=40,
            )
            self._client = Client(self._cluster)
        return dask_map(self._client)

    def __exit__(self, *exc):
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        return False
