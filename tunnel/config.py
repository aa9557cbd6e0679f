"""Run configurations: one frozen, typed object per rig kind, validated by one mechanism.

A configuration holds every parameter of one kind of run, with its default
written once, here:

* `StaticRig` (``kind = "static"``), `RollOscRig` (``"roll-osc"``) and
  `PitchOscRig` (``"pitch-osc"``): the constrained-motion rigs.  The committed
  ``rigs/static.toml``, ``rigs/roll_osc.toml`` and ``rigs/pitch_osc.toml``
  state the same defaults (``tests/test_config.py`` reads both);
* `FlightRig` (``"free-flight"``): a maneuver file, translated into
  `tunnel.maneuver.Maneuver` by `FlightRig.maneuver` (the scenario defaults
  are those of `Maneuver`; a file or option states only what it changes).

Every source of values goes through the same pydantic models: a rig or
maneuver file (`tunnel.io.toml.load_rig`, `tunnel.io.maneuver`), a campaign
run (`tunnel.batch`) and command-line options (`tunnel.cli`), the last two
with `override`, the one function that applies changes to a configuration
and validates the result.  Each rule therefore exists once: finite numbers
only, velocity and density > 0, amplitude in (0, 90] deg, |beta| <= 90 deg,
cycles above the discarded ones, at least 8 steps per cycle, the choice lists,
the unit-system names, altitude inside the atmosphere model.

Rules that need the specimen (the wake row shed per step against the
retained wake, the reduced frequency) are `assess`: it refuses what the model
cannot represent and returns notes for values that are legal but outside
the verified range (docs/validation.md); the runners record those notes in
the result file (``/rig`` attribute ``outside_verified_range``) and the
command line prints them.

A problem is a `ConfigError` carrying the key path (``cycles``,
``alpha_deg[2]``, ``alpha_deg.step``) and a one-line message; the caller
adds the file or option name.
"""

from __future__ import annotations

import math
import types
import typing
from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import (AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, ValidationError,
                      ValidationInfo, field_validator, model_validator)

__all__ = ["ConfigError", "StaticRig", "RollOscRig", "PitchOscRig", "FlightRig", "RIGS", "Rig", "override",
           "validate", "assess", "rig_for", "solver_options", "angle_range", "parse_angles", "describe", "check_altitude",
           "UNITS", "ALTITUDE_RANGE_M", "MAX_ANGLES", "MAX_REDUCED_FREQUENCY", "VERIFIED_REDUCED_FREQUENCY", "VERIFIED_ROW_CHORDS"]

UNITS = ("ft-slug-s", "m-kg-s")

#: Most values an angle list may expand to (guards against ``0:40:1e-9``).
MAX_ANGLES = 100_000

#: Geopotential altitude range of the atmosphere model (`ambiance`, ISA 1976 to 81 km) [m].
ALTITUDE_RANGE_M = (-5000.0, 81020.0)

#: Largest chord-based reduced frequency omega c_ref / 2V verified against Theodorsen's C(k)
#: with a bound (docs/validation.md section 2: k = 0.05, 0.1, 0.2 within 3 %).
VERIFIED_REDUCED_FREQUENCY = 0.2

#: Largest chord-based reduced frequency the model represents: the shed wave, pi / k chords
#: long, must be no shorter than the chord, which the lifting line lumps into one element.
MAX_REDUCED_FREQUENCY = math.pi

#: Largest wake-row spacing V dt / c_ref verified: the Theodorsen check at k = 0.05 with
#: 40 steps per cycle sheds rows pi / (40 k) = 1.57 chords apart (docs/validation.md section 2).
VERIFIED_ROW_CHORDS = math.pi / (40 * 0.05)

#: Longest run, as the distance flown in reference chords: the inertial coordinates of the
#: wing then carry round-off of at most about 1e-10 reference chords, far below any panel
#: width and below the kernel's on-line threshold (`tunnel.induction.ON_LINE_SIN2`).
MAX_FLOWN_CHORDS = 1e6


# --------------------------------------------------------------------------- errors


