"""Compiled induction kernels (tunnel.aero.kernels) against the numpy path.

- numba and numpy agree to round-off (1e-13 relative; in fact bit for bit) on
  random rings and on a tiny wing with a synthetic wake;
- batched and unbatched `tunnel.aero.step.step` agree to round-off;
- the numba path is mirror-exact bit for bit on a mirrored configuration.

The numba-specific tests are skipped when numba is not installed.  No timing
is asserted anywhere.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

from tests.wings import rectangular_wing
from tunnel.aero import guesses, influence, kernels
from tunnel.aero.induction import ring_velocity
from tunnel.aero.model import build_model
from tunnel.aero.options import SolverOptions
from tunnel.aero.step import step
from tunnel.aero.wake import WakeState, initial_wake, shedding_line, steady_wake, wake_rings
from tunnel.frames import Pose, inertial_points, point_velocity, rotate, rotate_back
from tunnel.rigs.motions import RollOscillation

needs_numba = pytest.mark.skipif(not kernels.AVAILABLE, reason="numba not installed")
#: The compiled path in use (numba installed and not switched off by TUNNEL_NUMBA=0): without it a
#: comparison of an entry point with the numpy path compares the numpy path with itself.
needs_compiled = pytest.mark.skipif(
    not kernels.AVAILABLE or os.environ.get("TUNNEL_NUMBA", "1") == "0", reason="the compiled kernels are not in use"
)

RTOL = 1e-13


def _rel(a, b):
    return np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)


def _wing_case(n_half=4, C=3, rows=6, dihedral=5.0, alpha_deg=(2.0, 6.0, 10.0), roll=True, seed=0):
    """A rectangular wing at a rolled attitude with a synthetic, randomly loaded wake."""
    spec = rectangular_wing(6.0, n_half, dihedral=dihedral)
    aero = build_model(spec, SolverOptions(wake_chords=2.0), 30.0, 1.2)
    amp = np.radians(15.0) if roll else 0.0
    rig = RollOscillation(np.radians(np.array(alpha_deg[:C])), amp, 2 * np.pi * 0.3, 30.0)
    pose = rig.pose(0.4 if roll else 0.0)
    dt = spec.reference_chord / (4 * 30.0)
    wake = initial_wake(aero, pose, dt, True)
    rng = np.random.default_rng(seed)
    wake = WakeState(wake.nodes[:, :rows], rng.normal(size=(C, rows, aero.lattice.n_panels)), True)
    return aero, pose, wake, dt


def _wake_inputs(aero, pose, wake, dt):

    speed = np.sqrt(np.sum(pose.velocity**2, axis=1))
    flight_dir = -rotate(pose.rotation, pose.velocity[:, None, :])[:, 0] / speed[:, None]
    shed = shedding_line(aero, pose, dt)
    points = inertial_points(pose, aero.points)
    corners, strength = wake_rings(aero, wake, shed, flight_dir)
    lat = aero.lattice
    singles = np.concatenate([lat.in_plane, lat.lone]).astype(int)
    return points, corners, strength, singles, shed


def _segment_angle_form(p, s, e, rc):
    """The velocity of a straight vortex segment of unit circulation from the angles at its
    ends (Katz & Plotkin, *Low-Speed Aerodynamics*, 2nd ed., eq. 2.68a: (cos b1 - cos b2) /
    (4 pi h) along r1 x r2), with the core of their eq. 10.115 (1/h -> h/(h^2 + rc^2)) and the
    on-line rule of `tunnel.aero.induction.ON_LINE_SIN2`: the law of
    `tunnel.aero.induction.segment_velocity`, written independently in another form."""
    r0, r1, r2 = e - s, p - s, p - e
    cross = np.cross(r1, r2)
    cn = np.linalg.norm(cross, axis=-1)
    length = np.linalg.norm(r0, axis=-1)
    n1, n2 = np.linalg.norm(r1, axis=-1), np.linalg.norm(r2, axis=-1)
    h = cn / length
    cos1 = np.sum(r0 * r1, axis=-1) / (length * n1)
    cos2 = np.sum(r0 * r2, axis=-1) / (length * n2)
    on_line = cn**2 <= 1e-16 * n1**2 * n2**2
    scale = np.where(on_line, 0.0, (cos1 - cos2) / (4 * np.pi) * h / (h**2 + rc**2) / np.where(on_line, 1.0, cn))
    return scale[..., None] * cross


def _ring_angle_form(points, corners, rc):
    """(P, 3) velocities of one unit ring (corners (4, 3)) at ``points`` (P, 3)."""
    return sum(_segment_angle_form(points, corners[k], corners[(k + 1) % 4], rc) for k in range(4))


#: Relative tolerance of the numpy kernels against the angle form: the two forms differ by the
#: association of about 30 operations per segment (a few ulp, 1e-15 relative to the segment's
#: own velocity) summed over 4 segments and up to 48 rings whose velocities partly cancel; the
#: difference measured on these cases is 2.8e-15 (wake) and 3.3e-16 (bound rings) of the largest
#: velocity.  1e-12 leaves a margin of 300 and still fails an error of the law itself: a core
#: radius 1 % off moves the wake's velocity by 1.1e-4 here, the singular law (no core) by 5.5e-3.
ANGLE_FORM_RTOL = 1e-12


@needs_compiled
def test_numpy_fallback_equals_the_step_path():
    """`tunnel.aero.influence.wake_velocity` (the compiled path where numba is present) gives the
    numpy reference path's bits."""
    aero, pose, wake, dt = _wing_case()
    points, corners, strength, singles, _ = _wake_inputs(aero, pose, wake, dt)
    a = kernels.wake_velocity_sum_numpy(points, corners, strength, aero.core, aero.lattice.pairs, singles)
    assert np.array_equal(a, influence.wake_velocity(aero, points, corners, strength))


