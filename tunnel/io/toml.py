"""Specimen and rig files (TOML): reading, validating, translating.

This is the only module that knows the file keys of formats.md.  It parses a
file with `tomllib`, validates it with pydantic v2 models (strict types, no
unknown keys, finite numbers), and translates it into the data model of
`tunnel.specimen` (angles in radians) or, for a rig file, into a plain dict.

Every problem with a file is raised as one `InputError` whose message is a
single line ``<file>: <key path>: <message>``, e.g.::

    specimens/x.toml: surfaces[1].chords[3]: chord must be > 0 (got -4.0)

The file is shown as the caller gave it; key paths use TOML's own nesting,
with ``[i]`` for array elements.  The command line prints that line and exits
with code 2.

Specimen translation rules
--------------------------
``chords`` (one per panel, equal panel spans; left tip -> right tip for a
mirrored surface, root -> tip for a single one) and ``panels`` (with
``spacing``, ``stations``, ``station_chords`` and ``station_sections`` or
``sections``) are mutually exclusive.  For the planform form:

* ``panels`` counts panels per half (mirrored) or in total (single);
* ``spacing = "uniform"`` gives equal panels; ``"cosine"`` (the default)
  gives, for a mirrored surface, the half of a full-span cosine distribution
  (edge fractions ``sin(pi/2 * i/n)``: fine at the tip, coarse at the root),
  and for a single surface a cosine distribution over its own span
  (``(1 - cos(pi i/n)) / 2``: fine at both ends);
* each panel's chord is ``station_chords`` linearly interpolated at the
  panel's mid-span fraction;
* each panel's section is that of the nearest station at or inboard of the
  panel's mid-span fraction.

``dihedral_deg``, ``incidence_deg`` and ``sweep_deg`` default to 0.  A
``notes`` string is allowed at the top level and in ``[reference]``,
``[mass]``, each ``[sections.NAME]`` and each ``[[surfaces]]``.
"""

from __future__ import annotations

import math
import os
import re
import tomllib
import types
import typing
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError

__all__ = ["InputError", "load_specimen", "load_rig", "parse_alpha_list"]

UNITS = ("ft-slug-s", "m-kg-s")
RIG_KINDS = ("static", "pitch-osc", "roll-osc", "free-flight")

#: Most values an angle list may expand to (guards against ``0:40:1e-9``).
MAX_ANGLES = 100_000


# --------------------------------------------------------------------------- errors


class InputError(Exception):
    """A problem with an input file, as one line ``<file>: <key path>: <message>``.

    Parameters
    ----------
    file : str or os.PathLike
        The file as the caller named it (shown verbatim, e.g. a relative path).
    key : str
        Key path inside the file, e.g. ``surfaces[1].chords[3]`` or
        ``reference.area``; for a TOML syntax error the position
        (``line 3, column 8``); empty when the whole file is concerned.
    message : str
        What is wrong; newlines are folded so that the whole is one line.

    Attributes
    ----------
    file, key, message : str
    """

    def __init__(self, file: str | os.PathLike, key: str, message: str) -> None:
        super().__init__(os.fspath(file), key, _one_line(message))
        self.file = os.fspath(file)
        self.key = key
        self.message = _one_line(message)

    def __str__(self) -> str:
        if self.key:
            return f"{self.file}: {self.key}: {self.message}"
        return f"{self.file}: {self.message}"


def _one_line(text: str) -> str:
    return "; ".join(part.strip() for part in str(text).splitlines() if part.strip())


def _num(x: float) -> str:
    """A bound for a message: 0 rather than 0.0, otherwise as Python prints it."""
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e15:
        return str(int(x))
    return repr(x)


def _got(value: Any) -> str:
    """Describe a TOML value for a type error: ``string '4.0'``, ``a table`` ..."""
    if isinstance(value, bool):
        return f"boolean {str(value).lower()}"
    if isinstance(value, (int, float)):
        return f"number {value!r}"
    if isinstance(value, str):
        return f"string {value!r}"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, dict):
        return "a table"
    return f"{type(value).__name__} {value}"


def _key_path(loc: tuple) -> str:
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
    "dict_type": "a table",
    "model_type": "a table",
    "model_attributes_type": "a table",
}


