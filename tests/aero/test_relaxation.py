"""The relaxation fallback judged from its residual history (`tunnel.aero.lifting_line._relax`).

Reference: the classical fixed-point iteration Gamma -> alpha_eff -> cl -> Gamma is unstable
where the section's lift slope is negative (docs/theory.md, "Solver"), so past the stall it can
diverge or cycle; a relaxation that does is abandoned at its least-residual iterate, and one that
converges runs as it always did.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import ROOT
from tunnel.aero import lifting_line
from tunnel.aero.model import build_model
from tunnel.aero.options import SolverOptions
from tunnel.io.toml import load_specimen
from tunnel.rigs.runs import OscillationParameters


def _diverging_state():
    """tests/data/relaxation_divergence.npz (make_relaxation_divergence.py): where Newton left a
    step of the 36-panel spread roll at 24 deg, the model, the evaluator and Newton's state."""
    data = np.load(ROOT / "tests" / "data" / "relaxation_divergence.npz")
    params = OscillationParameters(kind="roll-osc", alpha_deg=np.array([24.0]))
    model = build_model(
        load_specimen(ROOT / "specimens" / "basic_wing_tips.toml"),
        SolverOptions(stall_model="spread"),
        params.velocity,
        params.density,
    )
    ev = lifting_line.Evaluator(model.system, data["v_fixed"], data["influence"], data["speed"])
    return model, ev, data["g"].copy(), data["alpha"].copy()


def _relaxed(ev, system, g, alpha, sweeps=400, omega=0.15):
    f1, f2, aux = ev.residual(g, alpha)
    state = [g.copy(), alpha.copy(), f1, f2, aux, lifting_line._norm(f1, f2)]
    its = np.zeros(g.shape[0], dtype=int)
    start = state[5].copy()
    lifting_line._relax(ev, system, state, its, np.arange(g.shape[0]), sweeps, omega)
    return start, state, its


def test_a_diverging_relaxation_is_abandoned_at_its_best_iterate(monkeypatch):
    """From Newton's stalled state the classical iteration diverges (left to run its 400 sweeps
    it ends at more than 100 times the residual it started from: the state Newton then starts
    from is farther from a solution than the one it left); judged from its residual history it
    stops within the patience and returns the least-residual iterate it saw, the starting one,
    bit for bit."""
    model, ev, g, alpha = _diverging_state()
    start, state, its = _relaxed(ev, model.system, g, alpha)
    assert its[0] < lifting_line.RELAX_PATIENCE
    assert state[5][0] == start[0]
    assert np.array_equal(state[0], g) and np.array_equal(state[1], alpha)
    monkeypatch.setattr(lifting_line, "RELAX_DIVERGED", np.inf)
    monkeypatch.setattr(lifting_line, "RELAX_PATIENCE", 10**9)
    start, unjudged, its = _relaxed(ev, model.system, g, alpha)
    assert its[0] == 400 and unjudged[5][0] > 100.0 * start[0]


@pytest.mark.parametrize("name, n_half, alpha_deg", [("spread_kink_step", 8, 14.0), ("spread_tip_fold", 16, 30.0)])
def test_a_converging_relaxation_runs_as_before(name, n_half, alpha_deg, monkeypatch):
    """The stored fold steps of tests/aero/test_spread.py, whose relaxations rise (by 3.5x and
    8x) before they converge: the judged relaxation gives the same solve, bit for bit, as the
    one left to run (the rules never fire on them)."""
    from tests.aero.test_spread import _stored_roll_step

    model, data, kw = _stored_roll_step(name, n_half, alpha_deg)
    v_fixed, A, speed, ag, gg = (data[k] for k in ("v_fixed", "influence", "speed", "alpha_guess", "gamma_guess"))
    judged = lifting_line.solve(model.system, v_fixed, A, speed, ag, gg, **kw)
    monkeypatch.setattr(lifting_line, "RELAX_DIVERGED", np.inf)
    monkeypatch.setattr(lifting_line, "RELAX_PATIENCE", 10**9)
    free = lifting_line.solve(model.system, v_fixed, A, speed, ag, gg, **kw)
    for field in ("circulation", "alpha_eff", "residual", "iterations"):
        assert np.array_equal(getattr(judged, field), getattr(free, field)), field