@needs_numba
def test_ring_field_random_rings():
    rng = np.random.default_rng(1)
    for C, P, R in ((1, 1, 1), (3, 17, 40), (2, 5, 9)):
        pts = rng.normal(size=(C, P, 3))
        cor = rng.normal(size=(C, R, 4, 3))
        core = rng.uniform(0.0, 0.2, R)
        ref = ring_velocity(pts, cor, core)
        got = kernels.ring_field(pts, cor, core)
        assert got.shape == (C, P, R, 3)
        assert _rel(got, ref) <= RTOL
        assert np.array_equal(got, ref)  # same operations, same order: bit for bit
    # a point on a corner and on a segment (regularised, finite)
    cor = np.array([[[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]]], float)
    pts = np.array([[[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]]])
    got = kernels.ring_field(pts, cor, np.array([0.05]))
    assert np.all(np.isfinite(got))
    assert np.array_equal(got, ring_velocity(pts, cor, np.array([0.05])))


@needs_numba
def test_wake_velocity_sum_random_rings():
    rng = np.random.default_rng(2)
    C, P, K, n = 3, 11, 7, 10
    pts = rng.normal(size=(C, P, 3))
    cor = rng.normal(size=(C, K, n, 4, 3))
    st = rng.normal(size=(C, K, n))
    core = rng.uniform(0.0, 0.1, n)
    for pairs, singles in (
        (np.array([[4, 5], [3, 6], [2, 7], [1, 8]]), np.array([0, 9])),
        (np.array([[i, 9 - i] for i in range(5)]), np.zeros(0, int)),
        (np.zeros((0, 2), int), np.arange(n)),
    ):
        ref = kernels.wake_velocity_sum_numpy(pts, cor, st, core, pairs, singles)
        got = kernels.wake_velocity_sum(pts, cor, st, core, pairs, singles)
        assert _rel(got, ref) <= RTOL
        assert np.array_equal(got, ref)
    # more rows than the numpy path's chunk (64): chunks change nothing
    cor = rng.normal(size=(1, 70, 2, 4, 3))
    st = rng.normal(size=(1, 70, 2))
    ref = kernels.wake_velocity_sum_numpy(pts[:1], cor, st, core[:2], np.array([[0, 1]]), np.zeros(0, int))
    got = kernels.wake_velocity_sum(pts[:1], cor, st, core[:2], np.array([[0, 1]]), np.zeros(0, int))
    assert np.array_equal(got, ref)


@needs_numba
def test_tiny_wing_numba_equals_numpy():
    aero, pose, wake, dt = _wing_case()
    points, corners, strength, singles, shed = _wake_inputs(aero, pose, wake, dt)
    ref = kernels.wake_velocity_sum_numpy(points, corners, strength, aero.core, aero.lattice.pairs, singles)
    got = kernels.wake_velocity_sum(points, corners, strength, aero.core, aero.lattice.pairs, singles)
    assert _rel(got, ref) <= RTOL
    assert np.array_equal(got, ref)
    bound = influence.bound_rings(aero, pose, shed)
    n = aero.lattice.n_panels
    ref_b = influence.bound_field(aero, points, bound, kernels.ring_field_numpy)
    got_b = influence.bound_field(aero, points, bound)
    assert got_b.shape == (3, 2 * n, n, 3)
    assert np.array_equal(got_b, ref_b)


