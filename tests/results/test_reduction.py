"""Forced-oscillation data reduction (theory.md section 7, verification target
"data reduction" in section 8).

Tolerance reasoning: the synthetic signals are trigonometric polynomials (up to
the 3rd harmonic) sampled uniformly over whole periods, and the periodic
trapezoid rule (mean over samples without the duplicate endpoint) integrates
their products with sin/cos(omega t) exactly whenever no harmonic aliases
(here m >= 8 samples per cycle, harmonics <= 3).  What remains is round-off,
~1e-15 per operation on O(1)-O(10) values summed over a few hundred samples,
so 1e-10 is a safe but still meaningful bound: a quadrature error of the
ordinary (non-periodic) trapezoid or a half-sample phase slip would be
~1e-3..1e-2.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tunnel.results.reduction import (
    harmonic_components,
    hysteresis_loop,
    oscillation_columns,
    pitch_oscillation_derivatives,
    roll_oscillation_derivatives,
)

TOL = 1e-10


def _time(frequency_hz=0.3, steps_per_cycle=120, cycles=3, endpoint=False, t0=0.0):
    """Uniform samples over whole cycles; optionally with the final endpoint."""
    period = 1.0 / frequency_hz
    dt = period / steps_per_cycle
    n = cycles * steps_per_cycle + (1 if endpoint else 0)
    return t0 + dt * np.arange(n), 2.0 * math.pi * frequency_hz


def _synthetic(t, omega, mean, c_in, c_out, harmonics=(), transient_cycles=1, steps_per_cycle=120, rng=None):
    """mean + c_in sin + c_out cos + sum a_h sin(h w t) + b_h cos(h w t) + transient.

    The transient (a decaying exponential plus noise) is nonzero only on the
    samples of the first ``transient_cycles`` cycles.
    """
    signal = mean + c_in * np.sin(omega * t) + c_out * np.cos(omega * t)
    for h, a_h, b_h in harmonics:
        signal = signal + a_h * np.sin(h * omega * t) + b_h * np.cos(h * omega * t)
    rng = rng or np.random.default_rng(0)
    index = np.arange(t.size)
    in_transient = index < transient_cycles * steps_per_cycle
    transient = 7.0 * np.exp(-index / 15.0) + rng.normal(0.0, 0.5, t.size)
    return signal + np.where(in_transient, transient, 0.0)


@pytest.mark.parametrize("endpoint", [False, True])
@pytest.mark.parametrize("t0", [0.0, 1.0 / 0.3 / 120])
def test_recovers_mean_first_and_higher_harmonics(endpoint, t0):
    t, omega = _time(endpoint=endpoint, t0=t0)
    harmonics = [(2, 0.3, -0.2), (3, -0.15, 0.05)]
    c = _synthetic(t, omega, 0.7, -1.3, 0.45, harmonics)
    h = harmonic_components(t, c, omega, n_discard_cycles=1, n_cycles=3)
    assert abs(h["mean"] - 0.7) < TOL
    assert abs(h["in_phase"] - (-1.3)) < TOL
    assert abs(h["out_of_phase"] - 0.45) < TOL
    assert abs(h["amplitude"] - math.hypot(1.3, 0.45)) < TOL
    expected_share = math.sqrt(0.3**2 + 0.2**2 + 0.15**2 + 0.05**2) / math.hypot(1.3, 0.45)
    assert abs(h["harmonic_share"] - expected_share) < TOL
    assert h["cycle_spread"] < TOL
    assert h["n_cycles_used"] == 2 and h["samples_per_cycle"] == 120
    np.testing.assert_allclose(h["in_phase_per_cycle"], [-1.3, -1.3], atol=TOL)


def test_transient_is_really_discarded():
    """Control: keeping the transient cycle spoils the result, so the test above bites."""
    t, omega = _time()
    c = _synthetic(t, omega, 0.7, -1.3, 0.45)
    h = harmonic_components(t, c, omega, n_discard_cycles=0)
    assert abs(h["mean"] - 0.7) > 1e-3


def test_vectorised_over_cases():
    t, omega = _time(steps_per_cycle=64, cycles=4)
    params = [(0.1, 1.0, -0.5), (-2.0, 0.25, 3.0), (0.0, -4.0, 0.0)]
    c = np.stack(
        [
            _synthetic(
                t,
                omega,
                *p,
                harmonics=[(2, 0.1 * i, 0.2)],
                steps_per_cycle=64,
                transient_cycles=2,
                rng=np.random.default_rng(i),
            )
            for i, p in enumerate(params)
        ]
    )
    h = harmonic_components(t, c, omega, 2)
    assert h["mean"].shape == (3,)
    assert h["in_phase_per_cycle"].shape == (3, 2)
    np.testing.assert_allclose(h["mean"], [p[0] for p in params], atol=TOL)
    np.testing.assert_allclose(h["in_phase"], [p[1] for p in params], atol=TOL)
    np.testing.assert_allclose(h["out_of_phase"], [p[2] for p in params], atol=TOL)
    for i, (_, a, b) in enumerate(params):
        one = harmonic_components(t, c[i], omega, 2)
        assert abs(one["harmonic_share"] - h["harmonic_share"][i]) < TOL
        assert abs(one["harmonic_share"] - math.hypot(0.1 * i, 0.2) / math.hypot(a, b)) < TOL


def test_cycle_spread_measures_unsettled_response():
    """Retained cycles with in-phase parts 1.0 and 1.1: spread = 0.1 / 1.05."""
    t, omega = _time(steps_per_cycle=50, cycles=3)
    cycle = np.arange(t.size) // 50
    amplitude = np.choose(cycle, [5.0, 1.0, 1.1])
    c = amplitude * np.sin(omega * t)
    h = harmonic_components(t, c, omega, 1)
    assert abs(h["in_phase"] - 1.05) < TOL
    assert abs(h["cycle_spread"] - 0.1 / 1.05) < TOL
    # The phase-averaged cycle is a pure sine: no higher harmonics.
    assert h["harmonic_share"] < TOL


def test_standard_error_of_the_cycle_mean():
    """Four retained cycles whose out-of-phase (cos) parts are 1, 2, 4, 5 and in-phase (sin)
    parts 3, 3, 3, 3: the window's C_out is their mean 3 and its standard error is the
    sample standard deviation sqrt(10/3) over sqrt(4); C_in's is zero.  In the roll
    derivative the same error is divided by k phi_A like the derivative itself."""
    t, omega = _time(steps_per_cycle=40, cycles=5)
    cycle = np.arange(t.size) // 40
    out_j = np.choose(np.minimum(cycle, 4), [9.0, 1.0, 2.0, 4.0, 5.0])
    c = 3.0 * np.sin(omega * t) + out_j * np.cos(omega * t)
    h = harmonic_components(t, c, omega, 1)
    assert abs(h["out_of_phase"] - 3.0) < TOL
    assert abs(h["out_of_phase_sem"] - math.sqrt(10.0 / 3.0) / 2.0) < TOL
    assert h["in_phase_sem"] < TOL
    k, amplitude = 0.05, 0.25
    r = roll_oscillation_derivatives(t, {"Cl": c, "Cn": c, "CY": c}, amplitude, omega, k, 1)
    assert abs(r["Clp_plus_Clbetadot_sin_alpha_sem"] - math.sqrt(10.0 / 3.0) / 2.0 / (k * amplitude)) < TOL
    assert r["Clbeta_sin_alpha_minus_k2_Clpdot_sem"] < TOL


def test_single_retained_cycle_has_no_spread():
    t, omega = _time(cycles=2)
    h = harmonic_components(t, np.sin(omega * t), omega, 1)
    assert math.isnan(h["cycle_spread"])
    assert math.isnan(h["in_phase_sem"]) and math.isnan(h["out_of_phase_sem"])
    assert abs(h["in_phase"] - 1.0) < TOL


def test_zero_first_harmonic_ratios():
    t, omega = _time(steps_per_cycle=40)
    constant = harmonic_components(t, np.full(t.size, 2.0), omega, 1)
    assert constant["harmonic_share"] == 0.0 and constant["cycle_spread"] == 0.0
    second_only = harmonic_components(t, np.sin(2 * omega * t), omega, 1)
    assert second_only["amplitude"] < TOL
    # Round-off leaves amplitude ~1e-17, below the 1e-12 * peak floor: counted as zero.
    assert second_only["harmonic_share"] == math.inf


@settings(max_examples=200, deadline=None)
@given(
    c_in=st.floats(-10, 10),
    c_out=st.floats(-10, 10),
    mean=st.floats(-5, 5),
    a2=st.floats(-3, 3),
    phase2=st.floats(0, 2 * math.pi),
    a3=st.floats(-3, 3),
    phase3=st.floats(0, 2 * math.pi),
    quarter=st.integers(2, 40),
    frequency_hz=st.floats(0.05, 20.0),
    cycles=st.integers(2, 5),
    endpoint=st.booleans(),
)
def test_quarter_period_shift_swaps_in_and_out_of_phase(
    c_in, c_out, mean, a2, phase2, a3, phase3, quarter, frequency_hz, cycles, endpoint
):
    """C'(t) = C(t + T/4): sin -> cos and cos -> -sin, so in' = -out and out' = in."""
    m = 4 * quarter
    t, omega = _time(frequency_hz, m, cycles, endpoint)
    period = 2 * math.pi / omega

    def signal(time):
        return (
            mean
            + c_in * np.sin(omega * time)
            + c_out * np.cos(omega * time)
            + a2 * np.sin(2 * omega * time + phase2)
            + a3 * np.sin(3 * omega * time + phase3)
        )

    h = harmonic_components(t, signal(t), omega, 1)
    s = harmonic_components(t, signal(t + period / 4), omega, 1)
    scale = 1.0 + abs(c_in) + abs(c_out) + abs(mean) + abs(a2) + abs(a3)
    assert abs(s["in_phase"] + h["out_of_phase"]) < TOL * scale
    assert abs(s["out_of_phase"] - h["in_phase"]) < TOL * scale
    assert abs(s["mean"] - h["mean"]) < TOL * scale
    assert abs(h["in_phase"] - c_in) < TOL * scale
    assert abs(h["out_of_phase"] - c_out) < TOL * scale
    # The share is invariant under the shift (each harmonic only rotates).
    first = math.hypot(c_in, c_out)
    if first > 0.1:
        expected = math.hypot(a2, a3) / first
        assert abs(h["harmonic_share"] - expected) < TOL * scale / first
        assert abs(s["harmonic_share"] - expected) < TOL * scale / first


