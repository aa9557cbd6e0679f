"""Forced roll in the inviscid limit against the steady-rate Clp (docs/validation.md section 2b).

The rectangular AR 6.115 wing of tests/wings.py (linear 2 pi section) with a 1 m chord,
40 panels per half with cosine spacing, alpha0 2 deg, +-5 deg of roll, V 30 m/s,
rho 1.225 kg/m^3, three cycles (the first discarded).  Steady-rate Clp: steady rolling at pb/2V = +-0.02.
Run from the repository root: ``python docs/scripts/inviscid_roll.py``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from tests.wings import rectangular_wing  # noqa: E402
from tunnel.aero.options import SolverOptions  # noqa: E402
from tunnel.rigs.runs import OscillationParameters, StaticParameters, run_oscillation, run_static  # noqa: E402

VELOCITY, DENSITY = 30.0, 1.225
CASES = ((0.05, 600), (0.05, 120), (0.02, 120))  # (frequency Hz, steps per cycle): k 0.032, 0.032, 0.013


def steady_clp(spec, opts) -> float:
    cl = [
        run_static(
            spec, StaticParameters(alpha_deg=np.array([2.0]), pb2v=s, velocity=VELOCITY, density=DENSITY), opts
        ).reduction["Cl"][0]
        for s in (0.02, -0.02)
    ]
    return (cl[0] - cl[1]) / 0.04


def forced_roll(spec, opts, frequency, steps):
    run = run_oscillation(
        spec,
        OscillationParameters(
            kind="roll-osc",
            alpha_deg=np.array([2.0]),
            amplitude_deg=5.0,
            frequency_hz=frequency,
            velocity=VELOCITY,
            density=DENSITY,
            cycles=3,
            steps_per_cycle=steps,
        ),
        opts,
    )
    case = run.cases[0]
    return (
        float(run.reduction["Clp_plus_Clbetadot_sin_alpha"][0]),
        float(np.max(np.abs(case.coefficients["Cl"]))),
        float(run.reduction["reduced_frequency"][0]),
        bool(case.attrs["converged"]),
    )


def main():
    spec = rectangular_wing(6.115, 40, span=6.115, spacing="cosine")
    print("| core [c_ref] | steady-rate Clp | f [Hz], steps/cycle | k | dynamic Clp | diff | max abs(Cl) |")
    print("|---|---|---|---|---|---|---|")
    for core, label in ((None, "model"), (1e-9 / spec.reference_chord, "1e-9 m"), (0.0, "0")):
        opts = SolverOptions(core_radius=core)
        ref = steady_clp(spec, opts)
        for frequency, steps in CASES:
            clp, cl_max, k, ok = forced_roll(spec, opts, frequency, steps)
            print(
                f"| {label} | {ref:.4f} | {frequency}, {steps} | {k:.3f} | {clp:.4f}{'' if ok else '*'} | "
                f"{100 * (clp / ref - 1):+.2f} % | {cl_max:.4f} |"
            )


if __name__ == "__main__":
    main()
