"""Thin-airfoil section tables (`tunnel.sections.builder.thin`): the camber line's zero-lift angle
and quarter-chord moment, the 2 pi lift slope with AVL's CLAF, and the stated stall."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tunnel.sections.builder.thin import (
    THIN_STALL,
    build_thin_airfoil,
    camber_from_coordinates,
    naca4_camber_slope,
    thin_airfoil_coefficients,
)


def _naca4(m: float, p: float, t: float, n: int = 121) -> np.ndarray:
    """A NACA 4-digit contour, trailing edge - upper - leading edge - lower - trailing edge
    (Abbott & von Doenhoff, section 6.4)."""
    x = 0.5 * (1 - np.cos(np.linspace(0, np.pi, n)))
    yt = 5 * t * (0.2969 * np.sqrt(x) - 0.1260 * x - 0.3516 * x**2 + 0.2843 * x**3 - 0.1015 * x**4)
    yc = np.where(x < p, m / p**2 * (2 * p * x - x**2), m / (1 - p) ** 2 * ((1 - 2 * p) + 2 * p * x - x**2))
    th = np.arctan(np.where(x < p, 2 * m / p**2 * (p - x), 2 * m / (1 - p) ** 2 * (p - x)))
    up = np.column_stack([x - yt * np.sin(th), yc + yt * np.cos(th)])
    lo = np.column_stack([x + yt * np.sin(th), yc - yt * np.cos(th)])
    return np.vstack([up[::-1], lo[1:]])


def test_naca_2412_by_thin_airfoil_theory():
    """NACA 2412: alpha_L0 = -2.077 deg (Anderson, Fundamentals of Aerodynamics, example 4.6, from
    the closed-form integrals of the mean line); cm_c/4 = (pi/4)(A2 - A1) from the same closed
    form evaluated here by 20001-point quadrature of the Fourier integrals (an independent
    evaluation): the product's 2001-point trapezoid on theta agrees to 1e-4 deg and 1e-5."""
    a0, cm = thin_airfoil_coefficients(None, slope=lambda x: naca4_camber_slope("2412", x))
    assert a0 == pytest.approx(-2.077, abs=1e-3)
    th = np.linspace(0, np.pi, 20001)
    s = naca4_camber_slope("2412", 0.5 * (1 - np.cos(th)))
    a1 = 2 / np.pi * np.trapezoid(s * np.cos(th), th)
    a2 = 2 / np.pi * np.trapezoid(s * np.cos(2 * th), th)
    assert cm == pytest.approx(np.pi / 4 * (a2 - a1), abs=1e-5)
    assert cm == pytest.approx(-0.053, abs=5e-4)
    # a symmetric code has no camber, and neither does a code without a position of maximum camber
    assert thin_airfoil_coefficients(None, slope=lambda x: naca4_camber_slope("0012", x)) == (0.0, 0.0)
    assert thin_airfoil_coefficients(None, slope=lambda x: naca4_camber_slope("2012", x)) == (0.0, 0.0)


def test_camber_line_from_coordinates():
    """The camber line taken from a contour (the mean of the two surfaces on the chord line from
    the leading edge, the point farthest from the trailing edge) gives the mean line's zero-lift
    angle within 0.1 deg for the 12 % thick NACA 2412 (the surfaces are offset normal to the mean
    line, not vertically: a second-order difference in thickness times camber slope), and exactly
    0 for a symmetric contour."""
    x, z = camber_from_coordinates(_naca4(0.02, 0.4, 0.12))
    a0, cm = thin_airfoil_coefficients(x, z)
    assert a0 == pytest.approx(-2.077, abs=0.1) and cm == pytest.approx(-0.053, abs=0.003)
    x, z = camber_from_coordinates(_naca4(0.0, 0.4, 0.12))
    assert thin_airfoil_coefficients(x, z)[0] == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("claf", [1.0, 0.8, 1.2])
def test_thin_table(claf):
    """The table's lift is 2 pi CLAF per radian from alpha_L0 to 5 deg above it, its moment cm_ac
    there, its stall Sheldahl & Klimas' (cl_max 0.8322 times the slope ratio at 10 deg above zero
    lift); exact on the 1-deg grid of the linear range (1e-12)."""
    t = build_thin_airfoil(-2.0, -0.05, claf=claf)
    a = t.alpha_deg
    lin = (a >= -2.0) & (a <= 3.0)
    np.testing.assert_allclose(t.cl[lin], 2 * np.pi * claf * np.radians(a[lin] + 2.0), rtol=0, atol=1e-12)
    np.testing.assert_allclose(t.cm[lin], -0.05, rtol=0, atol=1e-12)
    k = 2 * np.pi * claf * np.pi / 180 / THIN_STALL["slope_per_deg"]
    stall = (a > -2) & (a < 12)
    assert a[stall][int(np.argmax(t.cl[stall]))] == 8.0
    assert t.cl[stall].max() == pytest.approx(THIN_STALL["cl_max"] * k, rel=1e-12)
    assert any("Sheldahl & Klimas" in line for line in t.header_lines)
    flat = build_thin_airfoil(0.0, 0.0)
    np.testing.assert_allclose(flat.cl, -flat.cl[::-1], rtol=0, atol=1e-12)  # a flat plate's lift is odd
    with pytest.raises(ValueError, match="claf"):
        build_thin_airfoil(0.0, 0.0, claf=2.5)
    assert math.isfinite(t.cd.max())