def test_batched_step_equals_unbatched():
    """`tunnel.aero.step.step` on C cases at once equals each case alone, to round-off."""
    aero, pose, wake, dt = _wing_case(C=3)

    speed = np.sqrt(np.sum(pose.velocity**2, axis=1))
    ag, gg = guesses.guess(aero, None, guesses.kinematic_alpha(aero, pose), speed)
    batched = step(aero, pose, wake, dt, ag, gg, density=1.2)
    for c in range(3):
        s = slice(c, c + 1)
        p1 = Pose(pose.rotation[s], pose.position[s], pose.velocity[s], pose.rates[s])
        w1 = WakeState(wake.nodes[s], wake.strength[s], wake.closed)
        one = step(aero, p1, w1, dt, ag[s], gg[s], density=1.2)
        for name, value in one.coefficients.items():
            assert abs(value[0] - batched.coefficients[name][c]) <= RTOL * (1 + abs(value[0])), name
        assert _rel(one.solution.circulation[0], batched.solution.circulation[c]) <= 1e-12


@needs_numba
def test_numba_mirror_exact():
    """Symmetric flight of a mirrored wing with a mirrored wake: the velocity at the
    control point of panel `left` is the bitwise mirror image of that at `right`."""
    aero, pose, wake, dt = _wing_case(C=2, roll=False, alpha_deg=(4.0, 12.0))
    lat = aero.lattice
    n = lat.n_panels
    rng = np.random.default_rng(5)
    g = rng.normal(size=wake.strength.shape)
    g[..., lat.pairs[:, 1]] = g[..., lat.pairs[:, 0]]  # mirrored strengths
    wake = WakeState(wake.nodes, g, True)
    points, corners, strength, singles, shed = _wake_inputs(aero, pose, wake, dt)
    # the configuration itself is mirrored bit for bit
    left, right = lat.pairs[:, 0], lat.pairs[:, 1]
    assert np.array_equal(points[:, left, 0], points[:, right, 0])
    assert np.array_equal(points[:, left, 1], -points[:, right, 1])
    v = kernels.wake_velocity_sum(points, corners, strength, aero.core, lat.pairs, singles)
    for idx_l, idx_r in ((left, right), (left + n, right + n)):  # control points and midpoints
        assert np.array_equal(v[:, idx_l, 0], v[:, idx_r, 0])
        assert np.array_equal(v[:, idx_l, 1], -v[:, idx_r, 1])
        assert np.array_equal(v[:, idx_l, 2], v[:, idx_r, 2])
    # the bound-ring field: ring j at point i mirrors ring mirror(j) at point mirror(i)
    A = influence.bound_field(aero, points, influence.bound_rings(aero, pose, shed))
    m = lat.mirror
    pm = np.concatenate([m, m + n])
    Am = A[:, pm][:, :, m]
    assert np.array_equal(A[..., 0], Am[..., 0])
    assert np.array_equal(A[..., 1], -Am[..., 1])
    assert np.array_equal(A[..., 2], Am[..., 2])


def test_fallback_without_numba(monkeypatch):
    """With numba unavailable both entry points run the numpy path (its bits), and that path
    gives the independent angle form of the Biot-Savart law (`_segment_angle_form`) within
    `ANGLE_FORM_RTOL`: the fallback is checked against a reference, not only against itself."""
    monkeypatch.setattr(kernels, "AVAILABLE", False)
    aero, pose, wake, dt = _wing_case(C=1, alpha_deg=(5.0,))
    points, corners, strength, singles, shed = _wake_inputs(aero, pose, wake, dt)
    v = kernels.wake_velocity_sum(points, corners, strength, aero.core, aero.lattice.pairs, singles)
    assert np.array_equal(
        v, kernels.wake_velocity_sum_numpy(points, corners, strength, aero.core, aero.lattice.pairs, singles)
    )
    K, n = strength.shape[1:]
    ref = sum(
        strength[0, k, j] * _ring_angle_form(points[0], corners[0, k, j], aero.core[j])
        for k in range(K)
        for j in range(n)
    )
    assert _rel(v[0], ref) < ANGLE_FORM_RTOL
    bound = influence.bound_rings(aero, pose, shed)
    field = influence.bound_field(aero, points, bound)
    assert np.array_equal(field, influence.bound_field(aero, points, bound, kernels.ring_field_numpy))
    ref = np.stack(
        [sum(_ring_angle_form(points[0], bound[0, i, j], aero.core[j]) for i in range(2)) for j in range(n)], axis=1
    )
    assert _rel(field[0], ref) < ANGLE_FORM_RTOL


