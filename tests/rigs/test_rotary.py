"""The rotary balance (`tunnel.rigs.rotary`, `tunnel.rigs.motions.Coning`): kinematics, the limit
Omega -> 0 against the static rig with steady rates, mirror symmetry of +Omega and -Omega, and
the settled (periodic) wake."""

from __future__ import annotations

import math

import numpy as np

from tests.conftest import BASIC, YANKEE
from tunnel.aero import guesses
from tunnel.aero.model import build_model
from tunnel.aero.options import SolverOptions
from tunnel.aero.step import AeroState, advance
from tunnel.aero.wake import WakeState, shedding_line, wake_rows
from tunnel.config.rigs import RotaryRig, override
from tunnel.frames import point_velocity, rotate, speeds
from tunnel.io.toml import load_specimen
from tunnel.rigs.motions import Coning, FixedAttitude
from tunnel.rigs.rotary import run_rotary
from tunnel.rigs.runs import run_static

V, RHO = 103.0, 0.002377


def _rotary(specimen, **values):
    return run_rotary(specimen, override(RotaryRig(), values), SolverOptions())


def test_coning_is_a_steady_rotation_about_the_velocity_vector():
    """Rigid-body kinematics (closed form): with R(t) = R_x(Omega t) R_0, dR/dt = R [w]x for the
    constant body rates w = Omega v_hat, v_hat = (cos a cos b, sin b, sin a cos b), the body
    velocity is V v_hat at all times and the moment centre moves along inertial x.  Tolerance:
    the central difference's truncation, Omega^3 h^2 / 6 = 4e-10 at h = 1e-5 s and Omega = 2.8 /s,
    and its round-off, 1e-16 / h = 1e-11."""
    a, b = np.radians([0.0, 35.0, 80.0]), np.radians([0.0, -6.0, 10.0])
    omega = np.array([1.5, -2.8, 0.7])
    rig = Coning(a, b, omega, V)
    vhat = np.stack([np.cos(a) * np.cos(b), np.sin(b), np.sin(a) * np.cos(b)], axis=1)
    h = 1e-5
    for t in (0.0, 0.37, 2.9):
        pose = rig.pose(t)
        np.testing.assert_allclose(pose.velocity, V * vhat, rtol=0, atol=1e-12)
        np.testing.assert_allclose(pose.rates, omega[:, None] * vhat, rtol=0, atol=1e-15)
        np.testing.assert_allclose(pose.position, np.array([[V * t, 0.0, 0.0]] * 3), rtol=0, atol=1e-12)
        R = pose.rotation
        np.testing.assert_allclose(np.einsum("cij,ckj->cik", R, R), np.broadcast_to(np.eye(3), R.shape), atol=1e-15)
        dR = (rig.pose(t + h).rotation - rig.pose(t - h).rotation) / (2 * h)
        p, q, r = pose.rates.T
        skew = np.zeros_like(R)
        skew[:, 0, 1], skew[:, 0, 2], skew[:, 1, 2] = -r, q, -p
        skew[:, 1, 0], skew[:, 2, 0], skew[:, 2, 1] = r, -q, p
        np.testing.assert_allclose(dR, R @ skew, rtol=0, atol=1e-9)


def _tangent_wake_solve(model, pose, dt):
    """The steady solve of a straight wake along each trailing-edge point's own motion (the
    tangent of its helix), rows V dt apart: the rotary rig's wake as Omega -> 0."""
    shed = shedding_line(model, pose, dt)
    v_te = rotate(pose.rotation, point_velocity(pose, model.trailing_edge))
    rows = wake_rows(model, float(np.max(speeds(pose))), dt)
    k = np.arange(1, rows + 1, dtype=float)
    nodes = shed[:, None] - dt * k[None, :, None, None, None] * v_te[:, None]
    state = AeroState(WakeState(nodes, np.zeros(nodes.shape[:3]), True), None, rows)
    guess = guesses.guess(model, None, guesses.kinematic_alpha(model, pose), speeds(pose))
    result, _ = advance(model, state, pose, dt, RHO, steady=True, guess=guess)
    return result.coefficients


