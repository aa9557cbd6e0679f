"""The compiled (numba) solver and induction agree with the numpy path.

The numpy path is the reference implementation; the compiled one repeats its
operations case by case.  Agreement is to round-off (the only difference is
the order in which numpy's pairwise summation and the compiled loops add the
same terms); mirror exactness holds in both (tests/aero/test_stall_and_symmetry.py
runs on whichever path is active).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tests.conftest import ROOT
from tunnel.aero import kernels
from tunnel.aero.options import SolverOptions
from tunnel.io.toml import load_specimen
from tunnel.rigs.runs import OscillationParameters, StaticParameters, run_oscillation, run_static

pytestmark = pytest.mark.skipif(kernels.compiled() is None, reason="numba not installed")


@pytest.fixture
def numpy_path(monkeypatch):
    def use():
        monkeypatch.setattr(kernels, "_MODULE", False)

    return use


def _roll(spec):
    params = OscillationParameters(kind="roll-osc", alpha_deg=np.array([4.0, 14.0, 18.0]), cycles=2, steps_per_cycle=24)
    return run_oscillation(spec, params, SolverOptions(wake_chords=6.0))


def test_compiled_roll_oscillation_equals_numpy(numpy_path):
    """The whole forced-roll run, through the stall: coefficients within 1e-9 (the
    solutions agree to the Newton tolerance, 1e-10, since both converge on the same
    branch from the same guesses), the reduced damping within 1e-8."""
    spec = load_specimen(ROOT / "specimens" / "yankee.toml")
    fast = _roll(spec)
    numpy_path()
    slow = _roll(spec)
    for a, b in zip(fast.cases, slow.cases):
        assert a.attrs["converged"] and b.attrs["converged"]
        for name in ("CL", "Cl", "Cm", "Cn", "CY"):
            assert np.max(np.abs(a.coefficients[name] - b.coefficients[name])) < 1e-9
    assert np.allclose(
        fast.reduction["Clp_plus_Clbetadot_sin_alpha"],
        slow.reduction["Clp_plus_Clbetadot_sin_alpha"],
        rtol=0,
        atol=1e-8,
    )


def test_compiled_static_sweep_equals_numpy(numpy_path):
    spec = load_specimen(ROOT / "specimens" / "basic_wing.toml")
    params = StaticParameters(alpha_deg=np.arange(10.0, 21.0, 2.0), direction="both", seed="asymmetric")
    fast = run_static(spec, params, SolverOptions())
    numpy_path()
    slow = run_static(spec, params, SolverOptions())
    for name in ("CL", "Cl", "Cm"):
        assert np.max(np.abs(fast.reduction[name] - slow.reduction[name])) < 1e-9


def test_fused_step_equals_call_by_call_through_the_stall(monkeypatch):
    """The whole forced-roll run through the stall, where steps fall back to relaxation and
    to the retry guesses: the fused step (resuming its first Newton pass) gives the bits
    of the call-by-call compiled path."""
    from tunnel.aero import influence

    spec = load_specimen(ROOT / "specimens" / "yankee.toml")
    fused = _roll(spec)

    def no_fused(*args):
        raise np.linalg.LinAlgError("the call-by-call path, as after a singular fused pass")

    monkeypatch.setattr(influence, "induce_fused", no_fused)
    calls = _roll(spec)
    assert any(c.attrs["iterations_max"] > 30 for c in calls.cases)  # the fallbacks ran
    _assert_same_bits(fused, calls)


def _assert_same_bits(one, other) -> None:
    """Two runs' coefficients, panel histories and solver records, bit for bit."""
    for a, b in zip(one.cases, other.cases, strict=True):
        for name in ("CL", "CD", "CY", "Cl", "Cm", "Cn"):
            assert np.array_equal(a.coefficients[name], b.coefficients[name]), name
        for name in ("gamma", "alpha_eff_deg", "stalled"):
            assert np.array_equal(a.panels[name], b.panels[name]), name
        for name in ("iterations", "converged"):
            assert np.array_equal(a.solver[name], b.solver[name]), name


