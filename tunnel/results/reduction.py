"""Data reduction of forced-oscillation time histories (theory.md section 7).

The displacement is ``A sin(omega t)`` (``tunnel.conventions``): "in-phase" is
the ``sin(omega t)`` part of a coefficient, "out-of-phase" its
``cos(omega t)`` part, both referred to the absolute time ``t`` the rig
recorded.  For a coefficient ``C(t)`` sampled uniformly over whole cycles,
after the first ``n_discard`` (transient) cycles are dropped::

    C_mean = (1 / (n T)) integral C dt
    C_in   = (2 / (n T)) integral C sin(omega t) dt
    C_out  = (2 / (n T)) integral C cos(omega t) dt

The integrals use the periodic trapezoid rule, i.e. the plain mean over the
samples of the retained whole cycles with the duplicate endpoint excluded.  On
``m`` uniform samples per period this rule is exact for every trigonometric
polynomial whose products with ``sin``/``cos(omega t)`` do not alias, i.e.
harmonics below ``m - 1``; only round-off remains.

Derived quantities (all dimensionless):

harmonic share
    The higher harmonics' share of the *phase-averaged* retained cycle
    (sample-wise mean over the retained cycles at equal phase):
    ``RMS(residual) / RMS(first harmonic)``, where the residual is that cycle
    minus its mean and first harmonic, and ``RMS(first harmonic) =
    sqrt(C_in**2 + C_out**2) / sqrt(2)``.  For ``C = sum_h a_h sin(h omega t
    + phi_h)`` it equals ``sqrt(sum_{h >= 2} a_h**2) / a_1`` (the total
    harmonic distortion).  Phase averaging removes cycle-to-cycle variation,
    which `cycle spread` measures instead.
cycle spread
    ``max_{j, k} |Z_j - Z_k| / |Z|``, with ``Z_j = C_in,j + i C_out,j`` the
    first harmonic of retained cycle ``j`` alone (same quadrature over that
    cycle) and ``Z`` that of the whole retained window: the largest
    difference between two retained cycles' first harmonics, relative to the
    first-harmonic amplitude.  Zero for a settled (periodic) response; NaN
    when only one cycle is retained (no second cycle to compare with).
standard error
    ``std_j(C_in,j) / sqrt(n)`` (and the same of ``C_out,j``): the sample
    standard deviation (``ddof = 1``) of the ``n`` retained cycles' own
    first-harmonic parts over the square root of their number, i.e. the
    standard error of the window's ``C_in`` and ``C_out``, which are the means
    of the per-cycle values.  It treats the cycles as independent samples, so
    it is a lower bound where successive cycles are correlated (a response
    that wanders slowly).  Zero to round-off for a periodic response; NaN
    when only one cycle is retained.

When the first-harmonic amplitude is zero to round-off (at most 1e-12 of the
largest ``|C|`` in the retained window) both ratios are 0 if their numerator is
zero to the same level too, and ``inf`` otherwise.

No I/O, no printing; only numpy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "harmonic_components",
    "roll_oscillation_derivatives",
    "pitch_oscillation_derivatives",
    "hysteresis_loop",
]

#: Relative tolerance on uniform spacing and on "period = whole number of steps".
_SPACING_RTOL = 1e-6

#: Amplitudes below this fraction of the signal's peak |C| are round-off, i.e. zero.
_ZERO_RTOL = 1e-12


@dataclass(frozen=True, slots=True)
class _Window:
    """Sample layout of a record: retained samples ``start:stop``, whole cycles."""

    start: int
    stop: int
    samples_per_cycle: int
    n_cycles_total: int
    n_cycles_used: int
    endpoint: bool


def _window(t: np.ndarray, omega: float, n_discard_cycles: int, n_cycles: int | None) -> _Window:
    """Locate the retained whole cycles of a uniformly sampled record.

    Cycles are counted from ``t[0]``: cycle ``j`` holds samples
    ``j m .. (j + 1) m - 1`` where ``m = T / dt``.  The record may end with the
    endpoint of its last cycle (``n_cycles m + 1`` samples; the duplicate is
    ignored) or without it (``n_cycles m`` samples).
    """
    t = np.asarray(t, dtype=float)
    if t.ndim != 1:
        raise ValueError(f"t must be 1-D (n_t,), got shape {t.shape}")
    if not (np.isfinite(omega) and omega > 0.0):
        raise ValueError(f"omega must be a finite positive angular frequency, got {omega!r}")
    if int(n_discard_cycles) != n_discard_cycles or n_discard_cycles < 0:
        raise ValueError(f"n_discard_cycles must be a non-negative integer, got {n_discard_cycles!r}")
    n_discard_cycles = int(n_discard_cycles)
    n_t = t.size
    if n_t < 3:
        raise ValueError(f"need at least 3 samples, got {n_t}")
    dt = (t[-1] - t[0]) / (n_t - 1)
    steps = np.diff(t)
    if not dt > 0.0 or np.max(np.abs(steps - dt)) > _SPACING_RTOL * dt:
        raise ValueError(
            f"t must be uniformly spaced and increasing (steps range {steps.min():.6g}..{steps.max():.6g} s)"
        )
    period = 2.0 * math.pi / omega
    ratio = period / dt
    m = int(round(ratio))
    if m < 3 or abs(ratio - m) > _SPACING_RTOL * ratio:
        raise ValueError(
            f"the period 2 pi / omega = {period:.9g} s is not a whole number "
            f"(>= 3) of time steps dt = {dt:.9g} s (ratio {ratio:.9g})"
        )
    if n_t % m == 0:
        total, endpoint = n_t // m, False
    elif (n_t - 1) % m == 0:
        total, endpoint = (n_t - 1) // m, True
    else:
        raise ValueError(
            f"t does not cover whole cycles: {n_t} samples at {m} samples per "
            f"cycle ({n_t / m:.4g} cycles), with or without the final endpoint"
        )
    if n_cycles is not None:
        if int(n_cycles) != n_cycles or n_cycles != total:
            raise ValueError(f"n_cycles = {n_cycles!r} but t covers {total} whole cycles of {m} samples")
    if n_discard_cycles >= total:
        raise ValueError(f"discarding {n_discard_cycles} of {total} cycles leaves no whole cycle to reduce")
    return _Window(
        start=n_discard_cycles * m,
        stop=total * m,
        samples_per_cycle=m,
        n_cycles_total=total,
        n_cycles_used=total - n_discard_cycles,
        endpoint=endpoint,
    )


def _ratio(numerator: np.ndarray, denominator: np.ndarray, floor: np.ndarray) -> np.ndarray:
    """numerator / denominator; values <= floor count as zero: 0/0 = 0, x/0 = inf."""
    numerator = np.asarray(numerator, dtype=float)
    denominator = np.asarray(denominator, dtype=float)
    zero_den, zero_num = denominator <= floor, numerator <= floor
    with np.errstate(divide="ignore", invalid="ignore"):
        out = numerator / denominator
    return np.where(zero_den, np.where(zero_num, 0.0, np.inf), out)[()]


def harmonic_components(
    t: np.ndarray, signal: np.ndarray, omega: float, n_discard_cycles: int, n_cycles: int | None = None
) -> dict:
    """Mean, first harmonic, higher-harmonic share and cycle spread of a signal.

    Parameters
    ----------
    t : array_like, shape (n_t,)
        Sample times [s], uniformly spaced, covering whole cycles of period
        ``2 pi / omega`` counted from ``t[0]``, with or without the endpoint of
        the last cycle.  The phase reference is the absolute time: the
        displacement is ``A sin(omega t)``.
    signal : array_like, shape (..., n_t)
        The sampled coefficient (or any signal), time on the last axis, e.g.
        ``(n_cases, n_t)``.
    omega : float
        Angular frequency of the displacement [rad/s].
    n_discard_cycles : int
        Leading (transient) cycles to drop; at least one cycle must remain.
    n_cycles : int, optional
        Total cycles ``t`` covers; checked against the samples if given,
        inferred otherwise.

    Returns
    -------
    dict
        ``mean``, ``in_phase``, ``out_of_phase`` : ndarray, shape (...)
            Window mean, ``sin(omega t)`` and ``cos(omega t)`` parts [signal
            units].
        ``amplitude`` : ndarray, shape (...)
            First-harmonic amplitude ``sqrt(in**2 + out**2)`` [signal units].
        ``phase`` : ndarray, shape (...)
            ``atan2(out, in)`` [rad]: lead of the signal's first harmonic over
            the displacement.
        ``harmonic_share``, ``cycle_spread`` : ndarray, shape (...)
            Dimensionless; defined in the module docstring.
        ``in_phase_sem``, ``out_of_phase_sem`` : ndarray, shape (...)
            Standard errors of ``in_phase`` and ``out_of_phase`` over the
            retained cycles [signal units] (module docstring).
        ``mean_per_cycle``, ``in_phase_per_cycle``, ``out_of_phase_per_cycle``
            : ndarray, shape (..., n_cycles_used)
            The same quadrature over each retained cycle alone.
        ``samples_per_cycle``, ``n_cycles_used``, ``n_cycles_total`` : int
        ``start``, ``stop`` : int
            The retained samples are ``signal[..., start:stop]``.

    Raises
    ------
    ValueError
        If ``t`` is not uniform, the period is not a whole number of steps,
        the record is not whole cycles, or no whole cycle is retained.
    """
    t = np.asarray(t, dtype=float)
    signal = np.asarray(signal, dtype=float)
    if signal.shape[-1:] != t.shape:
        raise ValueError(f"signal's last axis must match t: signal {signal.shape}, t {t.shape}")
    w = _window(t, omega, n_discard_cycles, n_cycles)
    m, n = w.samples_per_cycle, w.n_cycles_used
    tw = t[w.start : w.stop].reshape(n, m)
    cw = signal[..., w.start : w.stop].reshape(*signal.shape[:-1], n, m)
    sin_wt, cos_wt = np.sin(omega * tw), np.cos(omega * tw)

    mean_j = cw.mean(axis=-1)
    in_j = 2.0 * (cw * sin_wt).mean(axis=-1)
    out_j = 2.0 * (cw * cos_wt).mean(axis=-1)
    mean, c_in, c_out = mean_j.mean(axis=-1), in_j.mean(axis=-1), out_j.mean(axis=-1)
    amplitude = np.hypot(c_in, c_out)

    # Higher harmonics of the phase-averaged cycle (cycle-to-cycle variation excluded).
    cycle = cw.mean(axis=-2)
    residual = cycle - mean[..., None] - c_in[..., None] * sin_wt.mean(axis=0) - c_out[..., None] * cos_wt.mean(axis=0)
    rms_residual = np.sqrt(np.mean(residual**2, axis=-1))
    # Round-off floor: a first harmonic below it is "zero" (module docstring).
    floor = _ZERO_RTOL * np.max(np.abs(cw), axis=(-2, -1))
    harmonic_share = _ratio(rms_residual, amplitude / math.sqrt(2.0), floor)

    if n > 1:
        z = in_j + 1j * out_j
        spread = np.abs(z[..., :, None] - z[..., None, :]).max(axis=(-2, -1))
        cycle_spread = _ratio(spread, amplitude, floor)
        in_sem = in_j.std(axis=-1, ddof=1) / math.sqrt(n)
        out_sem = out_j.std(axis=-1, ddof=1) / math.sqrt(n)
    else:
        cycle_spread = np.full(np.shape(amplitude), np.nan)[()]
        in_sem = out_sem = cycle_spread

    return {
        "mean": mean,
        "in_phase": c_in,
        "out_of_phase": c_out,
        "amplitude": amplitude,
        "phase": np.arctan2(c_out, c_in),
        "harmonic_share": harmonic_share,
        "cycle_spread": cycle_spread,
        "in_phase_sem": in_sem,
        "out_of_phase_sem": out_sem,
        "mean_per_cycle": mean_j,
        "in_phase_per_cycle": in_j,
        "out_of_phase_per_cycle": out_j,
        "samples_per_cycle": m,
        "n_cycles_used": n,
        "n_cycles_total": w.n_cycles_total,
        "start": w.start,
        "stop": w.stop,
    }


def _check_positive(name: str, value) -> np.ndarray:
    value = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(value) & (value > 0.0)):
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return value


def _oscillation_derivatives(
    t, coefficients, amplitude_rad, omega, reduced_frequency, n_discard, names, primary
) -> dict:
    amplitude_rad = _check_positive("amplitude_rad", amplitude_rad)
    k = _check_positive("reduced_frequency", reduced_frequency)
    missing = [c for c in names if c not in coefficients]
    if missing:
        raise ValueError(f"coefficients lacks {', '.join(missing)}")
    out = {}
    for coefficient, (out_name, in_name) in names.items():
        h = harmonic_components(t, coefficients[coefficient], omega, n_discard)
        # theory.md section 7: C_out / (k A) and C_in / A, A in radians.
        out[out_name] = h["out_of_phase"] / (k * amplitude_rad)
        out[in_name] = h["in_phase"] / amplitude_rad
        out[f"{coefficient}_mean"] = h["mean"]
        if coefficient == primary:
            out["harmonic_share"] = h["harmonic_share"]
            out["cycle_spread"] = h["cycle_spread"]
            sem = {
                f"{out_name}_sem": h["out_of_phase_sem"] / (k * amplitude_rad),
                f"{in_name}_sem": h["in_phase_sem"] / amplitude_rad,
            }
    out.update(sem)
    return out


_ROLL_NAMES = {
    "Cl": ("Clp_plus_Clbetadot_sin_alpha", "Clbeta_sin_alpha_minus_k2_Clpdot"),
    "Cn": ("Cnp_plus_Cnbetadot_sin_alpha", "Cnbeta_sin_alpha_minus_k2_Cnpdot"),
    "CY": ("CYp_plus_CYbetadot_sin_alpha", "CYbeta_sin_alpha_minus_k2_CYpdot"),
}

_PITCH_NAMES = {
    "Cm": ("Cmq_plus_Cmalphadot", "Cmalpha_minus_k2_Cmqdot"),
    "CL": ("CLq_plus_CLalphadot", "CLalpha_minus_k2_CLqdot"),
}


def oscillation_columns(kind: str) -> list[str]:
    """The `/reduction` columns of an oscillation run of ``kind`` ("roll-osc" or "pitch-osc"),
    as `tunnel.rigs.runs.run_oscillation` writes them (docs/formats.md)."""
    names, primary = {"roll-osc": (_ROLL_NAMES, "Cl"), "pitch-osc": (_PITCH_NAMES, "Cm")}[kind]
    out = ["alpha_deg", "reduced_frequency", "amplitude_deg", "frequency_hz", "velocity"]
    for coefficient, pair in names.items():
        out += [*pair, f"{coefficient}_mean"]
    return out + ["harmonic_share", "cycle_spread"] + [f"{name}_sem" for name in names[primary]]


def roll_oscillation_derivatives(
    t: np.ndarray,
    coefficients: dict[str, np.ndarray],
    amplitude_rad: float,
    omega: float,
    reduced_frequency: float,
    n_discard: int,
) -> dict:
    """Combined roll derivatives from a forced roll oscillation (theory.md section 7).

    The rig rolls about the body x axis, ``phi(t) = phi_A sin(omega t)``, with
    the sting at mean pitch alpha0; rolling about the inclined axis makes
    ``beta ~ phi sin(alpha0)``, hence the combinations below.

    Parameters
    ----------
    t : array_like, shape (n_t,)
        Sample times [s]; whole cycles (see `harmonic_components`).
    coefficients : dict
        ``Cl``, ``Cn``, ``CY`` : array_like, shape (..., n_t); body axes,
        about the moment reference point (Cl > 0 right wing down).
    amplitude_rad : float or array_like, shape (...)
        Roll amplitude phi_A [rad], > 0.
    omega : float
        Angular frequency [rad/s].
    reduced_frequency : float or array_like, shape (...)
        ``k = omega b / 2V`` [1], > 0.
    n_discard : int
        Leading cycles dropped as transient.

    Returns
    -------
    dict of ndarray, shape (...)
        The docs/formats.md ``/reduction`` columns for roll-osc [1/rad for the
        derivatives, 1 otherwise]:
        ``Clp_plus_Clbetadot_sin_alpha = Cl_out / (k phi_A)``,
        ``Clbeta_sin_alpha_minus_k2_Clpdot = Cl_in / phi_A``, likewise
        ``Cnp_plus_...``, ``Cnbeta_...``, ``CYp_plus_...``, ``CYbeta_...``;
        ``Cl_mean``, ``Cn_mean``, ``CY_mean``; ``harmonic_share`` and
        ``cycle_spread`` of Cl; the standard errors of Cl's two derivatives over
        the retained cycles, ``Clp_plus_Clbetadot_sin_alpha_sem`` and
        ``Clbeta_sin_alpha_minus_k2_Clpdot_sem`` (module docstring).  A damped
        roll gives ``Clp_plus_Clbetadot_sin_alpha < 0``.
    """
    return _oscillation_derivatives(
        t, coefficients, amplitude_rad, omega, reduced_frequency, n_discard, _ROLL_NAMES, "Cl"
    )


def pitch_oscillation_derivatives(
    t: np.ndarray,
    coefficients: dict[str, np.ndarray],
    amplitude_rad: float,
    omega: float,
    reduced_frequency: float,
    n_discard: int,
) -> dict:
    """Combined pitch derivatives from a forced pitch oscillation (theory.md section 7).

    ``theta(t) = alpha0 + theta_A sin(omega t)`` about the moment center.

    Parameters
    ----------
    t : array_like, shape (n_t,)
        Sample times [s]; whole cycles (see `harmonic_components`).
    coefficients : dict
        ``Cm`` (body axes, nose up > 0) and ``CL`` (wind axes) : array_like,
        shape (..., n_t).
    amplitude_rad : float or array_like, shape (...)
        Pitch amplitude theta_A [rad], > 0.
    omega : float
        Angular frequency [rad/s].
    reduced_frequency : float or array_like, shape (...)
        ``k = omega c_ref / 2V`` [1], > 0.
    n_discard : int
        Leading cycles dropped as transient.

    Returns
    -------
    dict of ndarray, shape (...)
        The docs/formats.md ``/reduction`` columns for pitch-osc [1/rad for the
        derivatives, 1 otherwise]:
        ``Cmq_plus_Cmalphadot = Cm_out / (k theta_A)``,
        ``Cmalpha_minus_k2_Cmqdot = Cm_in / theta_A``,
        ``CLq_plus_CLalphadot = CL_out / (k theta_A)``,
        ``CLalpha_minus_k2_CLqdot = CL_in / theta_A``, ``CL_mean``,
        ``Cm_mean``; ``harmonic_share`` and ``cycle_spread`` of Cm; the standard
        errors ``Cmq_plus_Cmalphadot_sem`` and ``Cmalpha_minus_k2_Cmqdot_sem``.
    """
    return _oscillation_derivatives(
        t, coefficients, amplitude_rad, omega, reduced_frequency, n_discard, _PITCH_NAMES, "Cm"
    )


def _infer_omega(t: np.ndarray, displacement: np.ndarray) -> float:
    """Angular frequency of a sinusoidal displacement covering whole cycles.

    Tries both sample layouts (with and without the endpoint of the last
    cycle) and takes the one whose spectrum is most concentrated in one bin.
    """
    x = displacement.reshape(-1, displacement.shape[-1])[0]
    dt = (t[-1] - t[0]) / (t.size - 1)
    best = None
    for n_used in (t.size, t.size - 1):
        spectrum = np.abs(np.fft.rfft(x[:n_used] - x[:n_used].mean())) ** 2
        spectrum[0] = 0.0
        j = int(np.argmax(spectrum))
        total = spectrum.sum()
        if j == 0 or total == 0.0:
            continue
        leakage = 1.0 - spectrum[j] / total
        if best is None or leakage < best[0]:
            best = (leakage, 2.0 * math.pi * j / (n_used * dt))
    if best is None or best[0] > 1e-6:
        raise ValueError("cannot infer omega: the displacement is not a sinusoid over whole cycles; pass omega")
    return best[1]


def hysteresis_loop(
    t: np.ndarray, displacement: np.ndarray, signal: np.ndarray, n_discard: int, omega: float | None = None
) -> dict:
    """The retained cycles' loop ``signal`` versus ``displacement`` and its area.

    Parameters
    ----------
    t : array_like, shape (n_t,)
        Sample times [s]; whole cycles (see `harmonic_components`).
    displacement : array_like, shape (n_t,) or (..., n_t)
        The prescribed motion ``x0 + A sin(omega t)`` (any units, e.g. deg).
    signal : array_like, shape (..., n_t)
        The response, e.g. Cl [1]; broadcast against ``displacement``.
    n_discard : int
        Leading cycles dropped as transient.
    omega : float, optional
        Angular frequency [rad/s]; inferred from the displacement's spectrum
        if omitted.

    Returns
    -------
    dict
        ``displacement``, ``signal`` : ndarray, shape (..., n_used m + 1)
            The retained samples in time order, closed by one more sample:
            the next recorded one (the start of the following cycle or the
            endpoint) if present, else the first retained sample again.
        ``area`` : ndarray, shape (...)
            Enclosed signed area per cycle, ``(1 / n_used) oint signal
            d(displacement)`` [displacement x signal units], positive for a
            clockwise loop in the (displacement, signal) plane, i.e. when
            the signal leads the displacement.  For a pure first harmonic it
            equals ``pi A C_out``.  ``d(displacement)/dt`` is taken
            spectrally over the retained window, so the value is exact (to
            round-off) for trigonometric polynomials, unlike a polygon area.
        ``area_per_cycle`` : ndarray, shape (..., n_used)
        ``samples_per_cycle``, ``n_cycles_used`` : int

    Notes
    -----
    ``oint C dx`` is the work per cycle the air does on the specimen, in
    coefficient form: negative for a damped motion (e.g. Clp < 0).
    """
    t = np.asarray(t, dtype=float)
    displacement = np.asarray(displacement, dtype=float)
    signal = np.asarray(signal, dtype=float)
    displacement, signal = np.broadcast_arrays(displacement, signal)
    if signal.shape[-1:] != t.shape:
        raise ValueError(f"last axes must match t: signal {signal.shape}, t {t.shape}")
    if omega is None:
        omega = _infer_omega(t, displacement)
    w = _window(t, omega, n_discard, None)
    m, n = w.samples_per_cycle, w.n_cycles_used
    x = displacement[..., w.start : w.stop]
    c = signal[..., w.start : w.stop]

    # Spectral time derivative of the periodic displacement over the window.
    n_w = n * m
    dt = (t[-1] - t[0]) / (t.size - 1)
    frequency = np.fft.rfftfreq(n_w, d=dt)
    factor = 2j * math.pi * frequency
    if n_w % 2 == 0:
        factor[-1] = 0.0
    x_dot = np.fft.irfft(np.fft.rfft(x, axis=-1) * factor, n=n_w, axis=-1)
    work = (c * x_dot).reshape(*c.shape[:-1], n, m)
    area_per_cycle = work.sum(axis=-1) * dt

    if w.stop < t.size:
        close_x, close_c = displacement[..., w.stop], signal[..., w.stop]
    else:
        close_x, close_c = x[..., 0], c[..., 0]
    return {
        "displacement": np.concatenate([x, close_x[..., None]], axis=-1),
        "signal": np.concatenate([c, close_c[..., None]], axis=-1),
        "area": area_per_cycle.mean(axis=-1),
        "area_per_cycle": area_per_cycle,
        "samples_per_cycle": m,
        "n_cycles_used": n,
    }
