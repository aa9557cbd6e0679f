"""The spread stall model (`--stall-model spread`): the separation deficit past the stall shared
along the span by a Gaussian of half a chord (docs/theory.md section 2, "The separation spread
over a chord"; `tunnel.aero.stall_model.spread_lift`).

References: Kirchhoff's separation point as in `tunnel.aero.dynamic_stall` (its own tests); the
Gaussian's moments; central differences for the Jacobian; the issue's static bound (32 -> 64
panels within 0.02 in CL) for the mesh convergence, measured in docs/validation.md section 10.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests import stall_states as reg
from tests.conftest import ROOT
from tests.jacobians import central_differences
from tunnel.aero import stall_model
from tunnel.aero.geometry import discretize
from tunnel.aero.options import SolverOptions
from tunnel.rigs.runs import OscillationParameters, StaticParameters, run_oscillation, run_static


def _spec(name="basic_wing"):
    from tunnel.io.toml import load_specimen

    return load_specimen(ROOT / "specimens" / f"{name}.toml")


def _system(spec):
    from tunnel.aero.model import build_model

    return build_model(spec, SolverOptions(stall_model="spread"), 103.0, 0.002377)


def test_gaussian_weights():
    """Each row sums to 1 (to round-off), is zero on the other surfaces, and at mid-semispan
    on a fine wing its second moment is sigma^2 = (c/2)^2 to 1 % (the discrete Gaussian's
    moment on panels of 0.095 c differs from the continuous one by about (w/sigma)^2 / 12 = 0.3 %).
    Mirror images have the same weights in the same order, bit for bit."""
    aero = _system(_spec("yankee"))
    sp, lat = aero.system.spread, aero.lattice
    assert np.allclose(sp.weight.sum(axis=1), 1.0, rtol=0, atol=1e-14)
    surf = np.asarray(lat.surface)
    assert np.all(sp.kernel[surf[:, None] != surf[None, :]] == 0.0)
    for a, b in lat.pairs:
        assert np.array_equal(sp.weight[a], sp.weight[b])
        assert np.array_equal(sp.order[a], lat.mirror[sp.order[b]])
    fine = _system(_spec().with_uniform_panels(0, 32)).system.spread
    lat = discretize(_spec().with_uniform_panels(0, 32))
    i = 16  # mid-semispan of the left wing
    mid = np.asarray(lat.midpoint)
    m2 = np.sum(fine.kernel[i] * np.sum((mid - mid[i]) ** 2, axis=1))  # distances in 3-D (the dihedral)
    sigma = stall_model.SPREAD_SIGMA_CHORDS * lat.chord[i]
    assert abs(m2 / sigma**2 - 1.0) < 0.01


@pytest.mark.parametrize("band", [(15.5, 18.5), (20.0, 40.0), (5.0, 25.0), (-40.0, -21.0)])
def test_jacobian_matches_finite_differences(band, monkeypatch):
    """The full d cl_i / d alpha_j of the shared separation in the Newton Jacobian, against
    central differences of the residual, h = 1e-6: within 1e-6 of the largest entry
    (truncation h^2 |F'''| ~ 1e-11, round-off 1e-16 / h ~ 1e-10; the kink of the deficit
    at the stall angle is avoided by the random angles, which miss it)."""
    real = reg.build_model
    monkeypatch.setattr(
        reg, "build_model", lambda spec, opts, *a: real(spec, SolverOptions(stall_model="spread", wake_chords=2.0), *a)
    )
    aero, ev, g, alpha = reg.post_stall_state(band=band)
    n = g.shape[1]
    f1, f2, aux = ev.residual(g, alpha)
    J = ev.jacobian(aux, slice(None), alpha)
    fd = central_differences(ev, g, alpha, h=1e-6)
    assert fd.shape == J.shape
    assert np.max(np.abs(J - fd)) < 1e-6 * np.max(np.abs(J))
    off = J[:, :n, n:].copy()
    off[:, np.arange(n), np.arange(n)] = 0.0
    assert np.max(np.abs(off)) > 0.0 or band == (5.0, 25.0)  # the lift couples the panels' angles


def test_below_the_stall_the_models_are_bitwise_equal():
    """Where no panel is past a stall the deficit is zero: the spread lift is the table's bit
    for bit, and the step keeps the table's solve (the paper model's, compiled where numba
    is), so a static sweep 0..12 deg both ways and a forced roll at 4 deg give the paper
    model's bits."""
    spec = _spec().with_uniform_panels(0, 8)
    params = StaticParameters(alpha_deg=np.arange(0.0, 13.0, 2.0), direction="both")
    reg.same_cases(
        run_static(spec, params, SolverOptions()), run_static(spec, params, SolverOptions(stall_model="spread"))
    )
    osc = OscillationParameters(kind="roll-osc", alpha_deg=np.array([4.0]), cycles=2, steps_per_cycle=24)
    reg.same_cases(
        run_oscillation(spec, osc, SolverOptions(wake_chords=4.0)),
        run_oscillation(spec, osc, SolverOptions(wake_chords=4.0, stall_model="spread")),
    )


def test_spread_lift_below_the_stall_is_the_table():
    """The lift itself: angles between the stalls give the table's cl and slope bit for bit."""
    aero = _system(_spec())
    s = aero.system
    alpha = np.radians(np.random.default_rng(3).uniform(-10.0, 14.0, size=(4, aero.lattice.n_panels)))
    cl, dcl = stall_model.spread_lift(s, alpha)
    ref_cl, ref_dcl, _, _ = s.sections.evaluate(s.section, alpha)
    assert np.array_equal(cl, ref_cl) and np.array_equal(dcl, ref_dcl)


def test_spread_model_is_mirror_exact_through_the_stall():
    """Symmetric static sweep 14..24 deg at the paper's 8 panels: past the stall, converged,
    Cl = Cn = CY = 0.0 exactly and the circulation mirror-symmetric bit for bit (the rows'
    sums in the mirror-invariant order)."""
    spec = _spec()
    run = run_static(
        spec,
        StaticParameters(alpha_deg=np.arange(14.0, 25.0, 1.0), direction="up"),
        SolverOptions(stall_model="spread"),
    )
    lat = discretize(spec)
    past = False
    for c in run.cases:
        assert c.attrs["converged"]
        for name in ("Cl", "Cn", "CY"):
            assert np.all(c.coefficients[name] == 0.0), name
        gam = c.panels["gamma"][-1]
        assert np.array_equal(gam[lat.pairs[:, 0]], gam[lat.pairs[:, 1]])
        past |= bool(np.any(c.panels["stalled"][-1]))
    assert past
    assert run.rig["stall_model"] == "spread"


@pytest.mark.slow
def test_static_sweep_converges_with_the_mesh_and_has_one_cell():
    """The up-sweep 0..30 deg at 32 and 64 panels across the basic wing: CL within 0.02 at every
    angle (the issue's bound; measured 0.0113, and 0.0110 below the stall, where it is the
    attached lifting line's own discretisation error: docs/validation.md section 10), every
    angle converged, and at every angle one stall cell, a single run of panels past cl_max
    about the root, as the lifting-line cell spacing of 6.7-10.7 chords allows on the
    6.1-chord span (docs/theory.md section 2)."""
    cl = {}
    for n in (32, 64):
        run = run_static(
            _spec().with_uniform_panels(0, n // 2),
            StaticParameters(alpha_deg=np.arange(0.0, 31.0, 1.0), direction="up"),
            SolverOptions(stall_model="spread"),
        )
        assert all(c.attrs["converged"] for c in run.cases)
        cl[n] = run.reduction["CL"]
        for c in run.cases:
            s = np.concatenate([[0], c.panels["stalled"][-1].astype(int), [0]])
            assert np.count_nonzero(np.diff(s) == 1) <= 1, c.attrs["alpha_deg"]
        assert np.any(run.cases[-1].panels["stalled"][-1])
    assert np.max(np.abs(cl[32] - cl[64])) < 0.02


def test_spread_with_memory_below_the_stall_is_the_paper_model_with_memory():
    """With separation memory the lag's input is the spread separation point; where no panel's
    angle (nor its lagged angle) is past a stall the deficit is zero, the input is f_st and the
    lagged lift and its Jacobian are the paper model's with memory bit for bit: a forced roll at
    4 deg at 16 panels, both ways (numpy path, memory)."""
    spec = _spec().with_uniform_panels(0, 8)
    osc = OscillationParameters(kind="roll-osc", alpha_deg=np.array([4.0]), cycles=2, steps_per_cycle=24)
    reg.same_cases(
        run_oscillation(spec, osc, SolverOptions(wake_chords=4.0, separation="memory")),
        run_oscillation(spec, osc, SolverOptions(wake_chords=4.0, stall_model="spread", separation="memory")),
    )


def test_spread_with_memory_and_zero_time_constants_is_the_static_spread(monkeypatch):
    """tau1 = tau2 = 0: the lag returns its input, the spread separation point of the new angles,
    so a pitch oscillation through the stall (15 +- 10 deg, the paper's 8 panels) is the static
    spread model's run to the Newton tolerance (1e-10 in the residual; the lift is the same
    expression regrouped, cl_st + ((f_st + d - G d) - f_st) delta against cl_st + (d - G d) delta,
    so the bits differ at round-off), and the recorded separation is
    `tunnel.aero.stall_model.spread_separation` of the recorded angles (their round trip through
    degrees costs 1e-16 rad, times |du/dalpha| < 10)."""
    from tunnel.aero import dynamic_stall
    from tunnel.aero.dynamic_stall import TimeConstants
    from tunnel.aero.model import build_model

    monkeypatch.setattr(dynamic_stall, "published_time_constants", lambda: TimeConstants(0.0, 0.0))
    spec = _spec()
    osc = OscillationParameters(
        kind="pitch-osc", alpha_deg=np.array([15.0]), amplitude_deg=10.0, frequency_hz=1.0, cycles=2, steps_per_cycle=16
    )
    static = run_oscillation(spec, osc, SolverOptions(wake_chords=4.0, stall_model="spread"))
    memory = run_oscillation(spec, osc, SolverOptions(wake_chords=4.0, stall_model="spread", separation="memory"))
    a, b = static.cases[0], memory.cases[0]
    assert a.attrs["converged"] and b.attrs["converged"]
    assert np.max(b.panels["alpha_eff_deg"]) > 19.0  # past the drop
    for name in ("CL", "Cm"):
        assert np.max(np.abs(a.coefficients[name] - b.coefficients[name])) < 1e-8, name
    aero = build_model(spec, SolverOptions(stall_model="spread"), 103.0, 0.002377)
    u = stall_model.spread_separation(aero.system, np.radians(b.panels["alpha_eff_deg"]))[0]
    assert np.max(np.abs(b.panels["separation"] - u)) < 1e-12
    f_st = aero.system.spread.kirchhoff.static(aero.section_index, np.radians(b.panels["alpha_eff_deg"])).f
    assert np.max(np.abs(u - f_st)) > 0.05  # the shared point is not f_st
    assert memory.rig["separation"] == "memory" and memory.rig["stall_model"] == "spread"


def test_a_symmetric_fold_keeps_the_symmetry():
    """A step of the symmetric departure at 16 wing panels (tests/data/spread_symmetric_fold.npz,
    written by make_spread_symmetric_fold.py) that Newton, the relaxation and both retries
    leave unconverged.  Its system and guess are mirror-symmetric bit for bit.

    - `nearest_branch` on it: the candidates that flip a fin panel (in the mirror plane)
      converge on an asymmetric solution nearer the guess than the symmetric ones (RMS 40
      against 57, measured), and are not taken: the circulation is mirror-symmetric bit for
      bit, the fin's zero (the symmetric candidates all reach the attached branch).
    - The whole recovery (`solve_step`) converges there before the branch search, through
      the solve with the stall sides held (`fixed_regimes`), on a symmetric solution too.
    """
    from tunnel.aero import lifting_line, recovery
    from tunnel.flight.atmosphere import density_at
    from tunnel.flight.trim import AeroCache

    data = np.load(ROOT / "tests" / "data" / "spread_symmetric_fold.npz")
    spec = _spec("yankee").with_split_panels("wing", 2)
    model = AeroCache(spec, SolverOptions(stall_model="spread"), 103.0, density_at(3000.0, spec.units)).get(
        -15.0
    )  # the maneuver's, its tail after the stall
    lat = model.lattice
    v_fixed, A, speed, ag, gg = (data[k] for k in ("v_fixed", "influence", "speed", "alpha_guess", "gamma_guess"))
    assert recovery.mirror_symmetric(lat, v_fixed, A, ag, gg).all() and np.any(ag > model.stall_pos)
    kw = recovery.solver_keywords(model.options)
    plain = lifting_line.solve(model.system, v_fixed, A, speed, ag, gg, **kw)
    assert not plain.converged[0]
    jumped = recovery.nearest_branch(model, plain, np.array([0]), v_fixed, A, speed, ag, gg, kw)
    assert jumped.converged.all()
    assert recovery.mirror_symmetric(lat, v_fixed, A, jumped.alpha_eff, jumped.circulation).all()
    sol = recovery.solve_step(model, v_fixed, A, speed, ag, gg, lambda: data["alpha_kin"])
    assert sol.converged.all()
    assert recovery.mirror_symmetric(lat, v_fixed, A, sol.alpha_eff, sol.circulation).all()


def test_held_regimes_lift_and_jacobian(monkeypatch):
    """The spread lift with each panel's side of its stalls held (`stall_model.regimes`): held
    at the angles' own sides it is the lift bit for bit; held across the stall it continues the
    deficit's formula smoothly, and the Newton Jacobian with the held sides matches central
    differences (h = 1e-6, within 1e-6 of the largest entry, as above) on angles within 1 deg
    of the stall on both sides, where the model's own lift has its kink."""
    from tunnel.aero import lifting_line

    real = reg.build_model
    monkeypatch.setattr(
        reg, "build_model", lambda spec, opts, *a: real(spec, SolverOptions(stall_model="spread", wake_chords=2.0), *a)
    )
    aero, ev, g, alpha = reg.post_stall_state(band=(14.0, 16.0))
    s = aero.system
    own = stall_model.regimes(s, alpha)
    assert np.any(own == 1) and np.any(own == 0)
    for a, b in zip(
        stall_model.spread_lift(s, alpha, matrix=True), stall_model.spread_lift(s, alpha, matrix=True, regime=own)
    ):
        assert np.array_equal(a, b)
    flipped = np.where(own == 1, 0, 1).astype(np.int8)  # every panel held on the other side
    held = lifting_line.Evaluator(s, ev.v_fixed, ev.A, ev.v_ref, regime=flipped)
    f1, f2, aux = held.residual(g, alpha)
    assert not np.array_equal(aux[4], ev.residual(g, alpha)[2][4])
    J = held.jacobian(aux, slice(None), alpha)
    fd = central_differences(held, g, alpha, h=1e-6)
    assert np.max(np.abs(J - fd)) < 1e-6 * np.max(np.abs(J))
    with pytest.raises(ValueError):
        lifting_line.Evaluator(aero.table_system, ev.v_fixed, ev.A, ev.v_ref, regime=own)


def _stored_roll_step(name, n_half, alpha_deg, branch_rule=None):
    """A stored step of the basic wing's forced roll under the spread model (tests/data/
    ``name``.npz, written by make_spread_roll_steps.py at ``n_half`` uniform panels per half
    and ``alpha_deg``): the model of that roll, the stored inputs, the solver's keywords.
    ``branch_rule``: `SolverOptions.branch_rule` (None: the spread model's own, the transient)."""
    from tunnel.aero import recovery
    from tunnel.aero.model import build_model

    params = OscillationParameters(kind="roll-osc", alpha_deg=np.array([alpha_deg]))
    model = build_model(
        _spec().with_uniform_panels(0, n_half),
        SolverOptions(stall_model="spread", branch_rule=branch_rule),
        params.velocity,
        params.density,
    )
    return model, np.load(ROOT / "tests" / "data" / f"{name}.npz"), recovery.solver_keywords(model.options)


def test_a_step_across_the_kink_converges():
    """A step of the forced roll (basic wing, 16 uniform panels, 14 deg, the spread model;
    tests/data/spread_kink_step.npz, written by make_spread_roll_steps.py) that Newton, the
    relaxation and both retries leave at a residual of 6.6e-4: it cycles over the kink of the
    spread lift at the stall angle.  Solved with each panel's side of its stalls held
    (`tunnel.aero.recovery.fixed_regimes`), it converges: to a solution of the model's own
    equations (the residual evaluated afresh within the tolerance) with the stall pattern
    of the step's guess, the continued branch, and that is the step's solution under the search
    rule (the branch search's jump from the branch's end, which comes after, would converge it
    too; the spread model's own rule, the transient, reaches the same solution:
    tests/aero/test_branch_rule.py)."""
    from tunnel.aero import lifting_line, recovery

    model, data, kw = _stored_roll_step("spread_kink_step", 8, 14.0, branch_rule="search")
    v_fixed, A, speed, ag, gg = (data[k] for k in ("v_fixed", "influence", "speed", "alpha_guess", "gamma_guess"))
    plain = lifting_line.solve(model.system, v_fixed, A, speed, ag, gg, **kw)
    assert not plain.converged[0] and plain.residual[0] > 1e-4
    held = recovery.fixed_regimes(model.system, plain, np.array([0]), v_fixed, A, speed, ag, gg, kw)
    assert held.converged[0]
    sol = recovery.solve_step(model, v_fixed, A, speed, ag, gg, lambda: data["alpha_kin"])
    assert sol.converged[0] and np.array_equal(sol.circulation, held.circulation)  # the step takes that solution
    ev = lifting_line.Evaluator(model.system, v_fixed, A, speed)
    f1, f2, _ = ev.residual(sol.circulation / ev.scale, sol.alpha_eff)
    assert max(np.abs(f1).max(), np.abs(f2).max()) <= model.options.tolerance
    assert np.array_equal(stall_model.regimes(model.system, sol.alpha_eff), stall_model.regimes(model.system, ag))
    assert sol.iterations[0] > plain.iterations[0]  # every solve's iterations are counted


def test_a_branch_that_ends_at_the_stall_angle_jumps_from_its_end():
    """A step of the forced roll (basic wing, 32 uniform panels, 30 deg, the spread model;
    tests/data/spread_tip_fold.npz, written by make_spread_roll_steps.py) whose branch ends
    at a panel's stall angle: the panel at the edge of the right tip's attached zone.

    - Newton stops on a residual of 2e-4 with that panel at its stall angle, and the
      solve with the sides held (`fixed_regimes`) finds no solution there: held past its
      stall the panel's solution is below it, held below it is past it (a fold at the kink).
    - No flip of the step's guess converges.  The same flips of the state the solve
      stopped at do (`nearest_branch`), and the one taken is the smallest jump: the edge
      panel falls back from its stall angle by more than 1 deg (measured: 15.0 to 13.7 deg)
      while every other panel moves by less than 0.2 deg.
    """
    from tunnel.aero import lifting_line, recovery

    model, data, kw = _stored_roll_step("spread_tip_fold", 16, 30.0)
    v_fixed, A, speed, ag, gg = (data[k] for k in ("v_fixed", "influence", "speed", "alpha_guess", "gamma_guess"))
    plain = lifting_line.solve(model.system, v_fixed, A, speed, ag, gg, **kw)
    assert not plain.converged[0] and plain.residual[0] > 1e-5
    edge = int(np.argmin(np.abs(plain.alpha_eff[0] - model.stall_pos)))
    assert abs(np.degrees(plain.alpha_eff[0, edge] - model.stall_pos[edge])) < 0.05
    held = recovery.fixed_regimes(
        model.system, plain, np.array([0]), v_fixed, A, speed, plain.alpha_eff, plain.circulation, kw
    )
    assert not held.converged[0]
    guess_only = recovery.nearest_branch(model, plain, np.array([0]), v_fixed, A, speed, ag, gg, kw, from_end=False)
    assert not guess_only.converged[0]
    sol = recovery.solve_step(model, v_fixed, A, speed, ag, gg, lambda: data["alpha_kin"])
    assert sol.converged[0]
    moved = np.degrees(sol.alpha_eff[0] - plain.alpha_eff[0])
    assert moved[edge] < -1.0 and np.max(np.abs(np.delete(moved, edge))) < 0.2


def test_cli_stall_model_spread(tmp_path):
    """`--stall-model spread` reaches the file, with `--separation memory` too; an unknown
    model is one line, exit 2, nothing written."""
    from typer.testing import CliRunner

    from tunnel.cli.main import app
    from tunnel.io.hdf5 import read_run

    spec = str(ROOT / "specimens" / "basic_wing.toml")
    for sep in ("static", "memory"):
        out = tmp_path / f"ok-{sep}.h5"
        res = CliRunner().invoke(
            app,
            [
                "static",
                spec,
                "--alpha",
                "18",
                "--stall-model",
                "spread",
                "--separation",
                sep,
                "--out",
                str(out),
                "--no-png",
            ],
        )
        assert res.exit_code == 0, res.output
        rig = read_run(out).rig
        assert rig["stall_model"] == "spread" and rig["separation"] == sep
    bad = tmp_path / "bad.h5"
    res = CliRunner().invoke(app, ["static", spec, "--alpha", "18", "--stall-model", "spreading", "--out", str(bad)])
    assert res.exit_code == 2 and "Traceback" not in res.output and not bad.exists()
    assert len(res.output.strip().splitlines()) == 1, res.output


def test_a_case_does_not_depend_on_its_batch(monkeypatch):
    """The numpy Newton solves each case of a batch as if alone, bit for bit: three post-stall
    states of the spread model solved together and each one by itself give the same
    circulation and angles (a (C, k) @ (k, m) product's rows depend on C at round-off, which a
    post-stall roll amplifies: `tunnel.aero.lifting_line._rowwise`)."""
    from tunnel.aero import lifting_line

    real = reg.build_model
    monkeypatch.setattr(
        reg, "build_model", lambda spec, opts, *a: real(spec, SolverOptions(stall_model="spread", wake_chords=2.0), *a)
    )
    aero, ev, g, alpha = reg.post_stall_state(n_half=16, band=(20.0, 34.0))
    gamma = g * ev.scale
    both = lifting_line.solve(aero.system, ev.v_fixed, ev.A, ev.v_ref, alpha, gamma)
    assert both.converged.all()
    for c in range(alpha.shape[0]):
        one = lifting_line.solve(
            aero.system, ev.v_fixed[c : c + 1], ev.A[c : c + 1], ev.v_ref[c : c + 1], alpha[c : c + 1], gamma[c : c + 1]
        )
        assert np.array_equal(one.circulation[0], both.circulation[c])
        assert np.array_equal(one.alpha_eff[0], both.alpha_eff[c])


def test_rowwise_products_do_not_depend_on_the_batch():
    """`tunnel.aero.lifting_line._rowwise`, the Newton step's change of basis: each row of a batch
    gives the bits of the same row multiplied alone, at the sizes of a 64-panel wing
    (k = m = 128) and batches of 1 to 21 cases (a plain (C, k) @ (k, m) product does not, on
    the BLAS measured here: other kernels for other C)."""
    from tunnel.aero.lifting_line import _rowwise

    rng = np.random.default_rng(0)
    M = rng.standard_normal((128, 128))
    X = rng.standard_normal((21, 128))
    full = _rowwise(X, M)
    for C in (1, 2, 3, 5, 21):
        assert np.array_equal(_rowwise(X[:C], M), full[:C])


def test_a_fold_with_memory_jumps_from_where_newton_stalled(monkeypatch):
    """Spread + memory, forced roll at 28 deg on the basic wing with 16 uniform panels a side
    and the two outer ones halved (docs/validation.md section 10, `tiprefine`): at the 5th step
    a panel at 17.96 deg, in the band where the lift at a fixed separation point falls, reaches
    a fold.  Newton from the step's guess stalls near it (measured: residual 2.2e-3), and the
    relaxation that follows throws the case off the branch (measured: 2.7e6, angles to -134 deg).

    - The branch search jumps from the end of the branch (`recovery.branch_end`: Newton from
      the guess without the relaxation), not from the failed solve's final state: the end lies
      within 1 deg of the guess at every panel and its residual is below 1e-2.
    - With that, every step of the roll converges.  With the jump taken from the failed
      solve's final state instead, two steps stay unconverged and this test fails (checked).
    """
    from dataclasses import replace

    from tunnel.aero import recovery

    spec = _spec().with_uniform_panels(0, 16)
    s0 = spec.surfaces[0]
    st = np.asarray(s0.stations, dtype=float)
    st = np.concatenate([st[:-3], [st[-3], 0.5 * (st[-3] + st[-2]), st[-2], 0.5 * (st[-2] + st[-1]), 1.0]])
    spec = spec.with_surface(
        0, replace(s0, stations=st, chords=np.full(36, s0.chords[0]), sections=(s0.sections[0],) * 36)
    )
    seen = []
    real = recovery.nearest_branch

    def watched(model, sol, bad, v_fixed, A, speed, alpha_guess, gamma_guess, kw, memory=None, system=None, **k):
        if not seen:
            seen.append((model, sol, bad, v_fixed, A, speed, alpha_guess, gamma_guess, kw, memory, system))
        return real(model, sol, bad, v_fixed, A, speed, alpha_guess, gamma_guess, kw, memory, system, **k)

    monkeypatch.setattr(recovery, "nearest_branch", watched)
    run = run_oscillation(
        spec,
        OscillationParameters(kind="roll-osc", alpha_deg=np.array([28.0]), cycles=2, steps_per_cycle=60),
        SolverOptions(stall_model="spread", separation="memory", branch_rule="search"),
    )
    assert run.cases[0].attrs["converged"]
    assert seen, "the fold was not reached: the test no longer exercises the branch search"
    model, sol, bad, v_fixed, A, speed, ag, gg, kw, memory, system = seen[0]
    assert not (sol.residual[bad] < 1.0).any()  # the failed solve's final state is off the branch
    end = recovery.branch_end(model, bad, v_fixed, A, speed, ag, gg, kw, memory, system)
    assert np.all(end.residual < 1e-2)
    assert np.degrees(np.max(np.abs(end.alpha_eff - ag[bad]))) < 1.0


def test_the_tip_refined_specimen_is_the_studys_mesh():
    """specimens/basic_wing_tips.toml is basic_wing.toml's geometry on the mesh of the tip
    study (docs/scripts/stall_convergence.py `tip_refined(spec, 32, 0.4)`), bit for bit."""
    base, tips = _spec(), _spec("basic_wing_tips")
    study = base.with_uniform_panels(0, 16)
    study = study.with_surface(0, study.surfaces[0].with_tips_refined(0.4))
    a, b = tips.surfaces[0], study.surfaces[0]
    assert a.n_panels == 36
    for k in ("stations", "chords", "root_quarter_chord"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k))
    assert (a.sections, a.span, a.dihedral, a.incidence, a.sweep) == (
        b.sections,
        b.span,
        b.dihedral,
        b.incidence,
        b.sweep,
    )
    assert (tips.reference_area, tips.reference_span, tips.reference_chord, tips.mass) == (
        base.reference_area,
        base.reference_span,
        base.reference_chord,
        base.mass,
    )


def test_deep_stall_damping_needs_the_tips_resolved():
    """Spread + memory forced roll (the main job's rig, 2 cycles of 60 steps) at 34 and 40 deg,
    where 32 uniform panels miss the 64-panel damping by 0.042 (docs/validation.md section 10):
    with the panels within 0.4 c of the tips halved (`tip_refinement_chords`, 36 panels) the
    damping is the 64-uniform-panel value within 0.004, the agreement validation.md states for
    32-40 deg (measured 0.0003 / 0.0001 here).  The 32-uniform difference (> 0.03) shows the
    test tells the meshes apart: the refinement does the work."""
    base = _spec()
    rig = OscillationParameters(kind="roll-osc", alpha_deg=np.array([34.0, 40.0]), cycles=2, steps_per_cycle=60)
    opts = SolverOptions(stall_model="spread", separation="memory")
    damping = {}
    for name, spec in (
        ("tips", _spec("basic_wing_tips")),
        ("64", base.with_uniform_panels(0, 32)),
        ("32", base.with_uniform_panels(0, 16)),
    ):
        run = run_oscillation(spec, rig, opts)
        assert all(c.attrs["converged"] for c in run.cases), name
        damping[name] = run.reduction["Clp_plus_Clbetadot_sin_alpha"]
    assert np.max(np.abs(damping["tips"] - damping["64"])) < 0.004
    assert np.min(np.abs(damping["32"] - damping["64"])) > 0.03