def test_spread_first_pass_solves_only_the_cases_the_step_takes_it_for(monkeypatch):
    """Under the spread model without memory the fused step's first Newton pass (the table's
    lift) is run only on the cases whose guess is before the stall, the only ones whose state
    `recovery.solve_step` resumes (`recovery.table_first`): the run through the stall, with
    cases on both sides of it in one batch, gives the bits of the pass run on every case."""
    from tunnel.aero import influence, step

    spec = load_specimen(ROOT / "specimens" / "yankee.toml")
    params = OscillationParameters(kind="roll-osc", alpha_deg=np.array([4.0, 18.0, 30.0]), cycles=2, steps_per_cycle=24)
    opts = SolverOptions(wake_chords=6.0, stall_model="spread")
    fused, masks = influence.induce_fused, []

    def spy(*args):
        masks.append(None if args[-1] is None else args[-1].copy())
        return fused(*args)

    monkeypatch.setattr(influence, "induce_fused", spy)
    own = run_oscillation(spec, params, opts)
    assert all(m is not None for m in masks)
    assert any(m.any() and not m.all() for m in masks)  # a batch on both sides of the stall
    assert sum(int((~m).sum()) for m in masks) > len(masks)  # the pass skipped past-stall cases
    monkeypatch.setattr(step, "table_first", lambda *a: None)
    _assert_same_bits(own, run_oscillation(spec, params, opts))
    # a batch wholly past the stall: no case for the pass, in one thread or shared among several
    from tunnel.aero.lifting_line import newton_passes

    for parts in (1, 2):
        newton_passes(kernels.compiled(), (), np.zeros(3, dtype=bool), (), (), parts)


@pytest.mark.skipif(not kernels.AVAILABLE, reason="numba not installed")
def test_kernel_cache_is_named_by_every_kernel_source(tmp_path):
    """numba keys a cached function on its own file only: the fused step, which calls the
    Newton iteration in another module, kept the old iteration after that module changed
    (found when the F2 own-angle term was added).  The cache directory is named by a hash
    of all the kernel sources, so a change in any of them gives a new one."""
    import shutil

    from tunnel.aero.kernels import _compiled

    here = Path(_compiled.__file__).resolve().parent
    for path in here.glob("_compiled*.py"):
        shutil.copy(path, tmp_path / path.name)
    before = _compiled._cache_dir(tmp_path)
    assert before == _compiled._cache_dir(tmp_path) and Path(before).parent == tmp_path / "__pycache__"
    newton = tmp_path / "_compiled_newton.py"
    newton.write_text(newton.read_text() + "\n# changed\n")
    assert _compiled._cache_dir(tmp_path) != before


@pytest.mark.skipif(not kernels.AVAILABLE, reason="numba not installed")
def test_compiled_kernels_are_found_in_their_cache():
    """Once the kernels are compiled, the first-run notice's check finds them in the cache
    directory `tunnel.aero.kernels._compiled` names (a check that looked elsewhere would print the
    "compiling" notice on every run)."""
    from tunnel.aero.kernels import cached as kernels_cached

    run_static(
        load_specimen(ROOT / "specimens" / "basic_wing.toml"),
        StaticParameters(alpha_deg=np.array([4.0])),
        SolverOptions(),
    )  # the fused step, compiled
    assert kernels_cached()


# ---------------------------------------------------------------------------- every stall model, compiled


def _lift_states(model_name, memory_on, n_half=8):
    """Post-stall states of the basic wing (`tests.stall_states.post_stall_state`) under the
    stall model ``model_name``, with a separation state before the step (random f, the angles
    within 1 deg of the step's, ds of 0.05-0.3 chords) if ``memory_on``: the evaluators of every
    band (the drop, past it, past the negative stall, a band across the stall), and the held stall
    sides of the spread model without memory (its own, and every panel on the other side)."""
    from tests import stall_states
    from tunnel.aero import lifting_line, stall_model
    from tunnel.aero.dynamic_stall import SeparationLag, StepMemory

    real = stall_states.build_model
    out = []
    for band in (*stall_states.POST_STALL_RANGES, (10.0, 16.0)):
        stall_states.build_model = lambda spec, opts, *a: real(
            spec, SolverOptions(stall_model=model_name, wake_chords=2.0), *a
        )
        try:
            aero, ev, g, alpha = stall_states.post_stall_state(n_half=n_half, band=band)
        finally:
            stall_states.build_model = real
        s = aero.system
        memory = None
        if memory_on:
            rng = np.random.default_rng(5)
            lag = SeparationLag(s.sections)
            a_old = alpha + np.radians(rng.uniform(-1.0, 1.0, alpha.shape))
            ds = rng.uniform(0.05, 0.3, alpha.shape)
            memory = StepMemory(
                lag,
                s.section,
                rng.uniform(0.0, 1.0, alpha.shape),
                a_old,
                ds,
                stall_model.memory_coefficient(s, lag, a_old, ds),
                stall_model.SharedSeparation(s) if s.spread is not None else None,
            )
        regimes = [None]
        if s.spread is not None and memory is None:
            own = stall_model.regimes(s, alpha)
            regimes += [own, np.where(own == 1, 0, 1).astype(np.int8)]
        for regime in regimes:
            out.append((lifting_line.Evaluator(s, ev.v_fixed, ev.A, ev.v_ref, memory, regime), g, alpha))
    return out


