"""Separation with memory in the step (`--separation memory`, docs/theory.md section 2).

References: the quasi-static limit (tau1 = tau2 = 0 is the table, so the run is
the table's run); the analytic Jacobian against central differences; exact
mirror symmetry (docs/theory.md section 2); and in the 2-D limit (the elliptic
AR 100 wing of tests/aero/test_verification_unsteady.py) the standalone model's own
expectations (tests/aero/test_dynamic_stall.py, Hansen, Gaunaa & Madsen, Risoe-R-1354,
2004): a pitch loop through the stall above the static curve on the upstroke and
below it on the downstroke, and a slow pitch within the first-order expansion
cl - cl_st = -(tau1 + tau2) f_st' (cl_inv - cl_fs) dalpha/ds of the static curve.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from tests.conftest import ROOT
from tests.jacobians import central_differences
from tests.wings import elliptic_wing
from tunnel.aero import dynamic_stall, kernels, lifting_line, recovery
from tunnel.aero.dynamic_stall import SeparationLag, StepMemory, TimeConstants, published_time_constants
from tunnel.aero.geometry import discretize
from tunnel.aero.influence import induce_call_by_call, kinematic_velocity
from tunnel.aero.model import build_model
from tunnel.aero.options import SolverOptions
from tunnel.aero.stall_model import SharedSeparation, memory_coefficient
from tunnel.aero.wake import initial_wake
from tunnel.io.toml import load_specimen
from tunnel.rigs.march import Prescribed, march
from tunnel.rigs.motions import PitchOscillation, RollOscillation
from tunnel.rigs.runs import OscillationParameters, StaticParameters, run_oscillation, run_static
from tunnel.sections.files import read_section_csv


@pytest.fixture
def numpy_path(monkeypatch):
    """The numpy reference path for the rest of the test (the table's run on the same path)."""
    monkeypatch.setattr(kernels, "_MODULE", False)


def _spec():
    return load_specimen(ROOT / "specimens" / "basic_wing.toml")


def _same_cases(a, b):
    for x, y in zip(a.cases, b.cases, strict=True):
        for name in x.coefficients:
            assert np.array_equal(x.coefficients[name], y.coefficients[name]), name
        for name in ("gamma", "alpha_eff_deg", "cl", "stalled"):
            assert np.array_equal(x.panels[name], y.panels[name]), name
        assert np.array_equal(x.solver["iterations"], y.solver["iterations"])


def test_option_is_checked_and_recorded():
    assert SolverOptions().separation == "static"
    with pytest.raises(ValueError, match="separation"):
        SolverOptions(separation="dynamic")
    assert build_model(_spec(), SolverOptions(), 103.0, 0.002377).separation_lag is None


@pytest.mark.parametrize("stall_model", ["paper", "regularised"])
def test_zero_time_constants_give_the_tables_run(numpy_path, monkeypatch, stall_model):
    """tau1 = tau2 = 0: f = f_st(alpha_new) exactly and the lift is the table's bit for bit
    (tests/aero/test_dynamic_stall.py), so under the paper model a pitch oscillation through the
    stall (15 +- 10 deg, the basic wing) is the table's run bit for bit on the numpy path, and
    a static sweep (which settles at each angle) the table's sweep to the Newton tolerance; the
    memory run records f, the static f_st of its angles.  (The regularised model's runs are not
    the table's even at tau = 0: with memory its smoothing coefficient is the state's before the
    step, `lifting_line.Evaluator.step_coefficient`, docs/theory.md section 2, and where the
    table's model jumps at a fold the two land on different branches.  The
    separation memory keeps the table's bits without the lag: the test of
    `separation="static"` against the code before the option is the HDF5 comparison of
    docs/validation.md section 10.)"""
    monkeypatch.setattr(dynamic_stall, "published_time_constants", lambda: TimeConstants(0.0, 0.0))
    spec = _spec()
    osc = OscillationParameters(
        kind="pitch-osc", alpha_deg=np.array([15.0]), amplitude_deg=10.0, frequency_hz=1.0, cycles=2, steps_per_cycle=16
    )
    table = run_oscillation(spec, osc, SolverOptions(wake_chords=4.0, stall_model=stall_model))
    memory = run_oscillation(spec, osc, SolverOptions(wake_chords=4.0, stall_model=stall_model, separation="memory"))
    assert np.max(memory.cases[0].panels["alpha_eff_deg"]) > 17.0  # through the drop
    if stall_model == "paper":
        _same_cases(table, memory)
    assert "separation" not in table.cases[0].panels
    lag = SeparationLag(build_model(spec, SolverOptions(), 103.0, 0.002377).sections)
    c = memory.cases[0]
    # (the file's angles are in degrees: the round trip costs 1e-16 rad, times |f_st'| < 10)
    f_st = lag.initial_state(0, np.radians(c.panels["alpha_eff_deg"]))
    assert np.max(np.abs(c.panels["separation"] - f_st)) < 1e-13 and np.min(f_st) < 0.5
    assert memory.rig["separation"] == "memory" and table.rig["separation"] == "static"
    # a static sweep with memory settles at each angle (tunnel.aero.step.settle_separation); with
    # tau1 = 0 its first pseudo-step is the table's solve from the same continuation guess and
    # the state is then at rest: the same solution, to the Newton tolerance (the final solve
    # restarts from the converged state, so the bits need not agree)
    sweep = StaticParameters(alpha_deg=np.arange(12.0, 21.0, 2.0), direction="up")
    a = run_static(spec, sweep, SolverOptions(stall_model=stall_model))
    b = run_static(spec, sweep, SolverOptions(stall_model=stall_model, separation="memory"))
    assert all(c.attrs["converged"] for c in b.cases)
    if stall_model == "paper":
        for name in ("CL", "Cl", "Cm"):
            assert np.max(np.abs(a.reduction[name] - b.reduction[name])) < 1e-9, name


def _memory_state(stall_model, seed=3):
    """The basic wing at 12 panels in roll at 16-18 deg, its influence, a random state past the
    stall and a separation state before the step (f between f_st and 1: lagging behind a
    pitch-up), with the published constants."""
    spec = _spec().with_uniform_panels(0, 6)
    aero = build_model(
        spec, SolverOptions(stall_model=stall_model, wake_chords=2.0, separation="memory"), 103.0, 0.002377
    )
    rig = RollOscillation(np.radians(np.array([16.0, 17.0, 18.0])), np.radians(15.0), 2 * np.pi * 0.3, 103.0)
    pose = rig.pose(0.4)
    dt = spec.reference_chord / (4 * 103.0)
    wake = initial_wake(aero, pose, dt, True)
    speed = np.sqrt(np.sum(pose.velocity**2, axis=1))
    kin, shed, A, v = induce_call_by_call(aero, None, pose, wake, dt, speed, False)
    n = aero.lattice.n_panels
    rng = np.random.default_rng(seed)
    alpha = np.radians(rng.uniform(15.5, 22.0, size=(3, n)))
    g = rng.uniform(0.8, 1.6, size=(3, n))
    alpha_old = alpha - np.radians(rng.uniform(0.2, 1.0, size=(3, n)))
    lag = aero.separation_lag
    f_st = lag.initial_state(aero.section_index, alpha_old)
    f_old = f_st + rng.uniform(0.2, 0.8, size=(3, n)) * (1.0 - f_st)
    ds = np.full((3, n), 0.25)
    memory = StepMemory(
        lag,
        aero.section_index,
        f_old,
        alpha_old,
        ds,
        memory_coefficient(aero.system, lag, alpha_old, ds),
        SharedSeparation(aero.system) if stall_model == "spread" else None,
    )
    return aero, lifting_line.Evaluator(aero.system, v[:, :n], A[:, :n], speed, memory), g, alpha


@pytest.mark.parametrize("stall_model", ["paper", "regularised", "spread"])
def test_jacobian_with_memory_matches_finite_differences(stall_model):
    """The analytic Jacobian with the lift of the advanced state (its total derivative, the
    state's response included) against central differences, h = 1e-6: within 1e-6 of the
    largest entry (truncation h^2 |F'''| ~ 1e-11, round-off 1e-16 / h ~ 1e-10; away from the
    section table's knots, where the curve is only C1, no sample lies within h).  The
    state's response matters: the Jacobian with f held fixed differs by more than that.
    Under the spread model the lag's input is the shared separation point, so each panel's
    lift depends on the angles of its neighbours on the surface: the off-diagonal
    d cl_i / d alpha_j are checked too, and they are not zero (they are under the others)."""
    aero, ev, g, alpha = _memory_state(stall_model)
    n = g.shape[1]
    f1, f2, aux = ev.residual(g, alpha)
    J = ev.jacobian(aux, slice(None), alpha)
    fd = central_differences(ev, g, alpha, h=1e-6)
    assert fd.shape == J.shape
    assert np.max(np.abs(J - fd)) < 1e-6 * np.max(np.abs(J))
    # the lift differs from the table's, and so does the slope
    cl_t, dcl_t, _, _ = aero.sections.evaluate(aero.section_index, alpha)
    assert np.max(np.abs(aux[4] - cl_t)) > 0.05
    frozen = aero.separation_lag.kirchhoff.lift(aero.section_index, alpha, ev.memory.section_lift(alpha)[2])[1]
    assert np.max(np.abs(aux[5] - frozen)) > 0.1
    off = J[:, :n, n:].copy()
    off[:, np.arange(n), np.arange(n)] = 0.0
    assert (np.max(np.abs(off)) > 1e-3 * np.max(np.abs(J))) == (stall_model == "spread")


def test_memory_is_mirror_exact_through_the_stall():
    """Symmetric pitch oscillation 15 +- 10 deg of the basic wing with memory (paper,
    regularised and spread): Cl = Cn = CY = 0.0 exactly at every step, and the circulation and the
    separation point are mirror-symmetric bit for bit."""
    spec = _spec()
    lat = discretize(spec)
    osc = OscillationParameters(
        kind="pitch-osc", alpha_deg=np.array([15.0]), amplitude_deg=10.0, frequency_hz=1.0, cycles=2, steps_per_cycle=16
    )
    for model in ("paper", "regularised", "spread"):
        run = run_oscillation(spec, osc, SolverOptions(wake_chords=4.0, stall_model=model, separation="memory"))
        c = run.cases[0]
        assert c.attrs["converged"]
        for name in ("Cl", "Cn", "CY"):
            assert np.all(c.coefficients[name] == 0.0), name
        for name in ("gamma", "separation"):
            v = c.panels[name]
            assert np.array_equal(v[:, lat.pairs[:, 0]], v[:, lat.pairs[:, 1]]), name
        f = c.panels["separation"]
        assert np.min(f) < 0.5 and np.max(f) <= 1.0  # the lag is working through the stall


def _two_d_pitch(k, separation, steps, cycles):
    """The elliptic AR 100 wing (4 panels per half, the basic wing's section) in pitch about
    its quarter chord, 15 +- 10 deg at k = omega c / 2V, 8-chord wake: the last cycle's
    (alpha_eff, cl, f) of a root panel, CL, and each step's ds = V dt / c there (V the
    kinematic speed at the control point in the section plane, as the step takes it)."""
    sec = read_section_csv(ROOT / "specimens" / "sections" / "naca_64_2-415.csv", "naca_64_2_415")
    spec = elliptic_wing(100.0, 4, span=100.0, section=sec)
    aero = build_model(spec, SolverOptions(core_radius=0.0, separation=separation), 1.0, 1.0)
    c = spec.reference_chord
    omega = 2 * k / c
    rig = PitchOscillation(np.radians(np.array([15.0])), np.radians(10.0), omega, 1.0)
    dt = 2 * math.pi / omega / steps
    hist = march(Prescribed(aero, rig, dt, 1.0), np.arange(cycles * steps + 1) * dt)
    assert hist.converged.all()
    last = slice((cycles - 1) * steps, None)
    p = 4  # a root panel
    f = None if hist.separation is None else hist.separation[last, 0, p]
    kin = np.array([kinematic_velocity(aero, pose)[0, p] for pose in hist.poses[last]])
    vn = np.hypot(kin @ aero.chord_dir[p], kin @ aero.normal[p])
    return (
        hist.alpha_eff[last, 0, p],
        hist.cl[last, 0, p],
        f,
        hist.coefficients["CL"][last, 0],
        vn * dt / aero.chord[p],
        aero,
    )


def test_two_d_pitch_loop_through_the_stall():
    """15 +- 10 deg at k = 0.1 (60 steps a cycle, 3 cycles), the published constants: the
    section's loop has the standalone model's dynamic-stall shape (tests/aero/test_dynamic_stall.py):
    cl above the static cl_max (1.65) by a clear margin, upstroke above and downstroke below
    the static curve through the drop (16-19 deg), a loop of positive area; the wing's CL
    peaks above the table run's.  And the recorded f is the standalone model driven by the
    run's own effective angles (the state is carried from step to step)."""
    alpha, cl, f, CL, ds, aero = _two_d_pitch(0.1, "memory", 60, 3)
    _, _, _, CL_table, _, _ = _two_d_pitch(0.1, "static", 60, 3)
    cl_st = aero.sections.evaluate(0, alpha)[0]
    up = np.gradient(alpha) > 0
    assert cl.max() > 1.65 + 0.1
    assert np.sum(0.5 * (cl[1:] + cl[:-1]) * np.diff(alpha)) > 0.02
    band = (np.degrees(alpha) > 16.0) & (np.degrees(alpha) < 19.0)
    assert band.sum() >= 4
    assert np.all(cl[band & up] > cl_st[band & up])
    assert np.all(cl[band & ~up] < cl_st[band & ~up])
    assert CL.max() > CL_table.max() + 0.05
    lag = SeparationLag(aero.sections, published_time_constants())
    cl_re, _, f_re = lag.section_lift(0, f[:-1], alpha[:-1], alpha[1:], ds[1:])
    assert np.max(np.abs(f_re - f[1:])) < 1e-12 and np.max(np.abs(cl_re - cl[1:])) < 1e-12


def test_two_d_slow_pitch_is_first_order_in_the_rate():
    """k = 0.002 and 0.004 (100 steps a cycle: ds = 16 and 7.9 chords; the standalone model's
    step is exact for a linear input, tests/aero/test_dynamic_stall.py): the section's departure
    from the static curve halves with the rate, and follows
    the first-order expansion -(tau1 + tau2) f_st' (cl_inv - cl_fs) dalpha/ds to 10 % away from
    the kinks of f_st (the rate from the run's own effective angles, central differences)."""
    c = published_time_constants()
    dev = []
    for k in (0.002, 0.004):
        alpha, cl, _, _, ds, aero = _two_d_pitch(k, "memory", 100, 2)
        st = aero.separation_lag.kirchhoff.static(0, alpha)
        rate = np.gradient(alpha) / ds
        pred = -(c.tau1 + c.tau2) * st.df * st.delta * rate
        deg = np.degrees(alpha)
        smooth = ((deg > 9.5) & (deg < 14.5)) | ((deg > 20.0) & (deg < 24.0))
        smooth[[0, -1]] = False
        err = np.max(np.abs(cl - st.cl - pred)[smooth]) / np.max(np.abs(pred[smooth]))
        dev.append((np.max(np.abs(cl - st.cl)), err))
    print(dev)
    assert dev[0][0] / dev[1][0] == pytest.approx(0.5, abs=0.05)
    assert dev[1][1] < 0.1 and dev[0][1] < dev[1][1]


def test_cli_separation_option(tmp_path):
    """`--separation` reaches the solver, the file (/rig attribute, panels/separation) and the
    figures (the separation point through the cycle); a bad value is one line naming the
    option, exit 2, nothing written."""
    from typer.testing import CliRunner

    from tunnel.cli.main import app
    from tunnel.io.hdf5 import read_run

    spec = str(ROOT / "specimens" / "basic_wing.toml")
    bad = tmp_path / "bad.h5"
    res = CliRunner().invoke(app, ["static", spec, "--alpha", "4", "--separation", "lagged", "--out", str(bad)])
    assert res.exit_code == 2 and "Traceback" not in res.output
    assert "--separation" in res.output and len(res.output.strip().splitlines()) == 1 and not bad.exists()
    out = tmp_path / "ok.h5"
    res = CliRunner().invoke(
        app,
        [
            "pitch-osc",
            spec,
            "--alpha",
            "10",
            "--cycles",
            "2",
            "--steps-per-cycle",
            "8",
            "--wake-chords",
            "2",
            "--separation",
            "memory",
            "--out",
            str(out),
        ],
    )
    assert res.exit_code == 0, res.output
    assert (tmp_path / "ok-separation-cycle.png").is_file()  # the separation point's figure
    run = read_run(out)
    assert run.rig["separation"] == "memory"
    f = run.cases[0].panels["separation"]
    assert f.shape == run.cases[0].panels["gamma"].shape and np.all((f >= 0.0) & (f <= 1.0))


def test_campaign_carries_the_solver_options(tmp_path):
    """A campaign run's stall_model and separation are solver options of its tasks (the batch
    builds `SolverOptions` from them), and a bad value names the campaign key."""
    from tunnel.campaign.plan import load_campaign, plan
    from tunnel.io.toml import InputError

    text = (
        f'name = "c"\nroot = "{ROOT.as_posix()}"\nout = "{(tmp_path / "out").as_posix()}"\n'
        'specimens = ["specimens/basic_wing.toml"]\npng = false\n\n[[runs]]\nrig = "rigs/roll_osc.toml"\n'
        'alpha_deg = [10]\nstall_model = "regularised"\nseparation = "{sep}"\n'
    )
    p = tmp_path / "c.toml"
    p.write_text(text.replace("{sep}", "memory"), encoding="utf-8")
    (task,) = plan(load_campaign(p))
    assert SolverOptions(**task.options) == SolverOptions(stall_model="regularised", separation="memory")
    assert "separation" not in task.params and "stall_model" not in task.params
    p.write_text(text.replace("{sep}", "lagged"), encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_campaign(p)
    assert info.value.key == "runs[0].separation"


def test_with_memory_the_smoothing_coefficient_is_a_state_of_the_step():
    """Regularised with memory: the smoothing coefficient of an unsteady step is a state
    known before it, a constant of the step like the separation state, so the residual's
    smoothing term is linear in the circulation within the step.  Without a coefficient
    state (after a steady step) it is the table's k c^2 m at ``memory.alpha_old``; with one
    it relaxes from it towards that value with the separation lag over the step,
    mu_old e + target (1 - e), e = exp(-ds / tau1) (docs/theory.md section 2).  (Taken at the
    new angles, the term's steep dependence on the angle past the stall left Newton on a
    non-zero minimum of the residual; taken at the old angles without the lag, the
    coefficient fed back on the next step's angles within the step and a held attitude
    flip-flopped between two states, docs/validation.md section 10.)"""
    aero, ev, g, alpha = _memory_state("regularised")
    mu, dmu = ev.step_coefficient(alpha, *ev.lift(alpha), slice(None))
    a_old = ev.memory.alpha_old
    cl_old, dcl_old, _, _ = aero.sections.evaluate(aero.section_index, a_old)
    target = ev.smoothing_coefficient(a_old, cl_old, dcl_old, derivative=False)[0]
    assert np.array_equal(mu, target)
    assert np.all(dmu == 0.0) and np.any(mu > 0.0)
    mu_old = np.random.default_rng(5).uniform(0.0, 2.0, size=target.shape) * np.max(target)
    lag, ds = ev.memory.lag, ev.memory.ds
    lagged = lifting_line.Evaluator(
        aero.system,
        ev.v_fixed,
        ev.A,
        ev.v_ref,
        dataclasses.replace(ev.memory, mu=memory_coefficient(aero.system, lag, a_old, ds, mu_old)),
    )
    e = np.exp(-ds / published_time_constants().tau1)
    mu_lag, dmu_lag = lagged.step_coefficient(alpha, *lagged.lift(alpha), slice(None))
    assert np.allclose(mu_lag, mu_old * e + target * (1.0 - e), rtol=1e-14, atol=0.0)
    assert np.all(dmu_lag == 0.0)
    held = memory_coefficient(aero.system, lag, a_old, ds, target)  # a held attitude's fixed point
    assert np.allclose(held, target, rtol=1e-15, atol=0.0)
    no_lag = SeparationLag(aero.sections, TimeConstants(0.0, 0.0))
    assert np.array_equal(memory_coefficient(aero.system, no_lag, a_old, ds, mu_old), target)
    # the residual moves with the new angles only through the lift (F1) and F2
    f1, _, _ = ev.residual(g, alpha)
    f1_other, _, _ = ev.residual(g, alpha + np.radians(0.5))
    plain = lifting_line.Evaluator(
        dataclasses.replace(aero.system, smoothing=0.0), ev.v_fixed, ev.A, ev.v_ref, ev.memory
    )
    p1, _, _ = plain.residual(g, alpha)
    p1_other, _, _ = plain.residual(g, alpha + np.radians(0.5))
    assert np.max(np.abs((f1 - p1) - (f1_other - p1_other))) < 1e-13


def test_regularised_roll_with_memory_needs_no_fallback(monkeypatch):
    """The basic wing at 32 panels in the forced roll at 18 deg (rigs/roll_osc.toml's 15 deg
    at 0.3 Hz, two cycles of 60 steps), regularised with memory: Newton alone converges every
    step with memory, with neither the relaxation fallback nor the nearest-branch retry (with
    the smoothing coefficient at the new angles this run fell to both from the first cycle on).
    The steady start at step 0 is the table's solve, without memory, and may need them.  (The
    guess's part, measured at 64 panels and 16 deg in docs/validation.md section 10, is
    `test_with_memory_the_guess_is_the_previous_solution`: that run's steady start alone takes
    45 s.)"""
    n_panels, alpha0, n_steps = 32, 18.0, 120
    calls = {"relax": 0, "nearest": 0}
    relax, nearest = lifting_line._relax, recovery.nearest_branch

    def counted_relax(ev, *a, **k):
        calls["relax"] += ev.memory is not None
        return relax(ev, *a, **k)

    def counted_nearest(*a, **k):
        calls["nearest"] += (a[9] if len(a) > 9 else k.get("memory")) is not None
        return nearest(*a, **k)

    monkeypatch.setattr(lifting_line, "_relax", counted_relax)
    monkeypatch.setattr(recovery, "nearest_branch", counted_nearest)
    spec = _spec().with_uniform_panels(0, n_panels // 2)
    rig = OscillationParameters(kind="roll-osc")
    aero = build_model(spec, SolverOptions(stall_model="regularised", separation="memory"), rig.velocity, rig.density)
    motion = RollOscillation(
        np.radians(np.array([alpha0])), np.radians(rig.amplitude_deg), 2 * np.pi * rig.frequency_hz, rig.velocity
    )
    dt = 1.0 / (rig.frequency_hz * 60)
    hist = march(Prescribed(aero, motion, dt, rig.density), np.arange(n_steps + 1) * dt)
    assert hist.converged.all()
    assert np.degrees(hist.alpha_eff.max()) > 17.0  # well past the stall (15 deg)
    assert calls == {"relax": 0, "nearest": 0}


def test_with_memory_the_guess_is_the_previous_solution():
    """An unsteady step after a step with a separation state starts Newton from the previous
    solution as it is; with tau1 = 0 (no memory), or without a state, from the paper's rule
    (stalled panels at the deep stall)."""
    from tunnel.aero import guesses
    from tunnel.aero.step import StepResult

    aero, ev, g, alpha = _memory_state("paper")
    n = alpha.shape[1]
    sol = lifting_line.LiftingLineSolution(
        g * ev.scale, alpha, *ev.lift(alpha), ev.v_fixed, np.ones(3, bool), np.zeros(3), np.zeros(3, int)
    )
    stalled = alpha > aero.stall_pos
    assert stalled.any()
    f = aero.separation_lag.initial_state(aero.section_index, alpha)
    prev = StepResult(sol, np.zeros((3, 3)), np.zeros((3, 3)), {}, stalled, np.zeros((3, n, 2, 3)), f)
    speed = np.full(3, 103.0)
    a, c = guesses.guess(aero, prev, None, speed)
    assert np.array_equal(a, alpha) and np.array_equal(c, sol.circulation)
    table = dataclasses.replace(aero, separation_lag=None)
    a_t, _ = guesses.guess(table, dataclasses.replace(prev, separation=None), None, speed)
    deep = np.broadcast_to(aero.deep_pos, alpha.shape)
    assert np.array_equal(a_t[stalled], deep[stalled]) and np.array_equal(a_t[~stalled], alpha[~stalled])
    instant = dataclasses.replace(aero, separation_lag=SeparationLag(aero.sections, TimeConstants(0.0, 0.0)))
    assert np.array_equal(guesses.guess(instant, prev, None, speed)[0], a_t)