def _model_at(root: type[BaseModel], loc: tuple) -> type[BaseModel] | None:
    """The pydantic model that validates the table at ``loc`` (for unknown keys)."""
    model: type[BaseModel] | None = root
    for part in loc:
        if model is None:
            return None
        if isinstance(part, int):
            continue  # list element: handled when the field was entered
        field = model.model_fields.get(part)
        if field is None:
            # a dict key (e.g. a section name): the value type was entered already
            continue
        model = _inner_model(field.annotation)
    return model


def _inner_model(annotation: Any) -> type[BaseModel] | None:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    origin = typing.get_origin(annotation)
    if origin is Annotated:
        return _inner_model(typing.get_args(annotation)[0])
    if origin in (list, dict, typing.Union, types.UnionType):
        for arg in typing.get_args(annotation):
            found = _inner_model(arg)
            if found is not None:
                return found
    return None


def _error_message(err: dict, root: type[BaseModel]) -> str:
    """One pydantic error as the message part of an `InputError`."""
    kind = err["type"]
    value = err.get("input")
    ctx = err.get("ctx") or {}
    if kind == "missing":
        return "missing key"
    if kind == "extra_forbidden":
        model = _model_at(root, err["loc"][:-1])
        allowed = f" (allowed: {', '.join(model.model_fields)})" if model is not None else ""
        return f"unknown key {err['loc'][-1]!r}{allowed}"
    if kind in _EXPECTED:
        return f"expected {_EXPECTED[kind]} (got {_got(value)})"
    if kind == "literal_error":
        return f"expected {ctx.get('expected', 'one of the allowed values')} (got {_got(value)})"
    if kind == "finite_number":
        return f"must be a finite number (got {value!r})"
    bounds = {"greater_than": ("gt", ">"), "greater_than_equal": ("ge", ">="),
              "less_than": ("lt", "<"), "less_than_equal": ("le", "<=")}
    if kind in bounds:
        name, op = bounds[kind]
        return f"must be {op} {_num(ctx[name])} (got {value!r})"
    if kind in ("too_short", "too_long"):
        lo, hi = ctx.get("min_length"), ctx.get("max_length")
        n = ctx.get("actual_length")
        if kind == "too_short" and ctx.get("field_type") == "String":
            return "must not be empty"
        if kind == "too_short":
            return f"expected at least {lo} value{'s' if lo != 1 else ''} (got {n})"
        return f"expected at most {hi} values (got {n})"
    if kind in ("value_error", "assertion_error"):
        msg = err["msg"]
        for prefix in ("Value error, ", "Assertion failed, "):
            if msg.startswith(prefix):
                msg = msg[len(prefix):]
        return msg
    return err["msg"]


def _validate(model: type[BaseModel], data: dict, file: str) -> Any:
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        raise InputError(file, _key_path(err["loc"]) or "(top level)",
                         _error_message(err, model)) from None