# ---------------------------------------------------------------------------- the fused step


def _fused_cases():
    """(aerodynamics, pose, wake, dt, steady) on mirrored and tapered wings, one and two
    blocks of panels, with a closed, a truncated and an empty wake."""
    from tests.wings import elliptic_wing

    out = []
    for spec, opts in (
        (rectangular_wing(6.0, 4, dihedral=5.0), SolverOptions(wake_chords=2.0)),
        (elliptic_wing(7.0, 10), SolverOptions(wake_chords=3.0, far_wake="truncate")),
        (rectangular_wing(5.0, 9, dihedral=-3.0), SolverOptions(wake_chords=1.0)),
    ):
        aero = build_model(spec, opts, 30.0, 1.2)
        rig = RollOscillation(np.radians(np.array([2.0, 7.0, 12.0])), np.radians(15.0), 2 * np.pi * 0.3, 30.0)
        pose = rig.pose(0.4)
        dt = spec.reference_chord / (4 * 30.0)
        wake = initial_wake(aero, pose, dt, True)
        rng = np.random.default_rng(3)
        wake = WakeState(wake.nodes, rng.normal(size=wake.strength.shape), True)
        out.append((aero, pose, wake, dt, False))
        out.append((aero, pose, steady_wake(aero, pose, dt), dt, True))
        out.append((aero, pose, initial_wake(aero, pose, dt, False), dt, False))
    return out


def _step(aero, pose, wake, dt, steady):
    speed = np.sqrt(np.sum(pose.velocity**2, axis=1))
    ag, gg = guesses.guess(aero, None, guesses.kinematic_alpha(aero, pose), speed)
    return step(aero, pose, wake, dt, ag, gg, steady=steady, density=1.2)


def _step_call_by_call(aero, pose, wake, dt, steady):
    """`_step` by the call-by-call compiled path (`tunnel.aero.influence.induce` without the fused pass)."""

    def no_fused(*args):
        raise np.linalg.LinAlgError("the call-by-call path")

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(influence, "induce_fused", no_fused)
        return _step(aero, pose, wake, dt, steady)


def _same_result(a, b):
    for name in (
        "circulation",
        "alpha_eff",
        "lift_coefficient",
        "lift_slope",
        "velocity",
        "converged",
        "residual",
        "iterations",
    ):
        assert np.array_equal(getattr(a.solution, name), getattr(b.solution, name)), name
    for name in a.coefficients:
        assert np.array_equal(a.coefficients[name], b.coefficients[name]), name
    assert np.array_equal(a.force, b.force) and np.array_equal(a.moment, b.moment)
    assert np.array_equal(a.shedding, b.shedding) and np.array_equal(a.stalled, b.stalled)


