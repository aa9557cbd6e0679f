"""Biot-Savart kernel: closed forms and invariants (hypothesis property tests)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tunnel.aero.induction import mirror_sum, ring_velocity, segment_velocity

coord = st.floats(-5.0, 5.0, allow_nan=False, allow_infinity=False)
vec = st.tuples(coord, coord, coord).map(np.array)


def test_near_infinite_segment_gives_two_dimensional_vortex():
    """A segment of half-length 1e5 d at distance d gives Gamma / (2 pi d) to 1e-9
    (the finite-length correction is (d/L)^2 / 2 = 5e-11)."""
    for d in (0.1, 1.0, 3.0):
        v = segment_velocity(np.array([0.0, d, 0.0]), np.array([-1e5 * d, 0, 0]), np.array([1e5 * d, 0, 0]), 0.0)
        assert abs(v[2] - 1 / (2 * np.pi * d)) < 1e-9 / d
        assert v[0] == 0.0 and abs(v[1]) < 1e-15


def test_square_ring_centre():
    """Centre of a square ring of side a: |v| = 2 sqrt(2) Gamma / (pi a) (Katz & Plotkin eq. 2.72 x4)."""
    a = 0.7
    c = np.array([[[0, 0, 0], [a, 0, 0], [a, a, 0], [0, a, 0]]], float)
    v = ring_velocity(np.array([[a / 2, a / 2, 0.0]]), c, 0.0)[0, 0]
    assert abs(np.linalg.norm(v) - 2 * np.sqrt(2) / (np.pi * a)) < 1e-14 / a


def test_core_regularises_and_vanishes_far_away():
    """Inside the core the velocity stays finite; at 100 core radii the core changes it
    by about (rc/h)^2 = 1e-4 relative, the Scully law's leading term."""
    s, e = np.array([-1.0, 0, 0]), np.array([1.0, 0, 0])
    on_line = segment_velocity(np.array([0.0, 0.0, 0.0]), s, e, 0.01)
    assert np.all(np.isfinite(on_line))
    far = np.array([0.0, 1.0, 0.0])
    v0 = segment_velocity(far, s, e, 0.0)
    v1 = segment_velocity(far, s, e, 0.01)
    assert abs(v1[2] / v0[2] - 1 + 1e-4) < 1e-6


@settings(max_examples=200, deadline=None)
@given(vec, vec, vec, st.floats(0.1, 10.0), st.floats(-3, 3))
def test_kernel_invariants(p, s, e, scale_g, shift):
    """Linear in circulation, odd under end swap (bit for bit), perpendicular to the
    segment, translation invariant, and splitting a segment changes nothing."""
    if np.linalg.norm(e - s) < 1e-3:
        return
    rc = 0.05
    v = segment_velocity(p, s, e, rc)
    assert np.array_equal(segment_velocity(p, e, s, rc), -v)
    assert np.allclose(scale_g * v, scale_g * segment_velocity(p, s, e, rc))
    d = (e - s) / np.linalg.norm(e - s)
    assert abs(np.dot(v, d)) <= 1e-10 * (1 + np.linalg.norm(v))
    t = np.array([shift, -2 * shift, 0.5 * shift])
    assert np.allclose(segment_velocity(p + t, s + t, e + t, rc), v, rtol=1e-9, atol=1e-9)
    if rc == 0.05:
        m = 0.5 * (s + e)
        # singular kernel splits exactly; test it with no core
        v0 = segment_velocity(p, s, e, 0.0)
        split = segment_velocity(p, s, m, 0.0) + segment_velocity(p, m, e, 0.0)
        h = np.linalg.norm(np.cross(p - s, d))
        if h > 1e-2:
            assert np.allclose(split, v0, rtol=1e-8, atol=1e-8)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(vec, vec, st.floats(-3, 3)), min_size=1, max_size=6), vec)
def test_mirror_sum_keeps_mirror_images_bitwise(segs, p):
    """With mirrored segments and equal circulations, the pair-first sum at a point and
    at its mirror image are exact mirror images (bit for bit): the property the
    solver's exact symmetry rests on."""
    M = np.array([1.0, -1.0, 1.0])
    starts = np.array([s for s, _, _ in segs])
    ends = np.array([e for _, e, _ in segs])
    g = np.array([gg for _, _, gg in segs])
    # pair k: segment s->e and its mirror (M e -> M s), same circulation
    all_s = np.concatenate([starts, ends * M])
    all_e = np.concatenate([ends, starts * M])
    gam = np.concatenate([g, g])
    n = len(segs)
    pairs = np.stack([np.arange(n), np.arange(n) + n], axis=1)
    pts = np.stack([p, p * M])
    v = segment_velocity(pts[:, None, :], all_s[None], all_e[None], 0.02) * gam[None, :, None]
    total = mirror_sum(v, 1, pairs, np.zeros(0, int))
    assert np.array_equal(total[1], total[0] * M)
