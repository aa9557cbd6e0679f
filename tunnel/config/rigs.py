"""Run configurations: one frozen, typed object per rig kind, validated by one mechanism.

A configuration holds every parameter of one kind of run, with its default
written once, here:

* `StaticRig` (``kind = "static"``), `RollOscRig` (``"roll-osc"``) and
  `PitchOscRig` (``"pitch-osc"``): the constrained-motion rigs.  The committed
  ``rigs/static.toml``, ``rigs/roll_osc.toml`` and ``rigs/pitch_osc.toml``
  state the same defaults (``tests/config/test_config.py`` reads both);
* `RotaryRig` (``"rotary"``): the rotary balance, coning about the velocity vector;
  ``rigs/rotary.toml`` states its defaults;
* `FlightRig` (``"free-flight"``): a maneuver file, translated into
  `tunnel.config.maneuver.Maneuver` by `FlightRig.maneuver` (the scenario defaults
  are those of `Maneuver`; a file or option states only what it changes).

Every source of values goes through the same pydantic models: a rig or
maneuver file (`tunnel.io.toml.load_rig`, `tunnel.io.maneuver`), a campaign
run (`tunnel.campaign.plan`) and command-line options (`tunnel.cli.main`), the last two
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
from typing import TYPE_CHECKING, Annotated, Any, Literal

import numpy as np
from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationInfo,
    field_validator,
    model_validator,
)

# the validation mechanism every configuration goes through
from tunnel.config.validation import (
    MAX_ANGLES,
    ConfigError,
    SubKeyError,
    angle_range,
    angle_values,
    describe,
    furthest,
    parse_angles,
    validate,
)

if TYPE_CHECKING:  # pragma: no cover
    from tunnel.aero.options import SolverOptions
    from tunnel.config.maneuver import Maneuver
    from tunnel.specimen import Specimen

__all__ = [
    "ConfigError",
    "OutsideAtmosphere",
    "StaticRig",
    "RollOscRig",
    "PitchOscRig",
    "RotaryRig",
    "FlightRig",
    "RIGS",
    "Rig",
    "override",
    "validate",
    "assess",
    "check_distance",
    "BRANCH_SEED_CELLS",
    "MAX_RATE",
    "BRANCH_MARCH_CHORDS",
    "BRANCH_STEPS_PER_CHORD",
    "branch_march_steps",
    "rig_for",
    "solver_options",
    "angle_range",
    "parse_angles",
    "describe",
    "check_altitude",
    "check_controls",
    "UNITS",
    "ALTITUDE_RANGE_M",
    "MAX_ANGLES",
    "MAX_REDUCED_FREQUENCY",
    "VERIFIED_REDUCED_FREQUENCY",
    "VERIFIED_ROW_CHORDS",
]

UNITS = ("ft-slug-s", "m-kg-s")

#: Geopotential altitude range of the atmosphere model (`ambiance`, ISA 1976 to 81 km) [m].
ALTITUDE_RANGE_M = (-5000.0, 81020.0)


class OutsideAtmosphere(ValueError):
    """An altitude outside the standard atmosphere's range (`ALTITUDE_RANGE_M`;
    `tunnel.flight.atmosphere.density_at` raises it).  Defined here, beside the range, so that
    the command line catches it without importing the flight package on every run."""


#: Largest chord-based reduced frequency omega c_ref / 2V verified against Theodorsen's C(k)
#: with a bound (docs/validation.md section 2: k = 0.05, 0.1, 0.2 within 3 %).
VERIFIED_REDUCED_FREQUENCY = 0.2

#: Largest chord-based reduced frequency the model represents: the shed wave, pi / k chords
#: long, must be no shorter than the chord, which the lifting line lumps into one element.
MAX_REDUCED_FREQUENCY = math.pi

#: Largest wake-row spacing V dt / c_ref verified: the Theodorsen check at k = 0.05 with
#: 40 steps per cycle sheds rows pi / (40 k) = 1.57 chords apart (docs/validation.md section 2).
VERIFIED_ROW_CHORDS = math.pi / (40 * 0.05)

#: The branch map's search (`tunnel.rigs.branches.map_branches`): the stations across each
#: surface where a seed guess stalls a patch of panels, and the reference chords each branch is
#: marched for its stability test (steps of c / 4V).  Defined here, below the rigs, because
#: the resource estimate counts them too (`tunnel.config.resources.branch_map_estimate`).
BRANCH_SEED_CELLS = 5
BRANCH_MARCH_CHORDS = 10.0
#: The branch map's time steps per reference chord (its solves and its marches: dt = c / 4V).
BRANCH_STEPS_PER_CHORD = 4


def branch_march_steps(march_chords: float = BRANCH_MARCH_CHORDS) -> int:
    """The steps of a branch's stability march of ``march_chords`` chords (at least 2)."""
    return max(2, int(math.ceil(march_chords * BRANCH_STEPS_PER_CHORD)))


