"""Small synthetic `RunRecord`s of every rig kind, for tests that need a run.

The numbers are made up but consistent: the `/reduction` of the oscillation
runs is computed from their time histories by `tunnel.results.reduction`, and every
run carries the truth it was built from (module functions below), so tests
can check figures and comparisons against known values.  Runs are tiny (a
few panels, 16 samples per cycle) to keep tests fast; every factory takes
keyword overrides.
"""

from __future__ import annotations

import math

import numpy as np

from tunnel.results.records import CaseRecord, RunRecord
from tunnel.results.reduction import pitch_oscillation_derivatives, roll_oscillation_derivatives

SPECIMEN_SOURCE = """name = "Synthetic wing"
units = "ft-slug-s"
[reference]
area = 20.0
span = 10.0
chord = 2.0
moment_center = [0.0, 0.0, 0.0]
"""

SPAN = 10.0
C_REF = 2.0
STALL_UP_DEG = 16.0  # up sweep stalls above this angle
REATTACH_DOWN_DEG = 12.0  # down sweep reattaches at and below this angle


def panel_geometry(
    n_wing: int = 8,
    n_tail: int = 4,
    span: float = SPAN,
    chord: float = C_REF,
    tail_span: float = 4.0,
    tail_chord: float = 1.0,
) -> dict:
    """A mirrored wing (surface 0, "wing") and a mirrored tail (surface 1, "htail").

    Equal panels, left tip -> right tip; ``span_station`` is the mid-span y.
    """

    def stations(n, b):
        edges = np.linspace(-b / 2, b / 2, n + 1)
        return 0.5 * (edges[:-1] + edges[1:])

    return {
        "span_station": np.concatenate([stations(n_wing, span), stations(n_tail, tail_span)]),
        "surface": np.concatenate([np.zeros(n_wing, dtype=int), np.ones(n_tail, dtype=int)]),
        "chord": np.concatenate([np.full(n_wing, chord), np.full(n_tail, tail_chord)]),
        "surface_names": np.array(["wing", "htail"]),
    }


def _case(attrs, t, state, coefficients, panels, controls=None) -> CaseRecord:
    n_t = np.size(t)
    return CaseRecord(
        attrs={"beta_deg": 0.0, "converged": True, "max_residual": 1e-10, "iterations_max": 5, **attrs},
        time=np.asarray(t, dtype=float),
        state=state,
        controls=controls or {},
        coefficients=coefficients,
        solver={"converged": np.ones(n_t, dtype=bool), "residual": np.full(n_t, 1e-10), "iterations": np.full(n_t, 5)},
        panels=panels,
    )


# --------------------------------------------------------------------------- static


def static_lift(alpha_deg, direction: str = "up"):
    """CL of the synthetic hysteresis: attached 0.1 + 0.08 alpha, stalled 1.0 - 0.01 (alpha - 16)."""
    alpha = np.asarray(alpha_deg, dtype=float)
    stalled = static_stalled(alpha, direction)
    return np.where(stalled, 1.0 - 0.01 * (alpha - STALL_UP_DEG), 0.1 + 0.08 * alpha)


def static_stalled(alpha_deg, direction: str = "up"):
    """Whether the synthetic wing is stalled: up above 16 deg, down above 12 deg."""
    alpha = np.asarray(alpha_deg, dtype=float)
    return alpha > (STALL_UP_DEG if direction == "up" else REATTACH_DOWN_DEG)


