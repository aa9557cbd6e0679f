"""Maneuver files (``kind = "free-flight"``): TOML -> `tunnel.flight.Maneuver`.

Keys (every one optional except ``kind`` and ``units``; angles in degrees,
``*_deg``; dimensional values in the file's unit system, which must be the
specimen's):

=====================  =====================================================
kind                   "free-flight"
units                  "ft-slug-s" | "m-kg-s"
notes                  free text
velocity               initial true airspeed [ft/s or m/s] (> 0; default 103)
altitude               initial altitude [ft or m] (default 3000)
density                fixed air density [slug/ft^3 or kg/m^3]; omitted: ISA
                       at the current altitude (`ambiance`), every step
alpha_deg, beta_deg    initial angle of attack and sideslip [deg]
                       (default 10, 0; with ``trim``: offsets added to the trim)
gamma_deg              initial flight-path angle [deg], theta = alpha + gamma
                       (default 0; with ``trim``: offset)
phi_deg, psi_deg       initial bank and heading [deg] (default 0)
rates_deg_s            initial body rates [p, q, r] [deg/s] (default 0)
trim                   "level" | "glide": start from the equilibrium at
                       velocity and altitude (alpha, gamma, tail incidence)
tail_incidence_deg     initial incidence of the all-moving tail [deg]
                       (default: the trim's with ``trim``, else the specimen's)
tail_schedule          array of tables ``{ time = s, tail_incidence_deg = d }``
                       or ``{ event = "stall", tail_incidence_deg = d }``
                       (an event step acts from the step after the event)
thrust                 "none" | "constant" | "trim" (default "none"; "trim":
                       the level-flight trim thrust at velocity and altitude,
                       held; along body x through the CG)
thrust_force           [lbf or N] for thrust = "constant"
seed_steps             asymmetric-guess steps from stall penetration (default 0)
duration, dt           flight time and time step [s] (default 5, 0.01)
integrator             "extrapolated" (default) | "frozen"
wake_chords, far_wake  solver options (the command line overrides)
stall_model            "paper" | "regularised" (solver option; the command line overrides)
=====================  =====================================================
"""

from __future__ import annotations

import math
import os

from tunnel.flight import ControlStep, Maneuver
from tunnel.io.toml import InputError, _got, _read_toml

_NUMBERS = ("velocity", "altitude", "density", "alpha_deg", "beta_deg", "gamma_deg", "phi_deg", "psi_deg",
            "tail_incidence_deg", "thrust_force", "duration", "dt", "wake_chords")
_CHOICES = {"trim": ("level", "glide"), "thrust": ("none", "constant", "trim"),
            "integrator": ("extrapolated", "frozen"), "far_wake": ("closure", "truncate"),
            "stall_model": ("paper", "regularised")}
_POSITIVE = ("velocity", "density", "duration", "dt", "wake_chords")
KNOWN = {"kind", "units", "notes", "rates_deg_s", "tail_schedule", "seed_steps", *_NUMBERS, *_CHOICES}


