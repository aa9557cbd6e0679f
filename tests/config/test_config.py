"""tunnel.config.rigs: one frozen configuration per rig kind, its defaults, `override` and `assess`."""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

from tests.conftest import ROOT
from tunnel.config.rigs import (
    VERIFIED_REDUCED_FREQUENCY,
    FlightRig,
    PitchOscRig,
    RollOscRig,
    RotaryRig,
    StaticRig,
    assess,
    check_distance,
    override,
    rig_for,
)
from tunnel.config.validation import ConfigError
from tunnel.io.toml import load_rig, load_specimen

BASIC = load_specimen(ROOT / "specimens" / "basic_wing.toml")


@pytest.mark.parametrize(
    "name, cls",
    [("static", StaticRig), ("roll_osc", RollOscRig), ("pitch_osc", PitchOscRig), ("rotary", RotaryRig)],
)
def test_committed_rig_files_state_every_default(name, cls):
    """Each default is written once in the configuration; rigs/<kind>.toml states the same values,
    every one of them (the solver options and notes excepted)."""
    path = ROOT / "rigs" / f"{name}.toml"
    raw = tomllib.loads(path.read_text(encoding="utf-8"))
    default = cls()
    assert load_rig(path) == default
    stated = set(raw) - {"notes"}
    # tail_incidence_deg: default None, the specimen's own (no TOML value states it)
    unstated = {"notes", "wake_chords", "far_wake", "core_radius", "stall_model", "separation", "tail_incidence_deg"}
    expected = set(cls.model_fields) - unstated
    assert stated == expected, f"{path.name} does not state: {sorted(expected - stated)}"


def test_the_oscillation_kinds_have_their_own_defaults():
    """The pitch rig's 5 deg / 1 Hz over 0..20 deg, the roll rig's 15 deg / 0.3 Hz over 0..40 deg."""
    assert (PitchOscRig().amplitude_deg, PitchOscRig().frequency_hz, PitchOscRig().alpha_deg[-1]) == (5.0, 1.0, 20.0)
    assert (RollOscRig().amplitude_deg, RollOscRig().frequency_hz, RollOscRig().alpha_deg[-1]) == (15.0, 0.3, 40.0)
    assert StaticRig().direction == "both" and StaticRig().alpha_deg == tuple(np.arange(-4.0, 25.0))


def test_override_validates_again_and_keeps_the_original():
    r = RollOscRig()
    o = override(r, {"amplitude_deg": 5, "alpha_deg": "0,8", "cycles": None})
    assert (o.amplitude_deg, o.alpha_deg, o.cycles) == (5.0, (0.0, 8.0), 3)
    assert r.amplitude_deg == 15.0 and override(r, {}) is r
    with pytest.raises(ValueError):
        r.cycles = 4


@pytest.mark.parametrize(
    "cfg, changes, key, message",
    [
        (RollOscRig(), {"amplitude_deg": 91.0}, "amplitude_deg", "must be <= 90 (got 91.0)"),
        (RollOscRig(), {"amplitude_deg": 0.0}, "amplitude_deg", "must be > 0 (got 0.0)"),
        (StaticRig(), {"beta_deg": 1e9}, "beta_deg", "must be <= 90 (got 1000000000.0)"),
        (StaticRig(), {"pb2v": math.nan}, "pb2v", "must be a finite number (got nan)"),
        (StaticRig(), {"velocity": math.inf}, "velocity", "must be a finite number (got inf)"),
        (RollOscRig(), {"cycles": 1}, "cycles", "must be >= 2, the first 1 discarded (got 1)"),
        (RollOscRig(), {"steps_per_cycle": 7}, "steps_per_cycle", "must be >= 8 (got 7)"),
        (RollOscRig(), {"wake_chords": -5.0}, "wake_chords", "must be > 0 (got -5.0)"),
        (RollOscRig(), {"far_wake": "open"}, "far_wake", "expected 'closure' or 'truncate' (got string 'open')"),
        (StaticRig(), {"units": "SI"}, "units", "expected 'ft-slug-s' or 'm-kg-s' (got string 'SI')"),
        (RollOscRig(), {"alpha_deg": "0:1e9:1e-9"}, "alpha_deg", None),
        (RollOscRig(), {"alpha_deg": [0.0, math.nan]}, "alpha_deg[1]", "must be a finite number (got nan)"),
        (RotaryRig(), {"beta_deg": [0.0, 91.0]}, "beta_deg[1]", "must be within -90 .. 90 deg (got 91.0)"),
        (RotaryRig(), {"omega_b2v": [0.1, math.inf]}, "omega_b2v[1]", "must be a finite number (got inf)"),
        (RotaryRig(), {"wake_lengths": 1.0}, "wake_lengths", "must be >= 2 (got 1.0)"),
        (RotaryRig(), {"steps_per_chord": 0}, "steps_per_chord", "must be >= 1 (got 0)"),
        (FlightRig(), {"tail_incidence_deg": math.nan}, "tail_incidence_deg", "must be a finite number (got nan)"),
        (FlightRig(), {"altitude": 1e9}, "altitude", None),
        (FlightRig(units="m-kg-s"), {"altitude": -6000.0}, "altitude", None),
    ],
)
def test_every_rule_refuses_with_the_key(cfg, changes, key, message):
    with pytest.raises(ConfigError) as info:
        override(cfg, changes)
    assert info.value.key == key
    if message is not None:
        assert info.value.message == message
    assert "\n" not in str(info.value)


