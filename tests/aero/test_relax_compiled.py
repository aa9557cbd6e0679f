"""The compiled relaxation (`tunnel.aero.kernels._compiled_relax.relax_batch`) against the numpy
sweep (`tunnel.aero.lifting_line._relax`): the same bits.

Reference: the numpy relaxation itself.  Agreement to round-off would not do: where the sweep
wanders (docs/notes/solver.md section 5) its 400 sweeps amplify a difference in the last bit into
another basin, and the branch the search then picks would move.  Each relaxation below is one the
fallback chain runs in a post-stall roll step, captured from the run and replayed on both paths:
the state (circulation, angles, residuals, flow) and the iteration counts must be equal bit for
bit.  The cases: the paper model, the spread model and spread with memory on the tip-resolving
basic wing, the airplane with its fin in the mirror plane, and the controls' angle offsets.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

from tests.conftest import ROOT
from tunnel.aero import kernels, lifting_line
from tunnel.aero.options import SolverOptions
from tunnel.io.toml import load_specimen
from tunnel.rigs.runs import OscillationParameters, run_oscillation

needs_compiled = pytest.mark.skipif(
    not kernels.AVAILABLE or os.environ.get("TUNNEL_NUMBA", "1") == "0", reason="the compiled kernels are not in use"
)


def _copy(state):
    return [x.copy() if isinstance(x, np.ndarray) else tuple(y.copy() for y in x) for x in state]


def _relaxations(monkeypatch, specimen, alpha_deg, **options):
    """The first six relaxations of a two-cycle, 20-step roll at ``alpha_deg``: (evaluator,
    system, state, iterations, cases, sweeps, omega) as the chain calls `_relax`."""
    seen = []
    real = lifting_line._relax

    def capture(ev, system, state, iterations, which, n_iter, omega):
        if len(seen) < 6:
            seen.append((ev, system, _copy(state), iterations.copy(), np.array(which), n_iter, omega))
        return real(ev, system, state, iterations, which, n_iter, omega)

    monkeypatch.setattr(lifting_line, "_relax", capture)
    rig = OscillationParameters(
        "roll-osc",
        units="ft-slug-s",
        alpha_deg=np.array([alpha_deg]),
        amplitude_deg=15.0,
        frequency_hz=0.3,
        velocity=103.0,
        density=0.002378,
        cycles=2,
        steps_per_cycle=20,
        discard_cycles=1,
    )
    run_oscillation(load_specimen(ROOT / "specimens" / specimen), rig, SolverOptions(**options))
    monkeypatch.setattr(lifting_line, "_relax", real)
    return seen


def _replay(monkeypatch, captured, compiled_path):
    ev, system, state, iterations, which, n_iter, omega = captured
    state, iterations = _copy(state), iterations.copy()
    calls = []
    with monkeypatch.context() as m:
        if compiled_path:  # the compiled sweep must be the one that runs
            mod = kernels.compiled()
            kernel = mod.relax_batch
            m.setattr(mod, "relax_batch", lambda *a: calls.append(1) or kernel(*a))
        else:
            m.setattr(lifting_line, "compiled", lambda: None)
        lifting_line._relax(ev, system, state, iterations, which, n_iter, omega)
    assert len(calls) == (1 if compiled_path else 0)
    return state, iterations


def _assert_same(a, b):
    (sa, ia), (sb, ib) = a, b
    assert np.array_equal(ia, ib)
    for x, y in zip(sa, sb):
        for u, v in zip(x, y) if isinstance(x, tuple) else [(x, y)]:
            assert np.array_equal(u, v, equal_nan=True)
            assert np.array_equal(np.signbit(u), np.signbit(v))


@needs_compiled
@pytest.mark.parametrize(
    "specimen, alpha_deg, options",
    [
        ("basic_wing_tips.toml", 24.0, {}),
        # the spread model's relaxation has the same kernel signature as with memory: opt-in lane;
        # under the search rule, whose chain relaxes (the spread model's own rule, the transient,
        # relaxes only where its transient reaches no steady state)
        pytest.param(
            "basic_wing_tips.toml", 24.0, {"stall_model": "spread", "branch_rule": "search"}, marks=pytest.mark.slow
        ),
        ("basic_wing_tips.toml", 30.0, {"stall_model": "spread", "separation": "memory", "branch_rule": "search"}),
        ("yankee.toml", 18.0, {}),
    ],
)
def test_compiled_relaxation_is_the_numpy_sweep(monkeypatch, specimen, alpha_deg, options):
    captured = _relaxations(monkeypatch, specimen, alpha_deg, **options)
    assert captured, "the roll ran no relaxation: the test would prove nothing"
    swept = 0
    for case in captured:
        compiled = _replay(monkeypatch, case, True)
        _assert_same(compiled, _replay(monkeypatch, case, False))
        swept += int(np.sum(compiled[1] - case[3]))
    assert swept >= 50  # sweeps that wander, not only ones that stop at once


@needs_compiled
def test_compiled_relaxation_with_the_controls_offsets(monkeypatch):
    """The controls' angle offsets enter the sweep's angle and F2 (`Evaluator.shift`): the
    captured relaxations replayed with offsets of a few degrees on both paths."""
    captured = _relaxations(monkeypatch, "basic_wing_tips.toml", 24.0)
    rng = np.random.default_rng(3)
    for case in captured:
        ev = case[0]
        ev.shift = np.radians(rng.uniform(-4.0, 4.0, ev.v_fixed.shape[:2]))
        _assert_same(_replay(monkeypatch, case, True), _replay(monkeypatch, case, False))


@needs_compiled
def test_regularised_relaxation_stays_in_numpy(monkeypatch):
    """The regularised model's smoothing is not in the compiled sweep: its relaxation runs the
    numpy sweep (the kernel is never called), and the paper model's the kernel."""
    from tunnel.aero.model import build_model

    called = []
    mod = kernels.compiled()
    monkeypatch.setattr(mod, "relax_batch", lambda *a: called.append(1))
    spec = load_specimen(ROOT / "specimens" / "basic_wing_tips.toml")
    for stall_model, expected in (("regularised", []), ("paper", [1])):
        system = build_model(spec, SolverOptions(stall_model=stall_model), 103.0, 0.002378).system
        n = system.chord.shape[0]
        ev = lifting_line.Evaluator(system, np.ones((1, n, 3)), np.zeros((1, n, n, 3)), np.ones(1))
        z = np.zeros((1, n))
        aux = (np.zeros((1, n, 3)),) + tuple(np.zeros((1, n)) for _ in range(6))
        state = [z.copy(), np.full((1, n), 0.1), z.copy(), z.copy(), aux, np.ones(1)]
        called.clear()
        lifting_line._relax(ev, system, state, np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64), 2, 0.1)
        assert called == expected, stall_model