def test_small_rates_tend_to_the_static_rig_with_steady_body_rates(basic_wing):
    """Omega -> 0: the coning loads tend to those of the static rig with the steady body rates
    p b/2V = W cos(alpha), r b/2V = W sin(alpha) (tunnel static --pb2v --rb2v).

    Reference 1, the static rig: the lateral slopes dC/dW agree within 2 %.  The static rig's
    steady solve lays its wake straight along the free stream; the coning model's wake,
    fixed in the air, leaves each trailing-edge point along that point's own motion, tilted by
    the rotation (by W at the tips).  That tilt is the whole difference, which reference 2
    shows: measured 0.6 % (Cl) and 0.6 % (CY) at 5 deg, 1.3 % and 1.5 % at 10 deg, unchanged
    by the retained wake length (2 to 16 chords) and the time step (4 or 8 steps per chord)
    (docs/notes/rotary.md).

    Reference 2, the same steady solve with the straight wake along each trailing-edge point's
    motion: the slopes agree within 2e-4 (relative).  What remains is the helix's curvature
    and the body's turn while the retained wake is shed, both O(W): 1e-5 at W = 0.005."""
    specimen = basic_wing
    W = 0.005
    alpha = [5.0, 10.0]
    rot = _rotary(specimen, alpha_deg=alpha, omega_b2v=[0.0, W])
    red = rot.reduction
    for i, a in enumerate(alpha):
        ar = math.radians(a)
        p = W * math.cos(ar)
        r = W * math.sin(ar)
        base = run_static(specimen, override(rot_static(), {"alpha_deg": [a]}), SolverOptions()).reduction
        rated = run_static(
            specimen, override(rot_static(), {"alpha_deg": [a], "pb2v": p, "rb2v": r}), SolverOptions()
        ).reduction
        for name in ("CY", "Cl", "Cn"):
            rotary_slope = (red[name][2 * i + 1] - red[name][2 * i]) / W
            static_slope = (rated[name][0] - base[name][0]) / W
            assert red[name][2 * i] == 0.0  # W = 0: the symmetric flow, exactly
            assert abs(rotary_slope - static_slope) <= 0.02 * abs(static_slope), (a, name)
    model = build_model(specimen, SolverOptions(), V, RHO)
    dt = specimen.reference_chord / (4 * V)
    a = np.radians(alpha * 2)
    w = np.array([0.0, 0.0, W, W])
    omega = 2 * V * w / specimen.reference_span
    rates = omega[:, None] * np.stack([np.cos(a), 0 * a, np.sin(a)], axis=1)
    tangent = _tangent_wake_solve(model, FixedAttitude(a, 0 * a, rates, V).pose(0.0), dt)
    for i in range(2):
        for name in ("CY", "Cl", "Cn"):
            rotary_slope = (red[name][2 * i + 1] - red[name][2 * i]) / W
            tangent_slope = (tangent[name][2 + i] - tangent[name][i]) / W
            assert abs(rotary_slope - tangent_slope) <= 2e-4 * abs(tangent_slope), (alpha[i], name)


def rot_static():
    from tunnel.config.rigs import StaticRig

    return StaticRig(direction="up")


_MIRROR = {"CX": 1, "CY": -1, "CZ": 1, "Cl": -1, "Cm": 1, "Cn": -1, "CL": 1, "CD": 1}


def _mirror_pairs(red):
    key = {(a, b, w): i for i, (a, b, w) in enumerate(zip(red["alpha_deg"], red["beta_deg"], red["omega_b2v"]))}
    return [(i, key[(a, -b + 0.0, -w + 0.0)]) for (a, b, w), i in key.items()]


def test_plus_and_minus_omega_are_mirror_images_bit_for_bit():
    """Mirror symmetry (exact: docs/theory.md section 2, "Exact mirror symmetry"): on the
    symmetric AA-1, the case (alpha, -beta, -Omega) is the mirror image of (alpha, beta, Omega),
    so CY, Cl, Cn change sign and CX, CZ, Cm, CL, CD are equal, every step, bit for bit.
    Tolerance: none.  Through 55 deg (well past the wing's stall); beyond, see the next test."""
    yankee = load_specimen(YANKEE)
    run = _rotary(
        yankee, alpha_deg=[0.0, 20.0, 40.0, 55.0], beta_deg=[-4.0, 0.0, 4.0], omega_b2v=[-0.3, 0.3], wake_lengths=2.0
    )
    red = run.reduction
    for i, j in _mirror_pairs(red):
        for name, sign in _MIRROR.items():
            assert red[name][i] == sign * red[name][j], (red["alpha_deg"][i], name)
            assert np.array_equal(run.cases[i].coefficients[name], sign * run.cases[j].coefficients[name])