def test_altitude_range_is_the_atmosphere_models():
    """ambiance covers -5 km .. 81.02 km: the edges are accepted in either unit system."""
    assert FlightRig(units="m-kg-s", altitude=-5000.0).altitude == -5000.0
    assert FlightRig(units="ft-slug-s", altitude=81020.0 / 0.3048).altitude == pytest.approx(265813.65, rel=1e-6)
    with pytest.raises(ValueError):
        FlightRig(units="ft-slug-s", altitude=81021.0 / 0.3048)


def test_a_vanishing_dynamic_pressure_is_refused():
    """The coefficients divide by 0.5 rho V^2: 1e-300 ft/s gives 0 (underflow)."""
    with pytest.raises(ConfigError, match="dynamic pressure"):
        override(StaticRig(), {"velocity": 1e-300})


def test_assess_the_main_job_is_inside_the_verified_range():
    """Main job: k = omega c / 2V = 2 pi 0.3 x 4 / 206 = 0.037, rows 103 / 36 / 4 = 0.72 chords apart."""
    assert assess(RollOscRig(), BASIC, 8.0) == []
    assert assess(PitchOscRig(), BASIC, 8.0) == []  # k = 0.122


def test_assess_refuses_a_run_too_long_to_resolve():
    """--velocity 1e30 (issue 14: Clp 2.2e24 reported "ok"): the run flies 1e30 x 10 s / 4 ft
    = 2.5e30 chords, and the wing's inertial coordinates lose their resolution."""
    with pytest.raises(ConfigError) as info:
        assess(override(RollOscRig(), {"velocity": 1e30, "steps_per_cycle": 16}), BASIC, 8.0)
    assert info.value.key == "velocity" and "flies" in info.value.message


@pytest.mark.parametrize(
    "kind, changes, key, related",
    [
        # 1e-7 Hz: 3 cycles of 1e7 s at 206 ft/s; velocity and cycles at their defaults
        ("roll-osc", {"frequency_hz": 1e-7}, "frequency_hz", ("velocity", "cycles")),
        ("pitch-osc", {"cycles": 10**7}, "cycles", ("velocity", "frequency_hz")),
        # the rotary rig flies wake_lengths x wake_chords chords at any velocity
        ("rotary", {"wake_lengths": 2e5}, "wake_lengths", ("wake_chords",)),
        ("rotary", {"wake_chords": 1e6}, "wake_chords", ("wake_lengths",)),
        # an impulsive start flies impulsive_chords chords at any velocity
        ("static", {"start": "impulsive", "impulsive_chords": 2e6, "velocity": 1.0}, "impulsive_chords", ()),
        ("flight", {"duration": 1e6}, "duration", ("velocity",)),
        ("flight", {"velocity": 1e7}, "velocity", ("duration",)),
    ],
)
def test_a_run_too_long_names_what_makes_it_long(kind, changes, key, related):
    """The distance rule names the key furthest beyond its default in the direction that
    lengthens the flight, not always the velocity (which a rotary run or an impulsive start
    does not even depend on); the others are related (the command line names the one given)."""
    with pytest.raises(ConfigError) as info:
        check_distance(override(FlightRig() if kind == "flight" else rig_for(kind), changes), BASIC)
    assert info.value.key == key and info.value.related == related
    assert info.value.message.startswith("the run flies ") and f"({key} " in info.value.message


