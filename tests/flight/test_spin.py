"""The steady-spin analysis (`tunnel.flight.spin`): the inertia factors, the balances on data of
known equilibrium, the free-flight start at a mode."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from tests.conftest import YANKEE
from tunnel.flight.rigid_body import initial_state, quaternion_matrix
from tunnel.flight.spin import (
    SpinCoefficients,
    inertia_factors,
    inertial_coefficients,
    spin_maneuver,
    spin_modes,
)
from tunnel.io.toml import load_specimen
from tunnel.results.rotary import ROTARY_COEFFICIENTS, RotaryGrid
from tunnel.specimen import MassProperties

RHO = 0.002377


@pytest.fixture(scope="module")
def yankee():
    return load_specimen(YANKEE)


def test_inertia_factors_of_the_aa1(yankee):
    """K_m = 8 (Iz - Ix) / (rho S b^2 c) etc. with Riley's inertias (596 / 738 / 1268 slug ft^2),
    S 98.11 ft^2, b 24.46 ft, c 4.0 ft at sea level: K_m 9.63, K_l 1.24, K_n 0.333 (the values
    worked out from those inputs in the reference notes; to their three digits)."""
    riley = replace(
        yankee,
        reference_area=98.11,
        mass=MassProperties(weight=1577.0, Ixx=596.0, Iyy=738.0, Izz=1268.0, Ixz=0.0),
    )
    k = inertia_factors(riley, RHO)
    assert round(k["K_m"], 2) == 9.63 and round(k["K_l"], 2) == 1.24 and round(k["K_n"], 3) == 0.333
    # the pitch balance at W = 0.3, alpha 45 deg: Cm = -K_m W^2 sin a cos a = -0.43
    _, cm, _ = inertial_coefficients(riley, RHO, math.radians(45.0), 0.0, 0.3)
    assert round(float(cm), 2) == -0.43


def _known_spin_grid(specimen, target, slopes):
    """Rotary data whose only spin is ``target`` = (alpha [deg], beta [deg], W): the inertial
    moments plus terms linear in the distance from it (and their mirror for W < 0); the net
    pitching moment m_alpha (alpha - alpha_t) + 0.5 (W - W_t) makes the pitch balance a line
    W(alpha) through the target."""
    a = np.arange(0.0, 90.01, 2.0)
    b = np.array([-6.0, -3.0, 0.0, 3.0, 6.0])
    w = np.round(np.arange(-0.6, 0.601, 0.04), 10)
    A, B, Wg = np.meshgrid(a, b, w, indexing="ij")
    a0, b0, w0 = target
    s = np.sign(Wg)  # the mirror image of the right spin for W < 0
    da, db, dw = A - a0, B * s - b0, np.abs(Wg) - w0
    il, im, inn = inertial_coefficients(specimen, RHO, np.radians(A), np.radians(B), Wg)
    values = {name: np.zeros(A.shape) for name in ROTARY_COEFFICIENTS}
    values["Cm"] = im + slopes["m_alpha"] * da + 0.5 * dw
    values["Cl"] = il + s * (slopes["l_beta"] * db + slopes["l_alpha"] * da)
    values["Cn"] = inn + s * (slopes["n_w"] * dw + slopes["n_beta"] * db)
    ar, br = np.radians(A), np.radians(B)
    values["CD"] = 1.1 + 0 * A
    values["CL"] = 0.6 + 0 * A
    vhat = [np.cos(ar) * np.cos(br), np.sin(br), np.sin(ar) * np.cos(br)]
    lift_dir = [-np.sin(ar), 0 * ar, np.cos(ar)]  # body -z rotated: normal to v_hat in the plane of symmetry
    for k, name in enumerate(("CX", "CY", "CZ")):
        values[name] = -values["CD"] * vhat[k] - values["CL"] * lift_dir[k]
    ok = np.ones(A.shape, bool)
    return RotaryGrid(a, b, w, values, ok, ok)


def test_the_balances_find_a_known_spin_and_its_mirror(yankee):
    """Data built to balance at alpha 52 deg, beta 1.5 deg, W 0.33 (right) and its mirror (left):
    `spin_modes` finds both, within the interpolation error of the grid (bicubic in 2-deg and
    0.04 steps of the smooth inertial terms, linear in 3-deg sideslip steps of sin b cos b:
    below 0.05 deg and 1e-3 in W); the speed is sqrt(2 W / (rho S CD)); the slopes of the data
    make it stable in rate (dC_s/dW = n_w sin(alpha) < 0) and in pitch (m_alpha < 0).  Along the
    pitch-balanced, roll-balanced line the yawing moment left over changes by -0.0031 per deg of
    alpha, so a residual error of 5e-5 moves the root by 0.016 deg."""
    target = (52.0, 1.5, 0.33)
    slopes = {"m_alpha": -0.01, "l_beta": -0.004, "l_alpha": 0.002, "n_w": -0.08, "n_beta": -0.003}
    grid = _known_spin_grid(yankee, target, slopes)
    modes = spin_modes(grid, yankee, RHO)
    assert [m.direction for m in modes] == ["right", "left"]
    right, left = modes
    assert abs(right.alpha_deg - 52.0) < 0.05 and abs(right.beta_deg - 1.5) < 0.05
    assert abs(right.omega_b2v - 0.33) < 1e-3
    assert abs(left.alpha_deg - right.alpha_deg) < 1e-6 and abs(left.beta_deg + right.beta_deg) < 1e-6
    assert abs(left.omega_b2v + right.omega_b2v) < 1e-8
    V = math.sqrt(2 * yankee.mass.weight / (RHO * yankee.reference_area * 1.1))
    assert abs(right.velocity - V) < 1e-9 * V
    assert right.omega == pytest.approx(2 * V * right.omega_b2v / yankee.reference_span, rel=1e-12)
    assert right.stable_rate and right.stable_pitch and right.converged
    # the moment about the spin axis of the data as built, differentiated in W at the mode
    a, b = math.radians(right.alpha_deg), math.radians(right.beta_deg)
    vhat = (math.cos(a) * math.cos(b), math.sin(b), math.sin(a) * math.cos(b))

    def axis_moment(w):
        il, im, inn = (float(x) for x in inertial_coefficients(yankee, RHO, a, b, w))
        da, db, dw = right.alpha_deg - 52.0, right.beta_deg - 1.5, w - 0.33
        cl = il + slopes["l_beta"] * db + slopes["l_alpha"] * da
        cm = im + slopes["m_alpha"] * da + 0.5 * dw
        cn = inn + slopes["n_w"] * dw + slopes["n_beta"] * db
        return cl * vhat[0] + yankee.reference_chord / yankee.reference_span * cm * vhat[1] + cn * vhat[2]

    expected = (axis_moment(right.omega_b2v + 1e-4) - axis_moment(right.omega_b2v - 1e-4)) / 2e-4
    assert right.rate_slope == pytest.approx(expected, rel=0.01)  # the spline's slope of the built data


def test_a_propelling_yawing_moment_makes_the_mode_unstable_in_rate(yankee):
    """The same balance with dCn/dW > 0 (a faster spin meets a pro-spin moment): unstable in rate."""
    slopes = {"m_alpha": -0.01, "l_beta": -0.004, "l_alpha": 0.002, "n_w": 0.08, "n_beta": 0.003}
    right = spin_modes(_known_spin_grid(yankee, (40.0, -1.0, 0.25), slopes), yankee, RHO)[0]
    assert abs(right.alpha_deg - 40.0) < 0.05 and not right.stable_rate and right.stable_pitch


def test_no_sideslip_data_is_refused(yankee):
    grid = _known_spin_grid(
        yankee, (52.0, 1.5, 0.33), dict.fromkeys(("m_alpha", "l_beta", "l_alpha", "n_w", "n_beta"), -0.01)
    )
    one = RotaryGrid(
        grid.alpha_deg,
        grid.beta_deg[2:3],
        grid.omega_b2v,
        {k: v[:, 2:3] for k, v in grid.values.items()},
        grid.settled[:, 2:3],
        grid.converged[:, 2:3],
    )
    with pytest.raises(ValueError, match="both sides of beta = 0"):
        spin_modes(one, yankee, RHO)
    assert SpinCoefficients(one)("Cm", 30.0, 0.0, 0.1) == pytest.approx(float(grid.values["Cm"][15, 2, 18]), abs=0.1)


def test_the_flight_starts_on_the_helix(yankee):
    """The free-flight start of a mode (closed form; round-off): the angular velocity is
    vertical, Omega (0, 0, 1); the velocity has the mode's speed, tilted from the vertical by the
    helix angle along the turn; the aerodynamic force normal to it points at the spin axis
    (inertial -x); the body sees the mode's alpha and beta."""
    from tunnel.frames import air_angles

    slopes = {"m_alpha": -0.01, "l_beta": -0.004, "l_alpha": 0.002, "n_w": -0.08, "n_beta": -0.003}
    modes = spin_modes(_known_spin_grid(yankee, (52.0, 1.5, 0.33), slopes), yankee, RHO)
    for mode in modes:
        man = spin_maneuver(mode, RHO, altitude=10000.0, duration=1.0)
        x = initial_state(
            man.velocity,
            math.radians(man.alpha_deg),
            math.radians(man.beta_deg),
            math.radians(man.alpha_deg + man.gamma_deg),
            math.radians(man.phi_deg),
            math.radians(man.psi_deg),
            man.altitude,
            np.radians(man.rates_deg_s),
        )
        R = quaternion_matrix(x[6:10])
        eta = math.radians(mode.helix_deg)
        side = math.copysign(1.0, mode.omega)
        v = mode.velocity
        np.testing.assert_allclose(R @ x[3:6], [0.0, side * v * math.sin(eta), v * math.cos(eta)], atol=1e-12 * v)
        np.testing.assert_allclose(R @ x[10:13], [0.0, 0.0, mode.omega], atol=1e-12)
        np.testing.assert_allclose(R @ np.array(mode.normal_dir), [-1.0, 0.0, 0.0], atol=1e-12)
        alpha, beta = air_angles(x[3:6])
        assert abs(math.degrees(alpha) - mode.alpha_deg) < 1e-9 and abs(math.degrees(beta) - mode.beta_deg) < 1e-9
