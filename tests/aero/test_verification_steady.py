"""Steady linear-section verification (theory.md section 8).

The formulation evaluates the whole vortex system at the 3/4-chord point and
adds back the panel's own 2-D self-induced angle (Piszkin & Levinsky 1976).
With a linear 2 pi section this is Weissinger's 3/4-chord method, which tends
to LIFTING-SURFACE theory (a converged vortex lattice) at moderate aspect
ratio and to Prandtl's lifting line for slender wings.  docs/theory.md states
this; the tests below check it against a vortex lattice and Glauert's series
written here, independently of the product's kernels.

Inviscid theories have no vortex core, so these runs use none (core radius 0,
the singular law); the product's core model is tested in tests/aero/test_core_and_units.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.wings import elliptic_wing, rectangular_wing
from tunnel.aero.options import SolverOptions
from tunnel.rigs.runs import StaticParameters, run_static

TWO_PI = 2 * np.pi


def steady(spec, alpha_deg, pb2v=0.0):
    opts = SolverOptions(core_radius=0.0)
    run = run_static(
        spec,
        StaticParameters(alpha_deg=np.atleast_1d(alpha_deg).astype(float), pb2v=pb2v, velocity=10.0, density=1.0),
        opts,
    )
    assert all(c.attrs["converged"] for c in run.cases)
    return run.reduction


def lift_slope(spec):
    red = steady(spec, [0.0, 2.0])
    return (red["CL"][1] - red["CL"][0]) / math.radians(2.0)


# ---------------------------------------------------------------- independent references


def _horseshoe_velocity(p, a, b):
    """Singular Biot-Savart of horseshoes (bound a->b, legs to +infinity along +x) at points p.

    p (P,3), a, b (H,3) -> (P,H,3) per unit circulation.  Written here, apart
    from the product's kernels."""

    def seg(p, s, e):
        r1 = p[:, None] - s[None]
        r2 = p[:, None] - e[None]
        c = np.cross(r1, r2)
        n1 = np.linalg.norm(r1, axis=-1)
        n2 = np.linalg.norm(r2, axis=-1)
        r0 = e - s
        f = np.einsum("hk,phk->ph", r0, r1 / n1[..., None] - r2 / n2[..., None]) / (4 * np.pi * np.sum(c * c, -1))
        return c * f[..., None]

    def semi(p, s, sign):  # semi-infinite line from s to +infinity along x (sign=+1) or reverse
        r = p[:, None] - s[None]
        d = np.array([1.0, 0.0, 0.0])
        c = np.cross(d, r)
        h2 = np.sum(c * c, -1)
        f = (1 + (r @ d) / np.linalg.norm(r, axis=-1)) / (4 * np.pi * h2)
        return sign * c * f[..., None]

    # legs: from +inf to a (trailing into a), a->b bound, b to +inf
    return seg(p, a, b) + semi(p, b, +1.0) + semi(p, a, -1.0)


def vortex_lattice_lift_slope(chord_fn, span):
    """Converged lifting-surface CL_alpha: Richardson extrapolation of the lattice
    at 48 and 96 spanwise panels (its error is first order in the spanwise
    spacing, seen from 24/48/96: 3.848, 3.793, 3.762 at AR 4)."""
    coarse = _lattice(chord_fn, span, 48, 10)
    fine = _lattice(chord_fn, span, 96, 10)
    return 2 * fine - coarse


