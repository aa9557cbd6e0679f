"""The cost of a free flight's steps past the stall against its steps before it.

    python benchmarks/flight_cost.py [--specimen specimens/yankee_predict.toml]
                                     [--maneuver rigs/departure_seeded.toml] [--duration 6]
                                     [--models paper,spread,spread+memory] [--json FILE]

Each model flies the maneuver in this process (`tunnel.run`, the kernels loaded beforehand by a
0.3-s flight of the same model, and the children that compile kernels beside a first run
awaited), with the wall time of every step taken from the run's progress callback.  The flight's
steps are split at its stall penetration (the first step with a stalled panel, ``panels/stalled``):
the steps before it (the start's solve, step 0, left out) and the steps from it on, each with its
mean wall time and Newton iterations; the ratio is issue 29's item 2 for a flight ("no post-stall
roll or flight needs more than 3x the per-step cost of the same run below the stall").  The
models are set explicitly (``stall_model``, ``separation``), over a specimen's ``[model]``.  Speed
is never asserted; the machine is shared: compare rows of the same run.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import tunnel  # noqa: E402
from tunnel.aero import kernels  # noqa: E402

MODELS = {
    "paper": {"stall_model": "paper", "separation": "static"},
    "spread": {"stall_model": "spread", "separation": "static"},
    "spread+memory": {"stall_model": "spread", "separation": "memory"},
}


def one(specimen: str, maneuver: str, duration: float, model: dict) -> dict:
    """The flight's steps before and past its stall penetration: mean wall time and iterations."""
    tunnel.run(tunnel.prepare(specimen, maneuver, duration=0.3, **model))  # the kernels loaded or compiled
    kernels.await_every_compiled()
    prepared = tunnel.prepare(specimen, maneuver, duration=duration, **model)
    stamps: list[float] = []
    start = time.perf_counter()
    record = tunnel.run(prepared, progress=lambda done, total: stamps.append(time.perf_counter())).record
    case = record.cases[0]
    wall = np.diff(np.array([start, *stamps]))
    stalled = np.asarray(case.panels["stalled"])
    stalled = stalled.reshape(stalled.shape[0], -1).any(axis=1)
    its = np.asarray(case.solver["iterations"], dtype=float)
    n = min(wall.size, stalled.size)
    k = int(np.argmax(stalled[:n])) if stalled[:n].any() else n
    return {
        "steps": n,
        "steps_below": k - 1,
        "ms_below": 1e3 * float(wall[1:k].mean()),
        "iterations_below": float(its[1:k].mean()),
        "steps_past": n - k,
        "ms_past": 1e3 * float(wall[k:n].mean()) if k < n else float("nan"),
        "iterations_past": float(its[k:n].mean()) if k < n else float("nan"),
        "converged_share": float(np.mean(case.solver["converged"])),
    }


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--specimen", default="specimens/yankee_predict.toml")
    ap.add_argument("--maneuver", default="rigs/departure_seeded.toml")
    ap.add_argument("--duration", type=float, default=6.0, help="flight time [s]")
    ap.add_argument("--models", default=",".join(MODELS), help="comma-separated: " + ", ".join(MODELS))
    ap.add_argument("--json", default=None, help="write the rows to this JSON file")
    a = ap.parse_args(argv)
    rows = []
    for name in a.models.split(","):
        r = {"model": name, **one(a.specimen, a.maneuver, a.duration, MODELS[name])}
        rows.append(r)
        print(
            f"{name:14s} before the stall {r['steps_below']:4d} steps {r['ms_below']:7.2f} ms "
            f"({r['iterations_below']:6.1f} it)   past {r['steps_past']:4d} steps {r['ms_past']:7.2f} ms "
            f"({r['iterations_past']:6.1f} it)   ratio {r['ms_past'] / r['ms_below']:5.2f}   "
            f"converged {100 * r['converged_share']:5.1f} %",
            flush=True,
        )
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
