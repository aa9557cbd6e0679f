"""The rule for the solution a step takes where its continued branch ends (docs/theory.md
section 2, "When the continued branch ends"): the steady state of the circulation's own
transient from the step's guess (`tunnel.aero.lifting_line.transient`, `TUNNEL_BRANCH_RULE=transient`).

References: central differences for the transient's Jacobian (the angle rows F2'); the
model's own residual for every solution taken; a convergence study in the pseudo-time step
for the claim that the step is a numerical parameter only (the same solution at half the
step); the mirror-adapted basis for exact symmetry.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests import stall_states as reg
from tests.aero.test_spread import _stored_roll_step
from tunnel.aero import kernels, lifting_line, recovery
from tunnel.aero.options import SolverOptions


def _transient_residual(ev, g, alpha):
    f1, _, aux = ev.residual(g, alpha)
    return f1, lifting_line._transient_angle(ev, g, alpha, aux, slice(None))


def test_transient_jacobian_matches_central_differences(monkeypatch):
    """The Jacobian of (F1, F2') that every pseudo-step solves with (`_transient_rows` on the
    Newton Jacobian's F1 rows), against central differences of h = 1e-6 at a post-stall state
    of the spread model (angles 14-22 deg, random circulations): truncation h^2 |F'''| / 6 and
    round-off 1e-16 / h are both below 1e-8 of the largest entry; the bound 1e-6 is the one
    the Newton Jacobian's own test takes (tests/aero/test_spread.py)."""
    real = reg.build_model
    monkeypatch.setattr(
        reg, "build_model", lambda spec, opts, *a: real(spec, SolverOptions(stall_model="spread", wake_chords=2.0), *a)
    )
    aero, ev, g, alpha = reg.post_stall_state(band=(14.0, 22.0))
    n = g.shape[1]
    _, _, aux = ev.residual(g, alpha)
    rows = np.arange(g.shape[0])
    J = ev.jacobian(aux, rows, alpha)
    lifting_line._transient_rows(ev, J, aux, g, rows)
    h = 1e-6
    fd = np.empty_like(J)
    for k in range(2 * n):
        dg, da = np.zeros_like(g), np.zeros_like(alpha)
        (dg if k < n else da)[:, k % n] = h
        p1, p2 = _transient_residual(ev, g + dg, alpha + da)
        m1, m2 = _transient_residual(ev, g - dg, alpha - da)
        fd[:, :, k] = np.concatenate([p1 - m1, p2 - m2], axis=1) / (2 * h)
    assert np.max(np.abs(J - fd)) < 1e-6 * np.max(np.abs(J))


@pytest.mark.parametrize(
    "name, n_half, alpha_deg, halved", [("spread_kink_step", 8, 14.0, True), ("spread_tip_fold", 16, 30.0, False)]
)
def test_stored_folds_reach_one_solution_whatever_the_step(monkeypatch, name, n_half, alpha_deg, halved):
    """The two stored steps whose continued branch ends (tests/data/, make_spread_roll_steps.py:
    the basic wing's spread roll at 16 panels and 14 deg, across the spread lift's kink; at 32
    panels and 30 deg, a branch ending at a tip panel's stall angle).  The transient from the
    step's guess converges, to a solution of the model's own equations (residual evaluated
    afresh).  At half the pseudo-time step it reaches the same solution within 1e-10 of the
    largest circulation (measured 1.3e-13 on the kink step; 3.5e-15 on the tip fold,
    docs/notes/solver.md section 6.2, not repeated here for the test's cost): the step is a
    numerical parameter.  It is the solution the "search" rule takes there too (measured within
    1e-12): on these steps the held stall sides and the branch search's nearest jump are what
    the flow's transient does.  On the numpy reference path (the compiled transient's equality
    with it is tested below; here it would compile the spread lift's signature, 16 s of CI)."""
    model, data, kw = _stored_roll_step(name, n_half, alpha_deg)
    v, A, sp, ag, gg = (data[k] for k in ("v_fixed", "influence", "speed", "alpha_guess", "gamma_guess"))
    a = _numpy_transient(monkeypatch, model.system, v, A, sp, ag, gg, tolerance=kw["tolerance"])
    assert a.converged[0]
    big = np.max(np.abs(a.circulation))
    if halved:
        b = _numpy_transient(monkeypatch, model.system, v, A, sp, ag, gg, tolerance=kw["tolerance"], step=0.025)
        assert b.converged[0] and np.max(np.abs(a.circulation - b.circulation)) < 1e-10 * big
    ev = lifting_line.Evaluator(model.system, v, A, sp)
    f1, f2, _ = ev.residual(a.circulation / ev.scale, a.alpha_eff)
    assert max(np.abs(f1).max(), np.abs(f2).max()) <= kw["tolerance"]
    searched = recovery.solve_step(model, v, A, sp, ag, gg, lambda: data["alpha_kin"])
    assert np.max(np.abs(searched.circulation - a.circulation)) < 1e-10 * big


def test_the_search_rule_does_not_call_the_transient(monkeypatch):
    """Under the search rule (the paper's and the regularised model's own, any model's under
    ``branch_rule="search"``) the step's solve is the fallback chain and the branch search: the
    transient is never called (benchmarks/outputs.py proves the paper model's bits; this guards
    the switch)."""
    monkeypatch.delenv("TUNNEL_BRANCH_RULE", raising=False)
    model, data, kw = _stored_roll_step("spread_kink_step", 8, 14.0, branch_rule="search")

    def refuse(*args, **kwargs):
        raise AssertionError("the transient was called under the search rule")

    monkeypatch.setattr(lifting_line, "transient", refuse)
    v, A, sp, ag, gg = (data[k] for k in ("v_fixed", "influence", "speed", "alpha_guess", "gamma_guess"))
    assert recovery.solve_step(model, v, A, sp, ag, gg, lambda: data["alpha_kin"]).converged[0]


def test_the_spread_model_takes_the_transient_by_default(monkeypatch):
    """The spread model's own rule is the transient (`tunnel.aero.options.default_branch_rule`):
    its stored kink step, solved with the default options and no ``TUNNEL_BRANCH_RULE``, calls
    the transient, takes its solution, and that is a solution of the model's own equations
    (residual evaluated afresh within the tolerance); under the search rule the step reaches
    the same solution by the held stall sides (within 1e-10 of the largest circulation)."""
    monkeypatch.delenv("TUNNEL_BRANCH_RULE", raising=False)
    model, data, kw = _stored_roll_step("spread_kink_step", 8, 14.0)
    v, A, sp, ag, gg = (data[k] for k in ("v_fixed", "influence", "speed", "alpha_guess", "gamma_guess"))
    seen = []
    real = lifting_line.transient

    def kept(*args, **kwargs):
        seen.append(real(*args, **kwargs))
        return seen[-1]

    monkeypatch.setattr(lifting_line, "transient", kept)
    sol = recovery.solve_step(model, v, A, sp, ag, gg, lambda: data["alpha_kin"])
    assert len(seen) == 1 and seen[0].converged[0] and sol.converged[0]
    assert np.array_equal(sol.circulation, seen[0].circulation)
    ev = lifting_line.Evaluator(model.system, v, A, sp)
    f1, f2, _ = ev.residual(sol.circulation / ev.scale, sol.alpha_eff)
    assert max(np.abs(f1).max(), np.abs(f2).max()) <= kw["tolerance"]
    monkeypatch.setattr(lifting_line, "transient", real)
    searched_model, _, _ = _stored_roll_step("spread_kink_step", 8, 14.0, branch_rule="search")
    searched = recovery.solve_step(searched_model, v, A, sp, ag, gg, lambda: data["alpha_kin"])
    assert np.max(np.abs(searched.circulation - sol.circulation)) < 1e-10 * np.max(np.abs(sol.circulation))


def test_rule_is_read_and_checked(monkeypatch, capsys):
    """Each stall model's own rule (the search for the paper's and the regularised model, the
    transient for the spread model, with or without memory), ``branch_rule`` over it, and
    ``TUNNEL_BRANCH_RULE`` over both; an unknown rule is one line naming the variable and exit
    code 2, no traceback, and an unknown option value a ValueError naming the key."""
    monkeypatch.delenv("TUNNEL_BRANCH_RULE", raising=False)
    assert recovery.branch_rule() == "search"
    assert recovery.branch_rule(SolverOptions()) == "search"
    assert recovery.branch_rule(SolverOptions(stall_model="regularised", separation="memory")) == "search"
    assert recovery.branch_rule(SolverOptions(stall_model="spread")) == "transient"
    assert recovery.branch_rule(SolverOptions(stall_model="spread", separation="memory")) == "transient"
    assert recovery.branch_rule(SolverOptions(stall_model="spread", branch_rule="search")) == "search"
    assert recovery.branch_rule(SolverOptions(branch_rule="transient")) == "transient"
    with pytest.raises(ValueError, match="branch_rule"):
        SolverOptions(branch_rule="nearest")
    monkeypatch.setenv("TUNNEL_BRANCH_RULE", "search")
    assert recovery.branch_rule(SolverOptions(stall_model="spread")) == "search"
    monkeypatch.setenv("TUNNEL_BRANCH_RULE", "transient")
    assert recovery.branch_rule() == "transient"
    assert recovery.branch_rule(SolverOptions(branch_rule="search")) == "transient"
    monkeypatch.setenv("TUNNEL_BRANCH_RULE", "nearest")
    with pytest.raises(SystemExit) as stop:
        recovery.branch_rule()
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("TUNNEL_BRANCH_RULE: ") and "'nearest'" in err


def test_a_symmetric_fold_under_the_transient_rule(monkeypatch):
    """The stored symmetric fold (tests/data/spread_symmetric_fold.npz, see
    tests/aero/test_spread.py): its transient stays mirror-symmetric bit for bit (the
    mirror-adapted basis) and reaches no steady state (the symmetric subspace has no stable
    solution there; abandoned from its residual history), so the step goes on to the search
    chain, which takes the symmetric solution bit for bit as under the "search" rule."""
    from tests.aero.test_spread import ROOT, _spec
    from tunnel.flight.atmosphere import density_at
    from tunnel.flight.trim import AeroCache

    monkeypatch.delenv("TUNNEL_BRANCH_RULE", raising=False)  # the "search" solve first (the model's option)
    data = np.load(ROOT / "tests" / "data" / "spread_symmetric_fold.npz")
    spec = _spec("yankee").with_split_panels("wing", 2)
    options = SolverOptions(stall_model="spread", branch_rule="search")
    model = AeroCache(spec, options, 103.0, density_at(3000.0, spec.units)).get(-15.0)
    v, A, sp, ag, gg = (data[k] for k in ("v_fixed", "influence", "speed", "alpha_guess", "gamma_guess"))
    searched = recovery.solve_step(model, v, A, sp, ag, gg, lambda: data["alpha_kin"])
    seen = []
    real = lifting_line.transient

    def kept(*args, **kwargs):
        seen.append(real(*args, **kwargs))
        calls.append((args, kwargs))
        return seen[-1]

    calls = []

    monkeypatch.setattr(lifting_line, "transient", kept)
    monkeypatch.setenv("TUNNEL_BRANCH_RULE", "transient")
    sol = recovery.solve_step(model, v, A, sp, ag, gg, lambda: data["alpha_kin"])
    assert len(seen) == 1 and not seen[0].converged[0]  # the transient reached no steady state
    assert recovery.mirror_symmetric(model.lattice, v, A, seen[0].alpha_eff, seen[0].circulation).all()
    assert sol.converged[0] and np.array_equal(sol.circulation, searched.circulation)
    assert sol.iterations[0] > searched.iterations[0]  # the transient's steps are counted
    # the numpy reference (the compiled transient above, where numba is present): symmetric bit
    # for bit too, the same history (the fin's velocity sums in another order: round-off)
    ref = _numpy_transient(monkeypatch, *calls[0][0], **calls[0][1])
    assert not ref.converged[0] and ref.iterations[0] == seen[0].iterations[0]
    assert recovery.mirror_symmetric(model.lattice, v, A, ref.alpha_eff, ref.circulation).all()
    scale = 0.5 * model.system.chord * sp[0]
    assert np.max(np.abs(ref.circulation - seen[0].circulation) / scale) < 1e-12


# ---------------------------------------------------------------------------- the compiled pseudo-steps
# `tunnel.aero.kernels._compiled_transient` repeats the numpy iteration (`lifting_line._transient_numpy`)
# case by case.  The reference is the numpy iteration itself: on a wing (no panel in the mirror plane)
# every operation is the same on the same numbers (the residual's velocity sums pair by pair, the
# lift overloads numpy's bits, the same BLAS and LAPACK calls), so the bits are the same; with panels
# in the mirror plane (a fin) the velocity sums add those panels in another order, a few units in the
# last place per evaluation, which the transient's contraction towards its steady state does not grow.

needs_numba = pytest.mark.skipif(kernels.compiled() is None, reason="numba not installed")


_TRANSIENT = lifting_line.transient  # the tests below wrap the module's


def _numpy_transient(monkeypatch, *args, **kwargs):
    """`lifting_line.transient` on the numpy reference path."""
    with monkeypatch.context() as m:
        m.setattr(kernels, "_MODULE", False)
        return _TRANSIENT(*args, **kwargs)


def _same(a, b) -> bool:
    return all(
        np.array_equal(x, y)
        for x, y in zip(
            (a.circulation, a.alpha_eff, a.lift_coefficient, a.lift_slope, a.velocity, a.converged, a.residual),
            (b.circulation, b.alpha_eff, b.lift_coefficient, b.lift_slope, b.velocity, b.converged, b.residual),
        )
    ) and np.array_equal(a.iterations, b.iterations)


#: The compiled transient's kernel signatures are three (the table's lift, the regularised model's
#: smoothing, the spread and lag lift's tuple), each 7-16 s of compile on CI's empty cache: the
#: fast lane compiles the table's and the tuple's, the opt-in lane (--runslow) the regularised one.
SLOW = pytest.mark.slow


@needs_numba
@pytest.mark.parametrize(
    "model_name,memory_on",
    [
        ("paper", False),
        pytest.param("regularised", False, marks=SLOW),
        pytest.param("spread", False, marks=SLOW),
        ("spread", True),
    ],
)
def test_compiled_transient_is_numpys_bit_for_bit(monkeypatch, model_name, memory_on):
    """The three stall models, the spread model also with separation memory, at the post-stall
    states of tests/aero/test_compiled.py (the basic wing at 16 panels, every panel's angle in a
    band past the stall or across it, random circulations): the compiled transient from each
    state equals the numpy reference bit for bit, state, residual and pseudo-steps, over 10
    relaxation times (200 pseudo-steps, most of them time-accurate, the rest SER)."""
    from tests.aero.test_compiled import _lift_states

    for ev, g, alpha in _lift_states(model_name, memory_on):
        if ev.regime is not None:  # the transient holds no stall sides
            continue
        args = (ev.s, ev.v_fixed, ev.A, ev.v_ref, alpha, g * ev.scale)
        fast = lifting_line.transient(*args, memory=ev.memory, budget=10.0)
        slow = _numpy_transient(monkeypatch, *args, memory=ev.memory, budget=10.0)
        assert slow.iterations.min() > 20 and _same(fast, slow)


@needs_numba
@pytest.mark.parametrize(
    "model_name", ["paper", pytest.param("regularised", marks=SLOW), pytest.param("spread", marks=SLOW)]
)
def test_compiled_transient_through_the_stall_on_the_airplane(monkeypatch, model_name):
    """The airplane's forced roll at 14, 18 and 30 deg under the rule (yankee.toml: the fin's panels
    in the mirror plane), every transient of the run solved on both paths from the same inputs:
    circulation over 1/2 c V and angles within 1e-12, the same cases converged in the same
    pseudo-steps.  The bound: the fin's velocity sums differ in order (a few units of 1e-16 per
    evaluation); a transient contracts towards its steady state, so the difference at the end is
    the solution's sensitivity to round-off (measured at most 9e-16 for the three models).  A
    transient near the boundary of two basins could part where the numpy one does not; none of
    these does (the same convergence and step counts are asserted)."""
    from tests.conftest import ROOT
    from tunnel.io.toml import load_specimen
    from tunnel.rigs.runs import OscillationParameters, run_oscillation

    real = lifting_line.transient
    seen = []

    def both(system, v, A, sp, ag, gg, **kw):
        fast = real(system, v, A, sp, ag, gg, **kw)
        slow = _numpy_transient(monkeypatch, system, v, A, sp, ag, gg, **kw)
        scale = 0.5 * system.chord[None, :] * sp[:, None]
        seen.append(fast.converged.size)
        assert np.array_equal(fast.converged, slow.converged) and np.array_equal(fast.iterations, slow.iterations)
        assert np.max(np.abs(fast.circulation - slow.circulation) / scale) < 1e-12
        assert np.max(np.abs(fast.alpha_eff - slow.alpha_eff)) < 1e-12
        return fast

    monkeypatch.setenv("TUNNEL_BRANCH_RULE", "transient")
    monkeypatch.setattr(lifting_line, "transient", both)
    spec = load_specimen(ROOT / "specimens" / "yankee.toml")
    params = OscillationParameters(
        kind="roll-osc", alpha_deg=np.array([14.0, 18.0, 30.0]), cycles=2, steps_per_cycle=24
    )
    run = run_oscillation(spec, params, SolverOptions(wake_chords=6.0, stall_model=model_name))
    assert sum(seen) >= 3 and all(case.attrs["converged"] for case in run.cases)


@needs_numba
def test_a_singular_pseudo_step_goes_to_the_numpy_reference(monkeypatch):
    """A case the compiled kernel flags singular (LAPACK's dgesv found its matrix singular) is
    solved again by the numpy reference from its start, which takes a least-squares step there:
    its result is the reference's, its pseudo-steps both paths' (here a stand-in kernel flags
    every case after no step)."""
    model, data, kw = _stored_roll_step("spread_tip_fold", 16, 30.0)
    v, A, sp, ag, gg = (data[k] for k in ("v_fixed", "influence", "speed", "alpha_guess", "gamma_guess"))

    class Singular:
        @staticmethod
        def transient_batch(*args):
            active, iterations, singular = args[-14], args[-8], args[-7]  # after them: the lift's and options
            iterations[active] = 3
            singular[active] = True

    ref = _numpy_transient(monkeypatch, model.system, v, A, sp, ag, gg, tolerance=kw["tolerance"])
    monkeypatch.setattr(lifting_line, "transient_kernels", lambda: Singular)
    sol = lifting_line.transient(model.system, v, A, sp, ag, gg, tolerance=kw["tolerance"])
    assert ref.converged[0] and np.array_equal(sol.circulation, ref.circulation)
    assert np.array_equal(sol.alpha_eff, ref.alpha_eff) and sol.iterations[0] == ref.iterations[0] + 3


def test_the_default_path_does_not_load_the_transient_kernels():
    """The transient's kernels are imported (and compiled) only when the rule runs: a step through
    the stall under the search rule (the paper model's default path), in a fresh process,
    leaves them unimported."""
    import subprocess
    import sys

    from tests.conftest import ROOT

    code = (
        "import sys\n"
        "from tests.aero.test_spread import _stored_roll_step\n"
        "from tunnel.aero import recovery\n"
        "model, data, kw = _stored_roll_step('spread_kink_step', 8, 14.0, branch_rule='search')\n"
        "v, A, sp, ag, gg = (data[k] for k in ('v_fixed', 'influence', 'speed', 'alpha_guess', 'gamma_guess'))\n"
        "assert recovery.solve_step(model, v, A, sp, ag, gg, lambda: data['alpha_kin']).converged[0]\n"
        "print('tunnel.aero.kernels._compiled_transient' in sys.modules)\n"
    )
    env = {k: x for k, x in __import__("os").environ.items() if k != "TUNNEL_BRANCH_RULE"}
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_the_transient_a_first_run_compiles_beside_is_the_one_its_steps_call(monkeypatch):
    """A first run of a model whose branch rule is the transient compiles `transient_batch` in
    the child that `tunnel.aero.kernels.compile_beside` starts, for the types of
    `lifting_line.transient_arguments` (one zero case).  Those must be the types of the call
    the run's steps make, or the run would compile a second signature itself: compared by
    numba's own typing of each argument (nothing is compiled; the spread lift's tuple has the
    same types with separation memory, `lifting_line.lift_arguments`).  The stored kink step is
    the call's input."""
    if kernels.transient_kernels() is None:
        pytest.skip("numba not available")
    from tunnel.aero.kernels import _compiled_transient as tk

    real = tk.transient_batch
    seen = []
    monkeypatch.setattr(tk, "transient_batch", lambda *args: seen.append(args))
    monkeypatch.setattr(lifting_line, "await_compiled", lambda dispatcher: None)
    model, data, kw = _stored_roll_step("spread_kink_step", 8, 14.0)
    v, A, sp, ag, gg = (data[k] for k in ("v_fixed", "influence", "speed", "alpha_guess", "gamma_guess"))
    lifting_line.transient(model.system, v, A, sp, ag, gg, tolerance=kw["tolerance"])
    assert seen
    called = tuple(real.typeof_pyval(x) for x in seen[0])
    compiled_for = tuple(real.typeof_pyval(x) for x in lifting_line.transient_arguments(model.system))
    assert called == compiled_for