def static_run(
    alphas_deg=None,
    directions=("up", "down"),
    branches=(0,),
    *,
    impulsive: bool = False,
    n_t_impulsive: int = 21,
    velocity: float = 100.0,
    span_load_alpha_deg=None,
) -> RunRecord:
    """A static sweep: one case per (alpha, direction, branch), with hysteresis.

    The down sweep runs from the top angle down; branch 1 adds a rolling
    moment 0.02 where stalled (the asymmetric solution).  With ``impulsive``
    each case is a time history ``C(s) = C_final (1 - 0.5 exp(-s / 2))`` in
    chords travelled ``s = V t / c_ref``; otherwise n_t = 1.
    """
    alphas = np.arange(-4.0, 31.0, 2.0) if alphas_deg is None else np.asarray(alphas_deg, float)
    geometry = panel_geometry()
    y = geometry["span_station"]
    n_panels = y.size
    wing = geometry["surface"] == 0
    shape = np.where(wing, np.sqrt(np.clip(1.0 - (2.0 * y / SPAN) ** 2, 0.05, None)), 0.3)
    if impulsive:
        s = np.linspace(0.0, 10.0, n_t_impulsive)
        t = s * C_REF / velocity
        growth = 1.0 - 0.5 * np.exp(-s / 2.0)
    else:
        t = np.zeros(1)
        growth = np.ones(1)
    cases, rows = [], {k: [] for k in ("alpha_deg", "CL", "CD", "CY", "Cl", "Cm", "Cn", "direction", "branch")}
    for branch in branches:
        for direction in directions:
            sweep = alphas if direction == "up" else alphas[::-1]
            for alpha in sweep:
                stalled = bool(static_stalled(alpha, direction))
                final = {
                    "CL": float(static_lift(alpha, direction)),
                    "CD": 0.02 + 0.01 * alpha**2 / 10,
                    "CY": 0.0,
                    "Cl": 0.02 * branch if stalled else 0.0,
                    "Cm": -0.01 * alpha,
                    "Cn": -0.005 * branch if stalled else 0.0,
                }
                coefficients = {k: v * growth for k, v in final.items()}
                cl = np.outer(growth, final["CL"] * shape)
                outboard = stalled & (np.abs(y) > 0.25 * SPAN) & wing
                stalled_panels = np.broadcast_to(outboard, (t.size, n_panels)).copy()
                panels = {
                    "cl": cl,
                    "gamma": 0.5 * velocity * C_REF * cl,
                    "alpha_eff_deg": np.full((t.size, n_panels), alpha),
                    "stalled": stalled_panels,
                }
                state = {
                    "alpha_deg": np.full(t.size, alpha),
                    "beta_deg": np.zeros(t.size),
                    "V": np.full(t.size, velocity),
                }
                cases.append(
                    _case(
                        {"alpha_deg": float(alpha), "direction": direction, "branch": int(branch)},
                        t,
                        state,
                        coefficients,
                        panels,
                    )
                )
                for k in ("CL", "CD", "CY", "Cl", "Cm", "Cn"):
                    rows[k].append(final[k])
                rows["alpha_deg"].append(float(alpha))
                rows["direction"].append(direction)
                rows["branch"].append(int(branch))
    reduction = {k: np.asarray(v) for k, v in rows.items()}
    reduction["direction"] = reduction["direction"].astype(str)
    rig = {
        "kind": "static",
        "velocity": velocity,
        "density": 0.002377,
        "alpha_deg": alphas,
        "start": "impulsive" if impulsive else "steady",
    }
    if span_load_alpha_deg is not None:
        rig["span_load_alpha_deg"] = np.atleast_1d(np.asarray(span_load_alpha_deg, dtype=float))
    return RunRecord(
        command="tunnel static synthetic.toml",
        rig_kind="static",
        specimen_name="Synthetic wing",
        specimen_source=SPECIMEN_SOURCE,
        rig=rig,
        cases=cases,
        reduction=reduction,
        panel_geometry=geometry,
    )


# --------------------------------------------------------------------------- oscillations


def roll_damping(alpha_deg):
    """True Clp + Clbetadot sin(alpha) of the synthetic roll run [1/rad]: -0.45 at 0, +0.10 at 20."""
    return -0.45 + 0.0275 * np.asarray(alpha_deg, dtype=float)


def roll_in_phase(alpha_deg):
    """True Clbeta sin(alpha) - k^2 Clpdot [1/rad]."""
    return -0.05 + 0.004 * np.asarray(alpha_deg, dtype=float)


