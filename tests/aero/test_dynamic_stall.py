"""Separation with memory (tunnel/aero/dynamic_stall.py): the one-state model on its own.

References: the closed-form solution of the first-order lag (ramp and harmonic
input); the quasi-static limit (tau -> 0 gives the table); the model's own
first-order expansion in the pitch rate for slow pitching; and, for the pitch
loop through the stall, the qualitative dynamic-stall loop of Hansen, Gaunaa &
Madsen (Risoe-R-1354, 2004): lift above the static curve on the upstroke, below
it on the downstroke, a loop of positive area.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.conftest import ROOT
from tunnel.aero.dynamic_stall import (
    KirchhoffSections,
    SeparationLag,
    TimeConstants,
    lag_step,
    published_time_constants,
)
from tunnel.sections.files import read_section_csv
from tunnel.sections.tables import SectionSet


@pytest.fixture(scope="module")
def sections():
    # the basic wing's section, NACA 64(2)-415
    return SectionSet([read_section_csv(ROOT / "specimens" / "sections" / "naca_64_2-415.csv", "naca_64_2_415")])


def test_lag_step_is_exact_for_a_ramp():
    # tau x' + x = a + b s has x = a + b (s - tau) + C exp(-s / tau); any step size
    tau, a, b, x0 = 2.0, 0.3, 0.7, 1.0
    c = x0 - a + b * tau
    exact = lambda s: a + b * (s - tau) + c * math.exp(-s / tau)
    for ds in (0.01, 0.5, 3.0, 40.0):
        x, s = x0, 0.0
        for _ in range(7):
            x, _, _ = lag_step(x, a + b * s, a + b * (s + ds), ds, tau)
            s += ds
            # round-off only (1e-13 of the O(10) values reached)
            assert float(x) == pytest.approx(exact(s), abs=1e-12 * max(1.0, abs(exact(s))))


def test_lag_step_zero_tau_is_the_input_and_weights_are_positive():
    assert float(lag_step(0.2, 0.4, 0.9, 0.1, 0.0)[0]) == 0.9
    for h in (1e-8, 1e-5, 1e-3, 0.1, 1.0, 10.0, 1e3):
        _, w_old, w_new = lag_step(0.0, 0.0, 0.0, h, 1.0)
        assert w_old >= 0.0 and w_new >= 0.0
        # the two input weights add up to 1 - exp(-h) (a constant input is exact)
        assert float(w_old + w_new) == pytest.approx(-math.expm1(-h), rel=1e-12)


def test_lag_harmonic_response_second_order():
    # periodic response to u = sin(w s): amplitude 1 / sqrt(1 + (w tau)^2), lag atan(w tau)
    tau, w = 1.5, 0.8
    amp, ph = 1.0 / math.hypot(1.0, w * tau), math.atan(w * tau)
    errors = []
    for n in (40, 80, 160):  # steps per period
        ds = 2.0 * math.pi / w / n
        x, s = 0.0, 0.0
        err = 0.0
        for k in range(12 * n):  # 12 periods: the start decays by exp(-12 * 7.85 / 1.5)
            x, _, _ = lag_step(x, math.sin(w * s), math.sin(w * (s + ds)), ds, tau)
            s += ds
            if k >= 11 * n:
                err = max(err, abs(float(x) - amp * math.sin(w * s - ph)))
        errors.append(err)
    # exact for piecewise-linear input: the error is the input's interpolation error, O(ds^2)
    assert errors[0] < 2e-3
    for e0, e1 in zip(errors[:-1], errors[1:]):
        assert 3.5 < e0 / e1 < 4.5


def test_kirchhoff_reproduces_the_table(sections):
    k = KirchhoffSections(sections)
    alpha = np.radians(np.linspace(-180.0, 180.0, 3601))
    st = k.static(0, alpha)
    assert np.all((st.f >= 0.0) & (st.f <= 1.0))
    # attached in the linear range, separated past the drop
    assert np.all(st.f[np.abs(np.degrees(alpha) - 2.0) < 5.0] == 1.0)
    assert np.all(st.f[(np.degrees(alpha) > 40.0) & (np.degrees(alpha) < 170.0)] == 0.0)
    # Kirchhoff inverted: cl_inv ((1 + sqrt f) / 2)^2 is the table where 0 < f < 1
    mid = (st.f > 0.0) & (st.f < 1.0)
    assert mid.sum() > 100
    x = alpha - k.alpha_0[0]
    cl_k = k.cl_alpha[0] * x * ((1.0 + np.sqrt(st.f)) / 2.0) ** 2
    assert np.max(np.abs(cl_k[mid] - st.cl[mid])) < 1e-12
    # the lift at the static separation point is the table, bit for bit
    cl, _ = k.lift(0, alpha, st.f)
    assert np.array_equal(cl, sections.evaluate(0, alpha)[0])


def test_compiled_static_is_the_numpy_static_bit_for_bit(sections, monkeypatch):
    """`KirchhoffSections.static` compiled (`tunnel.aero.kernels.kirchhoff_static`) against its numpy
    code: the same bits for every angle of a fine sweep over both turns, the knots of the
    table, the zero-lift angle and its neighbours (the 0/0 of r), both stalls and the r = 1
    and r = 1/4 edges; each field, and the 2-section, 2-d broadcast of a spread solve."""
    from tunnel.aero import dynamic_stall, kernels
    from tunnel.sections.tables import TABLE_STEP

    if kernels.compiled() is None:
        pytest.skip("numba not available: the numpy path is the only one")
    two = SectionSet(
        [sections.sections[0], read_section_csv(ROOT / "specimens" / "sections" / "naca_64_2-415.csv", "copy")]
    )
    k = KirchhoffSections(two)
    a0 = k.alpha_0[0]
    knots = np.arange(-int(np.pi / TABLE_STEP) - 1, int(np.pi / TABLE_STEP) + 2) * TABLE_STEP
    edges = np.concatenate(
        [
            np.radians(np.linspace(-400.0, 400.0, 16001)),
            knots,
            a0 + np.array([0.0, 1e-300, -1e-300, 1e-15, -1e-15, 1e-9]),
            np.nextafter(knots, np.inf),
            np.nextafter(knots, -np.inf),
            two.alpha_stall_pos,
            two.alpha_stall_neg,
            [np.pi, -np.pi, 0.5 * np.pi + a0],
        ]
    )
    f = k.static(0, edges).f
    jumps = np.flatnonzero(np.diff(np.signbit(f - 1.0)) | np.diff(np.signbit(f - 0.0)))
    alpha = np.concatenate([edges, edges[jumps], np.nextafter(edges[jumps], np.inf)])
    index = np.arange(alpha.size) % 2
    for idx, ang in ((index, alpha), (np.array([0, 1, 1, 0]), alpha[: 4 * (alpha.size // 4)].reshape(-1, 4))):
        fast = k.static(idx, ang)
        monkeypatch.setattr(dynamic_stall, "kirchhoff_static", lambda *a: None)
        slow = k.static(idx, ang)
        monkeypatch.undo()
        for name in ("f", "df", "cl", "dcl", "delta", "ddelta"):
            assert np.array_equal(getattr(fast, name), getattr(slow, name)), name
            assert getattr(fast, name).shape == np.broadcast_shapes(np.shape(idx), ang.shape)
    assert np.any((fast.f > 0.0) & (fast.f < 1.0)) and np.any(fast.f == 0.0)


def test_derivatives_against_central_differences(sections):
    k = KirchhoffSections(sections)
    # angles away from the kinks of f_st (r = 1 and r = 1/4) and from the table's knots' slope jumps
    alpha = np.radians(np.array([-17.3, -9.7, 10.3, 12.6, 15.4, 16.6, 17.8, 21.3, 28.7]))
    h = 1e-6
    st = k.static(0, alpha)
    sp, sm = k.static(0, alpha + h), k.static(0, alpha - h)
    # central differences have O(h^2 f''') + O(1e-16 / h) error: 1e-7 relative is generous
    assert np.allclose(st.df, (sp.f - sm.f) / (2 * h), rtol=1e-6, atol=1e-7)
    assert np.allclose(st.ddelta, (sp.delta - sm.delta) / (2 * h), rtol=1e-6, atol=1e-6)
    lag = SeparationLag(sections, TimeConstants(2.0, 0.6))
    f_old = np.linspace(0.1, 0.9, alpha.size)
    a_old = alpha - np.radians(0.8)
    for ds in (0.05, 0.3, 2.0):
        cl, dcl, _ = lag.section_lift(0, f_old, a_old, alpha, ds)
        cp, _, _ = lag.section_lift(0, f_old, a_old, alpha + h, ds)
        cm, _, _ = lag.section_lift(0, f_old, a_old, alpha - h, ds)
        # the delayed angle alpha - tau2 rate can fall within h of a knot of the section
        # spline, where cl'' jumps (O(100) /rad^2): the difference is then off by O(h 100)
        assert np.allclose(dcl, (cp - cm) / (2 * h), rtol=0.0, atol=2e-4)


def test_quasi_static_limit_is_the_table(sections):
    lag = SeparationLag(sections, TimeConstants(0.0, 0.0))
    rng = np.random.default_rng(1)
    alpha = np.radians(rng.uniform(-40.0, 40.0, 200))
    f = lag.initial_state(0, alpha[0])
    for a_old, a_new in zip(alpha[:-1], alpha[1:]):
        cl, dcl, f = lag.section_lift(0, f, a_old, a_new, 0.25)
        t_cl, t_dcl, _, _ = sections.evaluate(0, a_new)
        assert cl == t_cl and dcl == t_dcl


def _pitch_loop(lag, mean_deg, amp_deg, k_red, steps=400, cycles=4):
    """alpha = mean + amp sin(w s), w = 2 k (k = w c / 2V), s in chords, for each reduced
    frequency of ``k_red`` at once (rows); returns the last cycle's alpha, cl, dalpha/ds."""
    w = 2.0 * np.atleast_1d(np.asarray(k_red, dtype=float))[:, None]
    ds = 2.0 * math.pi / w / steps
    s = np.arange(cycles * steps + 1)[None, :] * ds
    alpha = np.radians(mean_deg + amp_deg * np.sin(w * s))
    f = lag.initial_state(0, alpha[:, 0])
    cl = np.empty(s.shape)
    cl[:, 0] = lag.kirchhoff.lift(0, alpha[:, 0], f)[0]
    for n in range(1, s.shape[1]):
        cl[:, n], _, f = lag.section_lift(0, f, alpha[:, n - 1], alpha[:, n], ds[:, 0])
    last = slice((cycles - 1) * steps, None)
    return alpha[:, last], cl[:, last], w * np.radians(amp_deg) * np.cos(w * s[:, last])


