"""Attached flow on graded and narrow-panel meshes (docs/theory.md section 2, "Narrow panels").

The paper's form of the lifting-line equations has a Newton basin, in circulation, about a
panel's width over its chord wide; on a cosine mesh of the basic wing with 50 panels per half
the solve at 4 deg did not converge (2565 iterations).  A step whose first Newton pass fails from
a guess with no panel past a stall is solved in the velocity-component form, linear in the
circulation, from that guess (`tunnel.aero.lifting_line._attached`).

References: the equations' own residual (each solution is checked against the tolerance, not
against an answer); the component form's Jacobian against central differences; the count of
the component form's iterations against the panel-width ratio; AVL's spacing (SPACER,
`tests.wings.avl_spacing`) for the AVL-style mesh.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests import stall_states
from tests.conftest import ROOT
from tests.wings import avl_spacing, with_half_span_edges
from tunnel.aero import kernels, lifting_line
from tunnel.aero.options import SolverOptions
from tunnel.io.toml import load_specimen, panel_edges
from tunnel.rigs.runs import StaticParameters, run_static


@pytest.fixture
def component_iterations(monkeypatch):
    """The iterations of each call of the component-form stage (compiled or numpy)."""
    seen = []
    for name in ("_components_compiled", "_components_numpy"):
        real = getattr(lifting_line, name)

        def watched(*args, _real=real):
            out = _real(*args)
            seen.append(int(np.max(out[-1])))
            return out

        monkeypatch.setattr(lifting_line, name, watched)
    return seen


def _basic_wing(edges):
    return with_half_span_edges(load_specimen(ROOT / "specimens" / "basic_wing.toml"), edges)


def _static_4_deg(spec):
    run = run_static(spec, StaticParameters(alpha_deg=np.array([4.0]), direction="up"), SolverOptions())
    return run.cases[0]


#: The bound on a narrow-panel step's iterations: the first Newton pass's budget
#: (`SolverOptions.max_newton`, 30), which the paper's form may spend, and the component form's,
#: measured 3 at width ratios of 20 to 153 (AVL cosine and -sine spacing, 16-160 strips a side);
#: 5 leaves room for a harder step.
BOUND = SolverOptions().max_newton + 5


def test_fifty_cosine_panels_per_half_converge_at_4_deg(component_iterations):
    """The record's failing case (the basic wing at 50 cosine panels per half, 4 deg: 2565
    iterations, not converged): converged within BOUND iterations, the component form in 3."""
    edges = panel_edges(50, "cosine", "mirrored")
    w = np.diff(edges)
    assert w.max() / w.min() > 60  # 63.7
    case = _static_4_deg(_basic_wing(edges))
    assert case.attrs["converged"] and case.attrs["iterations_max"] <= BOUND
    assert component_iterations and max(component_iterations) <= 5


def test_an_avl_cosine_mesh_with_a_width_ratio_over_100_converges(component_iterations):
    """AVL's cosine spacing (Sspace 1.0, fine at both ends) with 160 strips a side: a panel-width
    ratio of 102, the narrowest panel 3e-4 chords wide.  Converged within BOUND iterations."""
    edges = avl_spacing(160, 1.0)
    w = np.diff(edges)
    assert w.max() / w.min() >= 100
    case = _static_4_deg(_basic_wing(edges))
    assert case.attrs["converged"] and case.attrs["iterations_max"] <= BOUND
    assert component_iterations and max(component_iterations) <= 5


def test_the_component_iterations_do_not_grow_with_the_width_ratio(component_iterations):
    """AVL's -sine spacing (Sspace -2, fine at the tip) at width ratios of 20 and 102 (16 and 80
    strips a side): the component form takes the same number of iterations (measured 3 and 3),
    where the paper's form alone does not converge within its budget at either."""
    counts = []
    for n in (16, 80):
        component_iterations.clear()
        case = _static_4_deg(_basic_wing(avl_spacing(n, -2.0)))
        assert case.attrs["converged"] and case.attrs["iterations_max"] <= BOUND
        counts.append(max(component_iterations))
    assert counts[1] <= counts[0] + 1


