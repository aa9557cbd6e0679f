"""The characteristics of a lift loop through the stall (`tunnel.results.reduction.stall_loop`).

References are closed forms of synthetic loops: the trapezoid area of an elliptic loop (the
affine image of a regular polygon inscribed in a circle, so exact to round-off), and a
downstroke whose deficit below a linear static curve is a triangle, whose half-deficit angle
linear interpolation finds exactly.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tunnel.results.reduction import stall_loop

STATIC_A = np.linspace(-10.0, 40.0, 51)
STATIC_CL = 0.1 * STATIC_A


def _ellipse(n: int, phase: float, start: float = 0.3):
    theta = start + 2.0 * math.pi * np.arange(n) / n
    alpha = 15.0 + 10.0 * np.sin(theta)
    cl = 1.2 + 0.5 * np.sin(theta + phase)
    return alpha, cl


@pytest.mark.parametrize("n", [16, 128, 1000])
@pytest.mark.parametrize("phase", [0.4, -1.1])
def test_elliptic_loop_area_is_the_polygon_area(n, phase):
    # oint cl dalpha = pi A B sin(phase) for the ellipse; the n-sample polygon has that times
    # (n / 2 pi) sin(2 pi / n) (a regular n-gon in a circle, mapped affinely); round-off only
    alpha, cl = _ellipse(n, phase)
    out = stall_loop(alpha, cl, STATIC_A, STATIC_CL)
    exact = math.pi * math.radians(10.0) * 0.5 * math.sin(phase) * n / (2.0 * math.pi) * math.sin(2.0 * math.pi / n)
    assert out["area"] == pytest.approx(exact, rel=1e-12, abs=1e-15)
    # a lift leading the angle (phase > 0): the upstroke above the downstroke, clockwise, area > 0
    assert (out["area"] > 0) == (phase > 0)


def test_top_bottom_and_maximum_of_an_elliptic_loop():
    # samples at theta = pi/2 and 3 pi/2 exactly (start 0, n divisible by 4)
    phase = 0.4
    alpha, cl = _ellipse(400, phase, start=0.0)
    out = stall_loop(alpha, cl, STATIC_A, STATIC_CL)
    assert out["alpha_top"] == 25.0 and out["alpha_bottom"] == 5.0
    assert out["cl_top"] == pytest.approx(1.2 + 0.5 * math.cos(phase), abs=1e-14)
    assert out["cl_bottom"] == pytest.approx(1.2 - 0.5 * math.cos(phase), abs=1e-14)
    # the largest lift: theta = pi/2 - phase, to within the sample spacing (2 pi / 400)
    assert out["cl_max"] == pytest.approx(1.7, abs=0.5 * (2.0 * math.pi / 400) ** 2)
    assert out["static_cl_max"] == pytest.approx(2.5, abs=1e-14)  # the linear static curve at 25 deg
    assert out["overshoot"] == pytest.approx(out["cl_max"] - 2.5, abs=1e-14)


def _separated_loop(depth: float, n: int = 201):
    """Up along the static line 5 -> 25 deg, down with a triangular deficit of ``depth`` over
    10..20 deg (peak at 15 deg); samples on whole quarter degrees."""
    up = np.linspace(5.0, 25.0, n)
    down = up[::-1][1:-1]
    deficit = depth * np.maximum(0.0, 1.0 - np.abs(down - 15.0) / 5.0)
    alpha = np.concatenate([up, down])
    cl = np.concatenate([0.1 * up, 0.1 * down - deficit])
    return alpha, cl


def test_reattachment_is_where_half_the_deficit_is_recovered():
    alpha, cl = _separated_loop(0.6)
    out = stall_loop(alpha, cl, STATIC_A, STATIC_CL)
    assert out["max_deficit"] == pytest.approx(0.6, abs=1e-14)
    assert out["alpha_max_deficit"] == 15.0
    # the triangle's half-depth below its peak: 15 - 2.5 deg, exact for the linear pieces
    assert out["alpha_reattach"] == pytest.approx(12.5, abs=1e-12)
    # the least downstroke lift is at the bottom here (the line falls faster than the deficit)
    assert out["alpha_cl_min_down"] == 5.0
    # area = the deficit's integral: 0.6 * 10 deg / 2, in rad (trapezoids exact on the triangle)
    assert out["area"] == pytest.approx(math.radians(3.0), rel=1e-12)


def test_an_attached_downstroke_has_no_reattachment_angle():
    alpha, cl = _separated_loop(0.05)
    assert math.isnan(stall_loop(alpha, cl, STATIC_A, STATIC_CL)["alpha_reattach"])


def test_the_starting_phase_does_not_matter():
    alpha, cl = _separated_loop(0.6)
    a = stall_loop(alpha, cl, STATIC_A, STATIC_CL)
    b = stall_loop(np.roll(alpha, 137), np.roll(cl, 137), STATIC_A, STATIC_CL)
    for key in a:
        assert a[key] == pytest.approx(b[key], rel=1e-12, abs=1e-15), key


@pytest.mark.parametrize(
    "args, match",
    [
        (([1.0, 2.0, 3.0], [1.0, 2.0, 3.0]), "at least 4"),
        (([1.0, 2.0, 3.0, 4.0], [1.0, 2.0, 3.0]), "at least 4"),
        (([1.0, 2.0, math.nan, 4.0], [1.0, 2.0, 3.0, 4.0]), "non-finite"),
        (([-20.0, 2.0, 3.0, 4.0], [1.0, 2.0, 3.0, 4.0]), "does not cover"),
    ],
)
def test_bad_input(args, match):
    with pytest.raises(ValueError, match=match):
        stall_loop(*args, STATIC_A, STATIC_CL)
    with pytest.raises(ValueError, match="increase"):
        stall_loop([1.0, 2.0, 3.0, 4.0], [1.0, 2.0, 3.0, 4.0], STATIC_A[::-1], STATIC_CL)


def test_a_top_between_two_samples_is_the_same_whichever_round_off_picks():
    # 102 samples a cycle from phase 0: the top lies half-way between samples 25 and 26, whose
    # angles are equal to round-off; the lift at the top is their mean either way
    alpha, cl = _ellipse(102, 0.4, start=0.0)
    a = stall_loop(alpha, cl, STATIC_A, STATIC_CL)
    nudged = alpha.copy()
    nudged[26 if alpha[25] >= alpha[26] else 25] += 1e-12
    b = stall_loop(nudged, cl, STATIC_A, STATIC_CL)
    assert a["cl_top"] == pytest.approx(0.5 * (cl[25] + cl[26]), abs=1e-9)
    assert b["cl_top"] == pytest.approx(a["cl_top"], abs=1e-9)
    # the parabola's vertex is the top of the motion to O(h^3) (h the phase step)
    assert a["alpha_top"] == pytest.approx(25.0, abs=10.0 * (2.0 * math.pi / 102) ** 3)
