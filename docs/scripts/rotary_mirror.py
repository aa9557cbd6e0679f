"""The rotary rig's mirror symmetry on the AA-1 (docs/notes/rotary.md, "Mirror symmetry").

(alpha, -beta, -Omega) is the mirror image of (alpha, beta, Omega) on a symmetric airplane:
CY, Cl and Cn change sign, CX, CZ and Cm do not.  Over alpha 0:90:5 deg, beta -4, 0, 4 deg and
Omega b/2V +-0.1, 0.3, 0.5 (two retained wake lengths, specimens/yankee.toml), prints per alpha
the largest mirror difference of the six body-axis coefficients over every step.  Usage:

    python docs/scripts/rotary_mirror.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tunnel.aero.options import SolverOptions
from tunnel.config.rigs import RotaryRig, override
from tunnel.io.toml import load_specimen
from tunnel.rigs.rotary import BODY_COEFFICIENTS, run_rotary

ROOT = Path(__file__).resolve().parents[2]

#: The sign of each body-axis coefficient under the mirror (y -> -y).
MIRROR = {"CX": 1.0, "CY": -1.0, "CZ": 1.0, "Cl": -1.0, "Cm": 1.0, "Cn": -1.0}


def main() -> None:
    yankee = load_specimen(ROOT / "specimens" / "yankee.toml")
    grid = {
        "alpha_deg": "0:90:5",
        "beta_deg": [-4.0, 0.0, 4.0],
        "omega_b2v": [-0.5, -0.3, -0.1, 0.1, 0.3, 0.5],
        "wake_lengths": 2.0,
    }
    run = run_rotary(yankee, override(RotaryRig(), grid), SolverOptions())
    red = run.reduction
    key = {(red["alpha_deg"][i], red["beta_deg"][i], red["omega_b2v"][i]): i for i in range(len(red["alpha_deg"]))}
    worst: dict[float, float] = {}
    for (a, b, w), i in key.items():
        j = key[(a, -b, -w)]
        d = max(
            float(np.max(np.abs(run.cases[i].coefficients[k] - MIRROR[k] * run.cases[j].coefficients[k])))
            for k in BODY_COEFFICIENTS
        )
        worst[a] = max(worst.get(a, 0.0), d)
    print(f"all converged: {all(c.attrs['converged'] for c in run.cases)}")
    for a in sorted(worst):
        print(f"alpha {a:4.0f} deg: largest mirror difference {worst[a]:.1e}")


if __name__ == "__main__":
    main()
