"""Rig runners: a specimen and rig parameters in, a `RunRecord` out.

Pure orchestration (no files, no printing): build the model once, march the
rig's motion (`tunnel.rigs.march`), collect time histories, and reduce them.  `case_record`
and `run_record` assemble what a result file holds, for these runners and for free flight
(`tunnel.flight.free_flight.run_flight`).  `tunnel.run` calls them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from tunnel.aero.loads import COEFFICIENT_NAMES as COEFFICIENTS
from tunnel.aero.model import Model, build_model
from tunnel.aero.options import SolverOptions
from tunnel.aero.recovery import branch_rule
from tunnel.config.rigs import PitchOscRig, RollOscRig, StaticRig, assess, rig_for
from tunnel.frames import air_angles, euler_angles
from tunnel.results import reduction
from tunnel.results.records import CaseRecord, RunRecord
from tunnel.rigs.march import Prescribed, Sweep, march
from tunnel.rigs.motions import FixedAttitude, PitchOscillation, RollOscillation

#: The static rig's configuration (`tunnel.config.rigs.StaticRig`: every default written there).
StaticParameters = StaticRig


def OscillationParameters(kind: str, **values) -> RollOscRig | PitchOscRig:
    """The configuration of a forced oscillation of ``kind`` ("roll-osc" or "pitch-osc"),
    `tunnel.config.rigs.RollOscRig` or `PitchOscRig`; unset values take that kind's defaults."""
    if kind not in ("roll-osc", "pitch-osc"):
        raise ValueError(f"kind: must be 'roll-osc' or 'pitch-osc' (got {kind!r})")
    return rig_for(kind, values)


def panel_geometry(model: Model) -> dict:
    """The /panel_geometry datasets of a result: span stations, surfaces, chords (and Re)."""
    lat = model.lattice
    out = {
        "span_station": lat.span_station(),
        "surface": lat.surface.astype(np.int64),
        "chord": lat.chord,
        "surface_names": np.array(lat.surface_names, dtype=object).astype(str),
    }
    if model.reynolds_info is not None:  # Reynolds-indexed sections: each panel's Re and table
        out.update(model.reynolds_info)
    return out


def unit_labels(unit_system: str) -> dict:
    from tunnel.conventions import UNIT_LABELS

    u = UNIT_LABELS[unit_system]
    return {
        "V": u["velocity"],
        "x": u["length"],
        "y": u["length"],
        "altitude": u["length"],
        "gamma": u["circulation"],
        "velocity": u["velocity"],
    }


def pose_state(history, c: int) -> dict:
    """Case ``c``'s state histories (formats.md names) from the poses of a history: degrees,
    rad/s, velocity, length."""
    R = np.array([p.rotation[c] for p in history.poses])
    X = np.array([p.position[c] for p in history.poses])
    v = np.array([p.velocity[c] for p in history.poses])
    w = np.array([p.rates[c] for p in history.poses])
    phi, theta, psi = euler_angles(R)
    alpha, beta = air_angles(v)
    return {
        "phi_deg": np.degrees(phi),
        "theta_deg": np.degrees(theta),
        "psi_deg": np.degrees(psi),
        "alpha_deg": np.degrees(alpha),
        "beta_deg": np.degrees(beta),
        "p": w[:, 0],
        "q": w[:, 1],
        "r": w[:, 2],
        "V": np.sqrt(np.sum(v**2, axis=1)),
        "x": X[:, 0],
        "y": X[:, 1],
        "altitude": -X[:, 2],
    }


def case_record(
    history,
    c: int,
    attrs: dict,
    *,
    state: dict | None = None,
    controls: dict | None = None,
    control_names: tuple = (),
) -> CaseRecord:
    """Case ``c`` of a batched history, as the record a result file holds.

    ``attrs`` gain the solver's status (``converged``, ``max_residual``, ``iterations_max``,
    ``unconverged_steps``).  ``state``: the state histories (default: `pose_state`, from the
    poses; a free flight gives its rigid body's); ``controls``: the control histories
    (default none), with each of ``control_names`` (the controls of ``history.deflection``)
    recorded as ``<name>_deg`` per step beside them.
    """
    if state is None:
        state = pose_state(history, c)
    conv = history.converged[:, c]
    attrs = dict(attrs)
    attrs.update(
        converged=bool(np.all(conv)),
        max_residual=float(np.max(history.residual[:, c])),
        iterations_max=int(np.max(history.iterations[:, c])),
        unconverged_steps=int(np.sum(~conv)),
    )
    return CaseRecord(
        attrs=attrs,
        time=history.time.copy(),
        state=state,
        controls={**({} if controls is None else controls), **control_histories(history, control_names, c)},
        coefficients={k: history.coefficients[k][:, c].copy() for k in COEFFICIENTS},
        solver={
            "converged": conv.copy(),
            "residual": history.residual[:, c].copy(),
            "iterations": history.iterations[:, c].astype(np.int64),
        },
        panels=panel_histories(history, c),
    )