class ConfigError(ValueError):
    """A bad configuration value: ``key`` (a key path, e.g. ``alpha_deg[2]``) and a one-line message."""

    def __init__(self, key: str, message: str, related: tuple[str, ...] = ()):
        super().__init__(key, one_line(message))
        self.key = key
        self.message = one_line(message)
        self.related = related       # other keys whose values made the rule fail (the option to name)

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
    "float_type": "a number", "float_parsing": "a number", "int_type": "an integer",
    "int_parsing": "an integer", "int_from_float": "an integer", "string_type": "a string",
    "bool_type": "true or false", "bool_parsing": "true or false", "list_type": "an array",
    "tuple_type": "an array", "dict_type": "a table", "model_type": "a table",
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


def error_of(err: dict, root: type[BaseModel]) -> tuple[str, str]:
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
    bounds = {"greater_than": ("gt", ">"), "greater_than_equal": ("ge", ">="),
              "less_than": ("lt", "<"), "less_than_equal": ("le", "<=")}
    if kind in bounds:
        name, op = bounds[kind]
        return key_path(loc), f"must be {op} {number_text(ctx[name])} (got {value!r})"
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
                msg = msg[len(prefix):]
        return path, one_line(msg)
    return key_path(loc), one_line(err["msg"])


def _split_sub(sub: str) -> list:
    """``"[2]"`` -> [2]; ``"step"`` -> ["step"]."""
    if sub.startswith("[") and sub.endswith("]"):
        return [int(sub[1:-1])]
    return [sub]


