"""Above the stall: several solutions, hysteresis, and exact mirror symmetry.

Reference: theory.md section 8 ("Stall", "Symmetry"); Schairer (1939) for the
existence of unsymmetrical solutions with a rolling moment in symmetric flight.
"""

from __future__ import annotations

import numpy as np

from tests.conftest import ROOT
from tests.stall_states import count_nearest_branch
from tunnel.aero.options import SolverOptions
from tunnel.io.toml import load_specimen
from tunnel.rigs.runs import OscillationParameters, StaticParameters, run_oscillation, run_static


def _spec(name):
    return load_specimen(ROOT / "specimens" / f"{name}.toml")


def test_basic_wing_has_symmetric_and_asymmetric_solutions_above_stall():
    """At 17-20 deg the symmetric guess gives a symmetric solution (Cl exactly 0:
    the arithmetic is mirror-exact) and the asymmetric guess an asymmetric one: a
    stall pattern that is not its own mirror image and a rolling moment far above
    round-off (|Cl| > 1e-3).  Its size depends on the cell pattern the seed lands
    on: at 18 deg one stalled panel on the left against two on the right nearly
    balance (|Cl| 0.005); at 17, 19 and 20 deg it is of aileron size (0.03;
    Schairer), and the test asks that at least there (|Cl| > 0.01)."""
    run = run_static(
        _spec("basic_wing"),
        StaticParameters(alpha_deg=np.arange(8.0, 21.0), direction="up", seed="asymmetric"),
        SolverOptions(),
    )
    red = run.reduction
    assert all(c.attrs["converged"] for c in run.cases)
    sym = red["branch"] == 0
    asym = red["branch"] == 1
    assert np.all(red["Cl"][sym] == 0.0) and np.all(red["Cn"][sym] == 0.0) and np.all(red["CY"][sym] == 0.0)
    above = asym & (red["alpha_deg"] >= 17)
    assert np.all(np.abs(red["Cl"][above]) > 1e-3)
    assert np.sum(np.abs(red["Cl"][above]) > 0.01) >= 3
    for c in run.cases:
        if c.attrs["branch"] == 1 and c.attrs["alpha_deg"] >= 17:
            pattern = c.panels["stalled"][-1]
            assert not np.array_equal(pattern, pattern[::-1]), c.attrs["alpha_deg"]
    below = asym & (red["alpha_deg"] <= 10)
    assert np.all(np.abs(red["Cl"][below]) < 1e-9)  # no asymmetric solution before the stall


def test_sweeping_up_and_down_gives_lift_hysteresis():
    """Continuation along the sweep: the up sweep stays attached past the angle where
    the down sweep is still stalled, so CL differs between directions above stall
    (by more than 0.1), and coincides below (the unique attached solution)."""
    run = run_static(
        _spec("basic_wing"), StaticParameters(alpha_deg=np.arange(8.0, 25.0), direction="both"), SolverOptions()
    )
    red = run.reduction
    up = {a: cl for a, cl, d in zip(red["alpha_deg"], red["CL"], red["direction"]) if d == "up"}
    down = {a: cl for a, cl, d in zip(red["alpha_deg"], red["CL"], red["direction"]) if d == "down"}
    gap = max(abs(up[a] - down[a]) for a in up)
    assert gap > 0.1
    assert abs(up[8.0] - down[8.0]) < 1e-9


def test_complete_configuration_stays_exactly_symmetric_through_the_stall():
    """Symmetric specimen (wing, tail, fin on the centreline) in symmetric pitch
    oscillation through the stall: roll, yaw and side force stay below 1e-9 at every
    step (they are exactly zero: round-off asymmetry would itself seed a wing drop)."""
    params = OscillationParameters(
        kind="pitch-osc",
        alpha_deg=np.array([12.0, 16.0]),
        amplitude_deg=6.0,
        frequency_hz=1.0,
        cycles=2,
        steps_per_cycle=24,
    )
    run = run_oscillation(_spec("yankee"), params, SolverOptions(wake_chords=6.0))
    for case in run.cases:
        assert case.attrs["converged"]
        for name in ("Cl", "Cn", "CY"):
            assert np.max(np.abs(case.coefficients[name])) < 1e-9
        stalled = case.panels["stalled"]
        assert stalled.any()  # the run does go through the stall
        gamma = case.panels["gamma"]
        n_wing = 8
        assert np.array_equal(gamma[:, :n_wing], gamma[:, :n_wing][:, ::-1])  # bitwise mirror


def test_mirrored_wing_is_closed_at_the_root():
    """Dihedral with incidence: the sections of a mirrored surface are parallel to the plane of
    symmetry, so the two halves' root trailing-edge points coincide on it (exactly)."""
    from tunnel.aero.geometry import discretize

    spec = load_specimen(ROOT / "specimens" / "basic_wing.toml")
    lat = discretize(spec)
    n = lat.n_panels // 2
    assert lat.trailing_b[n - 1, 1] == 0.0 and lat.trailing_a[n, 1] == 0.0
    assert np.array_equal(lat.trailing_b[n - 1], lat.trailing_a[n])
    assert np.all(lat.chord_dir[:, 1] == 0.0)