def control_histories(history, names, c: int) -> dict:
    """Case ``c``'s control deflections, ``<name>_deg`` (n_t,) [deg] per control (empty without)."""
    if history.deflection is None:
        return {}
    return {f"{name}_deg": np.degrees(history.deflection[:, c, k]) for k, name in enumerate(names)}


def rig_deflection(model: Model, params, n_cases: int):
    """The rig's ``controls`` (name -> deg, held) as the step loop's deflections (C, K) [rad]
    in the model's control order (`tunnel.aero.controls.deflection_array`), or None when the rig
    gives none; with the names they are recorded under."""
    from tunnel.aero.controls import deflection_array

    given = dict(getattr(params, "controls", None) or {})
    if not given:
        return None, ()
    if model.controls is None:
        raise ValueError(f"controls: the specimen has no control surfaces (given: {', '.join(given)})")
    return deflection_array(model.controls.names, given, n_cases), model.controls.names


def record_controls(rig_dict: dict, params) -> None:
    """The rig's control deflections as one /rig attribute, ``controls = "name=deg; ..."``."""
    given = getattr(params, "controls", None) or {}
    if given:
        rig_dict["controls"] = "; ".join(f"{k}={v:g}" for k, v in given.items())


def panel_histories(history, c: int) -> dict:
    """Case ``c``'s (n_t, n_panels) datasets of a history: gamma, alpha_eff_deg, cl, stalled,
    and with separation memory the separation point f (``separation``)."""
    out = {
        "gamma": history.circulation[:, c].copy(),
        "alpha_eff_deg": np.degrees(history.alpha_eff[:, c]),
        "cl": history.cl[:, c].copy(),
        "stalled": history.stalled[:, c].copy(),
    }
    if history.separation is not None:
        out["separation"] = history.separation[:, c].copy()
    return out


def run_record(
    specimen, model: Model, kind: str, rig: dict, cases: list, reduced: dict, command: str, units: dict | None = None
) -> RunRecord:
    """The `RunRecord` of a run of ``kind`` on ``specimen``: its ``rig`` attributes, its cases and
    reduction, the panel geometry of ``model``, the unit labels (``units``: more of them) and the
    section tables the specimen was loaded with (`tunnel.specimen.Specimen.section_files`)."""
    labels = unit_labels(specimen.units)
    labels.update(units or {})
    return RunRecord(
        command,
        kind,
        specimen.name,
        specimen.source_text,
        rig,
        cases,
        reduced,
        labels,
        panel_geometry(model),
        specimen.units,
        dict(specimen.section_files),
    )


# ---------------------------------------------------------------------------- static


