"""Write `spread_tip_fold.npz`: the inputs of the step of the forced roll (the basic wing at
32 uniform panels, 30 deg, the spread stall model, 2 cycles of 60 steps, the main job's rig
otherwise) where the branch ends at a panel's stall angle: the panel at the edge of the
right tip's attached zone stops at its stall angle, and no flip of the step's guess converges
(`tunnel.recovery.nearest_branch`).

The branch search from the state the solve stopped at is switched off here (only the flips
of the guess are tried), and the roll is stopped at the first step that stays unconverged.
Run from the repository root: ``python tests/data/make_spread_tip_fold.py`` (about 15 s).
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
    out = Path(__file__).with_name("spread_tip_fold.npz")
    nearest_branch = recovery.nearest_branch
    recovery.nearest_branch = lambda *a, **k: nearest_branch(*a, **k, from_end=False)
    solve_step = step.solve_step

    def watched(model, v_fixed, A, speed, alpha_guess, gamma_guess, alpha_kin, first=None, memory=None):
        sol = solve_step(model, v_fixed, A, speed, alpha_guess, gamma_guess, alpha_kin, first, memory)
        if not sol.converged.all():
            np.savez_compressed(out, v_fixed=v_fixed, influence=A, speed=speed, alpha_guess=alpha_guess,
                                gamma_guess=gamma_guess, alpha_kin=alpha_kin(), residual=sol.residual)
            raise Found
        return sol

    step.solve_step = watched
    spec = load_specimen(ROOT / "specimens" / "basic_wing.toml").with_uniform_panels(0, 16)
    params = OscillationParameters(kind="roll-osc", alpha_deg=np.array([30.0]), cycles=2, steps_per_cycle=60)
    try:
        run_oscillation(spec, params, SolverOptions(stall_model="spread"))
    except Found:
        print(f"wrote {out}")
        return
    raise SystemExit("every step converged")


if __name__ == "__main__":
    main()
