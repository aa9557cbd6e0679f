"""Write `spread_symmetric_fold.npz`: the inputs of the step of the symmetric departure
(rigs/departure_symmetric.toml, specimens/yankee.toml with each wing panel split in two,
the spread stall model) whose continued branch ends at a fold, so that `nearest_branch`
re-solves it from a mirror-symmetric system and guess.

Candidates that flip a panel in the mirror plane are let through here (as
`tunnel.aero.recovery.mirror_symmetric` answering no), and the flight is stopped at the first
step whose mirror-symmetric inputs then give an asymmetric circulation.  Run from the
repository root: ``python tests/data/make_spread_symmetric_fold.py`` (about 30 s).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from tunnel.aero import recovery, step  # noqa: E402
from tunnel.config.rigs import override, solver_options  # noqa: E402
from tunnel.flight.free_flight import run_flight  # noqa: E402
from tunnel.io.maneuver import load_flight_rig, maneuver_name  # noqa: E402
from tunnel.io.toml import load_specimen  # noqa: E402


class Found(Exception):
    pass


def main():
    out = Path(__file__).with_name("spread_symmetric_fold.npz")
    is_symmetric = recovery.mirror_symmetric
    recovery.mirror_symmetric = lambda lattice, *a: np.zeros(a[2].shape[0], dtype=bool)
    solve_step = step.solve_step

    def watched(model, v_fixed, A, speed, alpha_guess, gamma_guess, alpha_kin, first=None, memory=None):
        sol = solve_step(model, v_fixed, A, speed, alpha_guess, gamma_guess, alpha_kin, first, memory)
        lat = model.lattice
        if (
            is_symmetric(lat, v_fixed, A, alpha_guess, gamma_guess)[0]
            and not is_symmetric(lat, v_fixed, A, sol.alpha_eff, sol.circulation)[0]
        ):
            np.savez_compressed(
                out,
                v_fixed=v_fixed,
                influence=A,
                speed=speed,
                alpha_guess=alpha_guess,
                gamma_guess=gamma_guess,
                alpha_kin=alpha_kin(),
            )
            raise Found
        return sol

    step.solve_step = watched
    path = ROOT / "rigs" / "departure_symmetric.toml"
    rig, _ = load_flight_rig(path)
    rig = override(rig, {"stall_model": "spread", "separation": "static"})
    try:
        run_flight(
            load_specimen(ROOT / "specimens" / "yankee.toml").with_split_panels("wing", 2),
            rig.maneuver(maneuver_name(path)),
            solver_options(rig),
        )
    except Found:
        print(f"wrote {out}")
        return
    raise SystemExit("the flight stayed mirror-symmetric")


if __name__ == "__main__":
    main()