def _lattice(half_chord_fn, span, n_span, n_chord):
    """Flat planar vortex lattice (horseshoes on a cosine spanwise, uniform chordwise
    grid, straight unswept quarter-chord line), CL_alpha [1/rad]."""
    theta = np.linspace(0, np.pi, n_span + 1)
    ys = -0.5 * span * np.cos(theta)
    yc = 0.5 * (ys[1:] + ys[:-1])
    chord_at = lambda y: half_chord_fn(y)
    a_pts, b_pts, cps, areas = [], [], [], []
    for j in range(n_span):
        for ya, yb in [(ys[j], ys[j + 1])]:
            for i in range(n_chord):

                def x_at(y, frac):
                    c = chord_at(y)
                    return 0.25 * c - frac * c  # leading edge at +c/4 of the quarter-chord line

                f0, f1 = i / n_chord, (i + 1) / n_chord
                a_pts.append([x_at(ya, f0 + 0.25 * (f1 - f0)), ya, 0.0])
                b_pts.append([x_at(yb, f0 + 0.25 * (f1 - f0)), yb, 0.0])
                ym = yc[j]
                cps.append([x_at(ym, f0 + 0.75 * (f1 - f0)), ym, 0.0])
                areas.append(chord_at(ym) * (f1 - f0) * (yb - ya))
    a_pts, b_pts, cps = np.array(a_pts), np.array(b_pts), np.array(cps)
    # note: legs go aft = -x; mirror the x axis so the semi-infinite legs (+x) trail aft
    flip = np.array([-1.0, 1.0, 1.0])
    w = _horseshoe_velocity(cps * flip, a_pts * flip, b_pts * flip)[..., 2]
    alpha = 1.0  # per radian; linear system
    gamma = np.linalg.solve(w, np.full(len(cps), -alpha))  # V = 1: w_induced = -V alpha
    lift = np.sum(gamma * (b_pts[:, 1] - a_pts[:, 1]))
    area = np.sum(areas)
    return abs(2 * lift / area)


def glauert_rectangular(aspect_ratio, n_terms=40, a0=TWO_PI):
    """Glauert's series for a rectangular wing: CL_alpha and C_lp [1/rad].

    Monoplane equation sum A_n sin(n t) (mu n + sin t) = mu alpha(t) sin t,
    mu = a0 c / (4 b), collocated at n_terms points; CL = pi AR A1,
    Cl = -(pi AR / 4) A2 for alpha(t) = (pb/2V) cos t with y = -(b/2) cos t."""
    mu = a0 / (4 * aspect_ratio)
    t = np.linspace(0, np.pi, n_terms + 2)[1:-1]
    n = np.arange(1, n_terms + 1)
    M = np.sin(np.outer(t, n)) * (mu * n[None, :] + np.sin(t)[:, None])
    A_sym = np.linalg.solve(M, mu * np.sin(t))  # alpha = 1
    A_roll = np.linalg.solve(M, mu * np.cos(t) * np.sin(t))  # pb/2V = 1, right wing down: alpha = -cos t ... sign below
    cla = np.pi * aspect_ratio * A_sym[0]
    clp = -(np.pi * aspect_ratio / 4) * abs(A_roll[1])
    return cla, clp


# ---------------------------------------------------------------- tests


def test_independent_references_reproduce_published_values():
    """The test's own references against the values quoted in theory.md section 8:
    Glauert rectangular AR 6.115 CL_alpha 4.552, C_lp -0.528; converged vortex
    lattice for the elliptic wing about 3.73 / 4.39 at AR 4 / 6 (1 % slack: the
    quoted values are given to about that)."""
    cla, clp = glauert_rectangular(6.115)
    assert cla == pytest.approx(4.552, rel=2e-3)
    assert clp == pytest.approx(-0.528, rel=5e-3)
    for ar, ref in [(4, 3.73), (6, 4.39)]:
        span = 10.0
        c0 = 4 * span / (np.pi * ar)
        vlm = vortex_lattice_lift_slope(
            lambda y, c0=c0, span=span: c0 * np.sqrt(np.clip(1 - (2 * y / span) ** 2, 0, None)), span
        )
        assert vlm == pytest.approx(ref, rel=1e-2)


@pytest.mark.parametrize("aspect_ratio", [40.0, 80.0])
def test_slender_elliptic_wing_follows_prandtl(aspect_ratio):
    """AR >= 40: CL_alpha within 1 % of 2 pi / (1 + 2/AR) (Prandtl), and the
    near-field (Kutta-Joukowski) induced drag within 2 % of CL^2 / (pi AR)
    at 64 panels per half; that drag error is first order in the panel count
    (discrete trailing legs), so it must shrink as the panels double."""
    spec = elliptic_wing(aspect_ratio, 64)
    cla = lift_slope(spec)
    assert cla == pytest.approx(TWO_PI / (1 + 2 / aspect_ratio), rel=0.01)
    errors = []
    for n in (16, 32, 64):
        red = steady(elliptic_wing(aspect_ratio, n), 4.0)
        errors.append(abs(red["CD"][0] / (red["CL"][0] ** 2 / (np.pi * aspect_ratio)) - 1))
    assert errors[-1] < 0.02
    assert errors[0] > errors[1] > errors[2]