#: Longest run, as the distance flown in reference chords: the inertial coordinates of the
#: wing then carry round-off of at most about 1e-10 reference chords, far below any panel
#: width and below the kernel's on-line threshold (`tunnel.aero.induction.ON_LINE_SIN2`).
MAX_FLOWN_CHORDS = 1e6


# --------------------------------------------------------------------------- value types

Finite = float
Positive = Annotated[float, Field(gt=0)]


#: The largest steady rate, as the speed it gives the wingtip (p b/2, r b/2, a rotary
#: balance's Omega b/2) or a point half a chord from the moment centre (q c/2), over the flight
#: speed.  Past 1 a yaw rate or a spin (r = Omega sin alpha cos beta) runs the chordwise flow at
#: the retreating tip backwards (V - r b/2 < 0), where each panel's wake would be shed into the
#: oncoming air; rotary-balance tests reach Omega b/2V = 0.3-0.9.
MAX_RATE = 1.0


def _each_within(low: float, high: float, unit: str = ""):
    """A list's validator: each value within [low, high], else refused at its index."""

    def check(values: tuple[float, ...]) -> tuple[float, ...]:
        for i, v in enumerate(values):
            if not low <= v <= high:
                raise SubKeyError(f"[{i}]", f"must be within {low:g} .. {high:g}{unit} (got {v!r})")
        return values

    return check


Angles = Annotated[tuple[float, ...], BeforeValidator(angle_values), Field(min_length=1)]
#: Angles of attack, each within [-180, 180] deg: the section tables' turn (docs/formats.md,
#: section tables), beyond which an angle names the same attitude as one within it (and 1e300
#: deg names none: its sine has no digit left).
AttackAngles = Annotated[Angles, AfterValidator(_each_within(-180.0, 180.0, " deg"))]
#: Sideslips of a list, each within [-90, 90] deg (the Euler construction of the static rig).
Sideslips = Annotated[Angles, AfterValidator(_each_within(-90.0, 90.0, " deg"))]
Rate = Annotated[float, Field(ge=-MAX_RATE, le=MAX_RATE)]
Rates = Annotated[Angles, AfterValidator(_each_within(-MAX_RATE, MAX_RATE))]
Amplitude = Annotated[float, Field(gt=0, le=90)]
Sideslip = Annotated[float, Field(ge=-90, le=90)]
AirAngle = Annotated[float, Field(gt=-90, lt=90)]
Units = Literal["ft-slug-s", "m-kg-s"]
FarWake = Literal["closure", "truncate"]
#: `tunnel.aero.options.SolverOptions.stall_model` (None: the solver's default, the paper's model).
StallModel = Literal["paper", "regularised", "spread"]
#: `tunnel.aero.options.SolverOptions.separation` (None: the solver's default, the table's lift).
Separation = Literal["static", "memory"]
Count = Annotated[int, Field(ge=0)]

#: A control deflection is below this in magnitude [deg] (`tunnel.aero.controls.MAX_DEFLECTION_DEG`:
#: a flap at 90 deg or more no longer trails).
MAX_CONTROL_DEG = 90.0