def _compiled_case_lift(s, memory, regime, alpha):
    """The compiled section lift (`_compiled_lift.case_lift`) of every case of ``alpha``: cl and
    d cl_i / d alpha_i, (C, n) each, from the ``lift`` tuple `lifting_line.lift_arguments` builds."""
    from tunnel.aero import lifting_line
    from tunnel.aero.kernels import _compiled_lift as lift_kernels
    from tunnel.sections import tables as sec

    lift = lifting_line.lift_arguments(s, memory, regime)
    table = (s.section.astype(np.int64), s.sections.rows, sec.TABLE_POINTS, sec.TABLE_STEP)
    n = alpha.shape[1]
    work = lift_kernels.lift_scratch(n)
    cl, dcl = np.empty(alpha.shape), np.empty(alpha.shape)
    for c in range(alpha.shape[0]):
        lift_kernels.case_lift(lift, c, *table, np.ascontiguousarray(alpha[c]), cl[c], dcl[c], work)
    return cl, dcl


MODELS = [("paper", True), ("regularised", True), ("spread", False), ("spread", True)]


@pytest.mark.parametrize("model_name,memory_on", MODELS)
def test_compiled_lift_is_numpys_bit_for_bit(model_name, memory_on):
    """The compiled section lift (`tunnel.aero.kernels._compiled_lift`) repeats the numpy lift's
    operations in their order: the spread model's (with its held stall sides), the separation
    lag's with the table's or the spread model's separation point, and their angle derivatives,
    d cl_i / d alpha_i and the full d cl_i / d alpha_j, bit for bit (the spread model's row sums
    are numpy's pairwise sums)."""
    from tunnel.aero import lifting_line, stall_model
    from tunnel.aero.kernels import _compiled_lift as lift_kernels
    from tunnel.sections import tables as sec

    for ev, _g, alpha in _lift_states(model_name, memory_on):
        s = ev.s
        cl, dcl = ev.lift(alpha)
        lift = lifting_line.lift_arguments(s, ev.memory, ev.regime)
        table = (s.section.astype(np.int64), s.sections.rows, sec.TABLE_POINTS, sec.TABLE_STEP)
        n = alpha.shape[1]
        work = lift_kernels.lift_scratch(n)
        if s.spread is not None:
            D = (
                stall_model.spread_lift(s, alpha, matrix=True, regime=ev.regime)
                if ev.memory is None
                else ev.memory.section_lift(alpha, matrix=True)
            )[1]
        for c in range(alpha.shape[0]):
            a = np.ascontiguousarray(alpha[c])
            ccl, cdcl = np.empty(n), np.empty(n)
            lift_kernels.case_lift(lift, c, *table, a, ccl, cdcl, work)
            assert np.array_equal(ccl, cl[c]) and np.array_equal(cdcl, dcl[c])
            if s.spread is not None:
                Dc = np.empty((n, n))
                lift_kernels.lift_matrix(lift, c, *table, a, Dc, work)
                assert np.array_equal(Dc, D[c])