@pytest.mark.parametrize(
    ("make", "match"),
    [
        # 2.5 cycles: not whole cycles with or without an endpoint.
        (lambda: (np.arange(300) * (1 / 0.3 / 120), 2 * math.pi * 0.3, 1, None), "whole cycles"),
        # Period of 120.5 steps.
        (lambda: (np.arange(361) * (1 / 0.3 / 120.5), 2 * math.pi * 0.3, 1, None), "whole number"),
        # Discarding every cycle.
        (lambda: (np.arange(360) * (1 / 0.3 / 120), 2 * math.pi * 0.3, 3, None), "no whole cycle"),
        # Stated cycle count disagrees with the samples.
        (lambda: (np.arange(360) * (1 / 0.3 / 120), 2 * math.pi * 0.3, 1, 4), "n_cycles"),
        # Negative discard.
        (lambda: (np.arange(360) * (1 / 0.3 / 120), 2 * math.pi * 0.3, -1, None), "n_discard"),
        # Fractional discard.
        (lambda: (np.arange(360) * (1 / 0.3 / 120), 2 * math.pi * 0.3, 0.5, None), "n_discard"),
        # Bad omega.
        (lambda: (np.arange(360) * (1 / 0.3 / 120), 0.0, 1, None), "omega"),
    ],
)
def test_wrong_windows_raise(make, match):
    t, omega, n_discard, n_cycles = make()
    with pytest.raises(ValueError, match=match):
        harmonic_components(t, np.sin(omega * t), omega, n_discard, n_cycles)