def _deflection_deg(value: float) -> float:
    if not abs(value) < MAX_CONTROL_DEG:
        raise ValueError(f"a deflection must be below {MAX_CONTROL_DEG:g} deg in magnitude (got {value!r})")
    return value


#: One control's deflection [deg], trailing edge down (against the panel normal) positive.
Deflection = Annotated[float, AfterValidator(_deflection_deg)]


def _control_names(value: dict) -> dict:
    for name in value:
        if not name:
            raise ValueError("a control name must not be empty")
    return value


#: The rigs' ``controls``: control name -> deflection [deg], held through the run (none: all at 0).
Controls = Annotated[dict[str, Deflection], AfterValidator(_control_names)]


def _core_radius(value: Any) -> Any:
    """``core_radius``: "auto" (the model's core: `tunnel.aero.options.SolverOptions` None) or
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
        raise ConfigError(
            "velocity",
            f"the dynamic pressure 0.5 rho V^2 = {q:g} is not a usable number "
            f"(velocity {velocity!r}, density {density!r})",
        )


class ConfigModel(BaseModel):
    model_config = ConfigDict(strict=True, extra="forbid", allow_inf_nan=False, frozen=True, defer_build=True)


def _start_stop_step(start: float, stop: float, step: float):
    return Field(default_factory=lambda: angle_range(start, stop, step))


class _Sting(ConfigModel):
    """What every constrained-motion rig has: the air and the wake.

    ``velocity`` and ``density`` are in ``units``.  Their defaults are written
    in `tunnel.conventions.RIG_DEFAULT_UNITS` (ft-slug-s, as the committed rig
    files); a configuration in another system that does not set them gets
    them converted (`tunnel.conventions.convert`).  ``controls``: the specimen's
    control surfaces' deflections [deg] held through the run (name -> deg; none: all
    at 0; `tunnel.aero.controls`).
    """

    units: Units = "ft-slug-s"
    velocity: Positive = 103.0
    density: Positive = 0.002377
    wake_chords: Positive | None = None
    far_wake: FarWake | None = None
    core_radius: CoreRadius = None
    stall_model: StallModel | None = None
    separation: Separation | None = None
    controls: Controls = {}
    notes: str | None = None

    @model_validator(mode="before")
    @classmethod
    def _defaults_in_units(cls, data):
        from tunnel.conventions import RIG_DEFAULT_UNITS, convert

        if (
            isinstance(data, dict)
            and data.get("units", RIG_DEFAULT_UNITS) in UNITS
            and data.get("units", RIG_DEFAULT_UNITS) != RIG_DEFAULT_UNITS
        ):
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
    the solver's defaults (`tunnel.aero.options.SolverOptions`).  ``tail_incidence_deg``: the
    all-moving surface named "tail" set to this incidence [deg] (the pitch control, as in free
    flight: `tunnel.flight.trim.AeroCache`); None: the specimen's.
    """

    kind: Literal["static"] = "static"
    alpha_deg: AttackAngles = _start_stop_step(-4.0, 24.0, 1.0)
    beta_deg: Sideslip = 0.0
    direction: Literal["up", "down", "both"] = "both"
    pb2v: Rate = 0.0
    qc2v: Rate = 0.0
    rb2v: Rate = 0.0
    start: Literal["steady", "impulsive"] = "steady"
    seed: Literal["symmetric", "asymmetric"] = "symmetric"
    impulsive_chords: Positive = 20.0
    steps_per_chord: Annotated[int, Field(ge=1)] = 4
    tail_incidence_deg: Annotated[float, Field(gt=-90, lt=90)] | None = None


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
    alpha_deg: AttackAngles = _start_stop_step(0.0, 40.0, 2.0)
    amplitude_deg: Amplitude = 15.0
    frequency_hz: Positive = 0.3


class PitchOscRig(_OscillationRig):
    """Forced pitch oscillation about the moment centre: theta = alpha0 + A sin(2 pi f t)."""

    kind: Literal["pitch-osc"] = "pitch-osc"
    alpha_deg: AttackAngles = _start_stop_step(0.0, 20.0, 2.0)
    amplitude_deg: Amplitude = 5.0
    frequency_hz: Positive = 1.0


