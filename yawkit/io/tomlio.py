"""TOML in (stdlib tomllib) and out (a small writer for our parameter files).

The writer handles what yawkit's parameter and case files use: nested tables of
strings, booleans, numbers and flat lists of those. Comments are not kept.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path


def load_toml(path) -> dict:
    """Read a TOML file; errors name the file and the TOML problem."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: file not found")
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: invalid TOML ({exc})") from None
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not a TOML text file (not UTF-8: {exc.reason})") from None


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if hasattr(v, "item"):  # numpy scalar
        return _value(v.item())
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def dumps_toml(data: dict, _prefix: str = "") -> str:
    """TOML text for a nested dict (tables after plain keys, as TOML requires)."""
    lines = []
    tables = []
    for key, val in data.items():
        if isinstance(val, dict):
            tables.append((key, val))
        else:
            lines.append(f"{key} = {_value(val)}")
    for key, val in tables:
        name = f"{_prefix}.{key}" if _prefix else key
        lines.append("")
        lines.append(f"[{name}]")
        lines.append(dumps_toml(val, name))
    return "\n".join(ln for ln in lines if ln is not None).strip() + "\n"


def dump_toml(data: dict, path) -> None:
    """Write a nested dict as a TOML file."""
    Path(path).write_text(dumps_toml(data))
