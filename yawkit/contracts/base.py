"""The strict base of every input schema, and one-line error messages.

Every input file of yawkit (case, vehicle, tire, maneuver, tables) is read
through a pydantic model derived from :class:`StrictModel`: unknown keys are
refused, and :func:`schema_error` turns pydantic's report into one line that
names the file, the key, what was wrong and, for a typo, the key that was
probably meant.
"""

from __future__ import annotations

import difflib

from pydantic import BaseModel, ConfigDict, ValidationError


class StrictModel(BaseModel):
    """A frozen pydantic model that refuses unknown keys and NaN."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


def _loc(loc: tuple) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _known_keys(model: type[BaseModel], loc: tuple) -> list[str]:
    """The field names of the (sub)model that holds the key at ``loc``."""
    current = model
    for part in loc[:-1]:
        if isinstance(part, int):
            continue
        field = getattr(current, "model_fields", {}).get(part)
        if field is None:
            return []
        ann = field.annotation
        for cand in (ann, *getattr(ann, "__args__", ())):
            for sub in (cand, *getattr(cand, "__args__", ())):
                if isinstance(sub, type) and issubclass(sub, BaseModel):
                    current = sub
                    break
    return list(getattr(current, "model_fields", {}))


def schema_error(exc: ValidationError, source: str, model: type[BaseModel]) -> ValueError:
    """One ValueError naming the file, the key and the problem of the first error.

    Parameters
    ----------
    exc : pydantic.ValidationError
        What pydantic found.
    source : str
        The file (or other input) being read, named first in the message.
    model : type of BaseModel
        The model that was validated, to suggest the key that was meant.
    """
    err = exc.errors()[0]
    loc = tuple(err.get("loc", ()))
    key = _loc(loc) or "(top level)"
    if err.get("type") == "extra_forbidden" and loc:
        known = _known_keys(model, loc)
        hint = difflib.get_close_matches(str(loc[-1]), known, n=1, cutoff=0.6)
        msg = f"unknown key {str(loc[-1])!r}"
        msg += f"; did you mean {hint[0]!r}?" if hint else f"; expected one of {sorted(known)}"
    else:
        msg = err.get("msg", "invalid value")
        if "input" in err and err.get("type") != "missing":
            msg += f" (got {err['input']!r})"
    more = len(exc.errors()) - 1
    tail = f" (and {more} more problem{'s' if more > 1 else ''})" if more else ""
    return ValueError(f"{source}: {key}: {msg}{tail}")