class RotaryRig(_Sting):
    """Rotary balance: the model coning about the velocity vector (`tunnel.rigs.motions.Coning`).

    Every case is one (alpha, beta, Omega b/2V) of the three lists: the model is held at
    alpha and beta and turned at the rate Omega about the free-stream direction through
    the moment centre, Omega b/2V > 0 a right spin.  It flies ``wake_lengths`` retained
    wake lengths (the solver's ``wake_chords``) at ``steps_per_chord`` time steps per
    reference chord, from the steady flat-wake solution at rest; a case has settled when
    no body-axis coefficient changed by more than ``settle_tolerance`` over the last
    retained wake length (`tunnel.rigs.rotary`).  At least two lengths: the first replaces the
    initial flat wake, and the check looks at the last.
    """

    kind: Literal["rotary"] = "rotary"
    alpha_deg: AttackAngles = _start_stop_step(0.0, 90.0, 5.0)
    beta_deg: Sideslips = (0.0,)
    omega_b2v: Rates = _start_stop_step(-0.5, 0.5, 0.1)
    steps_per_chord: Annotated[int, Field(ge=1)] = 4
    wake_lengths: Annotated[float, Field(ge=2)] = 4.0
    settle_tolerance: Positive = 1e-5


def check_altitude(altitude: float, units: str) -> None:
    """Refuse an altitude outside the atmosphere model (`ALTITUDE_RANGE_M`), in the given units."""
    from tunnel.conventions import METRES_PER_LENGTH

    lo, hi = (v / METRES_PER_LENGTH[units] for v in ALTITUDE_RANGE_M)
    if not (math.isfinite(altitude) and lo <= altitude <= hi):
        raise ValueError(
            f"must be within the atmosphere model's {lo:.6g} .. {hi:.6g} "
            f"{'ft' if units == 'ft-slug-s' else 'm'} (got {altitude!r})"
        )


#: The events of a flight a control change may follow: the stall penetration, and the wing
#: drop (the first step whose bank magnitude exceeds the maneuver's ``drop_bank_deg``).
Event = Literal["stall", "drop"]


class _ScheduleStep(ConfigModel):
    tail_incidence_deg: float
    time: Annotated[float, Field(ge=0)] | None = None
    event: Event | None = None
    delay: Annotated[float, Field(ge=0)] | None = None

    @model_validator(mode="after")
    def _one(self):
        if (self.time is None) == (self.event is None):
            raise ValueError("give exactly one of 'time' and 'event'")
        if self.delay is not None and self.event is None:
            raise ConfigError("delay", "only with 'event' (the time after the event) [s]")
        return self


class _ControlHistory(ConfigModel):
    """One ``[[controls]]`` table of a maneuver: a control's deflection against time, piecewise
    linear through the points (``time`` [s], ``deflection_deg`` [deg]), held before the first
    and after the last; with ``event`` the times count from that event, and before it the
    first deflection holds."""

    name: Annotated[str, Field(min_length=1)]
    time: Annotated[tuple[Annotated[float, Field(ge=0)], ...], Field(min_length=1)]
    deflection_deg: Annotated[tuple[Deflection, ...], Field(min_length=1)]
    event: Event | None = None
    notes: str | None = None

    @field_validator("time", "deflection_deg", mode="before")
    @classmethod
    def _as_tuple(cls, value):
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return (value,)
        return tuple(value) if isinstance(value, list) else value

    @model_validator(mode="after")
    def _points(self):
        if len(self.time) != len(self.deflection_deg):
            raise ConfigError(
                "deflection_deg",
                f"expected {len(self.time)} values, one per time (got {len(self.deflection_deg)})",
            )
        for i in range(1, len(self.time)):
            if not self.time[i] > self.time[i - 1]:
                raise ConfigError(
                    f"time[{i}]", f"times must increase strictly (got {self.time[i]!r} after {self.time[i - 1]!r})"
                )
        return self


