"""Control surfaces: the flap's section increments, their lifting-line result, symmetry, AVL.

References: thin-airfoil flap theory (Houghton & Carpenter, Aerodynamics for Engineering
Students, sec. 4.5; the values tabulated in the project's reference notes from it), Roskam
Part VI Fig. 8.13 (K', `tunnel.sections.flaps.K_PRIME`), the mirror symmetry the solver
keeps (docs/theory.md section 2), and AVL (the optvl package: Drela & Youngren's AVL 3.x
with a Python interface) as an oracle for the aileron's rolling moment.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from tests.conftest import ROOT
from tests.wings import rectangular_wing
from tunnel.aero.model import build_model
from tunnel.aero.options import SolverOptions
from tunnel.rigs.march import steady_solve
from tunnel.rigs.motions import FixedAttitude
from tunnel.sections import flaps
from tunnel.specimen import ControlSurface

YANKEE = ROOT / "specimens" / "yankee.toml"


def with_controls(specimen, *controls, surface: int = 0):
    s = dataclasses.replace(specimen.surfaces[surface], controls=tuple(controls))
    surfaces = list(specimen.surfaces)
    surfaces[surface] = s
    return dataclasses.replace(specimen, surfaces=tuple(surfaces))


def solve(specimen, alpha_deg, deflection_deg, velocity=30.0, density=1.225, beta_deg=0.0):
    """Steady solves at each angle, one case per row of ``deflection_deg`` (C, K) [deg]."""
    n = len(alpha_deg) if deflection_deg is None else len(deflection_deg)
    alpha = np.radians(np.broadcast_to(np.asarray(alpha_deg, float), (n,)))
    C = alpha.size
    model = build_model(specimen, SolverOptions(), velocity, density)
    pose = FixedAttitude(alpha, np.full(C, math.radians(beta_deg)), np.zeros((C, 3)), velocity).pose(0.0)
    d = None if deflection_deg is None else np.radians(np.asarray(deflection_deg, float))
    res = steady_solve(model, pose, density, deflection=d)
    assert np.all(res.solution.converged)
    return res


# ----------------------------------------------------------------------------- section level


def test_thin_airfoil_flap_values():
    """tau and dcm/ddelta against the thin-airfoil values tabulated to 3 decimals (Houghton &
    Carpenter sec. 4.5: cl = 2 pi alpha + 2 (pi - theta_f + sin theta_f) delta; cm_c/4 =
    -(1/2) sin theta_f (1 - cos theta_f) delta).  Tolerance: half a unit of the last decimal."""
    e = np.array([0.10, 0.15, 0.20, 0.25, 0.30, 0.40, 0.50])
    tau = [0.396, 0.481, 0.550, 0.609, 0.661, 0.748, 0.818]
    dcm = [-0.540, -0.607, -0.640, -0.650, -0.642, -0.588, -0.500]
    np.testing.assert_allclose(flaps.effectiveness(e), tau, atol=5e-4)
    np.testing.assert_allclose(flaps.moment_rate(e), dcm, atol=5e-4)
    # a whole-chord rotation: tau = 1, no moment about the quarter chord (thin-airfoil theory)
    assert flaps.effectiveness(1.0) == pytest.approx(1.0, abs=1e-15)
    assert flaps.moment_rate(1.0) == pytest.approx(0.0, abs=1e-15)


def test_k_prime_table_and_limits():
    """K' reproduces Roskam Fig. 8.13's digitised points (exactly, they are the table), is 1 to
    10 deg, even in delta, and is held beyond 60 deg and outside c_f/c 0.10-0.50."""
    for i, e in enumerate(flaps.K_PRIME_CHORD_FRACTIONS):
        for j, d in enumerate(flaps.K_PRIME_DEFLECTIONS_DEG):
            assert flaps.k_prime(math.radians(d), e) == pytest.approx(flaps.K_PRIME[i, j], abs=1e-12)
            assert flaps.k_prime(-math.radians(d), e) == flaps.k_prime(math.radians(d), e)
    assert flaps.k_prime(math.radians(8.0), 0.25) == 1.0
    assert flaps.k_prime(math.radians(80.0), 0.25) == flaps.k_prime(math.radians(60.0), 0.25)
    assert flaps.k_prime(math.radians(30.0), 0.05) == flaps.k_prime(math.radians(30.0), 0.10)
    # Hoerner's factor: 1 at 0, 1.4309 at 10 deg, 3.0184 at 20 deg (the fit evaluated by hand)
    np.testing.assert_allclose(flaps.drag_factor(np.radians([0.0, 10.0, 20.0])), [1.0, 1.4309, 3.0184], atol=1e-4)


# ----------------------------------------------------------------------------- lifting line


@pytest.fixture(scope="module")
def high_aspect_flap():
    """A rectangular wing of aspect ratio 40 with the thin-airfoil (2 pi) section, 32 uniform
    panels per half, a full-span flap of c_f/c 0.25 (nearly two-dimensional)."""
    wing = rectangular_wing(40.0, 32, span=40.0)
    return with_controls(wing, ControlSurface("flap", 0.0, 1.0, 0.25, 1.0, 1.0))


def test_flap_lift_is_tau_times_the_lifting_lines_slope(high_aspect_flap):
    """A full-span flap of small deflection changes CL by tau times the lifting line's own lift
    slope (thin-airfoil theory: the flap acts as the angle tau delta), and CL / CL_2D tends to the
    lifting-line factor.  Tolerance 2e-3 relative: the flap offsets the section angle while an
    angle of attack also turns the free stream and the flat wake with it, a difference of
    second order (measured 1e-4 at 1 deg)."""
    res = solve(high_aspect_flap, [0.0, 1.0, 0.0], [[0.0], [0.0], [1.0]])
    CL = res.coefficients["CL"]
    cl_alpha = (CL[1] - CL[0]) / math.radians(1.0)
    cl_delta = (CL[2] - CL[0]) / math.radians(1.0)
    tau = float(flaps.effectiveness(0.25))
    assert cl_delta / (tau * cl_alpha) == pytest.approx(1.0, rel=2e-3)
    # the 2-D thin-airfoil increment 2 pi tau, reduced by the 3-D lift slope of AR 40
    assert cl_delta / (2 * math.pi * tau) == pytest.approx(cl_alpha / (2 * math.pi), rel=2e-3)
    assert 0.93 < cl_alpha / (2 * math.pi) < 0.97  # 2 pi A/(A + 2) = 0.952 (Prandtl), near 2-D


def test_flap_moment_is_thin_airfoil(high_aspect_flap):
    """The pitching moment about the quarter-chord line of the full-span flap at 1 deg is the
    thin-airfoil dcm/ddelta (the section moment is on: linear sections have cm = 0, the lift
    acts on the quarter-chord line through the moment reference).  Tolerance 1e-2 relative:
    the panel's dynamic pressure is that of its local flow, the induced speed of AR 40."""
    res = solve(high_aspect_flap, [0.0], [[1.0]])
    assert res.coefficients["Cm"][0] / math.radians(1.0) == pytest.approx(float(flaps.moment_rate(0.25)), rel=1e-2)