def test_non_uniform_or_mismatched_time_raises():
    t, omega = _time()
    jittered = t.copy()
    jittered[10] += 1e-3
    with pytest.raises(ValueError, match="uniformly"):
        harmonic_components(jittered, np.sin(omega * t), omega, 1)
    with pytest.raises(ValueError, match="last axis"):
        harmonic_components(t, np.zeros(t.size + 1), omega, 1)


@pytest.mark.parametrize("endpoint", [False, True])
@pytest.mark.parametrize("pass_omega", [False, True])
def test_loop_area_is_pi_amplitude_out_of_phase(endpoint, pass_omega):
    """oint C dx = pi A C_out for C = c0 + a sin + b cos (+ harmonics, orthogonal to cos)."""
    t, omega = _time(steps_per_cycle=72, cycles=3, endpoint=endpoint)
    amplitude, offset = 15.0, 10.0
    x = offset + amplitude * np.sin(omega * t)
    c = _synthetic(t, omega, 0.2, 0.03, -0.012, harmonics=[(2, 0.01, 0.004), (3, 0.0, 0.002)], steps_per_cycle=72)
    loop = hysteresis_loop(t, x, c, 1, omega if pass_omega else None)
    assert abs(loop["area"] - math.pi * amplitude * (-0.012)) < TOL
    np.testing.assert_allclose(loop["area_per_cycle"], math.pi * amplitude * (-0.012), atol=TOL)
    assert loop["displacement"].shape == (2 * 72 + 1,)
    # The loop closes: periodic response, last point equals the first.
    assert abs(loop["displacement"][-1] - loop["displacement"][0]) < TOL
    assert abs(loop["signal"][-1] - loop["signal"][0]) < TOL
    # Same sign and O(1/m^2)-close to the polygon area oint y dx (clockwise positive).
    xs, ys = loop["displacement"], loop["signal"]
    polygon = np.sum(np.diff(xs) * 0.5 * (ys[1:] + ys[:-1])) / 2
    assert polygon < 0
    assert abs(polygon / loop["area"] - 1.0) < (2 * math.pi / 72) ** 2


