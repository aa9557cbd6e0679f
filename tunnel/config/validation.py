"""Validation: raw values into checked configurations, and every problem into one line.

`validate` runs a pydantic model in strict mode and turns its first error into a
`ConfigError` carrying the key path (``cycles``, ``alpha_deg[2]``,
``alpha_deg.step``) and a one-line message; the caller adds the file or option
name.  Angle lists (``"start:stop:step"``, comma lists, ``{start, stop, step}``
tables) are expanded here, once for every source.
"""

from __future__ import annotations

import math
import re
import types
import typing
from collections.abc import Iterable, Mapping, Sequence
from typing import Annotated, Any

import numpy as np
from pydantic import BaseModel, ValidationError

#: Most values an angle list may expand to (guards against ``0:40:1e-9``).
MAX_ANGLES = 100_000


# --------------------------------------------------------------------------- errors


class ConfigError(ValueError):
    """A bad configuration value: ``key`` (a key path, e.g. ``alpha_deg[2]``) and a one-line message.

    Attributes
    ----------
    key, message : str
    related : tuple of str
        Other keys whose values made the rule fail (the option to name).
    file : str or None
        The file whose value it is (a rig, maneuver or campaign file); None where the value
        is a default or an override.  Set by `tunnel.api.prepare`.
    override : str or None
        The override (command-line option or keyword argument) responsible, by its
        configuration key; None where no override is.  Set by `tunnel.api.prepare`.
    """

    def __init__(self, key: str, message: str, related: tuple[str, ...] = ()) -> None:
        super().__init__(key, one_line(message))
        self.key = key
        self.message = one_line(message)
        self.related = related
        self.file: str | None = None
        self.override: str | None = None

    def field(self) -> str:
        """The configuration key at the head of the key path (``alpha_deg`` of ``alpha_deg[2]``)."""
        return self.key.split("[")[0].split(".")[0]

    def __str__(self) -> str:
        return f"{self.key}: {self.message}" if self.key else self.message


class SubKeyError(ValueError):
    """Raised inside a validator for a part of a value: ``sub`` is appended to the key path."""

    def __init__(self, sub: str, message: str):
        super().__init__(message)
        self.sub = sub


def one_line(text: str) -> str:
    """Fold a message onto one line."""
    return "; ".join(part.strip() for part in str(text).splitlines() if part.strip())


def number_text(x: float) -> str:
    """A bound for a message: 0 rather than 0.0, otherwise as Python prints it."""
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e15:
        return str(int(x))
    return repr(x)


def describe(value: Any) -> str:
    """Describe an input value for a type error: ``string '4.0'``, ``a table`` ..."""
    if isinstance(value, bool):
        return f"boolean {str(value).lower()}"
    if isinstance(value, (int, float)):
        return f"number {value!r}"
    if isinstance(value, str):
        return f"string {value!r}"
    if isinstance(value, (list, tuple, np.ndarray)):
        return "an array"
    if isinstance(value, dict):
        return "a table"
    return f"{type(value).__name__} {value}"


