"""Write `spread_kink_step.npz` and `spread_tip_fold.npz`: the inputs of two steps of the
basic wing's forced roll under the spread stall model (uniform panels, 2 cycles of 60 steps,
the main job's rig otherwise) that the solve's recovery once left unconverged.

- `spread_kink_step.npz`, 16 panels at 14 deg: Newton, the relaxation, both retries and the
  branch search's flips of the guess fail; Newton cycles over the kink of the spread lift at
  the stall angle (`tunnel.aero.recovery.fixed_regimes` is switched off here).
- `spread_tip_fold.npz`, 32 panels at 30 deg: the branch ends with the panel at the edge of
  the right tip's attached zone at its stall angle, and no flip of the step's guess converges.

For each, the branch search runs the flips of the guess only (`nearest_branch(from_end=False)`),
and the roll is stopped at the first step that stays unconverged.  Run from the repository
root: ``python tests/data/make_spread_roll_steps.py`` (about 40 s).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from tunnel.aero import recovery, step  # noqa: E402
from tunnel.aero.options import SolverOptions  # noqa: E402
from tunnel.io.toml import load_specimen  # noqa: E402
from tunnel.rigs.runs import OscillationParameters, run_oscillation  # noqa: E402


class Found(Exception):
    pass


def write_first_unconverged(out: Path, n_half: int, alpha_deg: float, hold_sides: bool) -> None:
    """Run the roll at ``n_half`` panels per half and ``alpha_deg``, the guess's flips only in
    the branch search and `fixed_regimes` on or off (``hold_sides``), and store the inputs of
    its first unconverged step in ``out``."""
    fixed_regimes, nearest_branch, solve_step = recovery.fixed_regimes, recovery.nearest_branch, step.solve_step

    def watched(model, v_fixed, A, speed, alpha_guess, gamma_guess, alpha_kin, first=None, memory=None):
        sol = solve_step(model, v_fixed, A, speed, alpha_guess, gamma_guess, alpha_kin, first, memory)
        if not sol.converged.all():
            np.savez_compressed(
                out,
                v_fixed=v_fixed,
                influence=A,
                speed=speed,
                alpha_guess=alpha_guess,
                gamma_guess=gamma_guess,
                alpha_kin=alpha_kin(),
                residual=sol.residual,
            )
            raise Found
        return sol

    if not hold_sides:
        recovery.fixed_regimes = lambda system, sol, *a, **k: sol
    recovery.nearest_branch = lambda *a, **k: nearest_branch(*a, **k, from_end=False)
    step.solve_step = watched
    spec = load_specimen(ROOT / "specimens" / "basic_wing.toml").with_uniform_panels(0, n_half)
    params = OscillationParameters(kind="roll-osc", alpha_deg=np.array([alpha_deg]), cycles=2, steps_per_cycle=60)
    try:
        run_oscillation(spec, params, SolverOptions(stall_model="spread"))
    except Found:
        print(f"wrote {out}")
        return
    finally:
        recovery.fixed_regimes, recovery.nearest_branch, step.solve_step = fixed_regimes, nearest_branch, solve_step
    raise SystemExit(f"{out.name}: every step converged")


def main():
    here = Path(__file__).parent
    write_first_unconverged(here / "spread_kink_step.npz", 8, 14.0, hold_sides=False)
    write_first_unconverged(here / "spread_tip_fold.npz", 16, 30.0, hold_sides=True)


if __name__ == "__main__":
    main()
