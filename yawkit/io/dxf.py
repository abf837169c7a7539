"""DXF export of a MarkSet (ezdxf), for the CAD plan.

One layer per wheel and kind, ``STRIATIONS_FR``, ``BORDER_FR``,
``CENTRELINE_FR`` and so on; every polyline an LWPOLYLINE in metres in the
plan frame {I}. Nothing is subtracted: the coordinates are those of the
survey (UTM offsets included), so the file lands on the surveyed plan and on
the orthophoto in any CAD program. Drawing units are metres ($INSUNITS = 6).

The file is byte-reproducible: the header's dates ($TDCREATE, $TDUCREATE,
$TDUPDATE, $TDUUPDATE) and ezdxf's "written by" stamps come from
:func:`dxf_timestamp` (``SOURCE_DATE_EPOCH``, else the case's date, else a
fixed date), and the GUIDs ($VERSIONGUID, $FINGERPRINTGUID) from that date
and the drawing's layers, never from the clock or a random source.
"""

from __future__ import annotations

import datetime as dt
import os
import uuid
from pathlib import Path

import ezdxf
import numpy as np
from ezdxf.tools.codepage import tocodepage
from ezdxf.tools.juliandate import juliandate

from yawkit.contracts.tables import MarkSet

#: Layer prefix per MarkSet kind.
LAYER_PREFIX = {"striations": "STRIATIONS", "borders": "BORDER", "centreline": "CENTRELINE"}
#: AutoCAD colour index per wheel (others: 7, white/black).
WHEEL_COLOURS = {"FL": 1, "FR": 3, "RL": 5, "RR": 6}


#: Date written when neither SOURCE_DATE_EPOCH nor a case date is given.
FIXED_DATE = dt.datetime(2000, 1, 1)


def dxf_timestamp(date=None) -> dt.datetime:
    """The date written into a DXF header (naive UTC).

    ``SOURCE_DATE_EPOCH`` (seconds since 1970, the reproducible-builds
    convention) wins; then ``date`` (a ``datetime``, a ``date`` or an ISO
    string such as the case's ``date = "2021-07-17"``); then
    :data:`FIXED_DATE`.

    Raises
    ------
    ValueError
        If SOURCE_DATE_EPOCH or ``date`` cannot be read as a date.
    """
    epoch = os.environ.get("SOURCE_DATE_EPOCH", "").strip()
    if epoch:
        try:
            return dt.datetime.fromtimestamp(int(epoch), dt.UTC).replace(tzinfo=None)
        except (ValueError, OverflowError, OSError):
            raise ValueError(
                f"SOURCE_DATE_EPOCH: expected whole seconds since 1970, got {epoch!r}"
            ) from None
    if date is None or date == "":
        return FIXED_DATE
    if isinstance(date, dt.datetime):
        return date.astimezone(dt.UTC).replace(tzinfo=None) if date.tzinfo else date
    if isinstance(date, dt.date):
        return dt.datetime(date.year, date.month, date.day)
    try:
        return dxf_timestamp(dt.datetime.fromisoformat(str(date)))
    except ValueError:
        raise ValueError(f"date: expected an ISO date such as 2021-07-17, got {date!r}") from None


def _freeze_metadata(doc, when: dt.datetime) -> None:
    """Make ``doc`` write ``when`` instead of the clock, and GUIDs derived from it."""
    stamp = f"{ezdxf.__version__} @ {when.isoformat()}+00:00 (yawkit)"
    layers = ",".join(sorted(layer.dxf.name for layer in doc.layers))
    guid = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, f"yawkit:{when.isoformat()}:{layers}")).upper()
    guid += "}"
    jd = juliandate(when)

    def update_metadata():
        meta = doc.ezdxf_metadata()
        meta["CREATED_BY_EZDXF"] = stamp
        meta["WRITTEN_BY_EZDXF"] = stamp
        for var in ("$TDCREATE", "$TDUCREATE", "$TDUPDATE", "$TDUUPDATE"):
            doc.header[var] = jd
        doc.header["$TDINDWG"] = 0.0  # editing time
        doc.header["$VERSIONGUID"] = guid
        doc.header["$FINGERPRINTGUID"] = guid
        doc.header["$HANDSEED"] = str(doc.entitydb.handles)  # next handle
        doc.header["$DWGCODEPAGE"] = tocodepage(doc.encoding)

    doc._update_metadata = update_metadata  # ezdxf calls this on every write


def layer_name(kind: str, wheel: str) -> str:
    """DXF layer of one kind of polyline of one wheel, e.g. ``STRIATIONS_FR``."""
    try:
        return f"{LAYER_PREFIX[kind]}_{wheel}"
    except KeyError:
        raise ValueError(f"kind must be one of {tuple(LAYER_PREFIX)}, got {kind!r}") from None


def write_markset_dxf(
    markset: MarkSet,
    path,
    kinds: tuple[str, ...] = ("striations", "borders", "centreline"),
    date=None,
) -> Path:
    """Write a MarkSet as DXF (R2010), LWPOLYLINEs in metres in {I}.

    Parameters
    ----------
    markset : MarkSet
    path : str or Path
        Output ``.dxf`` file.
    kinds : tuple of str
        Which polylines to write (see :data:`LAYER_PREFIX`).
    date : str, date or datetime, optional
        The case's date, written into the header unless SOURCE_DATE_EPOCH is
        set (see :func:`dxf_timestamp`).

    Returns
    -------
    Path
        The file written.
    """
    path = Path(path)
    doc = ezdxf.new("R2010", units=ezdxf.units.M)
    doc.header["$MEASUREMENT"] = 1  # metric
    msp = doc.modelspace()
    for wheel in markset.wheels:
        for kind in kinds:
            name = layer_name(kind, wheel)
            doc.layers.add(name, color=WHEEL_COLOURS.get(wheel, 7))
            attribs = {"layer": name}
            for line in markset.polylines(wheel, kind):
                msp.add_lwpolyline(line.tolist(), format="xy", dxfattribs=attribs)
    _freeze_metadata(doc, dxf_timestamp(date))
    try:
        doc.saveas(path)
    except OSError as exc:
        raise ValueError(f"{path}: cannot write DXF ({exc})") from None
    return path


def read_dxf_polylines(path) -> dict[str, list[np.ndarray]]:
    """Read the LWPOLYLINEs of a DXF file back, grouped by layer.

    Returns
    -------
    dict
        Layer name -> list of (N, 2) x,y arrays [drawing units], in file order.

    Raises
    ------
    ValueError
        If the file is missing or not a readable DXF; the message names it.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: DXF file not found")
    try:
        doc = ezdxf.readfile(path)
    except (OSError, ezdxf.DXFStructureError) as exc:
        raise ValueError(f"{path}: not a readable DXF ({exc})") from None
    out: dict[str, list[np.ndarray]] = {}
    for e in doc.modelspace().query("LWPOLYLINE"):
        pts = np.array(list(e.get_points("xy")), float).reshape(-1, 2)
        out.setdefault(e.dxf.layer, []).append(pts)
    return out
