"""Write `spread_kink_step.npz`: the inputs of the step of the forced roll (the basic wing at
16 uniform panels, 14 deg, the spread stall model, 2 cycles of 60 steps, the main job's rig
otherwise) that Newton, the relaxation and both retries leave unconverged: it cycles over the
kink of the spread lift at the stall angle (`tunnel.recovery.fixed_regimes`).

The recovery across the kink is switched off here (as `tunnel.recovery.fixed_regimes`
returning its input), and the roll is stopped at the first step that stays unconverged.
Run from the repository root: ``python tests/data/make_spread_kink_step.py`` (about 20 s).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from tunnel import recovery, step  # noqa: E402
from tunnel.io.toml import load_specimen  # noqa: E402
from tunnel.options import SolverOptions  # noqa: E402
from tunnel.runs import OscillationParameters, run_oscillation  # noqa: E402


class Found(Exception):
    pass


def main():
    out = Path(__file__).with_name("spread_kink_step.npz")
    recovery.fixed_regimes = lambda system, sol, *a, **k: sol
    solve_step = step.solve_step

    def watched(model, v_fixed, A, speed, alpha_guess, gamma_guess, alpha_kin, first=None, memory=None):
        sol = solve_step(model, v_fixed, A, speed, alpha_guess, gamma_guess, alpha_kin, first, memory)
        if not sol.converged.all():
            np.savez_compressed(out, v_fixed=v_fixed, influence=A, speed=speed, alpha_guess=alpha_guess,
                                gamma_guess=gamma_guess, alpha_kin=alpha_kin(), residual=sol.residual)
            raise Found
        return sol

    step.solve_step = watched
    spec = load_specimen(ROOT / "specimens" / "basic_wing.toml").with_uniform_panels(0, 8)
    params = OscillationParameters(kind="roll-osc", alpha_deg=np.array([14.0]), cycles=2, steps_per_cycle=60)
    try:
        run_oscillation(spec, params, SolverOptions(stall_model="spread"))
    except Found:
        print(f"wrote {out}")
        return
    raise SystemExit("every step converged")


if __name__ == "__main__":
    main()