@pytest.mark.parametrize("kind", ["static", "roll-osc", "pitch-osc", "rotary"])
def test_angles_of_attack_within_a_turn(kind):
    """An angle of attack beyond +-180 deg is refused at its index (1e300 deg swept "ok" with
    the sine of an angle that has no digit left); the turn's ends are accepted."""
    with pytest.raises(ConfigError) as info:
        override(rig_for(kind), {"alpha_deg": [0.0, 1e300]})
    assert (info.value.key, info.value.message) == ("alpha_deg[1]", "must be within -180 .. 180 deg (got 1e+300)")
    with pytest.raises(ConfigError, match=r"within -180 \.\. 180 deg \(got 200\.0\)"):
        override(rig_for(kind), {"alpha_deg": "0:200:50"})
    assert override(rig_for(kind), {"alpha_deg": [-180.0, 180.0]}).alpha_deg == (-180.0, 180.0)


@pytest.mark.parametrize(
    "kind, key, value, where",
    [
        ("static", "pb2v", 1e300, "pb2v"),
        ("static", "qc2v", -1.5, "qc2v"),
        ("static", "rb2v", 1.01, "rb2v"),
        ("rotary", "omega_b2v", [0.5, 1e6], "omega_b2v[1]"),
    ],
)
def test_rates_within_the_flight_speed_at_the_tip(kind, key, value, where):
    """A rate past `MAX_RATE` (the tip faster than the air: a yaw rate or a spin reverses the
    retreating tip's chordwise flow) is refused at its key (Omega b/2V = 1e300 ran to NaN);
    the bounds themselves are accepted."""
    from tunnel.config.rigs import MAX_RATE

    with pytest.raises(ConfigError) as info:
        override(rig_for(kind), {key: value})
    assert info.value.key == where
    edge = [-MAX_RATE, MAX_RATE] if isinstance(value, list) else MAX_RATE
    assert getattr(override(rig_for(kind), {key: edge}), key) == (tuple(edge) if isinstance(edge, list) else edge)


def test_assess_accepts_a_wake_row_longer_than_the_wake():
    """12.5 chords per step (issue 10's forced roll at 0.02 Hz): legal and flagged; the wake keeps
    one row and the closure, and the quasi-steady damping is right (validation.md section 2b)."""
    notes = assess(override(RollOscRig(), {"frequency_hz": 0.02, "steps_per_cycle": 8}), BASIC, 8.0)
    assert any("steps_per_cycle" in n for n in notes)


def test_assess_refuses_a_shed_wave_shorter_than_the_chord():
    """--frequency 1000 (issue 14: Clp -38 reported "ok"): k = 2 pi 1000 x 4 / 206 = 122, a shed
    wave pi/k = 0.026 chords long; 1e300 Hz asked for 1e300 wake rows."""
    for f in (1000.0, 1e300):
        with pytest.raises(ConfigError) as info:
            assess(override(RollOscRig(), {"frequency_hz": f}), BASIC, 8.0)
        assert info.value.key == "frequency_hz" and "shorter than the chord" in info.value.message


def test_assess_notes_a_reduced_frequency_beyond_the_verified():
    """5 Hz: k = 2 pi 5 x 4 / 206 = 0.61, legal (< pi) but above the verified 0.2."""
    notes = assess(override(RollOscRig(), {"frequency_hz": 5.0}), BASIC, 8.0)
    assert len(notes) == 1 and notes[0].startswith("frequency_hz: reduced frequency") and "0.61" in notes[0]
    k_edge = VERIFIED_REDUCED_FREQUENCY * 2 * 103.0 / (2 * math.pi * 4.0)
    assert assess(override(PitchOscRig(), {"frequency_hz": k_edge * 0.999}), BASIC, 8.0) == []


def test_rig_for_unknown_kind():
    with pytest.raises(ConfigError) as info:
        rig_for("yaw-osc")
    assert info.value.key == "kind"


def test_defaults_in_another_unit_system_are_converted():
    """An m-kg-s configuration that does not set speed and density gets the ft-slug-s defaults
    converted: 103 ft/s = 31.3944 m/s, 0.002377 slug/ft^3 = 1.22505 kg/m^3."""
    si = RollOscRig(units="m-kg-s")
    assert si.velocity == pytest.approx(31.3944, rel=1e-12) and si.density == pytest.approx(1.225055, rel=1e-6)
    assert override(RollOscRig(), {"units": "m-kg-s"}) == si
    assert RollOscRig(units="m-kg-s", velocity=40.0).velocity == 40.0


@pytest.mark.parametrize(
    "value, ok", [("auto", "auto"), (0, 0.0), (0.05, 0.05), (-1.0, None), (math.nan, None), ("big", None), (True, None)]
)
def test_core_radius_rule(value, ok):
    if ok is None:
        with pytest.raises(ConfigError) as info:
            override(StaticRig(), {"core_radius": value})
        assert info.value.key == "core_radius" and "'auto' or a number >= 0" in info.value.message
    else:
        assert override(StaticRig(), {"core_radius": value}).core_radius == ok