def test_uniform_meshes_never_enter_the_stage(component_iterations):
    """On the committed uniform mesh the paper's form converges from every attached guess: a
    sweep from -10 to 14 deg never runs the component form (its results are the paper form's
    bits, docs/theory.md section 2)."""
    spec = load_specimen(ROOT / "specimens" / "basic_wing.toml")
    run = run_static(spec, StaticParameters(alpha_deg=np.arange(-10.0, 15.0, 2.0), direction="both"), SolverOptions())
    assert all(c.attrs["converged"] for c in run.cases)
    assert not component_iterations


def _component_differences(ev, g, alpha, h=1e-6):
    """Central differences of `Evaluator.components` (C, 2n, 2n), columns as the Jacobian's."""
    n = g.shape[1]
    fd = np.empty((g.shape[0], 2 * n, 2 * n))
    for k in range(2 * n):
        dg, da = np.zeros_like(g), np.zeros_like(alpha)
        (dg if k < n else da)[:, k % n] = h
        p1, p2 = ev.components(g + dg, alpha + da)[:2]
        m1, m2 = ev.components(g - dg, alpha - da)[:2]
        fd[:, :, k] = np.concatenate([p1 - m1, p2 - m2], axis=1) / (2 * h)
    return fd


@pytest.mark.parametrize("model_name,band", [("paper", (5.0, 12.0)), ("paper", (15.5, 18.5)), ("spread", (20.0, 40.0))])
def test_component_jacobian_matches_finite_differences(model_name, band, monkeypatch):
    """The component form's Jacobian (`Evaluator.component_jacobian`) against central differences,
    h = 1e-6: within 1e-6 of the largest entry (truncation h^2 |F'''| ~ 1e-11, round-off 1e-16 / h
    ~ 1e-10), below the stall, in the drop and under the spread model's full angle coupling."""
    real = stall_states.build_model
    monkeypatch.setattr(
        stall_states,
        "build_model",
        lambda spec, opts, *a: real(spec, SolverOptions(stall_model=model_name, wake_chords=2.0), *a),
    )
    aero, ev, g, alpha = stall_states.post_stall_state(band=band)
    aux = ev.residual(g, alpha)[2]
    J = ev.component_jacobian(aux, alpha)
    fd = _component_differences(ev, g, alpha)
    assert np.max(np.abs(J - fd)) < 1e-6 * np.max(np.abs(J))


@pytest.mark.skipif(kernels.compiled() is None, reason="numba not installed")
def test_compiled_component_stage_equals_numpy(monkeypatch):
    """The compiled component-form Newton (`newton_components_case`) against the numpy one on the
    50-cosine-panel wing at 4 deg: the same iterations, solutions within 1e-12 (the Newton
    tolerance is 1e-10; the two paths differ in the velocity sums' order and LAPACK at
    round-off)."""
    captured = {}
    real = lifting_line._attached

    def capture(ev, system, state, iterations, tolerance, budget, failed, guess):
        captured.setdefault("args", (ev, system, failed, guess, tolerance, budget))
        return real(ev, system, state, iterations, tolerance, budget, failed, guess)

    monkeypatch.setattr(lifting_line, "_attached", capture)
    _static_4_deg(_basic_wing(panel_edges(50, "cosine", "mirrored")))
    ev, system, failed, guess, tol, budget = captured["args"]
    g0, a0 = guess
    fast = lifting_line._components_compiled(
        kernels.compiled(), ev, system, failed, g0[failed], a0[failed], tol, budget
    )
    slow = lifting_line._components_numpy(ev, system, failed, g0[failed], a0[failed], tol, budget)
    assert np.all(fast[5] <= tol) and np.all(slow[5] <= tol)
    assert np.array_equal(fast[6], slow[6])
    assert np.max(np.abs(fast[0] - slow[0])) < 1e-12 and np.max(np.abs(fast[1] - slow[1])) < 1e-12