def pitch_damping(alpha_deg):
    """True Cmq + Cmalphadot of the synthetic pitch run [1/rad]."""
    return -12.0 + 0.5 * np.asarray(alpha_deg, dtype=float)


def _oscillation_time(cycles: int, steps_per_cycle: int, frequency_hz: float):
    dt = 1.0 / (frequency_hz * steps_per_cycle)
    return np.arange(cycles * steps_per_cycle + 1) * dt


def _cycle_panels(y, wing, t, omega, base, tilt, stall_threshold):
    """Panel cl through the cycle: base load plus an antisymmetric part ~ sin(omega t)."""
    shape = np.where(wing, np.sqrt(np.clip(1.0 - (2.0 * y / SPAN) ** 2, 0.05, None)), 0.3)
    cl = base * shape[None, :] + tilt * np.sin(omega * t)[:, None] * (2.0 * y / SPAN)[None, :] * wing
    stalled = (cl > stall_threshold) & wing[None, :]
    return cl, stalled


def roll_osc_run(
    alphas_deg=(0.0, 10.0, 20.0),
    *,
    cycles: int = 3,
    steps_per_cycle: int = 16,
    amplitude_deg: float = 15.0,
    frequency_hz: float = 0.5,
    velocity: float = 100.0,
) -> RunRecord:
    """A forced roll oscillation, one case per mean angle.

    ``phi = A sin(omega t)``; ``Cl = A (I sin + k D cos)`` with ``D`` =
    `roll_damping`, ``I`` = `roll_in_phase`, A in radians; Cn and CY are a
    third and a tenth of it with a phase shift.  ``/reduction`` comes from
    `tunnel.results.reduction.roll_oscillation_derivatives`, so it recovers ``D``.
    """
    alphas = np.asarray(alphas_deg, dtype=float)
    t = _oscillation_time(cycles, steps_per_cycle, frequency_hz)
    omega = 2.0 * math.pi * frequency_hz
    k = omega * SPAN / (2.0 * velocity)
    amplitude = math.radians(amplitude_deg)
    geometry = panel_geometry()
    y, wing = geometry["span_station"], geometry["surface"] == 0
    cases = []
    for alpha in alphas:
        damping, in_phase = float(roll_damping(alpha)), float(roll_in_phase(alpha))
        sin_wt, cos_wt = np.sin(omega * t), np.cos(omega * t)
        cl_total = amplitude * (in_phase * sin_wt + k * damping * cos_wt)
        coefficients = {
            "Cl": cl_total,
            "Cn": amplitude * (0.3 * in_phase * sin_wt - k * 0.1 * cos_wt),
            "CY": amplitude * (0.1 * sin_wt + k * 0.05 * cos_wt),
            "CL": np.full(t.size, 0.1 + 0.08 * alpha),
            "CD": np.full(t.size, 0.03),
            "Cm": np.full(t.size, -0.01 * alpha),
        }
        base = 0.1 + 0.08 * alpha
        cl, stalled = _cycle_panels(y, wing, t, omega, base, 0.3, 1.5)
        phi = amplitude_deg * sin_wt
        state = {
            "phi_deg": phi,
            "theta_deg": np.full(t.size, alpha),
            "alpha_deg": np.full(t.size, alpha),
            "beta_deg": phi * math.sin(math.radians(alpha)),
            "p": math.radians(amplitude_deg) * omega * cos_wt,
            "q": np.zeros(t.size),
            "r": np.zeros(t.size),
            "V": np.full(t.size, velocity),
        }
        panels = {
            "cl": cl,
            "gamma": 0.5 * velocity * C_REF * cl,
            "alpha_eff_deg": np.full(cl.shape, alpha),
            "stalled": stalled,
        }
        cases.append(_case({"alpha_deg": float(alpha)}, t, state, coefficients, panels))
    stacked = {name: np.stack([c.coefficients[name] for c in cases]) for name in ("Cl", "Cn", "CY")}
    reduction = roll_oscillation_derivatives(t, stacked, amplitude, omega, k, 1)
    reduction = {name: np.asarray(v, dtype=float).reshape(-1) for name, v in reduction.items()}
    reduction.update(
        alpha_deg=alphas,
        reduced_frequency=np.full(alphas.size, k),
        amplitude_deg=np.full(alphas.size, amplitude_deg),
        frequency_hz=np.full(alphas.size, frequency_hz),
        velocity=np.full(alphas.size, velocity),
    )
    rig = {
        "kind": "roll-osc",
        "velocity": velocity,
        "density": 0.002377,
        "alpha_deg": alphas,
        "amplitude_deg": amplitude_deg,
        "frequency_hz": frequency_hz,
        "cycles": cycles,
        "steps_per_cycle": steps_per_cycle,
        "discard_cycles": 1,
    }
    return RunRecord(
        command="tunnel roll-osc synthetic.toml",
        rig_kind="roll-osc",
        specimen_name="Synthetic wing",
        specimen_source=SPECIMEN_SOURCE,
        rig=rig,
        cases=cases,
        reduction=reduction,
        panel_geometry=geometry,
    )


