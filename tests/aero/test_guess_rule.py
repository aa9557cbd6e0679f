"""A step's starting guess (`tunnel.aero.guesses.guess`, docs/theory.md section 6): the paper's
rule where the section lift is the table's (the paper's and the regularised model), the previous
solution under the spread model.

References: the rule itself (which panels move, which circulation goes with the angles), and a
time-step study of the spread model past the stall.  The study's bound is the one the roll
damping meets below the stall, where the scheme is first order in the step: 3.0 % from 60 to
120 steps per cycle (docs/validation.md section 5).  With the paper's rule the spread model's
damping on the tip-resolving wing at 24 deg moved by 13 % from 60 to 120 steps and by 15 % more
to 240: the rule, not the step, set the answer.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import ROOT
from tunnel.aero import guesses
from tunnel.aero.model import build_model
from tunnel.aero.options import SolverOptions
from tunnel.io.toml import load_specimen
from tunnel.rigs.runs import OscillationParameters, run_oscillation


class _Previous:
    """The fields of a `tunnel.aero.step.StepResult` that `guess` reads."""

    def __init__(self, alpha, gamma, velocity, stalled):
        self.solution = type("S", (), {"alpha_eff": alpha, "circulation": gamma, "velocity": velocity})()
        self.stalled = stalled
        self.separation = None


def _previous(model):
    """Two cases of the basic wing: the first with no panel stalled, the second with its
    right tip panel past the stall; circulations that are not the table's at the angles."""
    n = model.lattice.n_panels
    alpha = np.radians(np.stack([np.full(n, 6.0), np.full(n, 8.0)]))
    alpha[1, -1] = model.stall_pos[-1] + np.radians(9.0)
    gamma = np.stack([np.linspace(1.0, 2.0, n), np.linspace(2.0, 3.0, n)])
    velocity = np.zeros((2, n, 3))
    velocity[..., 0] = -100.0
    stalled = np.zeros((2, n), dtype=bool)
    stalled[1, -1] = True
    return _Previous(alpha, gamma, velocity, stalled)


@pytest.mark.parametrize("stall_model", ["paper", "spread", "regularised"])
def test_the_paper_rule_with_the_tables_lift_the_previous_solution_under_the_spread_model(stall_model):
    spec = load_specimen(ROOT / "specimens" / "basic_wing.toml")
    model = build_model(spec, SolverOptions(stall_model=stall_model), 103.0, 0.002377)
    prev = _previous(model)
    speed = np.full(2, 100.0)
    alpha, gamma = guesses.guess(model, prev, None, speed)
    table = guesses.circulation_for(model, alpha, np.full(alpha.shape, 100.0))
    # no panel stalled: the paper's guess, whatever the model (bit for bit)
    assert np.array_equal(alpha[0], prev.solution.alpha_eff[0])
    assert np.array_equal(gamma[0], table[0])
    if stall_model != "spread":
        assert guesses.moves_stalled(model)
        assert alpha[1, -1] == model.deep_pos[-1]  # moved to the deep stall
        assert np.array_equal(alpha[1, :-1], prev.solution.alpha_eff[1, :-1])
        assert np.array_equal(gamma[1], table[1])  # the table's circulation at those angles
    else:
        assert not guesses.moves_stalled(model)
        assert np.array_equal(alpha[1], prev.solution.alpha_eff[1])
        assert np.array_equal(gamma[1], prev.solution.circulation[1])
    # the asymmetric seed is the paper's under every model
    seeded_alpha, seeded_gamma = guesses.guess(model, prev, None, speed, asymmetric=True)
    assert np.array_equal(seeded_gamma, guesses.circulation_for(model, seeded_alpha, np.full(alpha.shape, 100.0)))


def test_the_spread_model_past_the_stall_converges_in_the_time_step():
    """The tip-resolving basic wing (specimens/basic_wing_tips.toml, 36 panels) under the spread
    model rolled at 24 deg: Clp + Clbetadot sin(alpha) at 60 and 120 steps per cycle within the
    first-order scheme's 3.0 % (module docstring; measured 0.46 %, -0.03255 and -0.03240), every
    step converged."""
    spec = load_specimen(ROOT / "specimens" / "basic_wing_tips.toml")
    damping = []
    for steps in (60, 120):
        rig = OscillationParameters(
            "roll-osc", alpha_deg=np.array([24.0]), cycles=3, steps_per_cycle=steps, discard_cycles=1
        )
        run = run_oscillation(spec, rig, SolverOptions(stall_model="spread"))
        assert np.all(run.cases[0].solver["converged"])
        damping.append(float(run.reduction["Clp_plus_Clbetadot_sin_alpha"][0]))
    assert abs(damping[1] - damping[0]) <= 0.03 * abs(damping[1]), damping


def test_a_step_the_previous_solution_cannot_reach_is_solved_from_the_papers_guess():
    """The basic wing at 32 uniform panels under the spread model rolled at 24 deg, 120 steps
    per cycle: from the previous solution every retry and every flip of one step in each half
    cycle ended on a residual of 7.7e-4 (steps 52, 112, 172, 232); solved again from the paper's
    guess of it (`tunnel.aero.recovery.solve_system`'s last resort) each converges, as every step
    did under the paper's rule.  Under the search rule, whose chain this is (the spread model's
    own rule, the transient, converges those steps before the chain: docs/notes/solver.md
    section 11)."""
    spec = load_specimen(ROOT / "specimens" / "basic_wing.toml").with_uniform_panels(0, 16)
    rig = OscillationParameters("roll-osc", alpha_deg=np.array([24.0]), cycles=2, steps_per_cycle=120, discard_cycles=1)
    run = run_oscillation(spec, rig, SolverOptions(stall_model="spread", branch_rule="search"))
    solver = run.cases[0].solver
    assert np.all(solver["converged"]), np.nonzero(~np.asarray(solver["converged"]))[0]
