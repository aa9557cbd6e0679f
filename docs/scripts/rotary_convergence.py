"""The rotary rig's numerical settings (docs/notes/rotary.md): the time step, the retained wake
length and the distance flown.

For the AA-1 (specimens/yankee.toml) at alpha 10, 30, 50, 70 deg and Omega b/2V = 0.3, prints
the six body-axis coefficients with 4 and 8 steps per chord, and 8 and 16 retained chords of
wake, and the largest difference of each against the default (4 steps per chord, 8 chords);
then, over alpha 0..90 deg at W = 0.1, 0.3, 0.5, the largest change of any coefficient over
one retained wake length after 2, 3, 4 and 6 wake lengths flown.  Usage:

    python docs/scripts/rotary_convergence.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tunnel.aero.options import SolverOptions
from tunnel.config.rigs import RotaryRig, override
from tunnel.io.toml import load_specimen
from tunnel.rigs.rotary import BODY_COEFFICIENTS, run_rotary

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    yankee = load_specimen(ROOT / "specimens" / "yankee.toml")
    alphas = [10.0, 30.0, 50.0, 70.0]
    base = override(RotaryRig(), {"alpha_deg": alphas, "omega_b2v": [0.3]})
    runs = {}
    for label, spc, wake in (("default", 4, 8.0), ("8 steps/chord", 8, 8.0), ("16-chord wake", 4, 16.0)):
        run = run_rotary(yankee, override(base, {"steps_per_chord": spc}), SolverOptions(wake_chords=wake))
        runs[label] = np.stack([run.reduction[k] for k in BODY_COEFFICIENTS], axis=1)
        print(f"{label:15s} settled {bool(np.all(run.reduction['settled']))}")
        for a, row in zip(alphas, runs[label]):
            print(f"  alpha {a:4.0f}: " + " ".join(f"{k} {v:+.5f}" for k, v in zip(BODY_COEFFICIENTS, row)))
    for label in ("8 steps/chord", "16-chord wake"):
        d = np.abs(runs[label] - runs["default"])
        print(
            f"{label} - default, largest per coefficient: "
            + " ".join(f"{k} {v:.1e}" for k, v in zip(BODY_COEFFICIENTS, d.max(axis=0)))
        )
    grid = override(RotaryRig(), {"alpha_deg": "0:90:10", "omega_b2v": [0.1, 0.3, 0.5], "wake_lengths": 6.0})
    run = run_rotary(yankee, grid, SolverOptions())
    per_wake = int(run.rig["settle_window_steps"])
    X = np.stack([np.stack([c.coefficients[k] for k in BODY_COEFFICIENTS], axis=-1) for c in run.cases])
    for lengths in (2, 3, 4, 6):
        k = lengths * per_wake
        change = np.max(np.abs(X[:, k] - X[:, k - per_wake]), axis=(0, 1))
        print(f"after {lengths} wake lengths ({k / 4:.0f} chords): largest change over the last one {change:.1e}")


if __name__ == "__main__":
    main()