def pitch_osc_run(
    alphas_deg=(0.0, 8.0, 16.0),
    *,
    cycles: int = 3,
    steps_per_cycle: int = 16,
    amplitude_deg: float = 5.0,
    frequency_hz: float = 1.0,
    velocity: float = 100.0,
) -> RunRecord:
    """A forced pitch oscillation, one case per mean angle.

    ``theta = alpha = alpha0 + A sin(omega t)``; ``Cm = A (-0.5 sin + k D cos)``
    with ``D`` = `pitch_damping`; ``CL = 0.1 + 0.08 alpha + A k 2 cos``.
    """
    alphas = np.asarray(alphas_deg, dtype=float)
    t = _oscillation_time(cycles, steps_per_cycle, frequency_hz)
    omega = 2.0 * math.pi * frequency_hz
    k = omega * C_REF / (2.0 * velocity)
    amplitude = math.radians(amplitude_deg)
    geometry = panel_geometry()
    y, wing = geometry["span_station"], geometry["surface"] == 0
    cases = []
    for alpha in alphas:
        sin_wt, cos_wt = np.sin(omega * t), np.cos(omega * t)
        theta = alpha + amplitude_deg * sin_wt
        coefficients = {
            "Cm": amplitude * (-0.5 * sin_wt + k * float(pitch_damping(alpha)) * cos_wt),
            "CL": 0.1 + 0.08 * theta + amplitude * k * 2.0 * cos_wt,
            "CD": 0.02 + 0.001 * theta**2,
            "CY": np.zeros(t.size),
            "Cl": np.zeros(t.size),
            "Cn": np.zeros(t.size),
        }
        cl, stalled = _cycle_panels(y, wing, t, omega, 0.1 + 0.08 * alpha, 0.0, 1.2)
        state = {
            "theta_deg": theta,
            "alpha_deg": theta,
            "phi_deg": np.zeros(t.size),
            "beta_deg": np.zeros(t.size),
            "q": amplitude * omega * cos_wt,
            "p": np.zeros(t.size),
            "r": np.zeros(t.size),
            "V": np.full(t.size, velocity),
        }
        panels = {
            "cl": cl,
            "gamma": 0.5 * velocity * C_REF * cl,
            "alpha_eff_deg": np.full(cl.shape, alpha),
            "stalled": stalled,
        }
        cases.append(_case({"alpha_deg": float(alpha)}, t, state, coefficients, panels))
    stacked = {name: np.stack([c.coefficients[name] for c in cases]) for name in ("Cm", "CL")}
    reduction = pitch_oscillation_derivatives(t, stacked, amplitude, omega, k, 1)
    reduction = {name: np.asarray(v, dtype=float).reshape(-1) for name, v in reduction.items()}
    reduction.update(
        alpha_deg=alphas,
        reduced_frequency=np.full(alphas.size, k),
        amplitude_deg=np.full(alphas.size, amplitude_deg),
        frequency_hz=np.full(alphas.size, frequency_hz),
        velocity=np.full(alphas.size, velocity),
    )
    rig = {
        "kind": "pitch-osc",
        "velocity": velocity,
        "density": 0.002377,
        "alpha_deg": alphas,
        "amplitude_deg": amplitude_deg,
        "frequency_hz": frequency_hz,
        "cycles": cycles,
        "steps_per_cycle": steps_per_cycle,
        "discard_cycles": 1,
    }
    return RunRecord(
        command="tunnel pitch-osc synthetic.toml",
        rig_kind="pitch-osc",
        specimen_name="Synthetic wing",
        specimen_source=SPECIMEN_SOURCE,
        rig=rig,
        cases=cases,
        reduction=reduction,
        panel_geometry=geometry,
    )