def test_mirror_images_at_deep_stall_angles():
    """As above at 70 and 80 deg, where the fin's angle residual exceeds 4 - pi in the first
    iterations: exact only because the residual's wrap into [-pi, pi] is odd in floating point
    (tunnel.aero.lifting_line._wrap; tests/aero/test_stall_and_symmetry.py)."""
    yankee = load_specimen(YANKEE)
    run = _rotary(yankee, alpha_deg=[70.0, 80.0], omega_b2v=[-0.3, 0.3], wake_lengths=2.0)
    red = run.reduction
    for i, j in _mirror_pairs(red):
        for name, sign in _MIRROR.items():
            assert red[name][i] == sign * red[name][j], name


def test_the_wake_settles_and_the_loads_repeat_every_turn():
    """Periodicity: once the retained wake has been shed along the helix the flow is steady in
    body axes, so the loads are the same after a whole turn.  W = 4 pi (b/c) / 160 makes one
    turn exactly 160 steps of a quarter chord; after 4 retained wake lengths (the default
    distance) and one more turn, 9 lengths in all, no coefficient changes over that turn by
    more than 1e-9 (the change over one length, measured over the AA-1's 0-90 deg at W 0.1-0.5:
    6e-8 after 4 lengths, 2e-11 after 6; docs/notes/rotary.md), and the rig's own criterion (the
    change over the last retained wake length) is met."""
    yankee = load_specimen(YANKEE)
    turn_steps = 160
    W = 4 * math.pi * (yankee.reference_span / yankee.reference_chord) / turn_steps
    wake = SolverOptions().wake_chords * 4  # steps per retained wake length
    lengths = (4 * wake + turn_steps) / wake
    run = _rotary(yankee, alpha_deg=[15.0, 50.0], omega_b2v=[W], wake_lengths=lengths)
    assert np.all(run.reduction["settled"])
    assert np.all(run.reduction["revolutions"] > 1.0)
    for case in run.cases:
        for name in ("CX", "CY", "CZ", "Cl", "Cm", "Cn"):
            c = case.coefficients[name]
            assert abs(c[-1] - c[-1 - turn_steps]) <= 1e-9, name
        assert case.attrs["settle_change"] <= 1e-9


def test_an_unsettled_case_is_reported():
    """Two retained wake lengths are too short to settle at 15 deg and W 0.25 (change 3e-4,
    above the 1e-5 tolerance): the case says so, in its attributes and the reduction."""
    run = _rotary(load_specimen(BASIC), alpha_deg=[15.0], omega_b2v=[0.25], wake_lengths=2.0)
    assert not run.reduction["settled"][0]
    assert run.cases[0].attrs["settle_change"] == run.reduction["settle_change"][0] > 1e-5


def test_the_result_file_holds_the_grid_and_draws_its_figures(tmp_path):
    """One writer (tunnel.io.transaction.write_result): the rotary run's file reads back to the
    same record, its /reduction fills the (alpha, beta, Omega b/2V) grid once, the body-axis
    coefficients carry frame "body", and the NASA-layout figures are written beside it."""
    import h5py

    from tunnel import __version__
    from tunnel.io.hdf5 import read_run
    from tunnel.io.transaction import write_result
    from tunnel.results.rotary import rotary_grid

    run = _rotary(load_specimen(BASIC), alpha_deg=[4.0, 30.0], omega_b2v=[-0.2, 0.0, 0.2], wake_lengths=2.0)
    path = tmp_path / "wing-rotary.h5"
    written = write_result(path, run, __version__, png=True)
    assert sorted(p.name for p in written) == [
        "wing-rotary-coefficients.png",
        "wing-rotary-moments.png",
        "wing-rotary.h5",
    ]
    back = read_run(path)
    back.check()
    assert back.rig_kind == "rotary" and back.rig["wake_lengths"] == 2.0
    for name in ("CX", "CZ", "Cn", "omega_b2v", "settled"):
        np.testing.assert_array_equal(back.reduction[name], run.reduction[name])
    with h5py.File(path) as f:
        assert f["reduction/CX"].attrs["frame"] == "body" and f["reduction/CL"].attrs["frame"] == "wind"
        assert f["cases/0000/coefficients/CZ"].attrs["frame"] == "body"
        assert f["cases/0000"].attrs["omega_b2v"] == -0.2
    grid = rotary_grid(back)
    assert grid.values["Cn"].shape == (2, 1, 3)
    np.testing.assert_array_equal(grid.values["Cn"][:, 0, 1], [0.0, 0.0])