def test_sideslip_derivatives_are_smooth_where_the_wing_wake_passes_the_fin():
    """Near alpha 11 deg at 103 ft/s the wing's root wake passes the fin's root control point.
    Reference: the fin alone gives Cnbeta = CLalpha_fin S_f l_f / (S b), about 0.09 with a
    low-aspect-ratio CLalpha of 2.5 per rad (S_f 8.5 ft^2, l_f 10.4 ft); the wing's sidewash
    changes it by a fraction, not by orders of magnitude.  Measured 0.05-0.08 over 10-12 deg;
    a wing open at the root gave -4.8 to +4.4 there.  Bound: |Cnbeta| < 0.3."""
    import math

    from tunnel.aero.options import SolverOptions
    from tunnel.flight.trim import AeroCache, steady_loads

    spec = load_specimen(ROOT / "specimens" / "yankee.toml")
    V, rho = 103.0, 0.0021751635
    aero = AeroCache(spec, SolverOptions(), V, rho).get(-5.19)
    db = math.radians(0.05)
    alphas = np.radians(np.arange(10.0, 12.01, 0.25))
    X = np.array(
        [
            [V * math.cos(a) * math.cos(b), V * math.sin(b), V * math.sin(a) * math.cos(b)]
            for a in alphas
            for b in (db, -db)
        ]
    )
    _, M, res = steady_loads(aero, X, np.zeros_like(X), rho)
    assert np.all(res.solution.converged)
    qsb = 0.5 * rho * V**2 * spec.reference_area * spec.reference_span
    cn_beta = (M[0::2, 2] - M[1::2, 2]) / (2 * db) / qsb
    assert np.all(np.abs(cn_beta) < 0.3), cn_beta
    assert np.all(cn_beta > 0.0), cn_beta  # weathercock stable, as the fin makes it


def test_a_solution_is_found_where_the_continued_branch_ends(monkeypatch):
    """Reference: the 2N equations always have a solution (each panel's cl is bounded, so
    alpha_eff + (induced angle) = alpha_kin has a root), so a step that reports no solution
    is the solver's failure.  The drooped wing in forced roll at 30 and 38 deg has steps
    where the branch being continued ends at a fold and Newton, the relaxation and both
    retry guesses fail (they were flagged with residuals of 1e-3 to 4e-3); flipping the
    stall state of one mirror group of panels finds the nearest solution.  Every step
    converges, and the fallback is exercised (12 times, measured)."""
    calls = count_nearest_branch(monkeypatch)
    run = run_oscillation(
        _spec("drooped_wing"), OscillationParameters(kind="roll-osc", alpha_deg=np.array([30.0, 38.0])), SolverOptions()
    )
    assert all(c.attrs["converged"] for c in run.cases)
    assert len(calls) > 0


def test_the_angle_residual_wrap_is_odd():
    """The angle residual's wrap into [-pi, pi] (both Newton paths) must be odd in floating point,
    or a mirrored case's residual is not exactly minus its twin's and the mirror symmetry of the
    solution is lost at round-off (theory.md section 2, "Exact mirror symmetry"; the fin's residual
    reaches about 1 rad in the first iterations of a deep-stall rotary case, tests/rigs/test_rotary.py).
    (a + pi) mod 2 pi - pi is odd only while pi + a and pi - a share a binade, |a| < 4 - pi; the
    wrap keeps its rounding there bit for bit (so that no other result moves) and is odd beyond.
    Reference: exact arithmetic, so the checks are bitwise; w(a) - a is a multiple of 2 pi to the
    round-off of pi + a (1e-15)."""
    from tunnel.aero.kernels._compiled_newton import _wrap as wrap_compiled
    from tunnel.aero.lifting_line import _wrap as wrap_numpy

    rng = np.random.default_rng(7)
    a = np.concatenate(
        [rng.uniform(-3.14, 3.14, 2000), rng.uniform(-20.0, 20.0, 2000), [0.9, 1.0, 4 - np.pi, 3.0, 1e-17, 0.0]]
    )
    for w in (wrap_numpy, lambda x: np.array([wrap_compiled(float(v)) for v in x])):
        assert np.array_equal(w(-a), -w(a))
        out = w(a)
        assert np.all(np.abs(out) <= np.pi)
        k = (a - out) / (2 * np.pi)
        assert np.allclose(k, np.rint(k), rtol=0, atol=1e-15)
        below = np.abs(a) < 4 - np.pi
        assert np.array_equal(out[below], (a[below] + np.pi) % (2 * np.pi) - np.pi)
    assert np.array_equal(wrap_numpy(a), np.array([wrap_compiled(float(v)) for v in a]))
