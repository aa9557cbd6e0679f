"""Compile the solver's kernels before the test workers start: ``python .ci/warm_kernels.py GROUP``.

A fresh clone has no kernel cache.  Without one, each of the two test workers (and each
command-line subprocess that starts before the cache is written) compiles the kernels it
meets for itself, so most of them are compiled twice over.  .ci/run starts the two groups
here side by side with the type check: the kernels of the paper's model and of the rigs
(``paper``), and those of the other stall models and the separation memory (``stall``).
The runs are tiny: numba compiles per argument type, not per size; the only sizes that
matter are those that choose the threaded kernels (``tunnel.aero.kernels.parallel_worth``).
"""

from __future__ import annotations

import sys
import time
import warnings
from pathlib import Path

import tunnel

ROOT = Path(__file__).resolve().parents[1]
SPEC = {name: ROOT / "specimens" / f"{name}.toml" for name in ("basic_wing", "basic_wing_tips", "yankee")}
ROLL = {"cycles": 2, "steps_per_cycle": 16}
GROUPS = {
    "paper": [
        ("basic_wing", "roll-osc", {"alpha_deg": [0.0, 20.0], **ROLL}),
        # the threaded step and Newton kernels (``threaded``: the size thresholds set aside)
        ("basic_wing", "roll-osc", {"alpha_deg": list(range(0, 42, 2)), **ROLL, "threaded": True}),
        ("basic_wing", "pitch-osc", {"alpha_deg": [0.0, 20.0], **ROLL}),
        ("basic_wing", "static", {"alpha_deg": [0.0, 20.0]}),
        ("yankee", "static", {"alpha_deg": [0.0, 20.0]}),
        ("yankee", ROOT / "rigs" / "departure_seeded.toml", {"duration": 0.05}),
    ],
    "stall": [
        ("basic_wing_tips", "roll-osc", {"alpha_deg": [20.0], **ROLL, "stall_model": "spread"}),
        ("basic_wing_tips", "roll-osc", {"alpha_deg": [20.0], **ROLL, "stall_model": "spread", "separation": "memory"}),
        ("basic_wing", "roll-osc", {"alpha_deg": [20.0], **ROLL, "separation": "memory"}),
        ("basic_wing", "roll-osc", {"alpha_deg": [20.0], **ROLL, "stall_model": "regularised"}),
        ("basic_wing", "roll-osc", {"alpha_deg": [20.0], **ROLL, "stall_model": "regularised", "separation": "memory"}),
    ],
}


def main(group: str) -> None:
    from tunnel.aero import kernels, lifting_line

    t0 = time.perf_counter()
    warnings.simplefilter("ignore")
    if group == "paper":
        kernels.warm_up()  # the induction kernels that tests call directly
    worth = kernels.parallel_worth
    for name, rig, overrides in GROUPS[group]:
        threaded = overrides.pop("threaded", False)
        choose = (lambda work, threshold: True) if threaded else worth
        kernels.parallel_worth = lifting_line.parallel_worth = choose
        tunnel.run(tunnel.load_specimen(SPEC[name]), str(rig), **overrides)
    kernels.parallel_worth = lifting_line.parallel_worth = worth
    print(f"kernels ({group}) compiled or loaded in {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main(sys.argv[1])