def key_path(loc: tuple) -> str:
    """``("surfaces", 1, "chords")`` -> ``surfaces[1].chords``."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


_EXPECTED = {
    "float_type": "a number",
    "float_parsing": "a number",
    "int_type": "an integer",
    "int_parsing": "an integer",
    "int_from_float": "an integer",
    "string_type": "a string",
    "bool_type": "true or false",
    "bool_parsing": "true or false",
    "list_type": "an array",
    "tuple_type": "an array",
    "dict_type": "a table",
    "model_type": "a table",
    "model_attributes_type": "a table",
}


def _inner_model(annotation: Any) -> type[BaseModel] | None:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    origin = typing.get_origin(annotation)
    if origin is Annotated:
        return _inner_model(typing.get_args(annotation)[0])
    if origin in (list, dict, tuple, typing.Union, types.UnionType):
        for arg in typing.get_args(annotation):
            found = _inner_model(arg)
            if found is not None:
                return found
    return None


def _model_at(root: type[BaseModel], loc: tuple) -> type[BaseModel] | None:
    """The pydantic model that validates the table at ``loc`` (for unknown keys)."""
    model: type[BaseModel] | None = root
    for part in loc:
        if model is None:
            return None
        if isinstance(part, int):
            continue
        field = model.model_fields.get(part)
        if field is None:
            continue
        model = _inner_model(field.annotation)
    return model


def error_of(err: Mapping[str, Any], root: type[BaseModel]) -> tuple[str, str]:
    """One pydantic error as (key path, one-line message)."""
    kind = err["type"]
    value = err.get("input")
    ctx = err.get("ctx") or {}
    loc = tuple(err["loc"])
    if kind == "missing":
        return key_path(loc), "missing key"
    if kind == "extra_forbidden":
        model = _model_at(root, loc[:-1])
        allowed = f" (allowed: {', '.join(model.model_fields)})" if model is not None else ""
        return key_path(loc), f"unknown key {loc[-1]!r}{allowed}"
    if kind in _EXPECTED:
        return key_path(loc), f"expected {_EXPECTED[kind]} (got {describe(value)})"
    if kind == "literal_error":
        return key_path(loc), f"expected {ctx.get('expected', 'one of the allowed values')} (got {describe(value)})"
    if kind == "finite_number":
        return key_path(loc), f"must be a finite number (got {value!r})"
    bounds = {
        "greater_than": ("gt", ">"),
        "greater_than_equal": ("ge", ">="),
        "less_than": ("lt", "<"),
        "less_than_equal": ("le", "<="),
    }
    if kind in bounds:
        name, op = bounds[kind]
        return key_path(loc), f"must be {op} {number_text(ctx[name])} (got {value!r})"
    if kind == "string_too_short":
        return key_path(loc), "must not be empty"
    if kind in ("too_short", "too_long"):
        lo, hi, n = ctx.get("min_length"), ctx.get("max_length"), ctx.get("actual_length")
        if kind == "too_short" and ctx.get("field_type") == "String":
            return key_path(loc), "must not be empty"
        if kind == "too_short":
            return key_path(loc), f"expected at least {lo} value{'s' if lo != 1 else ''} (got {n})"
        return key_path(loc), f"expected at most {hi} values (got {n})"
    if kind in ("value_error", "assertion_error"):
        error = ctx.get("error")
        path = key_path(loc)
        if isinstance(error, SubKeyError):
            path = key_path(loc + tuple(p for p in _split_sub(error.sub)))
            return path, one_line(str(error))
        if isinstance(error, ConfigError):
            return error.key or path, error.message
        msg = err["msg"]
        for prefix in ("Value error, ", "Assertion failed, "):
            if msg.startswith(prefix):
                msg = msg[len(prefix) :]
        return path, one_line(msg)
    return key_path(loc), one_line(err["msg"])


def furthest(drivers: Iterable[tuple[str, float, float, float]]) -> str:
    """Of (option, value, reference, exponent) drivers, the option whose value is furthest above
    its reference in the direction that grows the term (the first of equals; "" if none is): the
    key a refusal names (`tunnel.config.resources.Estimate.culprit`,
    `tunnel.config.rigs.check_distance`)."""
    best, score = "", -math.inf
    for option, value, reference, exponent in drivers:
        if not (value > 0 and reference > 0):
            continue
        s = exponent * math.log(value / reference)
        if s > score:
            best, score = option, s
    return best


def _split_sub(sub: str) -> list:
    """``"[2]"`` -> [2]; ``"step"`` -> ["step"]."""
    if sub.startswith("[") and sub.endswith("]"):
        return [int(sub[1:-1])]
    return [sub]


#: The forms of pydantic's names for the members of a union in an error's location
#: (``str``, ``constrained-str``, ``list[constrained-str]``, ``function-after[...]``, ...).
_MEMBER_TAG = re.compile(r"(str|int|float|bool|none|[a-z]+(-[a-z]+)+|[a-z-]+\[.*\])")


def _is_union(annotation: Any) -> bool:
    """A union of two or more members besides None (``Names | None``, ``str | list[str]``)."""
    origin = typing.get_origin(annotation)
    if origin is Annotated:
        return _is_union(typing.get_args(annotation)[0])
    if origin in (typing.Union, types.UnionType):
        members = [a for a in typing.get_args(annotation) if a is not type(None)]
        return len(members) > 1 or (len(members) == 1 and _is_union(members[0]))
    return False


def _union_at(err: Mapping[str, Any], root: type[BaseModel]) -> int | None:
    """The position in ``err``'s location of the tag of the union member that failed, or None:
    a part of a member tag's form right after a field whose annotation is a union (a key of the
    file that looks like a tag, a section named ``wing-tip``, is not after one)."""
    loc = tuple(err["loc"])
    for k in range(1, len(loc)):
        part, name = loc[k], loc[k - 1]
        if not (isinstance(part, str) and isinstance(name, str) and _MEMBER_TAG.fullmatch(part)):
            continue
        model = _model_at(root, loc[: k - 1])
        field = model.model_fields.get(name) if model is not None else None
        if field is not None and _is_union(field.annotation):
            return k
    return None


def first_error(errors: Sequence[Mapping[str, Any]], root: type[BaseModel]) -> Mapping[str, Any]:
    """The error to report of a failed validation, at its location without union member tags.

    A value that fits no member of a union (``specimens``: a name or a list of names) gets one
    error per member; reported is the first member of the value's own kind (an empty list: the
    list's "at least 1 value"), or, where the value is of none of their kinds, one line naming
    every kind expected."""
    err = errors[0]
    k = _union_at(err, root)
    if k is None:
        return err
    prefix = tuple(err["loc"])[:k]
    group = [e for e in errors if tuple(e["loc"])[:k] == prefix and _union_at(e, root) == k]
    mismatch = [e for e in group if e["type"] in _EXPECTED and len(e["loc"]) == k + 1]
    own = [e for e in group if e not in mismatch]
    if own:
        err = own[0]
    elif len(mismatch) > 1:
        kinds = list(dict.fromkeys(_EXPECTED[e["type"]] for e in mismatch))
        message = f"expected {' or '.join(kinds)} (got {describe(err.get('input'))})"
        return {**err, "type": "union", "loc": prefix, "msg": message}
    loc = tuple(err["loc"])
    return {**err, "loc": loc[:k] + loc[k + 1 :]}


def validate(model: type[BaseModel], data: dict) -> Any:
    """``model`` validated from ``data``; the first problem raised as a `ConfigError`
    (`first_error`)."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        key, msg = error_of(first_error(exc.errors(), model), model)
        raise ConfigError(key or "(top level)", msg) from None


