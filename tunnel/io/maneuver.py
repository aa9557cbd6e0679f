"""Maneuver files (``kind = "free-flight"``): TOML -> `tunnel.config.maneuver.Maneuver`.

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
                       or ``{ event = "stall" | "drop", tail_incidence_deg = d }``
                       with an optional ``delay = s`` after the event (an event
                       step acts from the step after the event, at the earliest)
controls               array of tables ``{ name = "aileron", time = [s, ...],
                       deflection_deg = [d, ...] }``: a control surface's
                       deflection (the specimen's ``[[surfaces.controls]]``),
                       piecewise linear through the points, held before the
                       first and after the last; with ``event = "stall" |
                       "drop"`` the times count from the event (before it the
                       first value holds).  |deflection| < 90 deg; an unknown
                       name is refused
drop_bank_deg          the bank magnitude [deg] whose first crossing is the
                       "drop" event (needed by any ``event = "drop"``)
thrust                 "none" | "constant" | "trim" (default "none"; "trim":
                       the level-flight trim thrust at velocity and altitude,
                       held; along body x through the CG)
thrust_force           [lbf or N] for thrust = "constant"
seed_steps             asymmetric-guess steps from stall penetration (default 0)
duration, dt           flight time and time step [s] (default 5, 0.01)
integrator             "extrapolated" (default) | "frozen"
wake_chords, far_wake  solver options (the command line overrides)
=====================  =====================================================
"""

from __future__ import annotations

import os

from tunnel.config.rigs import FlightRig
from tunnel.config.validation import ConfigError, describe, validate
from tunnel.io.toml import InputError, read_toml


def load_flight_rig(path: str | os.PathLike) -> tuple[FlightRig, dict]:
    """Read and check a maneuver file.

    Returns
    -------
    (FlightRig, dict)
        The validated configuration (`tunnel.config.rigs.FlightRig`) and the
        parsed table (every key as in the file), for the run record's
        ``/rig`` attributes.

    Raises
    ------
    InputError
        One line ``file: key: message``: unknown key, wrong type, value out
        of range (altitude outside the atmosphere model, |alpha|, |beta|
        >= 90 deg, ...), bad schedule entry.
    """
    file, _text, raw = read_toml(path)
    if raw.get("kind") != "free-flight":
        raise InputError(
            file, "kind", f"expected 'free-flight' (got {describe(raw['kind']) if 'kind' in raw else 'nothing'})"
        )
    if "units" not in raw:
        raise InputError(file, "units", "missing key")
    try:
        rig = validate(FlightRig, raw)
    except ConfigError as exc:
        raise InputError(file, exc.key, exc.message) from None
    return rig, flight_table(rig, raw)


def flight_table(rig: FlightRig, raw: dict) -> dict:
    """The ``/rig`` attributes of a flight: the file's keys, the schedule as one line."""
    table = {k: v for k, v in raw.items() if k not in ("tail_schedule", "controls")}
    table["tail_schedule"] = "; ".join(
        f"{'t=' + format(s.time, 'g') if s.time is not None else s.event}"
        + (f"+{s.delay:g} s" if s.delay else "")
        + f": {s.tail_incidence_deg:g} deg"
        for s in (rig.tail_schedule or ())
    )
    if rig.controls:
        table["controls"] = "; ".join(
            f"{c.name}"
            + (f" after {c.event}" if c.event else "")
            + ": "
            + ", ".join(f"t={t:g} s {d:g} deg" for t, d in zip(c.time, c.deflection_deg))
            for c in rig.controls
        )
    return table


def maneuver_name(path: str | os.PathLike) -> str:
    return os.path.splitext(os.path.basename(os.fspath(path)))[0]


def load_maneuver(path: str | os.PathLike):
    """Read a maneuver file: (`tunnel.config.maneuver.Maneuver`, parsed table); see `load_flight_rig`."""
    rig, table = load_flight_rig(path)
    return rig.maneuver(maneuver_name(path)), table
