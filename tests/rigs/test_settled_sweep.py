"""Static sweeps with separation memory settle at each angle (`tunnel.aero.step.settle_separation`,
docs/theory.md section 2, "A static sweep settles at each angle").

References: the settled state is a steady solution of the table's model (its own steady
solve converges at once to it, with f at its static value); below the stall it is the
sweep without memory's solution; the pseudo-step is a numerical parameter only (halving
it does not move the result); an angle that does not settle is reported.
"""

from __future__ import annotations

import numpy as np

from tests.conftest import ROOT
from tunnel.aero.dynamic_stall import SeparationLag, published_time_constants
from tunnel.aero.model import build_model
from tunnel.aero.options import SolverOptions
from tunnel.io.toml import load_specimen
from tunnel.rigs.runs import StaticParameters, run_static


def _spec():
    return load_specimen(ROOT / "specimens" / "basic_wing.toml")


def _settled_sweep(alpha, **options):
    return run_static(
        _spec(),
        StaticParameters(alpha_deg=alpha, direction="up"),
        SolverOptions(stall_model="regularised", separation="memory", **options),
    )


def test_settled_sweep_is_a_steady_solution_of_the_table():
    """A static up-sweep with memory holds each angle until the separation state settles
    (tunnel.aero.step.settle_separation), 8 panels (the paper's mesh), 10-22 deg in 2-deg steps: every angle
    settles and converges; each result is a steady solution of the table's model (its own
    steady solve from it converges at once to the same CL, 1e-9: the Newton tolerance) with
    the separation point at its static value; below the stall (10-12 deg) it is the sweep
    without memory's solution; the symmetric wing stays exactly symmetric (Cl = 0.0)."""
    from tunnel.rigs.march import steady_solve
    from tunnel.rigs.motions import FixedAttitude

    alpha = np.arange(10.0, 23.0, 2.0)
    run = _settled_sweep(alpha)
    below = alpha < 13.0
    table = run_static(
        _spec(), StaticParameters(alpha_deg=alpha[below], direction="up"), SolverOptions(stall_model="regularised")
    )
    assert all(c.attrs["converged"] for c in run.cases)
    assert np.all(run.reduction["Cl"] == 0.0)
    assert np.max(np.abs(run.reduction["CL"][below] - table.reduction["CL"])) < 1e-9
    aero = build_model(_spec(), SolverOptions(stall_model="regularised"), 103.0, run.rig["density"])
    for c in run.cases:
        pose = FixedAttitude(np.radians([c.attrs["alpha_deg"]]), np.zeros(1), np.zeros((1, 3)), 103.0).pose(0.0)
        a_eff = np.radians(c.panels["alpha_eff_deg"][-1:])
        again = steady_solve(aero, pose, run.rig["density"], guess=(a_eff, c.panels["gamma"][-1:]))
        assert again.solution.converged[0] and again.solution.iterations[0] <= 2
        assert abs(again.coefficients["CL"][0] - c.coefficients["CL"][-1]) < 1e-9
        f_st = aero_lag(aero).initial_state(aero.section_index, a_eff)
        assert np.max(np.abs(c.panels["separation"][-1:] - f_st)) < 1e-12
    assert np.max(run.reduction["CL"]) - run.reduction["CL"][-1] > 0.2  # through the stall


def aero_lag(aero):
    return SeparationLag(aero.sections, published_time_constants())


def test_settled_sweep_does_not_depend_on_its_pseudo_step(monkeypatch):
    """Halving the settle's pseudo-step (0.25 -> 0.125 reference chords) and tightening its
    tolerance tenfold lands every angle of the 8-panel sweep (14-22 deg in 2-deg steps:
    through the attached branch's fold and two partly stalled plateaus) on the same steady
    solution: CL within 1e-6 (the settle tolerance's reach, 1e-5 in f)."""
    from tunnel.aero import step as step_module

    alpha = np.arange(14.0, 23.0, 2.0)
    a = _settled_sweep(alpha).reduction["CL"]
    monkeypatch.setattr(step_module, "SETTLE_STEP", 0.125)
    monkeypatch.setattr(step_module, "SETTLE_TOLERANCE", 1e-6)
    b = _settled_sweep(alpha).reduction["CL"]
    assert np.max(np.abs(a - b)) < 1e-6


def test_an_unsettled_angle_is_reported(monkeypatch):
    """An angle whose separation state has not settled within SETTLE_MAX_STEPS pseudo-steps
    is flagged unconverged (with 3 allowed: every post-stall angle), not one whose sections
    all stay on the table's attached line (f_st = 1 up to 8 deg of alpha_eff, so that the
    state is at rest from the first pseudo-step)."""
    from tunnel.aero import step as step_module

    monkeypatch.setattr(step_module, "SETTLE_MAX_STEPS", 3)
    run = _settled_sweep(np.array([2.0, 4.0, 18.0, 20.0]))
    assert [c.attrs["converged"] for c in run.cases] == [True, True, False, False]


def test_settle_at_the_fold_does_not_flip_flop():
    """The basic wing at 32 panels, swept up in 0.25-deg steps to the attached branch's fold
    (14-15 deg): every angle settles.  With the smoothing coefficient of the angles before
    each pseudo-step and no lag, 14.75 and 15 deg did not: the coefficient fed back on the
    next pseudo-step's angles, and the separation state alternated between two states
    (1e-2 in f every pseudo-step for all 2000 pseudo-steps, docs/validation.md section 10).
    With the coefficient relaxing with the separation lag the loop gain per pseudo-step is
    1 - exp(-ds / tau1) = 0.08 of it, and the state settles."""
    spec = _spec().with_uniform_panels(0, 16)
    alpha = np.concatenate([np.arange(0.0, 14.0, 1.0), np.arange(14.0, 15.01, 0.25)])
    run = run_static(
        spec,
        StaticParameters(alpha_deg=alpha, direction="up"),
        SolverOptions(stall_model="regularised", separation="memory"),
    )
    assert all(c.attrs["converged"] for c in run.cases)
    assert run.cases[-1].panels["stalled"][-1].any()  # past the section's stall