# --------------------------------------------------------------------------- angle lists


def angle_range(start: float, stop: float, step: float) -> tuple[float, ...]:
    """``start, start + step, ...`` up to and including ``stop`` [deg].

    Robust to round-off: ``stop`` is included when it lies within 1e-9 steps
    of the grid, and values are rounded to 10 decimals so that 0.1 steps give
    0.3, not 0.30000000000000004.
    """
    for v in (start, stop, step):
        if not math.isfinite(v):
            raise ValueError(f"angles must be finite numbers (got {v})")
    if step == 0:
        raise ValueError("step must not be 0")
    count = (stop - start) / step
    if count < -1e-9:
        raise ValueError(
            f"step {number_text(float(step))} does not lead from {number_text(float(start))} "
            f"to {number_text(float(stop))} (use a {'negative' if step > 0 else 'positive'} step)"
        )
    if not count < MAX_ANGLES:
        raise ValueError(f"{count + 1:.0f} angles is too many (at most {MAX_ANGLES})")
    n = int(math.floor(count + 1e-9)) + 1
    values = np.round(start + step * np.arange(n, dtype=float), 10)
    if abs(values[-1] - stop) <= 1e-9 * max(1.0, abs(step)):
        values[-1] = stop
    return tuple(float(v) for v in values + 0.0)  # -0.0 -> 0.0


def _parse_number(item: str, text: str) -> float:
    try:
        value = float(item.strip())
    except ValueError:
        raise ValueError(
            f"not a number: {item.strip()!r} in {text!r} (expected start:stop:step or a comma list)"
        ) from None
    if not math.isfinite(value):
        raise ValueError(f"angles must be finite numbers (got {item.strip()!r})")
    return value


def parse_angles(text: str) -> tuple[float, ...]:
    """``start:stop:step`` (stop included; a negative step runs downward) or a comma list [deg]."""
    if not isinstance(text, str) or not text.strip():
        raise ValueError("empty angle list (expected start:stop:step or a comma list)")
    s = text.strip()
    if ":" in s:
        parts = s.split(":")
        if len(parts) != 3:
            raise ValueError(f"expected start:stop:step (got {text!r})")
        return angle_range(*(_parse_number(p, text) for p in parts))
    return tuple(_parse_number(p, text) for p in s.split(","))


def angle_values(value: Any) -> Any:
    """An angle list from a number, an array, ``{start, stop, step}`` or ``"start:stop:step"``."""
    if isinstance(value, bool):
        raise ValueError(
            f"expected a number, an array, {{start, stop, step}} or 'start:stop:step' (got {describe(value)})"
        )
    if isinstance(value, (int, float)):
        return (value,)
    if isinstance(value, str):
        return parse_angles(value)
    if isinstance(value, np.ndarray):
        return tuple(float(v) for v in np.ravel(value))
    if isinstance(value, (list, tuple)):
        if not value:
            raise ValueError("expected at least 1 value (got 0)")
        for i, v in enumerate(value):
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise SubKeyError(f"[{i}]", f"expected a number (got {describe(v)})")
            if not math.isfinite(v):
                raise SubKeyError(f"[{i}]", f"must be a finite number (got {v!r})")
        return tuple(value)
    if isinstance(value, dict):
        for k in value:
            if k not in ("start", "stop", "step", "notes"):
                raise SubKeyError(k, f"unknown key {k!r} (allowed: start, stop, step)")
        for k in ("start", "stop", "step"):
            if k not in value:
                raise SubKeyError(k, "missing key")
            v = value[k]
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise SubKeyError(k, f"expected a number (got {describe(v)})")
        return angle_range(float(value["start"]), float(value["stop"]), float(value["step"]))
    raise ValueError(f"expected a number, an array, {{start, stop, step}} or 'start:stop:step' (got {describe(value)})")