def test_pitch_loop_through_the_stall(sections):
    # alpha = 15 +- 10 deg at k = 0.1, the published constants: a dynamic-stall loop
    lag = SeparationLag(sections, published_time_constants())
    alpha, cl, _ = (v[0] for v in _pitch_loop(lag, 15.0, 10.0, 0.1, steps=200, cycles=3))
    cl_st = sections.evaluate(0, alpha)[0]
    up = np.gradient(alpha) > 0
    # lift overshoot: the upstroke passes the static cl_max (1.65 at 15 deg) by a clear margin
    assert cl.max() > 1.65 + 0.1
    # loop of positive area (upstroke above the downstroke: clockwise in the (alpha, cl) plane)
    area = np.sum(0.5 * (cl[1:] + cl[:-1]) * np.diff(alpha))
    assert area > 0.02
    # through the drop (16-19 deg) the upstroke is above, the downstroke below the static curve
    band = (np.degrees(alpha) > 16.0) & (np.degrees(alpha) < 19.0)
    assert np.all(cl[band & up] > cl_st[band & up])
    assert np.all(cl[band & ~up] < cl_st[band & ~up])


def test_slow_pitch_approaches_the_static_curve_at_first_order(sections):
    # f = f_st - (tau1 + tau2) f_st' dalpha/ds + O(rate^2): cl - cl_st = -(tau1 + tau2) f_st' delta rate
    c = published_time_constants()
    lag = SeparationLag(sections, c)
    dev = []
    # 500 steps a cycle: ds = 3.1 and 1.6 chords; the step's error (the input's
    # interpolation, O(ds^2 w^2)) is about 1 % of the O(w) deviation measured
    alphas, cls, rates = _pitch_loop(lag, 15.0, 10.0, [0.002, 0.004], steps=500, cycles=2)
    for alpha, cl, rate in zip(alphas, cls, rates):
        st = lag.kirchhoff.static(0, alpha)
        pred = -(c.tau1 + c.tau2) * st.df * st.delta * rate
        # away from the kinks of f_st (where the expansion needs f_st smooth over the lag distance)
        deg = np.degrees(alpha)
        smooth = ((deg > 9.5) & (deg < 14.5)) | ((deg > 20.0) & (deg < 24.0))
        err = np.max(np.abs(cl - st.cl - pred)[smooth])
        dev.append((np.max(np.abs(cl - st.cl)), err / np.max(np.abs(pred[smooth]))))
    # the deviation from the static curve halves with the rate (first order) ...
    assert dev[0][0] / dev[1][0] == pytest.approx(0.5, abs=0.05)
    # ... and the first-order prediction holds to O(rate) relative error (a few % at k = 0.004)
    assert dev[1][1] < 0.1 and dev[0][1] < dev[1][1]


def test_bad_constants():
    with pytest.raises(ValueError, match="tau1"):
        TimeConstants(-1.0, 0.0)
    with pytest.raises(ValueError, match="tau2"):
        TimeConstants(1.0, float("nan"))