def _three_rates(value):
    if isinstance(value, (list, tuple)):
        if len(value) != 3:
            raise ValueError(f"expected [p, q, r] (got {len(value)} values)")
        return tuple(value)
    return value


class FlightRig(ConfigModel):
    """A free-flight maneuver file (keys: `tunnel.io.maneuver`).  None: the scenario default
    of `tunnel.config.maneuver.Maneuver` (or, for wake_chords / far_wake, the solver's)."""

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
    controls: tuple[_ControlHistory, ...] | None = Field(default=None)
    drop_bank_deg: Annotated[float, Field(gt=0, lt=180)] | None = None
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
    separation: Separation | None = None

    @field_validator("tail_schedule", "controls", mode="before")
    @classmethod
    def _schedule_tuple(cls, value):
        return tuple(value) if isinstance(value, list) else value

    @model_validator(mode="after")
    def _drop_event(self):
        events = (
            ("tail_schedule", [s.event for s in self.tail_schedule or ()]),
            ("controls", [c.event for c in self.controls or ()]),
        )
        for key, items in events:
            for i, event in enumerate(items):
                if event == "drop" and self.drop_bank_deg is None:
                    raise ConfigError(
                        f"{key}[{i}].event",
                        "the 'drop' event needs the maneuver's drop_bank_deg (the bank [deg] that marks the wing drop)",
                    )
        return self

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

    def maneuver(self, name: str = "") -> Maneuver:
        """The `tunnel.config.maneuver.Maneuver` of this file (unset keys: its defaults)."""
        from tunnel.config.maneuver import ControlHistory, ControlStep, Maneuver

        kw = {
            k: getattr(self, k)
            for k in (
                "velocity",
                "altitude",
                "density",
                "alpha_deg",
                "beta_deg",
                "gamma_deg",
                "phi_deg",
                "psi_deg",
                "rates_deg_s",
                "trim",
                "tail_incidence_deg",
                "thrust",
                "thrust_force",
                "seed_steps",
                "duration",
                "dt",
                "integrator",
            )
            if getattr(self, k) is not None
        }
        kw["schedule"] = tuple(
            ControlStep(s.tail_incidence_deg, time=s.time)
            if s.time is not None
            else ControlStep(s.tail_incidence_deg, event=s.event, delay=s.delay or 0.0)
            for s in (self.tail_schedule or ())
        )
        kw["controls"] = tuple(ControlHistory(c.name, c.time, c.deflection_deg, c.event) for c in (self.controls or ()))
        if self.drop_bank_deg is not None:
            kw["drop_bank_deg"] = self.drop_bank_deg
        return Maneuver(name=name, **kw)


Rig = StaticRig | RollOscRig | PitchOscRig | RotaryRig | FlightRig

#: The configuration class of each rig kind.
RIGS: dict[str, type[BaseModel]] = {
    "static": StaticRig,
    "roll-osc": RollOscRig,
    "pitch-osc": PitchOscRig,
    "rotary": RotaryRig,
    "free-flight": FlightRig,
}


def rig_for(kind: str, values: dict | None = None) -> Any:
    """The configuration of ``kind`` from ``values`` (missing keys: the defaults)."""
    if kind not in RIGS:
        expected = ", ".join(repr(k) for k in RIGS)
        raise ConfigError("kind", f"expected one of {expected} (got {describe(kind)})")
    return validate(RIGS[kind], {"kind": kind, **(values or {})})


def override(config: Any, changes: dict) -> Any:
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


#: The solver options a rig, maneuver or campaign run may set (`solver_options`); a campaign
#: keeps them apart from the rig parameters (`tunnel.campaign.plan`).
SOLVER_KEYS = ("wake_chords", "far_wake", "core_radius", "stall_model", "separation")


def solver_options(config: Any, **extra: Any) -> SolverOptions:
    """`tunnel.aero.options.SolverOptions` of a configuration: its ``wake_chords``, ``far_wake``,
    ``core_radius``, ``stall_model`` and ``separation`` where set (None, and a core of "auto": the
    solver's defaults)."""
    from tunnel.aero.options import SolverOptions

    values = {k: getattr(config, k) for k in SOLVER_KEYS if getattr(config, k) not in (None, "auto")}
    return SolverOptions(**values, **extra)