def test_loop_vectorised_and_consistent_with_out_of_phase():
    t, omega = _time(steps_per_cycle=48, cycles=4)
    amplitude = math.radians(15.0)
    x = amplitude * np.sin(omega * t)
    outs = np.array([-0.4, 0.0, 0.25])
    c = np.stack([_synthetic(t, omega, 0.1, 0.5, b, harmonics=[(2, 0.2, 0.1)], steps_per_cycle=48) for b in outs])
    loop = hysteresis_loop(t, x, c, 1, omega)
    h = harmonic_components(t, c, omega, 1)
    np.testing.assert_allclose(loop["area"], math.pi * amplitude * h["out_of_phase"], atol=TOL)
    assert loop["signal"].shape == (3, 3 * 48 + 1)
    assert loop["displacement"].shape == (3, 3 * 48 + 1)


def test_roll_derivative_formulas():
    """Cl = Cl0 + phi_A (X sin + k Y cos): Clp + Clbetadot sin(a) = Y, Clbeta sin(a) - k^2 Clpdot = X."""
    t, omega = _time()
    amplitude = np.array([math.radians(15.0), math.radians(5.0)])
    k = np.array([0.04, 0.12])
    targets = {"Cl": (-0.47, -0.05, 0.01), "Cn": (0.02, 0.06, -0.003), "CY": (0.3, -0.1, 0.0)}
    coefficients = {}
    for name, (y, x, mean) in targets.items():
        coefficients[name] = np.stack(
            [
                _synthetic(t, omega, mean, a * x, a * kk * y, harmonics=[(2, 0.02, 0.01)], rng=np.random.default_rng(j))
                for j, (a, kk) in enumerate(zip(amplitude, k))
            ]
        )
    r = roll_oscillation_derivatives(t, coefficients, amplitude, omega, k, 1)
    np.testing.assert_allclose(r["Clp_plus_Clbetadot_sin_alpha"], -0.47, atol=TOL)
    np.testing.assert_allclose(r["Clbeta_sin_alpha_minus_k2_Clpdot"], -0.05, atol=TOL)
    np.testing.assert_allclose(r["Cnp_plus_Cnbetadot_sin_alpha"], 0.02, atol=TOL)
    np.testing.assert_allclose(r["Cnbeta_sin_alpha_minus_k2_Cnpdot"], 0.06, atol=TOL)
    np.testing.assert_allclose(r["CYp_plus_CYbetadot_sin_alpha"], 0.3, atol=TOL)
    np.testing.assert_allclose(r["CYbeta_sin_alpha_minus_k2_CYpdot"], -0.1, atol=TOL)
    np.testing.assert_allclose(r["Cl_mean"], 0.01, atol=TOL)
    np.testing.assert_allclose(r["Cn_mean"], -0.003, atol=TOL)
    np.testing.assert_allclose(r["CY_mean"], 0.0, atol=TOL)
    # harmonic_share and cycle_spread are those of Cl, the rig's primary moment.
    h = harmonic_components(t, coefficients["Cl"], omega, 1)
    np.testing.assert_allclose(r["harmonic_share"], h["harmonic_share"], atol=TOL)
    np.testing.assert_allclose(r["cycle_spread"], h["cycle_spread"], atol=TOL)
    assert set(r) == {
        "Clp_plus_Clbetadot_sin_alpha",
        "Clbeta_sin_alpha_minus_k2_Clpdot",
        "Cnp_plus_Cnbetadot_sin_alpha",
        "Cnbeta_sin_alpha_minus_k2_Cnpdot",
        "CYp_plus_CYbetadot_sin_alpha",
        "CYbeta_sin_alpha_minus_k2_CYpdot",
        "Cl_mean",
        "Cn_mean",
        "CY_mean",
        "harmonic_share",
        "cycle_spread",
        "Clp_plus_Clbetadot_sin_alpha_sem",
        "Clbeta_sin_alpha_minus_k2_Clpdot_sem",
    }
    assert set(r) == set(oscillation_columns("roll-osc")[5:])


