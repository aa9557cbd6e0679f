"""Roll-damping curve of the basic wing at 8, 16 and 32 panels (docs/validation.md, section 5).

Run from the repository root: ``python docs/scripts/roll_damping_panels.py``.
Prints a Markdown table and writes docs/figures/roll_damping_panels.png.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tunnel.aero.options import SolverOptions
from tunnel.io.toml import load_specimen
from tunnel.plots.oscillation import plot_damping
from tunnel.rigs.runs import OscillationParameters, run_oscillation

ROOT = Path(__file__).resolve().parents[2]


def main():
    spec = load_specimen(ROOT / "specimens" / "basic_wing.toml")
    alpha = np.arange(0.0, 41.0, 2.0)
    curves, rows = [], {}
    for n_half in (4, 8, 16):
        run = run_oscillation(
            spec.with_uniform_panels(0, n_half),
            OscillationParameters(kind="roll-osc", alpha_deg=alpha),
            SolverOptions(),
        )
        values = run.reduction["Clp_plus_Clbetadot_sin_alpha"]
        conv = [c.attrs["converged"] for c in run.cases]
        curves.append((f"{2 * n_half} panels", alpha, values))
        rows[2 * n_half] = [f"{v:+.3f}" + ("" if ok else "*") for v, ok in zip(values, conv)]
    print("| alpha0 deg | " + " | ".join(f"{k} panels" for k in rows) + " |")
    print("|---|" + "---|" * len(rows))
    for i, a in enumerate(alpha):
        print(f"| {a:.0f} | " + " | ".join(rows[k][i] for k in rows) + " |")
    fig = plot_damping(curves, title="Basic wing: Clp + Clbetadot sin(alpha) against panel count")
    fig.savefig(ROOT / "docs" / "figures" / "roll_damping_panels.png", dpi=100)


if __name__ == "__main__":
    main()