# --------------------------------------------------------------------------- free flight

FLIGHT_PEAK_P_TIME = 3.0


def free_flight_run(
    *, duration: float = 4.0, dt: float = 0.05, t_stall: float | None = 2.0, velocity: float = 100.0
) -> RunRecord:
    """One flight: a pull-up to the stall, then a roll departure.

    ``p`` peaks at `FLIGHT_PEAK_P_TIME`; ``attrs["t_stall"]`` is set unless
    ``t_stall`` is None; a ``tail_incidence_deg`` control is scheduled.
    """
    t = np.arange(round(duration / dt) + 1) * dt
    n = t.size
    alpha = 4.0 + 12.0 * t / duration
    p = 0.8 * np.exp(-(((t - FLIGHT_PEAK_P_TIME) / 0.3) ** 2))
    state = {
        "V": velocity - 5.0 * t,
        "alpha_deg": alpha,
        "theta_deg": alpha + 2.0 * t,
        "q": np.full(n, 0.05),
        "altitude": 1000.0 + 10.0 * t,
        "beta_deg": 2.0 * p,
        "phi_deg": np.degrees(np.cumsum(p) * dt),
        "p": p,
        "r": -0.1 * p,
        "psi_deg": np.degrees(np.cumsum(-0.1 * p) * dt),
        "x": velocity * t,
        "y": np.zeros(n),
    }
    geometry = panel_geometry()
    y, wing = geometry["span_station"], geometry["surface"] == 0
    base = (0.1 + 0.08 * alpha)[:, None]
    shape = np.where(wing, np.sqrt(np.clip(1.0 - (2.0 * y / SPAN) ** 2, 0.05, None)), 0.3)
    cl = base * shape[None, :] + 0.2 * p[:, None] * (2.0 * y / SPAN)[None, :] * wing
    stalled = (cl > 1.0) & wing[None, :]
    coefficients = {
        "CL": 0.1 + 0.08 * alpha,
        "CD": np.full(n, 0.05),
        "CY": np.zeros(n),
        "Cl": -0.02 * p,
        "Cm": np.zeros(n),
        "Cn": np.zeros(n),
    }
    panels = {
        "cl": cl,
        "gamma": 0.5 * velocity * C_REF * cl,
        "alpha_eff_deg": np.broadcast_to(alpha[:, None], cl.shape).copy(),
        "stalled": stalled,
    }
    attrs = {"alpha_deg": float(alpha[0])}
    if t_stall is not None:
        attrs["t_stall"] = float(t_stall)
    case = _case(attrs, t, state, coefficients, panels, controls={"tail_incidence_deg": -2.0 - 0.5 * t})
    rig = {"kind": "free-flight", "velocity": velocity, "density": 0.002377, "duration": duration}
    return RunRecord(
        command="tunnel fly synthetic.toml --maneuver stall.toml",
        rig_kind="free-flight",
        specimen_name="Synthetic wing",
        specimen_source=SPECIMEN_SOURCE,
        rig=rig,
        cases=[case],
        reduction={},
        panel_geometry=geometry,
    )