def test_pairwise_sum_is_numpys_for_any_length():
    """`pairwise_sum` adds in numpy's pairwise order (`np.add.reduce` along a contiguous row:
    numpy/_core/src/umath/loops_utils.h.src, ``pairwise_sum``), bit for bit, below 8 terms, in
    one block of up to 128, and through the halving tree above (to 20000 terms, five levels past
    the largest mesh).  Terms of mixed sign over twelve decades make the order show: the
    one-after-the-other sum differs from numpy's for most lengths above 8 (checked too, so the
    comparison can fail)."""
    from tunnel.aero.kernels._compiled_lift import pairwise_nodes, pairwise_sum

    rng = np.random.default_rng(29)
    lengths = [*range(0, 300), 383, 384, 385, 511, 1000, 1031, 2048, 4031, 4032, 4033, 5000, 20000]
    nodes = pairwise_nodes()
    differs = 0
    for n in lengths:
        x = rng.standard_normal(n + 7) * 10.0 ** rng.uniform(-6, 6, n + 7)
        row = x[3 : 3 + n]
        total = pairwise_sum(x, 3, n, *nodes)
        assert total == np.sum(row) or (n == 0 and total == 0.0), n
        assert total == np.sum(np.vstack([row, row]), axis=-1)[1], n  # a row of a 2-D array, as the lift sums
        sequential = 0.0
        for v in row:
            sequential += v
        differs += sequential != total
    assert differs > len(lengths) // 2


def test_the_tables_lift_is_none():
    """The compiled Newton takes the table's lift alone (no spread model, no memory) as None, so
    its kernels compile none of the other models' code (`lifting_line.lift_arguments`), and
    the smoothing's arrays as None where the model has none (`smoothing_kernel_arguments`)."""
    from tunnel.aero import lifting_line, stall_model

    for model_name, memory_on in [("paper", False), *MODELS]:
        for ev, _g, _alpha in _lift_states(model_name, memory_on)[:1]:
            lift = lifting_line.lift_arguments(ev.s, ev.memory, ev.regime)
            assert (lift is None) == (ev.s.spread is None and ev.memory is None), model_name
            smoothing = lifting_line.smoothing_kernel_arguments(stall_model.smoothing_arguments(ev.s))
            assert (smoothing[1] is None) == (model_name != "regularised"), model_name


#: the residual and Jacobian also of the regularised model without memory: the table's lift
#: (None) with the smoothing's arrays
@pytest.mark.parametrize("model_name,memory_on", [*MODELS, ("regularised", False)])
def test_compiled_residual_and_jacobian_of_every_model(model_name, memory_on):
    """The compiled residual and Jacobian of every stall model with and without memory equal the
    numpy ones within 1e-13 of the largest entry: the lift is the same bits (above), and the
    velocity sums of the in-plane panels are added in another order (none here: measured 0)."""
    from tests.jacobians import compiled_residual_and_jacobian

    for ev, g, alpha in _lift_states(model_name, memory_on):
        f1, f2, aux = ev.residual(g, alpha)
        J = ev.jacobian(aux, slice(None), alpha)
        F, Jc = compiled_residual_and_jacobian(ev, g, alpha)
        ref = np.concatenate([f1, f2], axis=1)
        assert np.max(np.abs(F - ref)) <= 1e-13 * np.max(np.abs(ref))
        assert np.max(np.abs(Jc - J)) <= 1e-13 * np.max(np.abs(J))


@pytest.mark.parametrize("name,alpha0", [("spread_kink_step", 14.0), ("spread_tip_fold", 30.0)])
def test_compiled_recovery_of_stored_spread_steps_equals_numpy(numpy_path, name, alpha0):
    """Two stored steps of the spread model's forced roll that need the fallbacks (tests/aero/
    test_spread.py): one across the lift's kink at the stall (the solve with the stall sides held,
    `fixed_regimes`), one at the end of a branch (the branch search, `nearest_branch`, from the
    branch's end).  The whole recovery (`solve_step`) on the compiled Newton gives the numpy
    path's solution, the same branch, within 1e-12 in circulation over 1/2 c V (measured: the same
    bits, both paths calling the same LAPACK on the same numbers)."""
    from tunnel.aero import recovery
    from tunnel.aero.model import build_model

    n_half = {"spread_kink_step": 8, "spread_tip_fold": 16}[name]
    params = OscillationParameters(kind="roll-osc", alpha_deg=np.array([alpha0]))
    spec = load_specimen(ROOT / "specimens" / "basic_wing.toml").with_uniform_panels(0, n_half)
    data = np.load(ROOT / "tests" / "data" / f"{name}.npz")
    v_fixed, A, speed, ag, gg = (data[k] for k in ("v_fixed", "influence", "speed", "alpha_guess", "gamma_guess"))

    def solved():
        model = build_model(spec, SolverOptions(stall_model="spread"), params.velocity, params.density)
        return recovery.solve_step(model, v_fixed, A, speed, ag, gg, lambda: data["alpha_kin"])

    fast = solved()
    numpy_path()
    slow = solved()
    assert fast.converged.all() and slow.converged.all()
    scale = 0.5 * 4.0 * speed[:, None]
    assert np.max(np.abs(fast.circulation - slow.circulation) / scale) < 1e-12
    assert np.max(np.abs(fast.alpha_eff - slow.alpha_eff)) < 1e-12