def test_flap_large_deflection_follows_k_prime(high_aspect_flap):
    """At 20 deg the lift increment is K'(20 deg, 0.25) = 0.85 of the linear one (Roskam Fig.
    8.13): the linear section keeps the whole offset (10.4 deg) in its linear range.  Tolerance
    1.5 %: an equivalent angle of 10.4 deg is not small, and the lifting line's lift is not
    linear in the section angle at that size (the local speed and the flow angle's atan2;
    measured 1.1 % above 0.85)."""
    res = solve(high_aspect_flap, [0.0, 0.0, 0.0], [[0.0], [1.0], [20.0]])
    CL = res.coefficients["CL"]
    ratio = (CL[2] - CL[0]) / (20.0 * (CL[1] - CL[0]))
    assert ratio == pytest.approx(0.85, rel=1.5e-2)


@pytest.fixture(scope="module")
def yankee():
    from tunnel.io.toml import load_specimen

    return load_specimen(YANKEE)


def test_symmetric_deflection_gives_no_rolling_moment(yankee):
    """A symmetric flap (gain = left gain) on the mirrored wing at zero sideslip: Cl, Cn and CY
    exactly 0, as in the undeflected airplane (the mirror symmetry the solver keeps bit for bit),
    below and past the stall."""
    flap = ControlSurface("flap", 0.0, 0.5, 0.25, 1.0, 1.0)
    spec = with_controls(yankee, *yankee.surfaces[0].controls, flap)
    assert spec.control_names == ("aileron", "flap", "rudder")
    res = solve(spec, [4.0, 14.0], [[0.0, 15.0, 0.0], [0.0, 15.0, 0.0]], velocity=130.0, density=0.002377)
    for k in ("Cl", "Cn", "CY"):
        assert np.all(res.coefficients[k] == 0.0), k
    assert np.all(res.coefficients["CL"] > 0.0)