def run_static(
    specimen,
    params: StaticParameters,
    options: SolverOptions,
    *,
    command: str = "",
    progress=None,
    notes: Sequence[str] | None = None,
) -> RunRecord:
    """Static rig: a steady solve per angle, continued along the sweep.

    Directions and solution branches are independent cases run as one batch;
    the angles of a sweep run in sequence (each starts from the previous
    solution, which is what gives hysteresis).  ``seed="asymmetric"`` adds
    branch 1, whose guess at every angle has the right half of each mirrored
    surface stalled.  ``start="impulsive"`` instead marches every angle (as
    one batch) from an impulsive start and keeps the time history.  ``notes``: the range
    notes of `tunnel.config.rigs.assess` (as `tunnel.api.prepare` made them; None: assessed
    here), recorded in ``/rig``.
    """
    notes = assess(params, specimen, options.wake_chords) if notes is None else list(notes)
    if params.tail_incidence_deg is not None:  # the all-moving tail at another incidence (the pitch control)
        k = specimen.surface_index("tail")
        specimen = specimen.with_surface(
            k, specimen.surfaces[k].with_incidence(math.radians(params.tail_incidence_deg))
        )
    model = build_model(specimen, options, params.velocity, params.density)
    V = params.velocity
    # body rates [rad/s] from pb/2V, qc/2V, rb/2V
    rates = np.array(
        [
            params.pb2v * 2 * V / specimen.reference_span,
            params.qc2v * 2 * V / specimen.reference_chord,
            params.rb2v * 2 * V / specimen.reference_span,
        ]
    )
    alpha_deg = np.asarray(params.alpha_deg, dtype=float)
    beta = math.radians(params.beta_deg)
    rig_dict = {
        "kind": "static",
        "alpha_deg": alpha_deg,
        "beta_deg": params.beta_deg,
        "direction": params.direction,
        "pb2v": params.pb2v,
        "qc2v": params.qc2v,
        "rb2v": params.rb2v,
        "start": params.start,
        "seed": params.seed,
        "velocity": V,
        "density": params.density,
        **options_dict(options, model),
    }
    if params.tail_incidence_deg is not None:  # recorded only when set (the specimen's otherwise)
        rig_dict["tail_incidence_deg"] = params.tail_incidence_deg
    cases: list[CaseRecord] = []
    if params.start == "impulsive":
        dt = specimen.reference_chord / (params.steps_per_chord * V)
        n_steps = int(math.ceil(params.impulsive_chords * params.steps_per_chord))
        C = len(alpha_deg)
        rig = FixedAttitude(np.radians(alpha_deg), np.full(C, beta), np.tile(rates, (C, 1)), V)
        deflection, names = rig_deflection(model, params, C)
        hist = march(
            Prescribed(model, rig, dt, params.density, start="impulsive", deflection=deflection),
            np.arange(n_steps + 1) * dt,
            progress=progress,
        )
        for c in range(C):
            cases.append(
                case_record(
                    hist,
                    c,
                    {"alpha_deg": float(alpha_deg[c]), "beta_deg": params.beta_deg, "direction": "up", "branch": 0},
                    control_names=names,
                )
            )
        rig_dict.update(dt=dt, n_steps=n_steps)
    else:
        directions = {"up": ["up"], "down": ["down"], "both": ["up", "down"]}[params.direction]
        branches = [0, 1] if params.seed == "asymmetric" else [0]
        combos = [(d, b) for d in directions for b in branches]
        C = len(combos)
        order = {"up": np.sort(alpha_deg), "down": np.sort(alpha_deg)[::-1]}
        # steady solves on the flat wake (`tunnel.aero.wake.steady_wake`), step c_ref / 4V for the shedding line
        dt = specimen.reference_chord / (4 * V)
        n_alpha = len(alpha_deg)
        poses = [
            FixedAttitude(
                np.radians([order[d][k] for d, _ in combos]), np.full(C, beta), np.tile(rates, (C, 1)), V
            ).pose(0.0)
            for k in range(n_alpha)
        ]
        seeded = np.array([b == 1 for _, b in combos])  # branch 1: right half of every mirrored surface stalled
        deflection, names = rig_deflection(model, params, C)
        hist = march(
            Sweep(model, poses, dt, params.density, np.full(C, V), seeded, deflection),
            np.zeros(n_alpha),
            progress=progress,
        )
        histories = [hist.sample(k) for k in range(n_alpha)]
        for c, (d, b) in enumerate(combos):
            for k in range(n_alpha):
                attrs = {"alpha_deg": float(order[d][k]), "beta_deg": params.beta_deg, "direction": d, "branch": b}
                cases.append(case_record(histories[k], c, attrs, control_names=names))
    red = {"alpha_deg": np.array([cr.attrs["alpha_deg"] for cr in cases])}
    for name in COEFFICIENTS:
        red[name] = np.array([cr.coefficients[name][-1] for cr in cases])
    red["direction"] = np.array([cr.attrs["direction"] for cr in cases])
    red["branch"] = np.array([cr.attrs["branch"] for cr in cases], dtype=np.int64)
    record_notes(rig_dict, notes)
    record_controls(rig_dict, params)
    return run_record(specimen, model, "static", rig_dict, cases, red, command)


def record_notes(rig_dict: dict, notes: list[str]) -> None:
    """Values outside the verified range (`tunnel.config.rigs.assess`) go into the /rig attributes."""
    if notes:
        rig_dict["outside_verified_range"] = "; ".join(notes)