# --------------------------------------------------------------------------- run-level checks


def check_controls(config: Any, specimen: Specimen) -> None:
    """Refuse (`ConfigError`) a control the specimen does not have, and a deflection that moves a
    surface by `MAX_CONTROL_DEG` or more (the command times the surface's gain): a rig's
    ``controls.NAME``, a maneuver's ``controls[i].name`` / ``controls[i].deflection_deg``."""
    from tunnel.aero.controls import check_deflection

    given = getattr(config, "controls", None) or {}
    if isinstance(given, dict):
        for name, deg in given.items():
            problem = check_deflection(specimen, name, deg)
            if problem is not None:
                raise ConfigError(f"controls.{name}", problem)
        return
    for i, h in enumerate(given):
        problem = check_deflection(specimen, h.name, 0.0)
        if problem is not None:
            raise ConfigError(f"controls[{i}].name", problem)
        for j, deg in enumerate(h.deflection_deg):
            problem = check_deflection(specimen, h.name, deg)
            if problem is not None:
                raise ConfigError(f"controls[{i}].deflection_deg[{j}]", problem)


def _time_stepping(
    config: Any, specimen: Specimen, wake_chords: float | None = None
) -> tuple[float, float, float, str] | None:
    """(velocity, time step, duration, the key that sets the step) of a marched run; None for
    a steady static sweep, which marches nothing.  A rotary run's duration is ``wake_lengths``
    retained wake lengths of ``wake_chords`` chords (None: the configuration's solver option)."""
    c = specimen.reference_chord
    if isinstance(config, (RollOscRig, PitchOscRig)):
        f = config.frequency_hz
        return config.velocity, 1.0 / (f * config.steps_per_cycle), config.cycles / f, "steps_per_cycle"
    if isinstance(config, StaticRig):
        if config.start != "impulsive":
            return None
        V = config.velocity
        return V, c / (config.steps_per_chord * V), config.impulsive_chords * c / V, "steps_per_chord"
    if isinstance(config, RotaryRig):
        V = config.velocity
        chords = solver_options(config).wake_chords if wake_chords is None else wake_chords
        return V, c / (config.steps_per_chord * V), config.wake_lengths * chords * c / V, "steps_per_chord"
    if isinstance(config, FlightRig):
        from tunnel.config.maneuver import Maneuver

        V = config.velocity if config.velocity is not None else Maneuver.velocity
        dt = config.dt if config.dt is not None else Maneuver.dt
        duration = config.duration if config.duration is not None else Maneuver.duration
        return V, dt, duration, "dt"
    return None