def _number(file, key, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(file, key, f"expected a number (got {_got(value)})")
    value = float(value)
    if not math.isfinite(value):
        raise InputError(file, key, f"must be finite (got {value})")
    return value


def load_maneuver(path: str | os.PathLike) -> tuple[Maneuver, dict]:
    """Read and check a maneuver file.

    Returns
    -------
    (Maneuver, dict)
        The maneuver and the parsed table (every key as in the file), for
        the run record's ``/rig`` attributes.

    Raises
    ------
    InputError
        One line ``file: key: message``: unknown key, wrong type, value out
        of range, bad schedule entry.
    """
    file, _text, raw = _read_toml(path)
    if raw.get("kind") != "free-flight":
        raise InputError(file, "kind", f"expected 'free-flight' (got {_got(raw['kind']) if 'kind' in raw else 'nothing'})")
    if raw.get("units") not in ("ft-slug-s", "m-kg-s"):
        raise InputError(file, "units", "missing key" if "units" not in raw else
                         f"expected 'ft-slug-s' or 'm-kg-s' (got {_got(raw['units'])})")
    for key in raw:
        if key not in KNOWN:
            raise InputError(file, key, f"unknown key (known: {', '.join(sorted(KNOWN))})")
    kw: dict = {}
    for key in _NUMBERS:
        if key in raw:
            kw[key] = _number(file, key, raw[key])
            if key in _POSITIVE and not kw[key] > 0:
                raise InputError(file, key, f"must be > 0 (got {kw[key]:g})")
    if "beta_deg" in kw and abs(kw["beta_deg"]) >= 90:
        raise InputError(file, "beta_deg", f"must be within (-90, 90) (got {kw['beta_deg']:g})")
    if "alpha_deg" in kw and abs(kw["alpha_deg"]) >= 90:
        raise InputError(file, "alpha_deg", f"must be within (-90, 90) (got {kw['alpha_deg']:g})")
    for key, allowed in _CHOICES.items():
        if key in raw:
            if raw[key] not in allowed:
                raise InputError(file, key, f"expected one of {', '.join(repr(a) for a in allowed)} "
                                            f"(got {_got(raw[key])})")
            kw[key] = raw[key]
    if "seed_steps" in raw:
        v = raw["seed_steps"]
        if isinstance(v, bool) or not isinstance(v, int) or v < 0:
            raise InputError(file, "seed_steps", f"expected an integer >= 0 (got {_got(v)})")
        kw["seed_steps"] = v
    if "rates_deg_s" in raw:
        v = raw["rates_deg_s"]
        if not isinstance(v, list) or len(v) != 3:
            raise InputError(file, "rates_deg_s", f"expected [p, q, r] (got {_got(v)})")
        kw["rates_deg_s"] = tuple(_number(file, f"rates_deg_s[{i}]", x) for i, x in enumerate(v))
    if kw.get("thrust") == "constant" and "thrust_force" not in kw:
        raise InputError(file, "thrust_force", "required with thrust = 'constant'")
    if "thrust_force" in kw and kw.get("thrust") != "constant":
        raise InputError(file, "thrust_force", "only used with thrust = 'constant'")
    schedule = []
    if "tail_schedule" in raw:
        entries = raw["tail_schedule"]
        if not isinstance(entries, list):
            raise InputError(file, "tail_schedule", f"expected an array of tables (got {_got(entries)})")
        for i, e in enumerate(entries):
            key = f"tail_schedule[{i}]"
            if not isinstance(e, dict):
                raise InputError(file, key, f"expected a table (got {_got(e)})")
            for k in e:
                if k not in ("time", "event", "tail_incidence_deg"):
                    raise InputError(file, f"{key}.{k}", "unknown key (known: event, tail_incidence_deg, time)")
            if "tail_incidence_deg" not in e:
                raise InputError(file, f"{key}.tail_incidence_deg", "missing key")
            inc = _number(file, f"{key}.tail_incidence_deg", e["tail_incidence_deg"])
            if ("time" in e) == ("event" in e):
                raise InputError(file, key, "give exactly one of 'time' and 'event'")
            if "time" in e:
                t = _number(file, f"{key}.time", e["time"])
                if t < 0:
                    raise InputError(file, f"{key}.time", f"must be >= 0 (got {t:g})")
                schedule.append(ControlStep(inc, time=t))
            else:
                if e["event"] != "stall":
                    raise InputError(file, f"{key}.event", f"expected 'stall' (got {_got(e['event'])})")
                schedule.append(ControlStep(inc, event="stall"))
    kw.pop("wake_chords", None)
    kw.pop("far_wake", None)
    kw.pop("stall_model", None)
    kw["schedule"] = tuple(schedule)
    kw["name"] = os.path.splitext(os.path.basename(file))[0]
    table = {k: v for k, v in raw.items() if k != "tail_schedule"}
    table["tail_schedule"] = "; ".join(
        f"{'t=' + format(s.time, 'g') if s.time is not None else s.event}: {s.tail_incidence_deg:g} deg"
        for s in schedule)
    return Maneuver(**kw), table