def test_antisymmetric_deflection_mirrors_exactly(yankee):
    """Aileron +delta and -delta (an antisymmetric deflection and its mirror image): the lateral
    coefficients change sign and the longitudinal ones are the same, bit for bit (the mirror
    symmetry of the solver); so do the rudder's.  Below and past the stall."""
    d = [[10.0, 0.0], [-10.0, 0.0], [0.0, 8.0], [0.0, -8.0]]
    for alpha in (4.0, 14.0):
        res = solve(yankee, [alpha] * 4, d, velocity=130.0, density=0.002377)
        c = res.coefficients
        for a, b in ((0, 1), (2, 3)):
            for k in ("Cl", "Cn", "CY"):
                assert c[k][a] == -c[k][b], (alpha, k)
            for k in ("CL", "CD", "Cm"):
                assert c[k][a] == c[k][b], (alpha, k)
        assert c["Cl"][0] < 0.0  # + aileron: right trailing edge down, roll to the left
        assert c["Cn"][2] > 0.0  # + rudder: trailing edge to the right, nose right


def test_zero_deflection_is_the_airplane_without_controls(yankee):
    """Controls at zero (given or not) leave every number as without control surfaces, bit for bit."""
    bare = dataclasses.replace(yankee, surfaces=tuple(dataclasses.replace(s, controls=()) for s in yankee.surfaces))
    a = solve(bare, [2.0, 15.0], None, velocity=130.0, density=0.002377)
    b = solve(yankee, [2.0, 15.0], None, velocity=130.0, density=0.002377)
    z = solve(yankee, [2.0, 15.0], [[0.0, 0.0], [0.0, 0.0]], velocity=130.0, density=0.002377)
    for k in a.coefficients:
        assert np.array_equal(a.coefficients[k], b.coefficients[k]), k
        assert np.array_equal(a.coefficients[k], z.coefficients[k]), k
    assert np.array_equal(a.solution.circulation, z.solution.circulation)


# ----------------------------------------------------------------------------- AVL oracle

AVL_WING = """aileron check: the AA-1 wing planform, flat plate
0.0
0 0 0
97.84 4.0 24.46
0.0 0.0 0.0
SURFACE
wing
{nc} 1.0
YDUPLICATE
0.0
SECTION
0.0 0.0 0.0 4.0 0.0 {ns} 0
SECTION
0.0 6.115 0.0 4.0 0.0 {ns} 0
CONTROL
aileron 1.0 0.75 0 0 0 -1
SECTION
0.0 12.23 0.0 4.0 0.0 1 0
CONTROL
aileron 1.0 0.75 0 0 0 -1
"""


def test_aileron_rolling_moment_against_avl(tmp_path):
    """The aileron's Cl_delta on the AA-1 wing planform (24.46 x 4 ft, no dihedral, a thin
    (2 pi) section; aileron on the outboard half of each semi-span, c_f/c 0.25) against AVL
    (optvl) on the same planform with the same spanwise strips (16 per half, uniform) and 16
    cosine chordwise panels.  Measured: the tunnel 0.934 of AVL.  Tolerance: the tunnel within
    0.88-1.0 of AVL.  The lifting line puts the flap in as an angle offset, with the section
    loaded as at an angle of attack; a lifting surface loads the flap's chord aft, where the
    trailing vortices' downwash is weaker, so its three-dimensional flap effectiveness is a few
    per cent above the lifting line's (and AVL's own value still rises with the chordwise
    panels, by 4.9 % from 8 to 16)."""
    optvl = pytest.importorskip("optvl")
    geo = tmp_path / "wing.avl"
    geo.write_text(AVL_WING.format(nc=16, ns=8))
    avl = optvl.OVLSolver(geo_file=str(geo))
    avl.set_variable("alpha", 0.0)
    avl.execute_run()
    avl_rate = float(avl.get_control_stab_derivs()["dCl/daileron"])  # per deg, standard axes
    wing = rectangular_wing(24.46 / 4.0, 16, span=24.46)
    wing = with_controls(wing, ControlSurface("aileron", 0.5, 1.0, 0.25, 1.0, -1.0))
    res = solve(wing, [0.0, 0.0], [[1.0], [-1.0]])
    ours = 0.5 * (res.coefficients["Cl"][0] - res.coefficients["Cl"][1])  # per deg
    assert avl_rate < 0.0 and ours < 0.0  # the same sign convention: + aileron rolls left
    assert 0.88 < ours / avl_rate < 1.0
