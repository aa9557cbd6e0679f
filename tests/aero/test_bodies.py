"""The fuselage: slender-body (Munk) plus viscous crossflow (Allen & Perkins), tunnel.aero.bodies.

References: Munk's slender-body moment M = 2 q V_body sin(alpha) cos(alpha), so Cm_alpha =
2 V_body / (S c) at small alpha (poststall.md); Allen & Perkins (NACA TR 1048): crossflow
normal force per length q sin^2(alpha) 2 r eta cd_c, so at 90 deg the body's drag is
q eta cd_c times its planform area.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.conftest import ROOT
from tunnel.aero.bodies import Body, body_loads


def _spheroid(n=401, a=8.0, b=1.5, x0=2.0, **kw):
    """Prolate spheroid, semi-axes a (along x) and b, centre at x0: V = 4/3 pi a b^2."""
    t = np.linspace(0.0, math.pi, n)
    x = x0 + a * np.cos(t)  # nose at x0 + a, tail at x0 - a
    r = b * np.sin(t)
    r[0] = r[-1] = 0.0
    return Body("s", x, r, **kw)


def _loads(body, alpha, V=100.0, rho=0.002, rates=(0.0, 0.0, 0.0), beta=0.0):
    v = V * np.array([[math.cos(alpha) * math.cos(beta), math.sin(beta), math.sin(alpha) * math.cos(beta)]])
    return body_loads((body,), v, np.array([rates], float), rho, np.zeros(3))


def test_munk_pitching_moment_slope():
    """Cm_alpha = 2 V_body / (S c) at small alpha, about any point (the potential load of a
    closed body is a pure couple), against the spheroid's exact volume: cosine stations put the
    trapezoidal volume within 1e-4 of 4/3 pi a b^2 at 401 stations; the slope is taken at
    alpha = 1e-4 rad where the sin alpha cos alpha and crossflow (alpha^2) terms are below 1e-8."""
    S, c, q = 97.84, 4.0, 0.5 * 0.002 * 100.0**2
    body = _spheroid(cd_c=0.0)
    v_exact = 4.0 / 3.0 * math.pi * 8.0 * 1.5**2
    assert body.volume == pytest.approx(v_exact, rel=1e-4)
    a = 1e-4
    f, m = _loads(body, a)
    cm_alpha = m[0, 1] / (q * S * c) / a
    assert cm_alpha == pytest.approx(2.0 * v_exact / (S * c), rel=2e-4)
    assert abs(f[0, 2]) < 1e-9 * q * S  # no net potential normal force
    # with crossflow on, the small-alpha slope is the same (crossflow ~ alpha^2)
    f2, m2 = _loads(_spheroid(), a)
    assert m2[0, 1] / (q * S * c) / a == pytest.approx(cm_alpha, rel=1e-3)


def test_crossflow_drag_at_90_deg_is_cd_c_times_planform_area():
    """At alpha = 90 deg the axial flow vanishes (no potential load) and the force is the
    crossflow drag q eta cd_c (planform area), exactly for the trapezoidal planform."""
    q = 0.5 * 0.002 * 100.0**2
    body = _spheroid(cd_c=1.2, eta=0.7)
    f, _ = _loads(body, math.pi / 2)
    drag = -f[0, 2]  # the flow comes from below (-z force is up... drag along W)
    assert abs(f[0, 0]) < 1e-12 and abs(f[0, 1]) < 1e-12
    assert abs(drag) == pytest.approx(q * 1.2 * 0.7 * body.planform_area, rel=1e-12)
    assert body.planform_area == pytest.approx(math.pi * 8.0 * 1.5, rel=1e-4)  # spheroid side area pi a b


def test_sideslip_mirrors_incidence_and_symmetry():
    """A body of revolution on the x axis: the load at sideslip beta is the load at incidence
    alpha = beta turned about x; no rolling moment."""
    body = _spheroid()
    f_a, m_a = _loads(body, math.radians(20))
    f_b, m_b = _loads(body, 0.0, beta=math.radians(20))
    np.testing.assert_allclose(f_b[0, 1], f_a[0, 2], rtol=1e-12)
    np.testing.assert_allclose(m_b[0, 2], -m_a[0, 1], rtol=1e-12)
    assert abs(m_a[0, 0]) < 1e-12 and abs(m_b[0, 0]) < 1e-12


def test_pitch_rate_terms_from_the_local_crossflow():
    """A steady pitch rate q at zero incidence: the local crossflow W_z = q x varies along the body.
    Potential part: integrating rho u d(A W_z)/ds by parts gives M = -rho u q V_body x_c (x_c the
    volume centroid), which the discretised load reproduces within 1e-3 (trapezoid, 401
    stations).  The viscous crossflow opposes the local motion, so it lowers the moment."""
    rho, V, qr = 0.002, 100.0, 0.5
    pot = _spheroid(x0=-2.0, cd_c=0.0)
    _, m = _loads(pot, 0.0, V=V, rho=rho, rates=(0.0, qr, 0.0))
    A = pot.area
    x_c = float(np.trapezoid(A * pot.x, pot.x) / np.trapezoid(A, pot.x))
    assert x_c == pytest.approx(-2.0, abs=1e-9)
    assert m[0, 1] == pytest.approx(-rho * V * qr * pot.volume * x_c, rel=1e-3)
    _, m_visc = _loads(_spheroid(x0=-2.0), 0.0, V=V, rho=rho, rates=(0.0, qr, 0.0))
    assert m_visc[0, 1] < m[0, 1]


def test_body_input_checks():
    with pytest.raises(ValueError, match="decrease"):
        Body("b", np.array([0.0, 1.0]), np.array([0.0, 0.0]))
    with pytest.raises(ValueError, match="radii"):
        Body("b", np.array([1.0, 0.0]), np.array([0.0]))
    with pytest.raises(ValueError, match="eta"):
        Body("b", np.array([1.0, 0.0]), np.array([0.0, 0.0]), eta=1.5)


def test_yankee_fuselage_specimen_carries_its_body_into_the_loads():
    """specimens/yankee_fuselage.toml: one body of the stated size; `tunnel.aero.model.build_model` carries it
    (`tunnel.aero.loads.loads` adds body_loads for every body it carries)."""
    from dataclasses import replace

    from tunnel.aero.model import build_model
    from tunnel.aero.options import SolverOptions
    from tunnel.io.toml import load_specimen

    spec = load_specimen(ROOT / "specimens" / "yankee_fuselage.toml")
    (body,) = spec.bodies
    assert body.name == "fuselage" and 90.0 < body.volume < 120.0  # ft^3, from the stated radii
    aero = build_model(spec, SolverOptions(), 103.0, 0.0023769)
    bare = build_model(replace(spec, bodies=()), SolverOptions(), 103.0, 0.0023769)
    assert aero.bodies == spec.bodies and bare.bodies == ()
