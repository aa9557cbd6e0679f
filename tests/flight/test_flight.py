"""Free flight (tunnel.flight.free_flight, tunnel.io.maneuver, tunnel.cli.flight).

Kept cheap: coarse steps (0.02 s) and a short retained wake (4 chords)
except where a figure is being checked.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.conftest import ROOT
from tunnel.aero.options import SolverOptions
from tunnel.config.maneuver import ControlStep, Maneuver
from tunnel.flight.free_flight import flight_state, fly
from tunnel.flight.modes import linear_modes
from tunnel.flight.rigid_body import MassModel, mechanical_energy
from tunnel.flight.trim import AeroCache, TrimError, trim
from tunnel.io.toml import InputError, load_specimen

SHORT = SolverOptions(wake_chords=4.0)


@pytest.fixture(scope="module")
def yankee():
    return load_specimen(ROOT / "specimens" / "yankee.toml")


@pytest.fixture(scope="module")
def trim130(yankee):
    cache = AeroCache(yankee, SHORT, 130.0, 0.0021751635)
    tp = trim(yankee, 130.0, 3000.0, mode="level", density=0.0021751635, options=SHORT, cache=cache)
    return tp, cache


def test_ballistic_energy_and_parabola(yankee):
    """Aerodynamics off: a tumbling rigid body in vacuum. Energy to 1e-10 relative, the CG on the parabola."""
    man = Maneuver(
        velocity=100.0,
        altitude=3000.0,
        alpha_deg=20.0,
        beta_deg=10.0,
        gamma_deg=15.0,
        phi_deg=30.0,
        rates_deg_s=(40.0, -20.0, 30.0),
        duration=3.0,
        dt=0.01,
        aerodynamics=False,
        density=0.002,
    )
    res = fly(yankee, man)
    mass = res.mass
    e = np.array([mechanical_energy(x, mass) for x in res.states])
    assert np.max(np.abs(e - e[0])) / e[0] < 1e-10
    t = res.history.time
    R0 = res.history.poses[0].rotation[0]
    v0 = R0 @ res.states[0, 3:6]
    X = res.states[0, :3] + np.outer(t, v0) + 0.5 * np.outer(t**2, [0.0, 0.0, mass.gravity])
    assert np.max(np.abs(res.states[:, :3] - X)) < 1e-8 * np.max(np.abs(X))


def test_inverse_inertia_with_ixz():
    m = MassModel(48.0, 600.0, 745.0, 1268.0, 35.0, 32.174)
    I = np.array([[600.0, 0, -35.0], [0, 745.0, 0], [-35.0, 0, 1268.0]])
    w = np.array([0.3, -0.2, 0.5])
    M = np.array([10.0, -5.0, 7.0])
    ref = np.linalg.solve(I, M - np.cross(w, I @ w))
    assert np.allclose(m.angular_acceleration(w, M), ref, rtol=1e-13)


def test_trim_stays_trimmed(yankee, trim130):
    """Level trim at 130 ft/s, thrust held, flown for 10 s: alpha drifts < 0.1 deg, V < 0.3 ft/s,
    |q| < 0.005 rad/s, altitude < 2 ft (measured 0.005 deg, 0.17 ft/s, 0.0003 rad/s, 0.64 ft:
    the marched wake's start from the steady flat wake excites a trace of the phugoid, 19 s)."""
    tp, cache = trim130
    man = Maneuver(
        velocity=130.0,
        altitude=3000.0,
        density=0.0021751635,
        trim="level",
        thrust="trim",
        alpha_deg=0.0,
        duration=10.0,
        dt=0.02,
    )
    res = fly(yankee, man, SHORT, cache=cache)
    st = flight_state(res)
    assert np.max(np.abs(st["alpha_deg"] - math.degrees(tp.alpha))) < 0.1
    assert np.max(np.abs(st["V"] - 130.0)) < 0.3
    assert np.max(np.abs(st["q"])) < 0.005
    assert np.ptp(st["altitude"]) < 2.0
    assert np.max(np.abs(st["phi_deg"])) < 1e-9


def test_trim_does_not_exist_at_low_speed(yankee):
    with pytest.raises(TrimError, match="no equilibrium.*CL needed"):
        trim(yankee, 85.0, 3000.0, options=SHORT)


@pytest.fixture(scope="module")
def short_period_fit(yankee, trim130):
    """A pitch-rate kick of 3 deg/s at trim, 3 s of flight (the short period is
    about 1.9 s and halves in 0.37 s), q fitted by a damped cosine plus a
    linear drift (the phugoid's start over these 3 s); with the linearisation's
    short-period root.  A record shorter than one period (1.5 s) leaves the
    fitted frequency and damping correlated (sigma -2.06 from 1.5 s against
    -1.83 from 3 s on the same flight)."""
    from scipy.optimize import curve_fit

    tp, cache = trim130
    sp = next(m for m in linear_modes(yankee, tp, options=SHORT, cache=cache).modes if m.name == "short period")
    man = Maneuver(
        velocity=130.0,
        altitude=3000.0,
        density=0.0021751635,
        trim="level",
        thrust="trim",
        alpha_deg=0.0,
        rates_deg_s=(0.0, 3.0, 0.0),
        duration=3.0,
        dt=0.01,
    )
    res = fly(yankee, man, SHORT, cache=cache)
    st = flight_state(res)
    t, q = res.history.time, st["q"]

    def model(t, a, sigma, omega, phase, c, d):
        return a * np.exp(sigma * t) * np.cos(omega * t + phase) + c + d * t

    lam = sp.eigenvalue
    p, _ = curve_fit(model, t, q, p0=[q[0], lam.real, lam.imag, 0.0, 0.0, 0.0])
    return p, lam


def test_short_period_matches_linearisation(short_period_fit):
    """A pitch-rate kick at trim (130 ft/s) oscillates with the short-period root of the
    linearisation within 5 % in frequency and in damping (issue target).  The
    linearisation includes the w-dot derivatives from a forced pitch oscillation of the
    same model; measured: omega 3.301 (marched) vs 3.223 rad/s (-2.4 %), sigma -1.822 vs
    -1.785 1/s (-2.0 %)."""
    p, lam = short_period_fit
    assert abs(p[2] - lam.imag) / lam.imag < 0.05, (p, lam)
    assert abs(p[1] - lam.real) / abs(lam.real) < 0.05, (p, lam)


def test_quasi_steady_linearisation_misses_the_wake_lag(yankee, trim130, short_period_fit):
    """Without the w-dot derivatives the short period is 18 % less damped than the
    marched flight (sigma -1.49 vs -1.83 1/s): the shed wake's and the tail's lag is
    an effect of the unsteady model, which the quasi-steady derivatives leave out."""
    p, _ = short_period_fit
    tp, cache = trim130
    qs = next(
        m
        for m in linear_modes(yankee, tp, options=SHORT, cache=cache, alpha_dot=False).modes
        if m.name == "short period"
    )
    assert abs(p[1] - qs.eigenvalue.real) / abs(p[1]) > 0.1


def test_symmetric_departure_stays_symmetric(yankee, monkeypatch):
    """The whole committed symmetric scenario (rigs/departure_symmetric.toml: 6 s at dt 0.01 s,
    stall penetration and the -15 deg tail step, a stalled wing oscillating): the lateral states
    stay below 1e-9 (they are exact zeros: the arithmetic is mirror-symmetric by construction).
    Where the stalled branch of two inner wing panels ends (2.15 s) the solver's last resort,
    the nearest-branch search, acts; its guesses flip whole mirror groups, so it stays exact."""
    from tests.stall_states import count_nearest_branch
    from tunnel.io.maneuver import load_maneuver

    calls = count_nearest_branch(monkeypatch)
    man, _ = load_maneuver(ROOT / "rigs" / "departure_symmetric.toml")
    res = fly(yankee, man)
    assert len(calls) > 0  # the nearest-branch fallback acted, symmetrically
    assert np.all(res.history.converged)
    assert res.stall_step > 0
    assert res.tail_incidence_deg[-1] == -15.0
    assert np.any(res.history.stalled[-1])
    st = flight_state(res)
    for name in ("phi_deg", "psi_deg", "p", "r", "beta_deg", "y"):
        assert np.max(np.abs(st[name])) < 1e-9, name


def test_the_spread_models_departure_is_the_same_under_round_off(yankee):
    """The seeded departure (rigs/departure_seeded.toml, 4 of its 6 s) under the spread model's
    stated branch rule, the flow's own transient (docs/theory.md section 2), from the committed
    initial speed and from the next float above it (a change of 1.4e-14 ft/s, the size of the
    last-bit differences between hosts' arithmetic: docs/validation.md section 18).  Reference:
    the departure itself; the two must agree far below any physical scale: bank, pitch, yaw,
    angle of attack and sideslip within 1e-8 deg (measured 3.4e-12 deg over the whole 6 s;
    the margin is for the growth of round-off through the unstable departure on other hosts).
    A choice between post-stall solutions made at round-off would move them by degrees: the
    paper model's search, given the same change, converges on another solution at 1.93 s and
    ends the 6 s at a bank of +9.6 deg instead of -10.6 deg (not asserted: that model's picks
    are its known sensitivity, docs/validation.md section 18)."""
    import dataclasses

    from tunnel.io.maneuver import load_maneuver

    man, _ = load_maneuver(ROOT / "rigs" / "departure_seeded.toml")
    man = dataclasses.replace(man, duration=4.0)
    nudged = dataclasses.replace(man, velocity=math.nextafter(man.velocity, math.inf))
    assert nudged.velocity != man.velocity
    options = SolverOptions(stall_model="spread")
    a, b = (flight_state(fly(yankee, m, options)) for m in (man, nudged))
    assert np.max(np.abs(a["phi_deg"])) > 30.0  # it departs: the wing drops (past 30 deg at 2.97 s)
    for name in ("phi_deg", "theta_deg", "psi_deg", "alpha_deg", "beta_deg"):
        assert np.max(np.abs(a[name] - b[name])) < 1e-8, name


def test_dt_convergence(yankee):
    """Convergence study (docs/scripts/flight_dt_study.py, docs/validation.md section 7): the
    paper's entry, tail -9 deg then -15 deg at stall penetration (0.49-0.50 s).  Halving dt
    0.02 -> 0.01 s changes the approach to the stall (t <= 0.45 s) by < 0.05 deg alpha,
    < 0.002 rad/s q, < 0.05 ft/s V (measured 0.016 deg, 0.00016 rad/s, 0.007 ft/s; the next
    halving gives half: first order).  Through the stall and the tail step (the first second)
    the change is < 1.5 deg alpha (measured 1.10 deg, then 0.59 deg at 0.01 -> 0.005 s): the
    stall is detected, and the tail moves, at a step, so the event itself moves by up to dt."""
    out, stall = {}, {}
    for dt in (0.02, 0.01):
        man = Maneuver(tail_incidence_deg=-9.0, schedule=(ControlStep(-15.0, event="stall"),), duration=1.0, dt=dt)
        res = fly(yankee, man, SHORT)
        st = flight_state(res)
        stall[dt] = res.history.time[res.stall_step]
        tc = np.arange(0.0, 1.0001, 0.02)
        out[dt] = {k: np.interp(tc, res.history.time, st[k]) for k in ("alpha_deg", "q", "V")}
    pre = np.arange(0.0, 1.0001, 0.02) <= 0.45 + 1e-9
    d = {k: np.max(np.abs(out[0.02][k] - out[0.01][k])[pre]) for k in ("alpha_deg", "q", "V")}
    assert stall[0.02] == pytest.approx(stall[0.01], abs=0.02)
    assert d["alpha_deg"] < 0.05 and d["q"] < 0.002 and d["V"] < 0.05, d
    assert np.max(np.abs(out[0.02]["alpha_deg"] - out[0.01]["alpha_deg"])) < 1.5


def test_seed_window_and_events(yankee):
    """The seed window starts at stall penetration; the stall time and the roll figures are recorded."""
    from tunnel.flight.free_flight import flight_figures

    man = Maneuver(
        tail_incidence_deg=-11.0, schedule=(ControlStep(-15.0, event="stall"),), seed_steps=5, duration=0.8, dt=0.02
    )
    res = fly(yankee, man, SHORT)
    figs = flight_figures(res)
    assert math.isfinite(figs["t_stall"]) and figs["t_stall"] == pytest.approx(res.stall_step * 0.02)
    assert res.tail_incidence_deg[res.stall_step] == -11.0
    assert res.tail_incidence_deg[res.stall_step + 1] == -15.0
    # the seeded guess makes the solution asymmetric from the stall step on
    cl = res.history.cl[res.stall_step, 0, :8]
    assert np.max(np.abs(cl - cl[::-1])) > 1e-3


# ---------------------------------------------------------------------------- maneuver files


def _write(tmp_path, text):
    p = tmp_path / "m.toml"
    p.write_text('kind = "free-flight"\nunits = "ft-slug-s"\n' + text)
    return p


@pytest.mark.parametrize(
    "text, key",
    [
        ("velocity = 103.0\nbogus = 1\n", "bogus"),
        ("velocity = -3.0\n", "velocity"),
        ('alpha_deg = "ten"\n', "alpha_deg"),
        ('thrust = "jet"\n', "thrust"),
        ("seed_steps = 2.5\n", "seed_steps"),
        ('tail_schedule = [{ event = "spin", tail_incidence_deg = -15.0 }]\n', "tail_schedule[0].event"),
        ('tail_schedule = [{ time = 1.0, event = "stall", tail_incidence_deg = -15.0 }]\n', "tail_schedule[0]"),
        ("tail_schedule = [{ time = 1.0 }]\n", "tail_schedule[0].tail_incidence_deg"),
        ("rates_deg_s = [1.0, 2.0]\n", "rates_deg_s"),
        ('thrust = "constant"\n', "thrust_force"),
    ],
)
def test_maneuver_errors(tmp_path, text, key):
    from tunnel.io.maneuver import load_maneuver

    p = _write(tmp_path, text)
    with pytest.raises(InputError) as err:
        load_maneuver(p)
    assert err.value.key == key
    assert str(err.value).startswith(f"{p}: {key}: ")
    assert "\n" not in str(err.value)


def test_committed_maneuvers_load():
    from tunnel.io.maneuver import load_maneuver

    for name in ("departure_symmetric", "departure_seeded", "departure_sideslip", "trim_130"):
        man, _ = load_maneuver(ROOT / "rigs" / f"{name}.toml")
        assert man.name == name
    man, _ = load_maneuver(ROOT / "rigs" / "departure_seeded.toml")
    assert man.seed_steps == 30 and man.tail_incidence_deg == -9.0
    assert man.schedule[0].event == "stall" and man.schedule[0].tail_incidence_deg == -15.0


def test_cli_fly_writes_run(tmp_path):
    import typer
    from typer.testing import CliRunner

    from tunnel.cli.flight import register
    from tunnel.io.hdf5 import read_run

    app = typer.Typer()
    register(app)
    out = tmp_path / "f.h5"
    r = CliRunner().invoke(
        app,
        [
            "fly",
            str(ROOT / "specimens" / "yankee.toml"),
            "--maneuver",
            str(ROOT / "rigs" / "departure_symmetric.toml"),
            "--duration",
            "0.1",
            "--dt",
            "0.02",
            "--wake-chords",
            "3",
            "--no-png",
            "--out",
            str(out),
        ],
    )
    assert r.exit_code == 0, r.output
    run = read_run(out)
    assert run.rig_kind == "free-flight" and len(run.cases) == 1
    case = run.cases[0]
    for k in ("phi_deg", "theta_deg", "psi_deg", "alpha_deg", "beta_deg", "p", "q", "r", "V", "x", "y", "altitude"):
        assert case.state[k].shape == case.time.shape
    assert np.all(case.controls["tail_incidence_deg"] == -9.0)
    assert math.isnan(case.attrs["t_stall"]) and math.isnan(case.attrs["t_roll_90"])
    bad = _write(tmp_path, "wat = 1\n")
    r = CliRunner().invoke(app, ["fly", str(ROOT / "specimens" / "yankee.toml"), "--maneuver", str(bad)])
    assert r.exit_code == 2 and "wat: unknown key" in r.output


def test_a_flight_that_leaves_the_atmosphere_ends_in_one_line(tmp_path):
    """A maneuver at 1e6 ft/s diverges within a step, out of the ISA's altitudes: ambiance's
    ValueError was a traceback (exit 1).  It is one line now, naming the maneuver file, the time
    and the altitude, exit 2, and no file is written; `density_at` itself refuses an altitude
    outside the model (`tunnel.config.rigs.ALTITUDE_RANGE_M`)."""
    from typer.testing import CliRunner

    from tunnel.cli.main import app
    from tunnel.flight.atmosphere import OutsideAtmosphere, density_at

    with pytest.raises(OutsideAtmosphere, match=r"altitude 300000 ft is outside the standard atmosphere"):
        density_at(300000.0, "ft-slug-s")
    assert density_at(0.0, "ft-slug-s") == pytest.approx(0.0023769, rel=1e-4)  # ISA sea level
    maneuver = tmp_path / "m.toml"
    maneuver.write_text(
        'kind = "free-flight"\nunits = "ft-slug-s"\nvelocity = 1e6\naltitude = 3000.0\nalpha_deg = 10.0\n'
        "tail_incidence_deg = -9.0\nduration = 0.2\ndt = 0.01\n"
    )
    out = tmp_path / "f.h5"
    res = CliRunner().invoke(
        app,
        ["fly", str(ROOT / "specimens" / "yankee.toml"), "--maneuver", str(maneuver), "--no-png", "--out", str(out)],
    )
    assert res.exit_code == 2, res.output
    (line,) = [ln for ln in res.output.strip().splitlines() if not ln.startswith("resources:")]
    assert line.startswith(f"error: {maneuver}: the flight left the atmosphere at t = "), line
    assert line.endswith("nothing written") and not out.exists()