def assess(config: Any, specimen: Specimen, wake_chords: float, *, distance: bool = True) -> list[str]:
    """Check a configuration against the specimen it drives.

    Refuses (`ConfigError`) a control the specimen does not have or a deflection of 90 deg
    or more (`check_controls`), a time step whose shed wake row is not a finite
    length, a reduced frequency above `MAX_REDUCED_FREQUENCY` (a shed wave shorter
    than the chord) and, with ``distance``, a run that flies more than
    `MAX_FLOWN_CHORDS` (`check_distance`).  A row longer than the retained wake is legal: the
    wake keeps one row and the far-wake closure (quasi-steady forced roll at
    12.5 chords per step is within 0.01 % of the steady-rate Clp,
    docs/validation.md section 2b).  Returns notes (one line
    each) for legal values outside the verified range: the chord-based
    reduced frequency above `VERIFIED_REDUCED_FREQUENCY`, the wake-row
    spacing V dt / c_ref above `VERIFIED_ROW_CHORDS`.  ``distance=False`` leaves out
    the distance rule: `tunnel.api.prepare` applies it (`check_distance`) after the
    resource estimate, which names --cycles or --duration where those make a run too long.
    """
    check_controls(config, specimen)
    c = specimen.reference_chord
    notes: list[str] = []
    if getattr(config, "tail_incidence_deg", None) is not None and isinstance(config, StaticRig):
        if not any(s.name == "tail" for s in specimen.surfaces):
            raise ConfigError("tail_incidence_deg", "the specimen has no surface named 'tail' (the all-moving tail)")
    if isinstance(config, (RollOscRig, PitchOscRig)):
        V, f = config.velocity, config.frequency_hz
        k_c = 2 * math.pi * f * c / (2 * V)
        if not k_c <= MAX_REDUCED_FREQUENCY:
            raise ConfigError(
                "frequency_hz",
                f"reduced frequency omega c/2V = {k_c:.3g}: the shed wave, "
                f"pi/k = {math.pi / k_c:.3g} chords long, is shorter than the chord, "
                "which one chordwise element cannot represent (at most pi)",
                related=("velocity",),
            )
        if k_c > VERIFIED_REDUCED_FREQUENCY:
            notes.append(
                f"frequency_hz: reduced frequency omega c/2V = {k_c:.3g} is above the verified "
                f"{VERIFIED_REDUCED_FREQUENCY:g}"
            )
    stepping = _time_stepping(config, specimen, wake_chords)
    if stepping is None:
        return notes
    V, dt, _, step_key = stepping
    row = V * dt / c
    if not math.isfinite(row):
        raise ConfigError(step_key, f"one time step sheds a wake row of {row:.3g} chords (velocity {V:g})")
    if distance:
        check_distance(config, specimen)
    if row > VERIFIED_ROW_CHORDS:
        notes.append(f"{step_key}: wake rows {row:.3g} chords apart, above the verified {VERIFIED_ROW_CHORDS:.3g}")
    return notes


def _distance_drivers(config: Any) -> list[tuple[str, float, float, float]]:
    """What sets the distance a marched run flies, as (key, value, default, exponent): the
    distance grows as value^exponent (a rotary run and an impulsive start fly a number of
    chords that no velocity changes)."""
    if isinstance(config, (RollOscRig, PitchOscRig)):
        d = rig_for(config.kind)
        return [
            ("velocity", config.velocity, d.velocity, 1.0),
            ("cycles", config.cycles, d.cycles, 1.0),
            ("frequency_hz", config.frequency_hz, d.frequency_hz, -1.0),
        ]
    if isinstance(config, StaticRig):
        return [("impulsive_chords", config.impulsive_chords, rig_for("static").impulsive_chords, 1.0)]
    if isinstance(config, RotaryRig):
        from tunnel.aero.options import SolverOptions

        return [
            ("wake_lengths", config.wake_lengths, rig_for("rotary").wake_lengths, 1.0),
            ("wake_chords", solver_options(config).wake_chords, SolverOptions().wake_chords, 1.0),
        ]
    from tunnel.config.maneuver import Maneuver

    return [
        ("velocity", config.velocity if config.velocity is not None else Maneuver.velocity, Maneuver.velocity, 1.0),
        ("duration", config.duration if config.duration is not None else Maneuver.duration, Maneuver.duration, 1.0),
    ]


def check_distance(config: Any, specimen: Specimen) -> None:
    """Refuse (`ConfigError`) a run that flies more than `MAX_FLOWN_CHORDS` reference chords:
    beyond it the round-off of the wing's inertial coordinates reaches its panel widths.  The
    key named is the one furthest beyond its default in the direction that lengthens the
    flight (`tunnel.config.validation.furthest`), the others related."""
    stepping = _time_stepping(config, specimen)
    if stepping is None:
        return
    V, _, duration, _ = stepping
    flown = V * duration / specimen.reference_chord
    if not flown <= MAX_FLOWN_CHORDS:
        drivers = _distance_drivers(config)
        key = furthest(drivers) or drivers[0][0]
        value = next(v for k, v, _, _ in drivers if k == key)
        raise ConfigError(
            key,
            f"the run flies {flown:.3g} reference chords ({key} {value:g}); beyond "
            f"{MAX_FLOWN_CHORDS:.0e} the round-off of the wing's coordinates reaches "
            "its panel widths",
            related=tuple(k for k, _, _, _ in drivers if k != key),
        )
