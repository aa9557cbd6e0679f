"""The rotary-balance runner: a specimen and a `tunnel.config.rigs.RotaryRig` in, a `RunRecord` out.

Every (alpha, beta, Omega b/2V) of the configuration is one case; all cases advance in
lockstep through the one step loop (`tunnel.rigs.march`) under the coning motion
(`tunnel.rigs.motions.Coning`), from the steady flat-wake solution at t = 0.  The wake
is fixed in the air, so it is shed along the helix each trailing-edge point describes.

Once the whole retained wake has been shed in the coning motion, the flow is steady in
body axes (periodic, with the period of one turn, in the air): the body velocity and
rates are constant and every retained wake row sits where the rows before it sat.  The
rig flies ``wake_lengths`` retained wake lengths and records, per case, the largest
change of any body-axis coefficient over the last retained wake length
(``settle_change``); the case has settled when it is at most ``settle_tolerance``.  The
result is the last step's loads.

Pure orchestration (no files, no printing), like `tunnel.rigs.runs`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from tunnel.aero.model import build_model
from tunnel.aero.options import SolverOptions
from tunnel.config.rigs import RotaryRig, assess
from tunnel.results.records import CaseRecord, RunRecord
from tunnel.rigs.march import Prescribed, march
from tunnel.rigs.motions import Coning
from tunnel.rigs.runs import (
    case_record,
    options_dict,
    record_controls,
    record_notes,
    rig_deflection,
    run_record,
)

if TYPE_CHECKING:  # pragma: no cover
    from tunnel.specimen import Specimen

__all__ = ["BODY_COEFFICIENTS", "run_rotary", "rotary_steps", "case_grid"]

#: The six body-axis coefficients of a rotary run (forces over q S, moments over q S b, q S c, q S b).
BODY_COEFFICIENTS = ("CX", "CY", "CZ", "Cl", "Cm", "Cn")


def rotary_steps(params: RotaryRig, specimen, wake_chords: float) -> tuple[float, int, int]:
    """(dt [time], steps after step 0, steps per retained wake length) of a rotary run."""
    dt = specimen.reference_chord / (params.steps_per_chord * params.velocity)
    per_wake = max(1, int(round(wake_chords * params.steps_per_chord)))
    n_steps = int(math.ceil(params.wake_lengths * per_wake))
    return dt, n_steps, per_wake


def case_grid(params: RotaryRig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """alpha_deg, beta_deg, omega_b2v of every case (C,): alpha outermost, Omega b/2V innermost."""
    a, b, w = np.meshgrid(
        np.asarray(params.alpha_deg, float),
        np.asarray(params.beta_deg, float),
        np.asarray(params.omega_b2v, float),
        indexing="ij",
    )
    return a.ravel(), b.ravel(), w.ravel()


def run_rotary(
    specimen: Specimen,
    params: RotaryRig,
    options: SolverOptions,
    *,
    command: str = "",
    progress: Callable[[int, int], None] | None = None,
    notes: Sequence[str] | None = None,
) -> RunRecord:
    """Rotary balance: every (alpha, beta, Omega b/2V) coning about the velocity vector.

    Parameters
    ----------
    specimen : tunnel.specimen.Specimen
    params : tunnel.config.rigs.RotaryRig
    options : tunnel.aero.options.SolverOptions
    command : str
        The command line, for the file.
    progress : callable, optional
        ``progress(done, total)`` after every step.
    notes : sequence of str, optional
        The range notes of `tunnel.config.rigs.assess` (as `tunnel.api.prepare` made them;
        None: assessed here), recorded in ``/rig``.

    Returns
    -------
    RunRecord
        ``rig_kind = "rotary"``; one case per (alpha, beta, Omega b/2V), its whole time
        history; ``/reduction`` one row per case: ``alpha_deg``, ``beta_deg``,
        ``omega_b2v``, the body rates ``pb2v``, ``qc2v``, ``rb2v``, the six body-axis
        coefficients ``CX CY CZ Cl Cm Cn`` and the wind-axis ``CL CD`` of the last step,
        ``revolutions`` flown, ``settle_change`` and ``settled``.
    """
    notes = assess(params, specimen, options.wake_chords) if notes is None else list(notes)
    model = build_model(specimen, options, params.velocity, params.density)
    V, rho = params.velocity, params.density
    b, c = specimen.reference_span, specimen.reference_chord
    alpha_deg, beta_deg, w = case_grid(params)
    C = len(alpha_deg)
    omega = 2.0 * V * w / b
    dt, n_steps, per_wake = rotary_steps(params, specimen, options.wake_chords)
    deflection, names = rig_deflection(model, params, C)
    motion = Prescribed(
        model, Coning(np.radians(alpha_deg), np.radians(beta_deg), omega, V), dt, rho, deflection=deflection
    )
    hist = march(motion, np.arange(n_steps + 1) * dt, progress=progress)

    qs = 0.5 * rho * V * V * specimen.reference_area
    body = {
        "CX": hist.loads[:, :, 0] / qs,
        "CY": hist.coefficients["CY"],
        "CZ": hist.loads[:, :, 2] / qs,
        "Cl": hist.coefficients["Cl"],
        "Cm": hist.coefficients["Cm"],
        "Cn": hist.coefficients["Cn"],
    }
    stack = np.stack([body[k] for k in BODY_COEFFICIENTS], axis=-1)  # (n_t, C, 6)
    change = np.max(np.abs(stack[-1] - stack[-1 - per_wake]), axis=-1)
    settled = change <= params.settle_tolerance
    duration = n_steps * dt

    cases: list[CaseRecord] = []
    for k in range(C):
        attrs = {
            "alpha_deg": float(alpha_deg[k]),
            "beta_deg": float(beta_deg[k]),
            "omega_b2v": float(w[k]),
            "settled": bool(settled[k]),
            "settle_change": float(change[k]),
        }
        record = case_record(hist, k, attrs, control_names=names)
        record.coefficients["CX"] = body["CX"][:, k].copy()
        record.coefficients["CZ"] = body["CZ"][:, k].copy()
        cases.append(record)

    a, bt = np.radians(alpha_deg), np.radians(beta_deg)
    red: dict[str, np.ndarray] = {
        "alpha_deg": alpha_deg,
        "beta_deg": beta_deg,
        "omega_b2v": w,
        "pb2v": w * np.cos(a) * np.cos(bt),
        "qc2v": w * np.sin(bt) * c / b + 0.0,  # -0.0 -> 0.0
        "rb2v": w * np.sin(a) * np.cos(bt),
    }
    for name in BODY_COEFFICIENTS:
        red[name] = body[name][-1].copy()
    for name in ("CL", "CD"):
        red[name] = hist.coefficients[name][-1].copy()
    red["revolutions"] = np.abs(omega) * duration / (2 * math.pi)
    red["settle_change"] = change
    red["settled"] = settled
    rig_dict = {
        "kind": "rotary",
        "alpha_deg": np.asarray(params.alpha_deg, float),
        "beta_deg": np.asarray(params.beta_deg, float),
        "omega_b2v": np.asarray(params.omega_b2v, float),
        "velocity": V,
        "density": rho,
        "steps_per_chord": params.steps_per_chord,
        "wake_lengths": params.wake_lengths,
        "settle_tolerance": params.settle_tolerance,
        "dt": dt,
        "n_steps": n_steps,
        "settle_window_steps": per_wake,
        **options_dict(options, model),
    }
    record_notes(rig_dict, notes)
    record_controls(rig_dict, params)
    return run_record(specimen, model, "rotary", rig_dict, cases, red, command)