def test_derivative_scaling_with_k_and_amplitude():
    """Same signal: doubling k halves the out-of-phase derivative; doubling phi_A halves both."""
    t, omega = _time(steps_per_cycle=60)
    cl = _synthetic(t, omega, 0.0, 0.02, -0.03, steps_per_cycle=60)
    coefficients = {"Cl": cl, "Cn": cl, "CY": cl}
    base = roll_oscillation_derivatives(t, coefficients, 0.2, omega, 0.05, 1)
    k2 = roll_oscillation_derivatives(t, coefficients, 0.2, omega, 0.10, 1)
    a2 = roll_oscillation_derivatives(t, coefficients, 0.4, omega, 0.05, 1)
    assert abs(base["Clp_plus_Clbetadot_sin_alpha"] - (-0.03 / (0.05 * 0.2))) < TOL
    assert abs(base["Clbeta_sin_alpha_minus_k2_Clpdot"] - 0.02 / 0.2) < TOL
    assert abs(2 * k2["Clp_plus_Clbetadot_sin_alpha"] - base["Clp_plus_Clbetadot_sin_alpha"]) < TOL
    assert abs(k2["Clbeta_sin_alpha_minus_k2_Clpdot"] - base["Clbeta_sin_alpha_minus_k2_Clpdot"]) < TOL
    for key in ("Clp_plus_Clbetadot_sin_alpha", "Clbeta_sin_alpha_minus_k2_Clpdot"):
        assert abs(2 * a2[key] - base[key]) < TOL


def test_pitch_derivative_formulas():
    t, omega = _time(frequency_hz=2.0, steps_per_cycle=96, cycles=4, endpoint=True)
    theta_a, k = math.radians(2.0), 0.08
    cm_q, cm_alpha, cl_q, cl_alpha = -12.0, -0.9, 6.0, 4.4
    cm = _synthetic(
        t,
        omega,
        0.03,
        theta_a * cm_alpha,
        theta_a * k * cm_q,
        harmonics=[(2, 0.004, 0.0)],
        transient_cycles=2,
        steps_per_cycle=96,
    )
    cl = _synthetic(
        t,
        omega,
        0.5,
        theta_a * cl_alpha,
        theta_a * k * cl_q,
        harmonics=[(3, 0.0, 0.05)],
        transient_cycles=2,
        steps_per_cycle=96,
    )
    r = pitch_oscillation_derivatives(t, {"Cm": cm, "CL": cl, "CD": cl}, theta_a, omega, k, 2)
    assert abs(r["Cmq_plus_Cmalphadot"] - cm_q) < TOL
    assert abs(r["Cmalpha_minus_k2_Cmqdot"] - cm_alpha) < TOL
    assert abs(r["CLq_plus_CLalphadot"] - cl_q) < TOL
    assert abs(r["CLalpha_minus_k2_CLqdot"] - cl_alpha) < TOL
    assert abs(r["Cm_mean"] - 0.03) < TOL and abs(r["CL_mean"] - 0.5) < TOL
    amplitude_cm = theta_a * math.hypot(cm_alpha, k * cm_q)
    assert abs(r["harmonic_share"] - 0.004 / amplitude_cm) < TOL
    assert r["cycle_spread"] < TOL
    # Every cycle the same: the standard errors are round-off.
    assert abs(r["Cmq_plus_Cmalphadot_sem"]) < TOL and abs(r["Cmalpha_minus_k2_Cmqdot_sem"]) < TOL
    assert set(r) == {
        "Cmq_plus_Cmalphadot",
        "Cmalpha_minus_k2_Cmqdot",
        "CLq_plus_CLalphadot",
        "CLalpha_minus_k2_CLqdot",
        "CL_mean",
        "Cm_mean",
        "harmonic_share",
        "cycle_spread",
        "Cmq_plus_Cmalphadot_sem",
        "Cmalpha_minus_k2_Cmqdot_sem",
    }


def test_derivatives_reject_bad_inputs():
    t, omega = _time()
    c = {"Cm": np.sin(omega * t), "CL": np.sin(omega * t)}
    with pytest.raises(ValueError, match="reduced_frequency"):
        pitch_oscillation_derivatives(t, c, 0.1, omega, 0.0, 1)
    with pytest.raises(ValueError, match="amplitude_rad"):
        pitch_oscillation_derivatives(t, c, -0.1, omega, 0.1, 1)
    with pytest.raises(ValueError, match="Cl"):
        roll_oscillation_derivatives(t, c, 0.1, omega, 0.1, 1)


def test_reduction_imports_numpy_only():
    code = (
        "import sys, tunnel.results.reduction; "
        "bad = [m for m in ('h5py', 'matplotlib', 'pandas', 'scipy', 'typer', 'rich') "
        "if m in sys.modules]; print(bad)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