def options_dict(options: SolverOptions, model: Model) -> dict:
    """The solver options as the /rig attributes record them; with the axial force table of
    the specimen's ``[loads]`` also ``drag = "axial force table"`` and the table's path and
    sha256 (without them the drag is the sections'); and ``branch_rule`` where the rule in force
    is not the search (`tunnel.aero.recovery.branch_rule`: the spread model's own, or
    ``TUNNEL_BRANCH_RULE``), so that a search's file is as before the rule existed."""
    rule = branch_rule(options)
    axial = getattr(model, "axial_force", None)
    extra = (
        {}
        if axial is None
        else {"drag": "axial force table", "axial_force_table": axial.path, "axial_force_sha256": axial.sha256}
    )
    return {
        **extra,
        "wake_chords": options.wake_chords,
        "far_wake": options.far_wake,
        "stall_model": options.stall_model,
        "separation": options.separation,
        "keep_whole_wake": options.keep_whole_wake,
        "core_radius": model.core,
        "core_radius_setting": "auto" if options.core_radius is None else float(options.core_radius),
        "tolerance": options.tolerance,
        **({} if rule == "search" else {"branch_rule": rule}),
    }


# ---------------------------------------------------------------------------- oscillations


def run_oscillation(
    specimen,
    params: RollOscRig | PitchOscRig,
    options: SolverOptions,
    *,
    command: str = "",
    progress=None,
    notes: Sequence[str] | None = None,
) -> RunRecord:
    """Forced roll (about body x) or pitch (about the moment centre) oscillation.

    Every mean angle is one case; all cases advance in lockstep from the
    steady flat-wake solution at t = 0.  The first ``discard_cycles`` cycles
    are dropped as transient before the reduction.  ``notes``: as `run_static`'s.
    """
    notes = assess(params, specimen, options.wake_chords) if notes is None else list(notes)
    model = build_model(specimen, options, params.velocity, params.density)
    alpha_deg = np.asarray(params.alpha_deg, dtype=float)
    omega = 2 * math.pi * params.frequency_hz
    amp = math.radians(params.amplitude_deg)
    V = params.velocity
    if params.kind == "roll-osc":
        rig = RollOscillation(np.radians(alpha_deg), amp, omega, V)
        k_red = omega * specimen.reference_span / (2 * V)
    else:
        rig = PitchOscillation(np.radians(alpha_deg), amp, omega, V)
        k_red = omega * specimen.reference_chord / (2 * V)
    dt = 1.0 / (params.frequency_hz * params.steps_per_cycle)
    n_steps = params.cycles * params.steps_per_cycle
    deflection, names = rig_deflection(model, params, len(alpha_deg))
    motion = Prescribed(
        model,
        rig,
        dt,
        params.density,
        start="steady",
        seed_steps=params.seed_steps,
        seed_start=params.seed_start,
        deflection=deflection,
    )
    hist = march(motion, np.arange(n_steps + 1) * dt, progress=progress)
    cases = [
        case_record(hist, c, {"alpha_deg": float(alpha_deg[c]), "beta_deg": 0.0}, control_names=names)
        for c in range(len(alpha_deg))
    ]
    t = hist.time
    coeffs = {k: hist.coefficients[k].T for k in COEFFICIENTS}  # (C, n_t)
    if params.kind == "roll-osc":
        red = reduction.roll_oscillation_derivatives(t, coeffs, amp, omega, k_red, params.discard_cycles)
    else:
        red = reduction.pitch_oscillation_derivatives(t, coeffs, amp, omega, k_red, params.discard_cycles)
    C = len(alpha_deg)
    red = {
        "alpha_deg": alpha_deg,
        "reduced_frequency": np.full(C, k_red),
        "amplitude_deg": np.full(C, params.amplitude_deg),
        "frequency_hz": np.full(C, params.frequency_hz),
        "velocity": np.full(C, V),
        **{k: np.asarray(v, dtype=float) for k, v in red.items()},
    }
    rig_dict = {
        "kind": params.kind,
        "alpha_deg": alpha_deg,
        "amplitude_deg": params.amplitude_deg,
        "frequency_hz": params.frequency_hz,
        "velocity": V,
        "density": params.density,
        "cycles": params.cycles,
        "steps_per_cycle": params.steps_per_cycle,
        "discard_cycles": params.discard_cycles,
        "reduced_frequency": k_red,
        "dt": dt,
        "seed_steps": params.seed_steps,
        "seed_start": params.seed_start,
        **options_dict(options, model),
    }
    record_notes(rig_dict, notes)
    record_controls(rig_dict, params)
    return run_record(specimen, model, params.kind, rig_dict, cases, red, command)