# ---------------------------------------------------------------------------- file round trip

ROUND_TRIP_SOURCE = """name = "AA-1 Yankee, basic wing"  # naïve UTF-8 check: ° ±
units = "ft-slug-s"
[reference]
area = 97.84
span = 24.46
chord = 4.0
moment_center = [0.0, 0.0, 0.0]
"""


def round_trip_case(alpha_deg: float, n_t: int = 37, n_panels: int = 8, seed: int = 0) -> CaseRecord:
    """A case with random histories and an unconverged step, for the file round trip."""
    rng = np.random.default_rng(seed)
    t = np.arange(n_t) * 0.05
    converged = np.ones(n_t, dtype=bool)
    converged[3] = False
    return CaseRecord(
        attrs={
            "alpha_deg": alpha_deg,
            "beta_deg": 0.0,
            "converged": False,
            "max_residual": 3.2e-9,
            "iterations_max": 14,
            "direction": "up",
            "branch": 0,
        },
        time=t,
        state={
            name: rng.normal(size=n_t)
            for name in (
                "phi_deg",
                "theta_deg",
                "psi_deg",
                "alpha_deg",
                "beta_deg",
                "p",
                "q",
                "r",
                "V",
                "x",
                "y",
                "altitude",
            )
        },
        controls={"tail_incidence_deg": np.full(n_t, -9.0)},
        coefficients={name: rng.normal(size=n_t) for name in ("CL", "CD", "CY", "Cl", "Cm", "Cn")},
        solver={"converged": converged, "residual": rng.random(n_t), "iterations": rng.integers(1, 20, n_t)},
        panels={
            "gamma": rng.normal(size=(n_t, n_panels)),
            "alpha_eff_deg": rng.normal(size=(n_t, n_panels)),
            "cl": rng.normal(size=(n_t, n_panels)),
            "stalled": rng.random((n_t, n_panels)) > 0.5,
        },
    )


def round_trip_run() -> RunRecord:
    """A static record with every kind of /rig attribute the writer takes (arrays, lists, nested
    tables, None, booleans) and a UTF-8 specimen text, for the file round trip (tests/io/test_hdf5.py)."""
    return RunRecord(
        command="tunnel static specimens/basic_wing.toml --alpha 0,10 --direction both",
        rig_kind="static",
        specimen_name="AA-1 Yankee, basic wing",
        specimen_source=ROUND_TRIP_SOURCE,
        rig={
            "kind": "static",
            "units": "ft-slug-s",
            "velocity": 103.0,
            "density": 0.002377,
            "alpha_deg": np.array([0.0, 10.0]),
            "alpha": np.radians([0.0, 10.0]),
            "cycles": 3,
            "strict": False,
            "notes": None,
            "far_wake": "closure",
            "sections": ["naca_64_2_415", "drooped"],
            "flags": np.array([True, False]),
            "alpha_range": {"start": 0.0, "stop": 10.0, "step": 10.0},
            "schedule": [{"time": 0.0, "tail_incidence_deg": -9.0}, {"time": 1.5, "tail_incidence_deg": -15.0}],
        },
        cases=[round_trip_case(0.0, seed=1), round_trip_case(10.0, seed=2)],
        reduction={
            "alpha_deg": np.array([0.0, 10.0]),
            "CL": np.array([0.31, 1.12]),
            "CD": np.array([0.01, 0.05]),
            "CY": np.zeros(2),
            "Cl": np.zeros(2),
            "Cm": np.array([-0.02, -0.05]),
            "Cn": np.zeros(2),
            "direction": np.array(["up", "down"]),
            "branch": np.array([0, 1]),
        },
        units={"V": "ft/s", "state/x": "ft", "gamma": "ft^2/s", "residual": "ft^2/s"},
        panel_geometry={"y": np.linspace(-11.0, 11.0, 8), "surface": np.zeros(8, dtype=int), "chord": np.full(8, 4.0)},
        unit_system="ft-slug-s",
    )