@pytest.mark.parametrize("aspect_ratio", [4.0, 6.0, 8.0, 12.0, 20.0])
def test_moderate_elliptic_wing_between_lifting_surface_and_lifting_line(aspect_ratio):
    """AR 4..20: between the lifting-surface value (vortex lattice, 1 % slack)
    and Prandtl's (1 % slack), and within 2 % of the lifting surface, which the
    3/4-chord formulation tends to (docs/theory.md)."""
    span = 10.0
    spec = elliptic_wing(aspect_ratio, 40, span=span)
    cla = lift_slope(spec)
    c0 = 4 * span / (np.pi * aspect_ratio)
    vlm = vortex_lattice_lift_slope(lambda y: c0 * np.sqrt(np.clip(1 - (2 * y / span) ** 2, 0, None)), span)
    prandtl = TWO_PI / (1 + 2 / aspect_ratio)
    assert 0.99 * vlm <= cla <= 1.01 * prandtl
    assert cla == pytest.approx(vlm, rel=0.02)


def test_rectangular_wing_lift_slope_and_roll_damping():
    """Rectangular AR 6.115 (the AA-1 wing): CL_alpha between the vortex
    lattice and Glauert's series, within 2 % of the lattice at 80 panels; the
    quasi-steady C_lp (static rig, pb/2V) between the converged lifting
    surface (-0.435) and Glauert (-0.528) at 8 panels (the paper's resolution)
    and at 80 panels, moving toward the lifting surface as panels are added."""
    ar = 6.115
    span = 24.46
    glauert_cla, glauert_clp = glauert_rectangular(ar)
    vlm = vortex_lattice_lift_slope(lambda y: np.full_like(y, span / ar), span)
    spec80 = rectangular_wing(ar, 40, span=span)
    cla = lift_slope(spec80)
    assert 0.99 * vlm <= cla <= 1.01 * glauert_cla
    assert cla == pytest.approx(vlm, rel=0.02)
    clp = {}
    for n_half in (4, 40):
        red = steady(rectangular_wing(ar, n_half, span=span), 0.0, pb2v=0.01)
        clp[n_half] = red["Cl"][0] / 0.01
        assert 1.01 * glauert_clp <= clp[n_half] <= -0.435 * 0.99
    assert clp[40] > clp[4]  # less damping with more panels, toward -0.435


def test_section_moment_switch_changes_only_the_pitching_moment():
    """Reference: strip theory of the section moment.  A flat rectangular
    wing (moment centre on its quarter-chord line) whose sections all carry
    cm = -0.07 about c/4 gets Cm = cm sum(c^2 w (V_N/V)^2) / (S c_ref) from
    them, and sum(c^2 w) = S c_ref for a rectangle, so the switch moves Cm by
    cm (V_N/V)^2 = cm (1 - 2 alpha alpha_i + ...): within 0.5 % at 4 deg,
    where alpha_i ~ CL / (pi AR) ~ 0.02 rad.  The circulation, lift, drag and
    the lateral coefficients must not move at all (the moment does not enter
    the lifting-line equations): compared bitwise."""
    from dataclasses import replace

    from tests.wings import linear_section
    from tunnel.sections.tables import Section

    lin = linear_section()
    sec = Section("with_cm", lin.alpha, lin.cl, lin.cd, np.full_like(lin.cl, -0.07), lin.source)
    on = rectangular_wing(6.0, 8, section=sec)
    off = replace(on, section_moment=False)
    a, b = steady(on, 4.0), steady(off, 4.0)
    for key in ("CL", "CD", "CY", "Cl", "Cn"):
        assert np.array_equal(a[key], b[key]), key
    assert b["Cm"][0] == pytest.approx(0.0, abs=1e-12)  # flat wing, moments about its quarter chord
    assert a["Cm"][0] - b["Cm"][0] == pytest.approx(-0.07, rel=5e-3)