def _read_toml(path: str | os.PathLike) -> tuple[str, str, dict]:
    """Read and parse a TOML file; returns (file as given, text, table)."""
    file = os.fspath(path)
    try:
        data = Path(file).read_bytes()
    except OSError as exc:
        raise InputError(file, "", f"cannot read file: {exc.strerror or exc}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(file, "", f"not UTF-8 text (byte {exc.start})") from None
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = re.match(r"^(.*) \(at line (\d+), column (\d+)\)$", msg)
        if m:
            line_no = int(m.group(2))
            lines = text.splitlines()
            shown = lines[line_no - 1].strip() if 0 < line_no <= len(lines) else ""
            if len(shown) > 60:
                shown = shown[:57] + "..."
            detail = f" in {shown!r}" if shown else ""
            raise InputError(file, f"line {line_no}, column {m.group(3)}",
                             f"invalid TOML: {m.group(1)}{detail}") from None
        m = re.match(r"^(.*) \(at end of document\)$", msg)
        if m:
            raise InputError(file, "end of file", f"invalid TOML: {m.group(1)}") from None
        raise InputError(file, "", f"invalid TOML: {msg}") from None
    return file, text, table


# --------------------------------------------------------------------------- models


class _Model(BaseModel):
    model_config = ConfigDict(strict=True, extra="forbid", allow_inf_nan=False)


def _positive_chord(value: float) -> float:
    if not value > 0:
        raise ValueError(f"chord must be > 0 (got {value!r})")
    return value


def _three(value: list[float]) -> list[float]:
    if len(value) != 3:
        raise ValueError(f"expected 3 values, x y z (got {len(value)})")
    return value


Positive = Annotated[float, Field(gt=0)]
Vector3 = Annotated[list[float], AfterValidator(_three)]
Chord = Annotated[float, AfterValidator(_positive_chord)]
Name = Annotated[str, Field(min_length=1)]


class _Reference(_Model):
    area: Positive
    span: Positive
    chord: Positive
    moment_center: Vector3
    notes: str | None = None


class _Mass(_Model):
    weight: Positive
    Ixx: Positive
    Iyy: Positive
    Izz: Positive
    Ixz: float = 0.0
    notes: str | None = None


class _Section(_Model):
    table: Name
    notes: str | None = None


class _Surface(_Model):
    name: Name
    kind: Literal["mirrored", "single"]
    root_quarter_chord: Vector3
    span: Positive
    dihedral_deg: Annotated[float, Field(ge=-180, le=180)] = 0.0
    incidence_deg: Annotated[float, Field(gt=-90, lt=90)] = 0.0
    sweep_deg: Annotated[float, Field(gt=-90, lt=90)] = 0.0
    chords: Annotated[list[Chord], Field(min_length=1)] | None = None
    panels: Annotated[int, Field(ge=1, le=10_000)] | None = None
    spacing: Literal["cosine", "uniform"] | None = None
    stations: Annotated[list[float], Field(min_length=2)] | None = None
    station_chords: Annotated[list[Chord], Field(min_length=2)] | None = None
    station_sections: Annotated[list[Name], Field(min_length=2)] | None = None
    sections: Any = None  # a name or a list of names: checked in translation
    notes: str | None = None


class _Loads(_Model):
    section_moment: bool = True
    notes: str | None = None


class _SpecimenFile(_Model):
    name: Name
    units: Literal["ft-slug-s", "m-kg-s"]
    reference: _Reference
    mass: _Mass | None = None
    loads: _Loads = _Loads()
    sections: Annotated[dict[str, _Section], Field(min_length=1)]
    surfaces: Annotated[list[_Surface], Field(min_length=1)]
    notes: str | None = None


class _RigBase(_Model):
    kind: str
    units: Literal["ft-slug-s", "m-kg-s"]
    velocity: Positive | None = None
    density: Positive | None = None
    alpha_deg: Any = None  # {start, stop, step}, a list or a number: checked below
    beta_deg: Annotated[float, Field(ge=-90, le=90)] = 0.0
    wake_chords: Positive | None = None
    far_wake: Literal["closure", "truncate"] | None = None
    core_radius: Annotated[float, Field(ge=0)] | Literal["auto"] | None = None   # reference chords
    notes: str | None = None


class _StaticRig(_RigBase):
    direction: Literal["up", "down", "both"] | None = None
    pb2v: float = 0.0
    qc2v: float = 0.0
    rb2v: float = 0.0
    start: Literal["steady", "impulsive"] | None = None
    seed: Literal["symmetric", "asymmetric"] | None = None


class _OscillationRig(_RigBase):
    amplitude_deg: Annotated[float, Field(gt=0, le=90)] | None = None
    frequency_hz: Positive | None = None
    cycles: Annotated[int, Field(ge=2)] | None = None
    steps_per_cycle: Annotated[int, Field(ge=8)] | None = None


class _AlphaRange(_Model):
    start: float
    stop: float
    step: float


# --------------------------------------------------------------------------- angle lists


def _angle_range(start: float, stop: float, step: float) -> np.ndarray:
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
        raise ValueError(f"step {_num(float(step))} does not lead from {_num(float(start))} "
                         f"to {_num(float(stop))} (use a {'negative' if step > 0 else 'positive'} step)")
    n = int(math.floor(count + 1e-9)) + 1
    if n > MAX_ANGLES:
        raise ValueError(f"{n} angles is too many (at most {MAX_ANGLES})")
    values = np.round(start + step * np.arange(n, dtype=float), 10)
    if abs(values[-1] - stop) <= 1e-9 * max(1.0, abs(step)):
        values[-1] = stop
    return values + 0.0  # -0.0 -> 0.0


def _parse_number(item: str, text: str) -> float:
    try:
        value = float(item.strip())
    except ValueError:
        raise ValueError(f"not a number: {item.strip()!r} in {text!r} "
                         "(expected start:stop:step or a comma list)") from None
    if not math.isfinite(value):
        raise ValueError(f"angles must be finite numbers (got {item.strip()!r})")
    return value


def parse_alpha_list(text: str) -> np.ndarray:
    """Parse an angle list as given on the command line.

    Parameters
    ----------
    text : str
        ``start:stop:step`` (stop included, robust to float round-off; a
        negative step gives a downward list, e.g. ``20:0:-2``) or a comma
        list ``0,5,10.5`` (a single number is a list of one).

    Returns
    -------
    ndarray, shape (n,)
        The angles [deg], in the order given.

    Raises
    ------
    ValueError
        On empty or malformed text, a zero step, a step of the wrong sign, a
        non-finite number, or more than `MAX_ANGLES` values.

    Examples
    --------
    >>> parse_alpha_list("0:40:2").size
    21
    >>> parse_alpha_list("10, 0,-5").tolist()
    [10.0, 0.0, -5.0]
    """
    if not isinstance(text, str) or not text.strip():
        raise ValueError("empty angle list (expected start:stop:step or a comma list)")
    s = text.strip()
    if ":" in s:
        parts = s.split(":")
        if len(parts) != 3:
            raise ValueError(f"expected start:stop:step (got {text!r})")
        start, stop, step = (_parse_number(p, text) for p in parts)
        return _angle_range(start, stop, step)
    return np.array([_parse_number(p, text) for p in s.split(",")], dtype=float)


def _alpha_from_file(value: Any, file: str, key: str) -> np.ndarray:
    """``alpha_deg`` of a rig file: a number, an array of numbers or {start, stop, step}."""
    if isinstance(value, bool):
        raise InputError(file, key, f"expected a number, an array or {{start, stop, step}} (got {_got(value)})")
    if isinstance(value, (int, float)):
        values = [float(value)]
    elif isinstance(value, list):
        if not value:
            raise InputError(file, key, "expected at least 1 value (got 0)")
        for i, v in enumerate(value):
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise InputError(file, f"{key}[{i}]", f"expected a number (got {_got(v)})")
        values = [float(v) for v in value]
    elif isinstance(value, dict):
        rng = _validate_sub(_AlphaRange, value, file, key)
        try:
            return _angle_range(rng.start, rng.stop, rng.step)
        except ValueError as exc:
            raise InputError(file, key, str(exc)) from None
    else:
        raise InputError(file, key, f"expected a number, an array or {{start, stop, step}} (got {_got(value)})")
    for i, v in enumerate(values):
        if not math.isfinite(v):
            raise InputError(file, f"{key}[{i}]" if isinstance(value, list) else key,
                             f"must be a finite number (got {v!r})")
    return np.array(values, dtype=float)


def _validate_sub(model: type[BaseModel], data: dict, file: str, prefix: str) -> Any:
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        raise InputError(file, _key_path((prefix, *err["loc"])), _error_message(err, model)) from None


# --------------------------------------------------------------------------- rigs


def load_rig(path: str | os.PathLike) -> dict:
    """Read a rig file (formats.md, "Rig files").

    Parameters
    ----------
    path : str or path-like
        The rig TOML; shown as given in error messages.

    Returns
    -------
    dict
        For ``kind`` "static", "pitch-osc" and "roll-osc": every parameter of
        that kind, with the file's degree values under their ``*_deg`` keys
        and radians under the same key without ``_deg``:

        * all kinds: ``kind``, ``units``, ``velocity``, ``density``,
          ``alpha_deg`` / ``alpha`` (1-D float arrays, the list expanded:
          ``{start, stop, step}`` includes ``stop``; a number gives one
          value), ``beta_deg`` / ``beta`` (default 0), ``wake_chords``,
          ``far_wake``, ``core_radius`` ("auto" or reference chords >= 0),
          ``notes``;
        * "static": ``direction``, ``pb2v``, ``qc2v``, ``rb2v`` (default 0),
          ``start``, ``seed``;
        * "pitch-osc", "roll-osc": ``amplitude_deg`` / ``amplitude``,
          ``frequency_hz``, ``cycles``, ``steps_per_cycle``.

        A key the file does not set is present with the value None (rates
        and beta: 0); the command line or the rig decides then.

        For ``kind = "free-flight"`` (maneuver files, designed elsewhere) only
        ``kind`` and ``units`` are checked, and the parsed TOML table is
        returned untouched.

    Raises
    ------
    InputError
        Unreadable file, bad TOML, unknown ``kind``, unknown key, wrong type
        or out-of-range value (velocity, density, frequency, amplitude and
        wake length > 0, cycles >= 2, steps_per_cycle >= 8, |beta| <= 90).
    """
    file, _text, raw = _read_toml(path)
    if "kind" not in raw:
        raise InputError(file, "kind", "missing key")
    kind = raw["kind"]
    if kind not in RIG_KINDS:
        expected = ", ".join(repr(k) for k in RIG_KINDS[:-1]) + f" or {RIG_KINDS[-1]!r}"
        raise InputError(file, "kind", f"expected {expected} (got {_got(kind)})")
    if kind == "free-flight":
        if "units" not in raw:
            raise InputError(file, "units", "missing key")
        if raw["units"] not in UNITS:
            raise InputError(file, "units", f"expected 'ft-slug-s' or 'm-kg-s' (got {_got(raw['units'])})")
        return raw
    model = _StaticRig if kind == "static" else _OscillationRig
    rig = _validate(model, raw, file)
    out = rig.model_dump()
    if rig.alpha_deg is None:
        out["alpha_deg"] = out["alpha"] = None
    else:
        out["alpha_deg"] = _alpha_from_file(rig.alpha_deg, file, "alpha_deg")
        out["alpha"] = np.radians(out["alpha_deg"])
    out["beta"] = math.radians(rig.beta_deg)
    if model is _OscillationRig:
        out["amplitude"] = None if rig.amplitude_deg is None else math.radians(rig.amplitude_deg)
    return out


# --------------------------------------------------------------------------- specimens


def _panel_edges(n: int, spacing: str, kind: str) -> np.ndarray:
    """Panel-edge fractions root -> tip (see the module notes on spacing)."""
    t = np.arange(n + 1, dtype=float) / n
    if spacing == "uniform":
        edges = t
    elif kind == "mirrored":
        edges = np.sin(0.5 * math.pi * t)
    else:
        edges = 0.5 * (1.0 - np.cos(math.pi * t))
    edges[0], edges[-1] = 0.0, 1.0
    return edges


def _section_names(value: Any, n: int, file: str, key: str) -> list[str]:
    """``sections`` of a surface: one name or a list of ``n`` names."""
    if isinstance(value, str):
        if not value:
            raise InputError(file, key, "must not be empty")
        return [value] * n
    if isinstance(value, list):
        for i, v in enumerate(value):
            if not isinstance(v, str) or not v:
                raise InputError(file, f"{key}[{i}]", f"expected a section name (got {_got(v)})")
        if len(value) != n:
            raise InputError(file, key, f"{n} panels need {n} section names (got {len(value)})")
        return list(value)
    raise InputError(file, key, f"expected a section name or an array of names (got {_got(value)})")


def _check_known(names: list[str], known: dict, file: str, key: str, indexed: bool) -> None:
    for i, name in enumerate(names):
        if name not in known:
            raise InputError(file, f"{key}[{i}]" if indexed else key,
                             f"unknown section {name!r} (known: {', '.join(known)})")


def _surface(s: _Surface, i: int, known: dict, file: str):
    """Translate one validated ``[[surfaces]]`` table into a `Surface`."""
    from tunnel.specimen import Surface

    p = f"surfaces[{i}]"
    planform_keys = ("spacing", "stations", "station_chords", "station_sections")
    if s.chords is not None and s.panels is not None:
        raise InputError(file, p, "give either 'chords' or 'panels' (with 'stations' and "
                                  "'station_chords'), not both")
    if s.chords is None and s.panels is None:
        raise InputError(file, f"{p}.chords", "missing key (give 'chords', one per panel, or "
                                              "'panels' with 'stations' and 'station_chords')")
    if s.chords is not None:
        for k in planform_keys:
            if getattr(s, k) is not None:
                raise InputError(file, f"{p}.{k}", "only with 'panels' (this surface gives 'chords')")
        n = len(s.chords)
        if s.kind == "mirrored" and n % 2:
            raise InputError(file, f"{p}.chords", "a mirrored surface needs an even number of "
                                                  f"chords, left tip to right tip (got {n})")
        n_half = n // 2 if s.kind == "mirrored" else n
        stations = np.linspace(0.0, 1.0, n_half + 1)
        chords = np.array(s.chords, dtype=float)
        if s.sections is None:
            raise InputError(file, f"{p}.sections", "missing key")
        sections = _section_names(s.sections, n, file, f"{p}.sections")
        _check_known(sections, known, file, f"{p}.sections", isinstance(s.sections, list))
        chord_key = f"{p}.chords"
    else:
        for k in ("stations", "station_chords"):
            if getattr(s, k) is None:
                raise InputError(file, f"{p}.{k}", "missing key (required with 'panels')")
        st = np.array(s.stations, dtype=float)
        if st[0] != 0.0 or st[-1] != 1.0 or np.any(np.diff(st) <= 0):
            raise InputError(file, f"{p}.stations", "must increase strictly from 0 to 1 "
                                                    f"(got {list(s.stations)})")
        m = len(st)
        if len(s.station_chords) != m:
            raise InputError(file, f"{p}.station_chords",
                             f"expected {m} chords, one per station (got {len(s.station_chords)})")
        stations = _panel_edges(s.panels, s.spacing or "cosine", s.kind)
        mid = 0.5 * (stations[:-1] + stations[1:])
        half_chords = np.interp(mid, st, np.array(s.station_chords, dtype=float))
        n_total = 2 * s.panels if s.kind == "mirrored" else s.panels
        if s.station_sections is not None and s.sections is not None:
            raise InputError(file, f"{p}.sections",
                             "give either 'sections' or 'station_sections', not both")
        if s.station_sections is not None:
            if len(s.station_sections) != m:
                raise InputError(file, f"{p}.station_sections",
                                 f"expected {m} names, one per station (got {len(s.station_sections)})")
            _check_known(list(s.station_sections), known, file, f"{p}.station_sections", True)
            idx = np.searchsorted(st, mid, side="right") - 1
            half_sections = [s.station_sections[k] for k in idx]
            sections = half_sections[::-1] + half_sections if s.kind == "mirrored" else half_sections
        elif s.sections is not None:
            sections = _section_names(s.sections, n_total, file, f"{p}.sections")
            _check_known(sections, known, file, f"{p}.sections", isinstance(s.sections, list))
        else:
            raise InputError(file, f"{p}.station_sections", "missing key (or give 'sections')")
        chords = np.concatenate([half_chords[::-1], half_chords]) if s.kind == "mirrored" else half_chords
        chord_key = f"{p}.station_chords"
    try:
        return Surface(
            name=s.name, kind=s.kind,
            root_quarter_chord=np.array(s.root_quarter_chord, dtype=float),
            span=float(s.span),
            dihedral=math.radians(s.dihedral_deg),
            incidence=math.radians(s.incidence_deg),
            sweep=math.radians(s.sweep_deg),
            stations=stations, chords=chords, sections=tuple(sections),
        )
    except ValueError as exc:
        key, msg = _split_field_message(str(exc))
        keymap = {"kind": f"{p}.kind", "span": f"{p}.span",
                  "stations": f"{p}.stations" if s.panels is not None else f"{p}.chords",
                  "chords": chord_key,
                  "sections": f"{p}.sections" if s.station_sections is None else f"{p}.station_sections"}
        base = keymap.get(key[0], p) if key else p
        if key and key[1] and base == f"{p}.chords":
            base += key[1]
        raise InputError(file, base, msg) from None


def _split_field_message(text: str) -> tuple[tuple[str, str] | None, str]:
    """Split ``"chords[3]: chord must be > 0"`` into (("chords", "[3]"), message)."""
    m = re.match(r"^([A-Za-z_]\w*)(\[\d+\])?: (.*)$", text)
    if not m:
        return None, text
    return (m.group(1), m.group(2) or ""), m.group(3)


def _load_sections(model: _SpecimenFile, base: Path, file: str) -> dict:
    from tunnel.sections import read_section_csv

    out = {}
    for name, sec in model.sections.items():
        key = f"sections.{name}.table"
        table = base / sec.table
        try:
            out[name] = read_section_csv(table, name)
        except ValueError as exc:
            msg = _one_line(str(exc))
            if sec.table not in msg and Path(sec.table).name not in msg:
                msg = f"{sec.table}: {msg}"
            raise InputError(file, key, msg) from None
        except OSError as exc:
            raise InputError(file, key, f"cannot read {sec.table!r}: {exc.strerror or exc}") from None
    return out


def load_specimen(path: str | os.PathLike):
    """Read a specimen file (formats.md, "Specimen file").

    Parameters
    ----------
    path : str or path-like
        The specimen TOML; shown as given in error messages.  Section tables
        are read relative to its directory with
        `tunnel.sections.read_section_csv`.

    Returns
    -------
    Specimen
        Angles in radians; ``source_text`` is the file text verbatim and
        ``source_path`` the path as given.  Per surface, ``stations`` are the
        panel-edge fractions root -> tip of one half (mirrored) or of the
        span (single); ``chords`` and ``sections`` list every panel, left tip
        -> right tip (mirrored) or root -> tip (single).  See the module
        notes for the planform (``panels``) form.

    Raises
    ------
    InputError
        Any problem, as one line naming the file and the key path:
        unreadable file or bad TOML, missing or unknown key, wrong type,
        out-of-range value, unknown section, ``chords`` together with
        ``panels`` (or neither), counts that do not add up, or a section
        table that `read_section_csv` refuses (key ``sections.NAME.table``).
    """
    from tunnel.specimen import MassProperties, Specimen

    file, text, raw = _read_toml(path)
    model = _validate(_SpecimenFile, raw, file)
    sections = _load_sections(model, Path(file).parent, file)
    surfaces = []
    seen: dict[str, int] = {}
    for i, s in enumerate(model.surfaces):
        if s.name in seen:
            raise InputError(file, f"surfaces[{i}].name",
                             f"duplicate surface name {s.name!r} (also surfaces[{seen[s.name]}])")
        seen[s.name] = i
        surfaces.append(_surface(s, i, sections, file))
    mass = None
    if model.mass is not None:
        m = model.mass
        try:
            mass = MassProperties(weight=m.weight, Ixx=m.Ixx, Iyy=m.Iyy, Izz=m.Izz, Ixz=m.Ixz)
        except ValueError as exc:
            key, msg = _split_field_message(str(exc))
            raise InputError(file, f"mass.{key[0]}" if key else "mass", msg) from None
    ref = model.reference
    try:
        return Specimen(
            name=model.name, units=model.units,
            reference_area=float(ref.area), reference_span=float(ref.span),
            reference_chord=float(ref.chord),
            moment_center=np.array(ref.moment_center, dtype=float),
            surfaces=tuple(surfaces), sections=sections, mass=mass,
            section_moment=model.loads.section_moment, source_text=text, source_path=file,
        )
    except ValueError as exc:
        key, msg = _split_field_message(str(exc))
        keymap = {"units": "units", "reference_area": "reference.area",
                  "reference_span": "reference.span", "reference_chord": "reference.chord"}
        where = keymap.get(key[0], "") if key else ""
        m = re.match(r"^surface '(.*)': (.*)$", str(exc))
        if m and m.group(1) in seen:
            where, msg = f"surfaces[{seen[m.group(1)]}].sections", m.group(2)
        raise InputError(file, where, msg) from None
