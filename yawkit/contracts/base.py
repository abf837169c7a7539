"""The strict base of every input schema, and one-line error messages.

Every input file of yawkit (case, vehicle, tire, maneuver, tables) is read
through a pydantic model derived from :class:`StrictModel`: unknown keys are
refused, numbers must be finite numbers (no strings, no booleans, no NaN), and
:func:`schema_error` turns pydantic's report into one line that names the
file, the key, what was wrong with the range and unit that the model declares
and, for a typo, the key that was probably meant.
"""

from __future__ import annotations

import difflib
import re
import types
import typing
from typing import Any

from pydantic import BaseModel, ConfigDict, ValidationError, create_model
from pydantic.fields import FieldInfo


class StrictModel(BaseModel):
    """A frozen pydantic model that refuses unknown keys, NaN and loose types.

    ``strict=True``: a number must be a TOML number (an integer is accepted
    where a float is expected), not a string or a boolean.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=True)


def _loc(loc: tuple) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _unwrap(ann: Any) -> list[Any]:
    """The candidate types of an annotation (Optional/Union members, Annotated stripped)."""
    if typing.get_origin(ann) is typing.Annotated:
        return _unwrap(typing.get_args(ann)[0])
    if typing.get_origin(ann) in (typing.Union, types.UnionType):
        return [c for a in typing.get_args(ann) for c in _unwrap(a)]
    return [ann]


def _submodel(ann: Any) -> type[BaseModel] | None:
    for cand in _unwrap(ann):
        if isinstance(cand, type) and issubclass(cand, BaseModel):
            return cand
    return None


def _item(ann: Any) -> Any:
    """The item annotation of a list/tuple annotation (Annotated kept), or None."""
    for cand in _unwrap(ann):
        if typing.get_origin(cand) in (list, tuple):
            args = typing.get_args(cand)
            return args[0] if args else None
    return None


def _resolve(model: type[BaseModel], loc: tuple) -> tuple[FieldInfo | None, Any]:
    """The field info of the last named key in ``loc``, and the annotation at ``loc``
    (an item's annotation when ``loc`` ends with a list index); None where unknown."""
    ann: Any = model
    info: FieldInfo | None = None
    for part in loc:
        if isinstance(part, int):
            ann = _item(ann)
            if ann is None:
                break
            continue
        sub = _submodel(ann)
        if sub is None or part not in sub.model_fields:
            return info, None
        info = sub.model_fields[part]
        ann = info.annotation
    return info, ann


def _bounds(meta: list) -> dict[str, float]:
    out: dict[str, float] = {}
    for m in meta:
        if isinstance(m, FieldInfo):
            out.update(_bounds(list(m.metadata)))
        for key in ("gt", "ge", "lt", "le"):
            val = getattr(m, key, None)
            if val is not None:
                out[key] = val
    return out


def _ann_bounds(ann: Any) -> dict[str, float]:
    """Bounds declared inside an annotation (Annotated metadata, Optional members)."""
    out: dict[str, float] = {}
    if typing.get_origin(ann) is typing.Annotated:
        args = typing.get_args(ann)
        out.update(_ann_bounds(args[0]))
        out.update(_bounds(list(args[1:])))
    elif typing.get_origin(ann) in (typing.Union, types.UnionType):
        for a in typing.get_args(ann):
            out.update(_ann_bounds(a))
    return out


def _range_text(b: dict[str, float]) -> str:
    lo = f"[{b['ge']:g}" if "ge" in b else (f"({b['gt']:g}" if "gt" in b else "(-inf")
    hi = f"{b['le']:g}]" if "le" in b else (f"{b['lt']:g})" if "lt" in b else "inf)")
    return f"{lo}, {hi}"


def _unit(info: FieldInfo | None) -> str:
    """The unit in brackets at the end of a field's description ('' for [-])."""
    desc = (info.description or "") if info is not None else ""
    found = re.findall(r"\[([^\[\]]+)\]\s*$", desc)
    return "" if not found or found[0] == "-" else f" {found[0]}"


def _got(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


_TYPE_WORDS = {
    "a valid number": "a number",
    "a valid integer": "an integer",
    "a valid string": "a string",
    "a valid boolean": "true or false",
    "a valid list": "a list",
    "a valid tuple": "a list",
    "a finite number": "a finite number",
    "a valid date": "a date",
    "a valid datetime": "a date and time",
}


def _unknown_key(model: type[BaseModel], loc: tuple, value: Any) -> str:
    """An unknown key: the key probably meant, or the table it belongs in, or the keys."""
    name = str(loc[-1]) if loc else "?"
    parent = _submodel(_resolve(model, loc[:-1])[1]) if len(loc) > 1 else model
    known = list(parent.model_fields) if parent is not None else []
    section = len(loc) == 1 and isinstance(value, dict)
    msg = "unknown section" if section else f"unknown key {name!r}"
    hint = difflib.get_close_matches(name, known, n=1, cutoff=0.6)
    if hint:
        meant = f"[{hint[0]}]" if section else repr(hint[0])
        return f"{msg}; did you mean {meant}?"
    home = _home_of(model, name) if len(loc) == 2 else None
    if home:
        return f"{msg}; it belongs in [{home}]"
    return f"{msg}; expected one of {sorted(known)}"


def _out_of_range(info: FieldInfo | None, ann: Any, loc: tuple, err: dict) -> str:
    """A value outside its declared range: the whole range and the unit."""
    if isinstance(loc[-1], int):
        b = _ann_bounds(ann)
    else:
        b = _bounds(list(info.metadata)) | _ann_bounds(info.annotation) if info else {}
    ctx = err.get("ctx") or {}
    b = b or {k: v for k, v in ctx.items() if k in ("gt", "ge", "lt", "le")}
    return f"must lie in {_range_text(b)}{_unit(info)}, got {_got(err.get('input'))}"


def _wrong_length(info: FieldInfo | None, err: dict) -> str:
    """A list with too few or too many values: how many, and what they are."""
    ctx = err.get("ctx") or {}
    meta = list(info.metadata) if info is not None else []
    n_min = next((m.min_length for m in meta if hasattr(m, "min_length")), ctx.get("min_length"))
    n_max = next((m.max_length for m in meta if hasattr(m, "max_length")), ctx.get("max_length"))
    want = f"{n_min}" if n_min == n_max else f"{n_min or 0} to {n_max or 'any'}"
    what = f" ({info.description})" if info is not None and info.description else ""
    return f"needs {want} values{what}, got {ctx.get('actual_length', '?')}"


_RANGE_ERRORS = ("greater_than", "greater_than_equal", "less_than", "less_than_equal")


def _message(err: dict, model: type[BaseModel]) -> str:
    """The problem of one pydantic error, in words, with the declared range and unit."""
    loc = tuple(err.get("loc", ()))
    kind = err.get("type", "")
    info, ann = _resolve(model, loc)
    if kind == "extra_forbidden":
        return _unknown_key(model, loc, err.get("input"))
    if kind == "missing":
        return "missing section" if _submodel(getattr(info, "annotation", None)) else "missing"
    if kind in _RANGE_ERRORS:
        return _out_of_range(info, ann, loc, err)
    if kind in ("too_short", "too_long"):
        return _wrong_length(info, err)
    if kind in ("model_type", "dict_type"):
        return f"must be a table, got {_got(err.get('input'))}"
    msg = str(err.get("msg", "invalid value"))
    if msg.startswith("Value error, "):
        return msg[len("Value error, ") :]
    if msg.startswith("Input should be "):
        what = msg[len("Input should be ") :]
        return f"must be {_TYPE_WORDS.get(what, what)}, got {_got(err.get('input'))}"
    return msg + (f", got {_got(err['input'])}" if "input" in err else "")


def _home_of(model: type[BaseModel], name: str) -> str | None:
    """The top-level section of ``model`` that declares the key ``name``, if one does."""
    for section, field in model.model_fields.items():
        sub = _submodel(field.annotation) or _submodel(_item(field.annotation))
        if sub is not None and name in sub.model_fields:
            return section
    return None


def schema_error(exc: ValidationError, source: str, model: type[BaseModel]) -> ValueError:
    """One ValueError naming the file, the key and the problem of the first error.

    Unknown keys are reported first: a typo of a required key also makes it
    missing, and the typo is the cause.

    Parameters
    ----------
    exc : pydantic.ValidationError
        What pydantic found.
    source : str
        The file (or other input) being read, named first in the message.
    model : type of BaseModel
        The model that was validated, to give the declared ranges and to
        suggest the key that was meant.
    """
    errors = sorted(exc.errors(), key=lambda e: e.get("type") != "extra_forbidden")
    for e in errors:
        e["loc"] = _key_loc(model, tuple(e.get("loc", ())), e.get("type", ""))
    loc = errors[0]["loc"]
    same = [e for e in errors if e["loc"] == loc]
    msg = _message(same[0], model)
    if len(same) > 1 and all(_message(e, model).startswith("must be ") for e in same):
        # the members of a union (e.g. a string or an integer)
        kinds = [_message(e, model)[len("must be ") :].split(", got ")[0] for e in same]
        msg = f"must be {' or '.join(dict.fromkeys(kinds))}, got {_got(same[0].get('input'))}"
    key = _loc(loc) or "(top level)"
    named = re.match(r"^([A-Za-z_][\w.\[\]]*): (.*)$", msg)
    if not loc and named:  # a check across tables names its own key
        key, msg = named.groups()
    if msg == "missing section" or msg.startswith("unknown section"):
        key = f"[{key}]"
    more = len({e["loc"] for e in errors}) - 1
    tail = f" (and {more} more problem{'s' if more > 1 else ''})" if more else ""
    return ValueError(f"{source}: {key}: {msg}{tail}")


def _key_loc(model: type[BaseModel], loc: tuple, kind: str) -> tuple:
    """``loc`` without pydantic's union and validator tags: keys and list indices only."""
    out: list = []
    ann: Any = model
    for i, part in enumerate(loc):
        if isinstance(part, int):
            out.append(part)
            ann = _item(ann)
            continue
        sub = _submodel(ann)
        if sub is not None and part in sub.model_fields:
            out.append(part)
            ann = sub.model_fields[part].annotation
        elif kind == "extra_forbidden" and i == len(loc) - 1:
            out.append(part)
    return tuple(out)


def validate(model: type[BaseModel], data: Any, source: str, context: dict | None = None):
    """``model.model_validate(data)``, with a failure turned into :func:`schema_error`.

    Parameters
    ----------
    model : type of StrictModel
    data : dict
        Plain data (e.g. a parsed TOML file).
    source : str
        The file it came from, for the message.
    context : dict, optional
        Passed to pydantic's validators.

    Raises
    ------
    ValueError
        One line: ``source: key: problem``.
    """
    try:
        return model.model_validate(data, context=context)
    except ValidationError as exc:
        raise schema_error(exc, source, model) from None


def check_value(model: type[BaseModel], key: str, value: Any, name: str) -> Any:
    """One value checked against the type and range that ``model`` declares for ``key``.

    For inputs that do not come from a file, e.g. a CLI flag, so that its range
    is the one of the schema (``check_value(MarkSchema, "step", 1e-6, "--step")``).

    Returns
    -------
    The validated value.

    Raises
    ------
    ValueError
        One line: ``name: problem`` with the declared range and unit.
    """
    info = model.model_fields[key]
    single = create_model(
        f"{model.__name__}_{key}", __base__=StrictModel, **{key: (info.annotation, info)}
    )
    try:
        return getattr(single.model_validate({key: value}), key)
    except ValidationError as exc:
        msg = str(schema_error(exc, name, single))
        raise ValueError(msg.replace(f"{name}: {key}: ", f"{name}: ", 1)) from None