@pytest.mark.parametrize("separation", ["static", "memory"])
def test_compiled_spread_roll_equals_numpy(numpy_path, separation):
    """The airplane's forced roll through the stall under the spread model, with and without
    memory (the fused step's first pass with the lag's lift, the compiled Newton, the fallbacks):
    coefficients within 1e-9 of the numpy path's and the damping within 1e-8, as for the paper
    model above (both converge to the Newton tolerance, 1e-10, on the same branch; the fin's
    in-plane panels are summed in another order; measured 2e-15)."""
    spec = load_specimen(ROOT / "specimens" / "yankee.toml")
    params = OscillationParameters(kind="roll-osc", alpha_deg=np.array([18.0, 30.0]), cycles=2, steps_per_cycle=24)
    opts = SolverOptions(wake_chords=6.0, stall_model="spread", separation=separation)
    fast = run_oscillation(spec, params, opts)
    numpy_path()
    slow = run_oscillation(spec, params, opts)
    for a, b in zip(fast.cases, slow.cases):
        assert a.attrs["converged"] and b.attrs["converged"]
        for name in ("CL", "Cl", "Cm", "Cn", "CY"):
            assert np.max(np.abs(a.coefficients[name] - b.coefficients[name])) < 1e-9
    assert np.allclose(
        fast.reduction["Clp_plus_Clbetadot_sin_alpha"],
        slow.reduction["Clp_plus_Clbetadot_sin_alpha"],
        rtol=0,
        atol=1e-8,
    )


@pytest.mark.parametrize("model_name", ["paper", "spread"])
def test_compiled_lift_takes_each_sections_time_constants(model_name):
    """A section's own time constants (``tau_separation``, ``tau_pressure``: per panel in the
    ``lift`` tuple) reach the compiled lag: with constants other than the published ones the
    compiled lift is still the numpy lift bit for bit (the same operations on the same numbers,
    as above), and it differs from the lift at the published constants (so they are read)."""
    from tunnel.aero import lifting_line
    from tunnel.aero.dynamic_stall import SeparationLag, StepMemory, TimeConstants

    for ev, _g, alpha in _lift_states(model_name, True)[:2]:
        s, m = ev.s, ev.memory
        own = SeparationLag(s.sections, TimeConstants(4.5, 1.25))
        memory = StepMemory(own, m.index, m.f_old, m.alpha_old, m.ds, m.mu, m.spread)
        ev_own = lifting_line.Evaluator(s, ev.v_fixed, ev.A, ev.v_ref, memory, ev.regime)
        cl, dcl = ev_own.lift(alpha)
        assert not np.array_equal(cl, ev.lift(alpha)[0])
        ccl, cdcl = _compiled_case_lift(s, memory, ev.regime, alpha)
        assert np.array_equal(ccl, cl) and np.array_equal(cdcl, dcl)


@pytest.mark.parametrize("cases", [1, 3])
def test_the_loads_kernel_has_one_signature_for_any_number_of_cases(cases):
    """`panel_loads` takes contiguous arrays whatever the case count: the step hands it
    ``A_body[:, n:]``, contiguous for one case and strided for several, which numba types as two
    layouts and compiled twice (a single-angle run after the main job printed the first-run
    notice again for the paper model)."""
    import numba

    from tunnel.aero.loads import panel_loads_arguments
    from tunnel.aero.model import build_model

    spec = load_specimen(ROOT / "specimens" / "basic_wing.toml")
    model = build_model(spec, SolverOptions(), 100.0, 0.002377)
    n = model.chord.size
    v_fixed, A_body = np.zeros((cases, 2 * n, 3)), np.zeros((cases, 2 * n, n, 3))
    arguments = panel_loads_arguments(model, v_fixed[:, n:], A_body[:, n:])
    layouts = {numba.typeof(a).layout for a in arguments if isinstance(a, np.ndarray) and a.ndim > 1}
    assert layouts == {"C"}