@needs_numba
def test_fused_step_equals_call_by_call(monkeypatch):
    """The fused compiled step (the induction in one call, then the first Newton pass) gives
    the call-by-call compiled path's bits, in one thread and shared among threads (three
    cases dealt by cases, one case's induction by points), on every kind of wake."""
    mod = kernels.compiled()
    calls = []
    fn = mod.step_induction
    monkeypatch.setattr(mod, "step_induction", lambda *a: calls.append(a[18:22]) or fn(*a))
    monkeypatch.setattr(kernels, "threads", lambda: 2)
    for aero, pose, wake, dt, steady in _fused_cases():
        one = Pose(pose.rotation[1:2], pose.position[1:2], pose.velocity[1:2], pose.rates[1:2])
        one_wake = WakeState(wake.nodes[1:2], wake.strength[1:2], wake.closed)
        for p, w in ((pose, wake), (one, one_wake)):
            reference = _step_call_by_call(aero, p, w, dt, steady)
            monkeypatch.setattr(kernels, "parallel_worth", lambda work, threshold: False)
            calls.clear()
            _same_result(_step(aero, p, w, dt, steady), reference)
            assert len(calls) == 1  # one call, every case and point
            monkeypatch.setattr(kernels, "parallel_worth", lambda work, threshold: True)
            calls.clear()
            _same_result(_step(aero, p, w, dt, steady), reference)
            C, P = p.rotation.shape[0], 2 * aero.lattice.n_panels
            shared = sorted((list(map(int, c)), lo, hi, setup) for c, lo, hi, setup in calls)  # any order
            if C > 1:  # two calls on cases 0, 2 and 1, every point
                assert shared == [([0, 2], 0, P, True), ([1], 0, P, True)]
            else:  # the set-up (first), then the two halves of the points
                assert calls[0][1:] == (0, 0, True)
                assert shared == [([0], 0, 0, True), ([0], 0, P // 2, False), ([0], P // 2, P, False)]


@needs_numba
def test_fused_step_batched_equals_unbatched_and_numpy(monkeypatch):
    """The fused step on three cases equals each case alone bit for bit (every case owns
    its arithmetic), and the numpy reference path to round-off."""
    for aero, pose, wake, dt, steady in _fused_cases():
        batched = _step(aero, pose, wake, dt, steady)
        for c in range(3):
            s = slice(c, c + 1)
            p1 = Pose(pose.rotation[s], pose.position[s], pose.velocity[s], pose.rates[s])
            w1 = WakeState(wake.nodes[s], wake.strength[s], wake.closed)
            one = _step(aero, p1, w1, dt, steady)
            assert np.array_equal(one.solution.circulation[0], batched.solution.circulation[c])
            for name, value in one.coefficients.items():
                assert np.array_equal(value[0], batched.coefficients[name][c]), name
        monkeypatch.setattr(kernels, "_MODULE", False)
        ref = _step(aero, pose, wake, dt, steady)
        monkeypatch.undo()
        assert np.all(batched.solution.converged) and np.all(ref.solution.converged)
        assert _rel(batched.solution.circulation, ref.solution.circulation) <= 1e-9
        for name, value in ref.coefficients.items():
            assert np.max(np.abs(batched.coefficients[name] - value)) <= 1e-9 * (1 + np.max(np.abs(value))), name


@needs_numba
def test_newton_batch_serial_equals_threaded(monkeypatch):
    """`newton_batch_serial` in one call and shared among two threads (the cases dealt in
    turn, `tunnel.aero.kernels.in_threads`) gives the same bits."""
    from tunnel.aero import lifting_line

    aero, pose, wake, dt, _ = _fused_cases()[0]
    points, corners, strength, singles, shed = _wake_inputs(aero, pose, wake, dt)
    n = aero.lattice.n_panels
    A = influence.bound_field(aero, points, influence.bound_rings(aero, pose, shed))

    A_body = rotate_back(pose.rotation, A.reshape(3, -1, 3)).reshape(A.shape)[:, :n]
    v = rotate_back(
        pose.rotation, kernels.wake_velocity_sum(points, corners, strength, aero.core, aero.lattice.pairs, singles)
    )[:, :n]
    v = v - point_velocity(pose, aero.points[:n])
    speed = np.sqrt(np.sum(pose.velocity**2, axis=1))
    ag, gg = guesses.guess(aero, None, guesses.kinematic_alpha(aero, pose), speed)
    out = []
    monkeypatch.setattr(lifting_line, "threads", lambda: 2)
    for flag in (False, True):
        monkeypatch.setattr(lifting_line, "parallel_worth", lambda work, threshold, flag=flag: flag)
        out.append(lifting_line.solve(aero.system, v, A_body, speed, ag, gg))
    assert np.array_equal(out[0].circulation, out[1].circulation)
    assert np.array_equal(out[0].iterations, out[1].iterations)


def test_in_threads_raises_after_every_call_has_ended():
    """`kernels.in_threads` returns the results in order, and raises a call's error only once
    every call has ended (no call still writes the shared arrays when the caller sees it)."""
    import time

    done = []

    def slow():
        time.sleep(0.2)
        done.append("slow")
        return 2

    def failing():
        raise np.linalg.LinAlgError("singular")

    assert kernels.in_threads([lambda: 1, slow]) == [1, 2]
    with pytest.raises(np.linalg.LinAlgError):
        kernels.in_threads([failing, slow])
    assert done == ["slow", "slow"]
    assert [list(s) for s in kernels.shares(5, 2)] == [[0, 2, 4], [1, 3]]
    assert [list(s) for s in kernels.shares(1, 2)] == [[0]]


@needs_numba
def test_section_eval_panels_equals_numpy():
    """The compiled section lookup of (C, n) angles gives `SectionSet.evaluate`'s bits, and
    non-finite angles take the numpy path (NaN where they are)."""
    from tests.wings import linear_section
    from tunnel.sections.tables import SectionSet

    secs = SectionSet([linear_section(), linear_section(5.0, 12.0, name="other")])
    rng = np.random.default_rng(4)
    index = np.array([0, 1, 1, 0, 1], dtype=np.int64)
    alpha = rng.uniform(-8.0, 8.0, size=(3, 5))
    alpha[0, 0], alpha[1, 1], alpha[2, 2] = 0.0, -0.0, np.pi
    ref = secs.evaluate(index, alpha)
    got = kernels.section_evaluate(secs, index, alpha)
    for r, g in zip(ref, got):
        assert g.shape == (3, 5) and np.array_equal(r, g)
    alpha[1, 3] = np.nan
    ref = secs.evaluate(index, alpha)
    got = kernels.section_evaluate(secs, index, alpha)
    for r, g in zip(ref, got):
        assert np.array_equal(r, g, equal_nan=True)
    # an index outside the table raises as the numpy path does (the kernel checks the bounds)
    for bad in (np.array([0, 1, 2, 0, 1]), np.array([0, -1, 1, 0, 1])):
        with pytest.raises(IndexError, match="out of range"):
            kernels.section_evaluate(secs, bad, np.zeros((3, 5)))


@needs_numba
def test_newton_linear_algebra_is_numbas_np_dot_and_solve():
    """The Newton's products and solves (`tunnel.aero.kernels._compiled_linalg`) call the BLAS
    and LAPACK entries that numba's own ``np.dot`` and ``np.linalg.solve`` call, with their
    arguments: the reference is numba's implementation itself, compiled here, and the results
    must be the same bits (the same routine on the same operands in the same layout), for
    every size from the smallest system (one panel: 2 x 2) past the 16-panel wing; a matrix or
    right-hand side that is not finite, and a singular matrix, raise LinAlgError as there."""
    from numba import njit

    from tunnel.aero.kernels import _compiled_linalg as la

    @njit
    def reference(x, y, v):
        return np.dot(x, y), np.dot(x.T, x), np.dot(x, v), np.dot(x.T, v), np.linalg.solve(x, v)

    rng = np.random.default_rng(29)
    for m in (2, 3, 8, 17, 32, 40):
        x, y = rng.standard_normal((m, m)), rng.standard_normal((m, m))
        v = rng.standard_normal(m)
        want = reference(x, y, v)
        got = (la.mat_mat(x, y), la.gram(x), la.mat_vec(x, v), la.mat_t_vec(x, v), la.solve(x, v))
        for w, g in zip(want, got):
            assert g.shape == w.shape and g.flags.c_contiguous and np.array_equal(g, w)
    bad = np.eye(3)
    bad[1, 2] = np.nan
    for a, b in ((bad, np.ones(3)), (np.eye(3), np.array([1.0, np.inf, 0.0])), (np.ones((3, 3)), np.ones(3))):
        with pytest.raises(np.linalg.LinAlgError):
            la.solve(a, b)
    with pytest.raises(ValueError, match="C-ordered"):
        la.mat_mat(np.asfortranarray(rng.standard_normal((3, 3))), np.eye(3))


@pytest.mark.parametrize("specimen", ["basic_wing.toml", "basic_wing_tips.toml", "yankee.toml"])
def test_basis_product_is_the_two_blas_products(specimen):
    """``B @ J @ Binv`` from the mirror-adapted basis's nonzeros (`_compiled_linalg.in_basis`,
    the Newton's and the transient's) is the two BLAS products it replaces, bit for bit, signs
    of zeros included, and numpy's ``B @ J @ Binv`` (the numpy Newton's): on the bases of a
    wing, a tip-resolving wing and the airplane (the fin's panels in the mirror plane, one
    nonzero in their rows), for Jacobians with entries over twenty decades, exact zeros of
    both signs and whole zero rows.  A basis that does not qualify takes the BLAS products."""
    from tests.conftest import SPECIMENS
    from tunnel.aero.kernels import _compiled_linalg as la
    from tunnel.io.toml import load_specimen

    aero = build_model(load_specimen(str(SPECIMENS / specimen)), SolverOptions(), 30.0, 1.2)
    system = aero.system
    B, Binv = system.basis, system.basis_inv
    basis = system.basis_nonzeros
    assert basis[0], "PanelSystem.build's basis qualifies"
    m = B.shape[0]
    rng = np.random.default_rng(7)
    X, out = np.empty((m, m)), np.empty((m, m))
    for trial in range(4):
        J = rng.standard_normal((m, m)) * 10.0 ** rng.uniform(-10, 10, (m, m))
        zero = rng.random((m, m)) < 0.3
        J[zero] = np.where(rng.random(zero.sum()) < 0.5, 0.0, -0.0)
        J[rng.integers(m)] = -0.0
        if trial == 3:  # a row and its mirror image equal and opposite: sums exactly zero
            left, right = system.pairs[0]
            J[right] = -J[left]
        want = la.mat_mat(la.mat_mat(B, J), Binv)
        got = la.in_basis(B, Binv, basis, J, X, out)
        assert np.array_equal(got, want) and np.array_equal(np.signbit(got), np.signbit(want))
        assert np.array_equal(B @ J @ Binv, want)
    other = rng.standard_normal((m, m))
    unqualified = (False, *basis[1:])
    got = la.in_basis(other, np.linalg.inv(other), unqualified, J, X, out)
    assert got is not out and np.array_equal(got, la.mat_mat(la.mat_mat(other, J), np.linalg.inv(other)))


def test_cross_and_rotate_equal_stacked_components():
    """`cross` and `rotate` assemble their components without np.stack: the same values."""
    from tunnel.frames import cross

    rng = np.random.default_rng(6)
    u, v = rng.normal(size=(4, 7, 3)), rng.normal(size=(7, 3))
    ref = np.stack(
        [
            u[..., 1] * v[..., 2] - u[..., 2] * v[..., 1],
            u[..., 2] * v[..., 0] - u[..., 0] * v[..., 2],
            u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0],
        ],
        axis=-1,
    )
    assert np.array_equal(cross(u, v), ref)
    R = rng.normal(size=(4, 3, 3))
    r = R.reshape(4, 1, 3, 3)
    ref = np.stack(
        [r[..., i, 0] * u[..., 0] + r[..., i, 1] * u[..., 1] + r[..., i, 2] * u[..., 2] for i in range(3)], axis=-1
    )
    assert np.array_equal(rotate(R, u), ref)


def test_mirror_map_is_the_brute_force_equality_search():
    """`geometry._mirror_map` looks panels up by their coordinates' bytes (linear time);
    the reference is the direct search by floating-point equality over every panel (which
    takes -0.0 == 0.0), on random lattices with coincident, in-plane and unmatched panels."""
    from tunnel.aero.geometry import MIRROR, mirror_map

    def brute(a, b, control, chord, section):
        mirror = np.full(len(a), -1)
        ma, mb, mc = a * MIRROR, b * MIRROR, control * MIRROR
        for i in range(len(a)):
            if a[i, 1] == 0.0 and b[i, 1] == 0.0 and control[i, 1] == 0.0:
                mirror[i] = i
                continue
            hit = np.nonzero(
                np.all(a == mb[i], axis=1)
                & np.all(b == ma[i], axis=1)
                & np.all(control == mc[i], axis=1)
                & (chord == chord[i])
                & (section == section[i])
            )[0]
            if len(hit):
                mirror[i] = hit[0]
        return mirror

    rng = np.random.default_rng(0)
    for _ in range(30):
        n = int(rng.integers(1, 30))
        pts = [rng.integers(-2, 3, (n, 3)).astype(float) for _ in range(3)]
        a, c = (np.concatenate([p, p * MIRROR]) for p in (pts[0], pts[2]))
        b = np.concatenate([pts[1], pts[1] * MIRROR])
        swapped = np.concatenate([b[n:] * MIRROR, b[:n] * MIRROR])  # true mirror pairs (a <-> b)
        chord, section = rng.integers(1, 3, 2 * n).astype(float), rng.integers(0, 2, 2 * n)
        for bb in (b, swapped):
            assert np.array_equal(mirror_map(a, bb, c, chord, section), brute(a, bb, c, chord, section))


def _panel_inputs(rng, C, n, pairs, singles):
    """A stand-in model and step state for the loads of n panels: the fields `loads` reads."""
    from types import SimpleNamespace

    def unit(x):
        return x / np.linalg.norm(x, axis=-1, keepdims=True)

    lattice = SimpleNamespace(
        pairs=np.asarray(pairs, dtype=np.int64).reshape(-1, 2),
        chord_dir=unit(rng.normal(size=(n, 3))),
        normal=unit(rng.normal(size=(n, 3))),
        chord=rng.uniform(0.5, 1.5, n),
        width=rng.uniform(0.1, 0.6, n),
        midpoint=rng.normal(size=(n, 3)),
    )
    model = SimpleNamespace(
        lattice=lattice,
        system=SimpleNamespace(singles=np.asarray(singles, dtype=np.int64)),
        bound_a=rng.normal(size=(n, 3)),
        bound_b=rng.normal(size=(n, 3)),
        moment_center=rng.normal(size=3),
        axial_force=None,
        section_moment=True,
    )
    from tunnel.aero.lifting_line import LiftingLineSolution

    gamma = rng.normal(size=(C, n)) * 10.0 ** rng.integers(-3, 3, (C, n))
    gamma[0, 0] = -0.0  # signed zeros: numpy's sums start from +0.0, so must the kernel's
    sol = LiftingLineSolution(gamma, None, None, None, rng.normal(size=(C, n, 3)) * 30.0, None, None, None)
    full = rng.normal(size=(C, 2 * n, n, 3))
    A_mid = full[:, n:]  # a view of the step's array, as `step` passes it
    return model, sol, rng.normal(size=(C, n, 3)), A_mid, rng.normal(size=(C, n)), rng.normal(size=(C, n))


@needs_compiled
@pytest.mark.parametrize(
    "pairs, singles",
    [
        ([(0, 5), (1, 4), (2, 3)], []),  # a mirrored wing
        ([(0, 4), (1, 3)], [2, 5]),  # with panels in the mirror plane (a fin)
        ([], [0, 1, 2, 3, 4, 5]),  # no mirror pairs: the sums start from zero
    ],
)
@pytest.mark.parametrize("section_moment", [True, False])
def test_panel_loads_equals_numpy(pairs, singles, section_moment):
    """The compiled loads of a solved step (`panel_loads`) are the numpy reference's
    (`tunnel.aero.loads._panel_loads`) bit for bit: the same operations in the same order,
    the panel sums (mirror pairs first) sequential from +0.0 as numpy's axis sums are."""
    from tunnel.aero.loads import _panel_loads

    rng = np.random.default_rng(11)
    C, n = 3, 6
    model, sol, v_fixed, A_mid, cd, cm = _panel_inputs(rng, C, n, pairs, singles)
    model.section_moment = section_moment
    ref_f, ref_m = _panel_loads(model, None, sol, v_fixed, A_mid, 1.225, cd, cm)
    force, moment = np.empty((C, 3)), np.empty((C, 3))
    kernels.compiled().panel_loads(
        v_fixed,
        A_mid,
        sol.circulation,
        model.bound_a,
        model.bound_b,
        sol.velocity,
        model.lattice.chord_dir,
        model.lattice.normal,
        cd,
        cm,
        model.lattice.chord,
        model.lattice.width,
        model.lattice.midpoint,
        model.moment_center,
        1.225,
        np.empty((0, 0)),
        False,
        section_moment,
        model.lattice.pairs,
        model.system.singles,
        force,
        moment,
    )
    assert np.array_equal(force, ref_f) and np.array_equal(moment, ref_m)
    assert np.array_equal(np.signbit(force), np.signbit(ref_f))


@needs_compiled
@pytest.mark.parametrize("specimen, axial", [("basic_wing.toml", False), ("yankee.toml", False), ("yankee.toml", True)])
def test_step_loads_compiled_equal_numpy(tmp_path, monkeypatch, specimen, axial):
    """`tunnel.aero.loads.loads` of real steps (a rolled wing, the airplane with its fin in
    the mirror plane, and with the paper's axial-force table) on the compiled path and on
    the numpy path (``kernels.compiled`` off): the same force, moment and coefficients, bit
    for bit."""
    from pathlib import Path

    import tunnel.aero.step as step_module
    from tunnel.io.toml import load_specimen

    root = Path(__file__).resolve().parents[2]
    path = root / "specimens" / specimen
    if axial:
        text = path.read_text().replace('"sections/', f'"{root}/specimens/sections/')
        (tmp_path / "axial.csv").write_text("# source: a test table\nalpha_deg,CA\n-20,0.08\n0,0.03\n25,0.05\n45,0.3\n")
        text = text.replace("section_moment = false ", 'section_moment = false\naxial_force = "axial.csv"  ', 1)
        path = tmp_path / "yankee.toml"
        path.write_text(text)
    spec = load_specimen(path)
    assert (spec.axial_force is not None) == axial
    model = build_model(spec, SolverOptions(), 30.0, 1.2)
    rig = RollOscillation(np.radians(np.array([4.0, 14.0, 22.0])), np.radians(15.0), 2 * np.pi * 0.3, 30.0)
    pose = rig.pose(0.4)
    dt = spec.reference_chord / (4 * 30.0)
    wake = initial_wake(model, pose, dt, True)
    ag, gg = guesses.guess(model, None, pose, np.full(3, 30.0))
    seen = []
    real = step_module.loads
    monkeypatch.setattr(step_module, "loads", lambda *a: seen.append(a) or real(*a))
    step(model, pose, wake, dt, ag, gg, steady=True, density=1.2)
    (args,) = seen
    compiled = real(*args)
    monkeypatch.setattr(kernels, "compiled", lambda: None)
    reference = real(*args)
    assert np.array_equal(compiled[0], reference[0]) and np.array_equal(compiled[1], reference[1])
    assert all(np.array_equal(compiled[2][k], reference[2][k]) for k in reference[2])
