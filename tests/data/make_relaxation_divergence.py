"""Write `relaxation_divergence.npz`: the state in which Newton left a step of the tip-resolving
basic wing's forced roll (specimens/basic_wing_tips.toml, 36 panels) at 24 deg under the spread
stall model (2 cycles of 20 steps per cycle, the main job's rig otherwise), where the relaxation
fallback of `tunnel.aero.lifting_line._relax` is first called: the step's inputs (v_fixed, the
influence, the reference speed) and Newton's circulation (over 1/2 c v_ref) and angles.  From
there the classical iteration diverges (measured: residual 2.1e-3 at the start, 4.2 after 100
sweeps).  Run from the repository root: ``python tests/data/make_relaxation_divergence.py``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from tunnel.aero import lifting_line  # noqa: E402
from tunnel.aero.options import SolverOptions  # noqa: E402
from tunnel.io.toml import load_specimen  # noqa: E402
from tunnel.rigs.runs import OscillationParameters, run_oscillation  # noqa: E402


class Found(Exception):
    pass


def main() -> None:
    out = Path(__file__).parent / "relaxation_divergence.npz"
    relax = lifting_line._relax

    def watched(ev, system, state, iterations, which, n_iter, omega):
        g, alpha, f1, f2, aux, res = state
        c = which[:1]
        np.savez_compressed(
            out, v_fixed=ev.v_fixed[c], influence=ev.A[c], speed=ev.v_ref[c], g=g[c], alpha=alpha[c], residual=res[c]
        )
        raise Found

    lifting_line._relax = watched
    spec = load_specimen(ROOT / "specimens" / "basic_wing_tips.toml")
    params = OscillationParameters(kind="roll-osc", alpha_deg=np.array([24.0]), cycles=2, steps_per_cycle=20)
    try:
        run_oscillation(spec, params, SolverOptions(stall_model="spread"))
    except Found:
        print(f"wrote {out}")
        return
    finally:
        lifting_line._relax = relax
    raise SystemExit("the relaxation was never called")


if __name__ == "__main__":
    main()
