"""The cost of a roll step against the panel count, stall model and flow regime.

    python benchmarks/step_cost.py [--panels 8,16,32,64,128] [--tips] [--specimen TOML] [--alpha 4,24]
                                   [--models paper,spread,spread+memory] [--steps 120] [--cycles 2]
                                   [--json FILE] [--rule search|transient]

The basic wing (specimens/basic_wing.toml) at ``panels`` uniform panels across the span (``--tips``:
then the panels within 0.4 chord of each tip halved, as specimens/basic_wing_tips.toml does: 16 per
half gives 36, 32 per half 72), or a specimen (``--specimen``), in the default roll rig (15 deg,
0.3 Hz) for ``cycles`` cycles (two; the default rig's is three) of ``steps`` steps at each mean
angle, one angle per run (so a run's cost is that angle's).  For each model, mesh and angle: the
wall and the process's CPU time per step of the time loop (`tunnel.rigs.runs.run_oscillation`, in
process, the kernels compiled or loaded beforehand by a 16-step run of the same model and mesh at
each angle, so that a kernel only post-stall steps call, the transient rule's, is loaded too, and
the children that compile kernels beside a first run awaited), the mean Newton iterations per
step, those of the first step (the impulsive start's solve, which the run's steps share) and the
share of steps that needed a fallback (iterations above the first pass's budget).  ``--rule``: the
rule for the solution a step takes where its branch ends (``TUNNEL_BRANCH_RULE``,
`tunnel.aero.recovery.branch_rule`; default: the environment's, else each model's own: the
search for the paper model, the transient for the spread model).  Speed is never
asserted; the machine is shared: compare rows of the same run.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.wings import with_half_span_edges  # noqa: E402
from tunnel.aero import kernels  # noqa: E402
from tunnel.aero.geometry import discretize  # noqa: E402
from tunnel.aero.options import SolverOptions  # noqa: E402
from tunnel.aero.recovery import branch_rule  # noqa: E402
from tunnel.io.toml import load_specimen, panel_edges  # noqa: E402
from tunnel.rigs.runs import OscillationParameters, run_oscillation  # noqa: E402

MODELS = {
    "paper": SolverOptions(),
    "spread": SolverOptions(stall_model="spread"),
    "spread+memory": SolverOptions(stall_model="spread", separation="memory"),
}

#: basic_wing_tips.toml's tip refinement (tip chords)
TIP_CHORDS = 0.4


def wing(panels: int, tips: bool):
    """The basic wing with ``panels`` uniform panels across the span (and its tips refined)."""
    spec = with_half_span_edges(
        load_specimen(ROOT / "specimens" / "basic_wing.toml"), panel_edges(panels // 2, "uniform", "mirrored")
    )
    if tips:
        spec = spec.with_surface(0, spec.surfaces[0].with_tips_refined(TIP_CHORDS))
    return spec


def one(spec, options: SolverOptions, alpha: float, steps: int, cycles: int = 2) -> dict:
    """Time per step, iterations per step and fallback share of ``cycles`` cycles at ``alpha``."""
    params = OscillationParameters(
        "roll-osc", alpha_deg=np.array([alpha]), cycles=cycles, steps_per_cycle=steps, discard_cycles=1
    )
    t, cpu = time.perf_counter(), time.process_time()
    run = run_oscillation(spec, params, options)
    wall, cpu = time.perf_counter() - t, time.process_time() - cpu
    its = np.asarray(run.cases[0].solver["iterations"], dtype=float)
    conv = np.asarray(run.cases[0].solver["converged"], dtype=bool)
    return {
        "s_per_step": wall / its.size,
        "cpu_s_per_step": cpu / its.size,
        "iterations_mean": float(its.mean()),
        "iterations_first": int(its[0]),
        "fallback_share": float(np.mean(its > options.max_newton)),
        "converged_share": float(conv.mean()),
    }


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--panels", default="8,16,32,64,128", help="panels across the span (even), comma-separated")
    ap.add_argument("--tips", action="store_true", help="halve the panels within 0.4 chord of each tip")
    ap.add_argument(
        "--specimen", default=None, help="a specimen TOML instead of the basic wing (--panels, --tips unused)"
    )
    ap.add_argument("--alpha", default="4,24", help="mean angles [deg], comma-separated (below, above the stall)")
    ap.add_argument("--models", default=",".join(MODELS), help="comma-separated: " + ", ".join(MODELS))
    ap.add_argument("--steps", type=int, default=120, help="steps per cycle (the default rig's 120)")
    ap.add_argument("--cycles", type=int, default=2, help="cycles, the first discarded (the default rig's 3)")
    ap.add_argument("--json", default=None, help="write the rows to this JSON file")
    ap.add_argument("--rule", default=None, choices=("search", "transient"), help="TUNNEL_BRANCH_RULE for the runs")
    a = ap.parse_args(argv)
    if a.rule is not None:
        os.environ["TUNNEL_BRANCH_RULE"] = a.rule
    rows = []
    meshes = [None] if a.specimen else [int(x) for x in a.panels.split(",")]
    for p in meshes:
        spec = load_specimen(a.specimen) if p is None else wing(p, a.tips)
        n = discretize(spec).n_panels
        for name in a.models.split(","):
            opts = MODELS[name]
            angles = [float(x) for x in a.alpha.split(",")]
            for alpha in angles:  # compile and warm, at every angle: the kernels a post-stall run loads too
                one(spec, opts, alpha, 8)
            # the kernels a first run compiles in children beside it: until one is saved the run
            # takes its numpy code (the loads, the relaxation), numpy's time in the measured run
            kernels.await_every_compiled()
            for alpha in angles:
                r = dict(panels=n, model=name, alpha=alpha, rule=branch_rule(opts))
                r.update(one(spec, opts, alpha, a.steps, a.cycles))
                rows.append(r)
                print(
                    f"{n:4d} {name:14s} {r['rule']:9s} {alpha:5.1f}  {1e3 * r['s_per_step']:9.2f} ms/step "
                    f"(cpu {1e3 * r['cpu_s_per_step']:8.2f})  "
                    f"{r['iterations_mean']:7.1f} it/step (first {r['iterations_first']})  "
                    f"fallback {100 * r['fallback_share']:5.1f} %  "
                    f"converged {100 * r['converged_share']:5.1f} %",
                    flush=True,
                )
    if a.json:
        Path(a.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