def validate(model: type[BaseModel], data: dict) -> Any:
    """``model`` validated from ``data``; the first problem raised as a `ConfigError`."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        key, msg = error_of(exc.errors()[0], model)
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
        raise ValueError(f"step {number_text(float(step))} does not lead from {number_text(float(start))} "
                         f"to {number_text(float(stop))} (use a {'negative' if step > 0 else 'positive'} step)")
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
        raise ValueError(f"not a number: {item.strip()!r} in {text!r} "
                         "(expected start:stop:step or a comma list)") from None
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


def _angles(value: Any) -> Any:
    """An angle list from a number, an array, ``{start, stop, step}`` or ``"start:stop:step"``."""
    if isinstance(value, bool):
        raise ValueError(f"expected a number, an array, {{start, stop, step}} or 'start:stop:step' "
                         f"(got {describe(value)})")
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
    raise ValueError(f"expected a number, an array, {{start, stop, step}} or 'start:stop:step' "
                     f"(got {describe(value)})")


# --------------------------------------------------------------------------- value types

Finite = float
Positive = Annotated[float, Field(gt=0)]
Angles = Annotated[tuple[float, ...], BeforeValidator(_angles), Field(min_length=1)]
Amplitude = Annotated[float, Field(gt=0, le=90)]
Sideslip = Annotated[float, Field(ge=-90, le=90)]
AirAngle = Annotated[float, Field(gt=-90, lt=90)]
Units = Literal["ft-slug-s", "m-kg-s"]
FarWake = Literal["closure", "truncate"]
#: `tunnel.options.SolverOptions.stall_model` (None: the solver's default, the paper's model).
StallModel = Literal["paper", "regularised"]
Count = Annotated[int, Field(ge=0)]


def _core_radius(value: Any) -> Any:
    """``core_radius``: "auto" (the model's core: `tunnel.options.SolverOptions` None) or
    reference chords >= 0; None: not set (auto)."""
    if value is None or value == "auto":
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value >= 0):
        raise ValueError(f"expected 'auto' or a number >= 0 [reference chords] (got {describe(value)})")
    return float(value)


CoreRadius = Annotated[Any, BeforeValidator(_core_radius)]


def _dynamic_pressure_ok(velocity: float, density: float) -> None:
    """The dynamic pressure must be a normal positive float: the coefficients divide by it."""
    q = 0.5 * density * velocity * velocity
    if not (math.isfinite(q) and q >= np.finfo(float).tiny):
        raise ConfigError("velocity", f"the dynamic pressure 0.5 rho V^2 = {q:g} is not a usable number "
                                      f"(velocity {velocity!r}, density {density!r})")


class _Config(BaseModel):
    model_config = ConfigDict(strict=True, extra="forbid", allow_inf_nan=False, frozen=True)


def _start_stop_step(start: float, stop: float, step: float):
    return Field(default_factory=lambda: angle_range(start, stop, step))


class _Sting(_Config):
    """What every constrained-motion rig has: the air and the wake.

    ``velocity`` and ``density`` are in ``units``.  Their defaults are written
    in `tunnel.conventions.RIG_DEFAULT_UNITS` (ft-slug-s, as the committed rig
    files); a configuration in another system that does not set them gets
    them converted (`tunnel.conventions.convert`).
    """

    units: Units = "ft-slug-s"
    velocity: Positive = 103.0
    density: Positive = 0.002377
    wake_chords: Positive | None = None
    far_wake: FarWake | None = None
    core_radius: CoreRadius = None
    stall_model: StallModel | None = None
    notes: str | None = None

    @model_validator(mode="before")
    @classmethod
    def _defaults_in_units(cls, data):
        from tunnel.conventions import RIG_DEFAULT_UNITS, convert

        if isinstance(data, dict) and data.get("units", RIG_DEFAULT_UNITS) in UNITS \
                and data.get("units", RIG_DEFAULT_UNITS) != RIG_DEFAULT_UNITS:
            data = dict(data)
            for q in ("velocity", "density"):
                if q not in data:
                    data[q] = convert(cls.model_fields[q].default, q, RIG_DEFAULT_UNITS, data["units"])
        return data

    @model_validator(mode="after")
    def _pressure(self):
        _dynamic_pressure_ok(self.velocity, self.density)
        return self


class StaticRig(_Sting):
    """Static sting sweep: steady solves along alpha, up and/or down, optional steady rates.

    Angles in degrees; ``velocity`` and ``density`` in the specimen's units.
    ``impulsive_chords`` and ``steps_per_chord`` set the impulsive start
    (``start = "impulsive"``): distance travelled [c_ref] and time step
    c_ref / (steps_per_chord V).  ``wake_chords`` / ``far_wake`` None take
    the solver's defaults (`tunnel.options.SolverOptions`).
    """

    kind: Literal["static"] = "static"
    alpha_deg: Angles = _start_stop_step(-4.0, 24.0, 1.0)
    beta_deg: Sideslip = 0.0
    direction: Literal["up", "down", "both"] = "both"
    pb2v: float = 0.0
    qc2v: float = 0.0
    rb2v: float = 0.0
    start: Literal["steady", "impulsive"] = "steady"
    seed: Literal["symmetric", "asymmetric"] = "symmetric"
    impulsive_chords: Positive = 20.0
    steps_per_chord: Annotated[int, Field(ge=1)] = 4


class _OscillationRig(_Sting):
    discard_cycles: Annotated[int, Field(ge=1)] = 1
    cycles: int = 3
    steps_per_cycle: Annotated[int, Field(ge=8)] = 120
    seed_steps: Count = 0
    seed_start: Count = 0

    @field_validator("cycles")
    @classmethod
    def _more_than_discarded(cls, value: int, info: ValidationInfo) -> int:
        discard = info.data.get("discard_cycles", 1)
        if value < discard + 1:
            raise ValueError(f"must be >= {discard + 1}, the first {discard} discarded (got {value})")
        return value


class RollOscRig(_OscillationRig):
    """Forced roll oscillation about body x: phi = A sin(2 pi f t) at each mean alpha."""

    kind: Literal["roll-osc"] = "roll-osc"
    alpha_deg: Angles = _start_stop_step(0.0, 40.0, 2.0)
    amplitude_deg: Amplitude = 15.0
    frequency_hz: Positive = 0.3


class PitchOscRig(_OscillationRig):
    """Forced pitch oscillation about the moment centre: theta = alpha0 + A sin(2 pi f t)."""

    kind: Literal["pitch-osc"] = "pitch-osc"
    alpha_deg: Angles = _start_stop_step(0.0, 20.0, 2.0)
    amplitude_deg: Amplitude = 5.0
    frequency_hz: Positive = 1.0


def check_altitude(altitude: float, units: str) -> None:
    """Refuse an altitude outside the atmosphere model (`ALTITUDE_RANGE_M`), in the given units."""
    from tunnel.conventions import METRES_PER_LENGTH

    lo, hi = (v / METRES_PER_LENGTH[units] for v in ALTITUDE_RANGE_M)
    if not (math.isfinite(altitude) and lo <= altitude <= hi):
        raise ValueError(f"must be within the atmosphere model's {lo:.6g} .. {hi:.6g} "
                         f"{'ft' if units == 'ft-slug-s' else 'm'} (got {altitude!r})")


class _ScheduleStep(_Config):
    tail_incidence_deg: float
    time: Annotated[float, Field(ge=0)] | None = None
    event: Literal["stall"] | None = None

    @model_validator(mode="after")
    def _one(self):
        if (self.time is None) == (self.event is None):
            raise ValueError("give exactly one of 'time' and 'event'")
        return self


def _three_rates(value):
    if isinstance(value, (list, tuple)):
        if len(value) != 3:
            raise ValueError(f"expected [p, q, r] (got {len(value)} values)")
        return tuple(value)
    return value


class FlightRig(_Config):
    """A free-flight maneuver file (keys: `tunnel.io.maneuver`).  None: the scenario default
    of `tunnel.maneuver.Maneuver` (or, for wake_chords / far_wake, the solver's)."""

    kind: Literal["free-flight"] = "free-flight"
    units: Units = "ft-slug-s"
    notes: str | None = None
    velocity: Positive | None = None
    altitude: float | None = None
    density: Positive | None = None
    alpha_deg: AirAngle | None = None
    beta_deg: AirAngle | None = None
    gamma_deg: float | None = None
    phi_deg: float | None = None
    psi_deg: float | None = None
    rates_deg_s: Annotated[tuple[float, float, float], BeforeValidator(_three_rates)] | None = None
    trim: Literal["level", "glide"] | None = None
    tail_incidence_deg: Annotated[float, Field(gt=-90, lt=90)] | None = None
    tail_schedule: tuple[_ScheduleStep, ...] | None = Field(default=None)
    thrust: Literal["none", "constant", "trim"] | None = None
    thrust_force: float | None = None
    seed_steps: Count | None = None
    duration: Positive | None = None
    dt: Positive | None = None
    integrator: Literal["extrapolated", "frozen"] | None = None
    wake_chords: Positive | None = None
    far_wake: FarWake | None = None
    core_radius: CoreRadius = None
    stall_model: StallModel | None = None

    @field_validator("tail_schedule", mode="before")
    @classmethod
    def _schedule_tuple(cls, value):
        return tuple(value) if isinstance(value, list) else value

    @field_validator("altitude")
    @classmethod
    def _altitude(cls, value, info: ValidationInfo):
        if value is not None:
            check_altitude(value, info.data.get("units", "ft-slug-s"))
        return value

    @model_validator(mode="after")
    def _thrust(self):
        if self.thrust == "constant" and self.thrust_force is None:
            raise ConfigError("thrust_force", "required with thrust = 'constant'")
        if self.thrust_force is not None and self.thrust != "constant":
            raise ConfigError("thrust_force", "only used with thrust = 'constant'")
        return self

    def maneuver(self, name: str = ""):
        """The `tunnel.maneuver.Maneuver` of this file (unset keys: its defaults)."""
        from tunnel.maneuver import ControlStep, Maneuver

        kw = {k: getattr(self, k) for k in ("velocity", "altitude", "density", "alpha_deg", "beta_deg",
                                            "gamma_deg", "phi_deg", "psi_deg", "rates_deg_s", "trim",
                                            "tail_incidence_deg", "thrust", "thrust_force", "seed_steps",
                                            "duration", "dt", "integrator")
              if getattr(self, k) is not None}
        kw["schedule"] = tuple(ControlStep(s.tail_incidence_deg, time=s.time) if s.time is not None
                               else ControlStep(s.tail_incidence_deg, event=s.event)
                               for s in (self.tail_schedule or ()))
        return Maneuver(name=name, **kw)


Rig = Union[StaticRig, RollOscRig, PitchOscRig, FlightRig]

#: The configuration class of each rig kind.
RIGS: dict[str, type[BaseModel]] = {"static": StaticRig, "roll-osc": RollOscRig, "pitch-osc": PitchOscRig,
                                    "free-flight": FlightRig}


def rig_for(kind: str, values: dict | None = None):
    """The configuration of ``kind`` from ``values`` (missing keys: the defaults)."""
    if kind not in RIGS:
        expected = ", ".join(repr(k) for k in RIGS)
        raise ConfigError("kind", f"expected one of {expected} (got {describe(kind)})")
    return validate(RIGS[kind], {"kind": kind, **(values or {})})


def override(config, changes: dict):
    """``config`` with ``changes`` applied (None values are ignored), validated again.

    The one way a command line or a campaign run changes a configuration.
    Raises `ConfigError` with the key path of the first bad value.
    """
    changes = {k: v for k, v in changes.items() if v is not None}
    if not changes:
        return config
    data = {k: getattr(config, k) for k in type(config).model_fields if k in config.model_fields_set}
    data.update(changes)
    data["kind"] = config.kind
    return validate(type(config), _plain(data))


def _plain(data: dict) -> dict:
    """Nested models back to plain tables (for re-validation in strict mode)."""
    out = {}
    for k, v in data.items():
        if isinstance(v, tuple) and v and isinstance(v[0], BaseModel):
            out[k] = [m.model_dump(exclude_none=True) for m in v]
        else:
            out[k] = v
    return out


def solver_options(config, **extra):
    """`tunnel.options.SolverOptions` of a configuration: its ``wake_chords``, ``far_wake``,
    ``core_radius`` and ``stall_model`` where set (None, and a core of "auto": the solver's defaults)."""
    from tunnel.options import SolverOptions

    values = {k: getattr(config, k) for k in ("wake_chords", "far_wake", "core_radius", "stall_model")
              if getattr(config, k) not in (None, "auto")}
    return SolverOptions(**values, **extra)


# --------------------------------------------------------------------------- run-level checks


def assess(config, specimen, wake_chords: float, *, distance: bool = True) -> list[str]:
    """Check a configuration against the specimen it drives.

    Refuses (`ConfigError`) a time step whose shed wake row is not a finite
    length, a run that flies more than `MAX_FLOWN_CHORDS`, and a reduced frequency above `MAX_REDUCED_FREQUENCY` (a shed wave
    shorter than the chord).  A row longer than the retained wake is legal: the
    wake keeps one row and the far-wake closure (quasi-steady forced roll at
    12.5 chords per step is within 0.01 % of the steady-rate Clp,
    docs/validation.md section 2b).  Returns notes (one line
    each) for legal values outside the verified range: the chord-based
    reduced frequency above `VERIFIED_REDUCED_FREQUENCY`, the wake-row
    spacing V dt / c_ref above `VERIFIED_ROW_CHORDS`.  ``distance=False`` leaves out
    the distance rule (the command line applies it after the resource estimate, which
    names --cycles or --duration where those make a run too long).
    """
    c = specimen.reference_chord
    notes: list[str] = []
    if isinstance(config, (RollOscRig, PitchOscRig)):
        V, f = config.velocity, config.frequency_hz
        dt = 1.0 / (f * config.steps_per_cycle)
        duration = config.cycles / f
        step_key = "steps_per_cycle"
        k_c = 2 * math.pi * f * c / (2 * V)
        if not k_c <= MAX_REDUCED_FREQUENCY:
            raise ConfigError("frequency_hz", f"reduced frequency omega c/2V = {k_c:.3g}: the shed wave, "
                                              f"pi/k = {math.pi / k_c:.3g} chords long, is shorter than the chord, "
                                              "which one chordwise element cannot represent (at most pi)",
                              related=("velocity",))
        if k_c > VERIFIED_REDUCED_FREQUENCY:
            notes.append(f"frequency_hz: reduced frequency omega c/2V = {k_c:.3g} is above the verified "
                         f"{VERIFIED_REDUCED_FREQUENCY:g}")
    elif isinstance(config, StaticRig):
        if config.start != "impulsive":
            return notes
        V, dt, step_key = config.velocity, c / (config.steps_per_chord * config.velocity), "steps_per_chord"
        duration = config.impulsive_chords * c / V
    elif isinstance(config, FlightRig):
        from tunnel.maneuver import Maneuver

        V = config.velocity if config.velocity is not None else Maneuver.velocity
        dt = config.dt if config.dt is not None else Maneuver.dt
        duration = config.duration if config.duration is not None else Maneuver.duration
        step_key = "dt"
    else:
        return notes
    row = V * dt / c
    if not math.isfinite(row):
        raise ConfigError(step_key, f"one time step sheds a wake row of {row:.3g} chords (velocity {V:g})")
    flown = V * duration / c
    if distance and not flown <= MAX_FLOWN_CHORDS:
        raise ConfigError("velocity", f"the run flies {flown:.3g} reference chords (velocity {V:g}); beyond "
                                      f"{MAX_FLOWN_CHORDS:.0e} the round-off of the wing's coordinates reaches "
                                      "its panel widths", related=("cycles", "frequency_hz", "duration"))
    if row > VERIFIED_ROW_CHORDS:
        notes.append(f"{step_key}: wake rows {row:.3g} chords apart, above the verified {VERIFIED_ROW_CHORDS:.3g}")
    return notes


# --------------------------------------------------------------------------- campaigns

Name = Annotated[str, Field(min_length=1)]
Names = Union[Name, Annotated[list[Name], Field(min_length=1)]]

#: Rig parameters a campaign run may give as a list: one task per combination.
GRID = ("frequency_hz", "amplitude_deg", "velocity")


def _label(value: str) -> str:
    if any(c in value for c in "/\\ "):
        raise ValueError(f"must not contain '/', '\\' or spaces (got {value!r})")
    return value


class CampaignRun(BaseModel):
    """One ``[[runs]]`` table of a campaign file.  Keys other than these are rig parameters
    (overrides of the rig file or of the kind's defaults, applied by `override`)."""

    model_config = ConfigDict(strict=True, extra="allow", allow_inf_nan=False, frozen=True)

    label: Annotated[Name, AfterValidator(_label)] | None = None
    rig: Name | None = None
    kind: Literal["static", "roll-osc", "pitch-osc"] | None = None
    specimens: Names | None = None
    strict: bool | None = None
    png: bool | None = None
    notes: str | None = None

    @model_validator(mode="after")
    def _rig_or_kind(self):
        if self.rig is None and self.kind is None:
            raise ValueError("needs 'rig' (a rig file) or 'kind'")
        return self


class CampaignCompare(_Config):
    """One ``[[compare]]`` table: tunnel data against runs (specimen stem and run label, or "*")."""

    data: Name
    specimen: Name = "*"
    run: Name = "*"
    notes: str | None = None


class CampaignFile(_Config):
    """A campaign file (``rigs/campaigns/README.md``): paths resolve against ``root``."""

    name: Name | None = None
    root: Name = "."
    out: Name | None = None
    specimens: Names | None = None
    png: bool = True
    strict: bool = False
    runs: Annotated[tuple[CampaignRun, ...], BeforeValidator(lambda v: tuple(v) if isinstance(v, list) else v),
                    Field(min_length=1)]
    compare: Annotated[tuple[CampaignCompare, ...], BeforeValidator(
        lambda v: tuple(v) if isinstance(v, list) else v)] = ()
    notes: str | None = None


def grid_points(config, values: dict) -> list[dict]:
    """Expand a campaign run's parameters into its grid points and validate each against ``config``.

    ``values`` maps rig keys to values; a `GRID` key may hold a list.  Returns
    one dict of changes per point (grid keys in `GRID` order, the last
    varying fastest).  Raises `ConfigError` with the key path of the first bad
    value (``frequency_hz[1]`` for a list element).
    """
    from itertools import product

    allowed = set(type(config).model_fields) - {"kind", "notes"}
    for k in values:
        if k not in allowed:
            raise ConfigError(k, f"not a parameter of a {config.kind} run (allowed: {', '.join(sorted(allowed))})")
    axes = []
    for k in GRID:
        v = values.get(k)
        if isinstance(v, list):
            if not v:
                raise ConfigError(k, "expected at least 1 value (got 0)")
            axes.append([(k, i, x) for i, x in enumerate(v)])
    scalars = {k: v for k, v in values.items() if not (k in GRID and isinstance(v, list))}
    try:
        override(config, scalars)
    except ConfigError as exc:
        raise exc from None
    points = []
    for combo in product(*axes):
        changes = dict(scalars)
        changes.update({k: x for k, _, x in combo})
        try:
            override(config, changes)
        except ConfigError as exc:
            field = exc.key.split("[")[0].split(".")[0]
            where = {k: i for k, i, _ in combo}
            if field in where:
                raise ConfigError(f"{exc.key}[{where[field]}]", exc.message) from None
            raise
        points.append(changes)
    return points
