"""Separation with memory in the step (docs/validation.md section 10, "Separation with memory").

Run from the repository root:

    python docs/scripts/separation_memory.py loops
    python docs/scripts/separation_memory.py roll [--panels 8 32] [--cycles 2] [--steps 60]
        [--models paper regularised spread] [--refine-tips C]
    python docs/scripts/separation_memory.py flights [--model paper|regularised|spread]

- loops: the 2-D limit.  The elliptic AR 100 wing of docs/validation.md section 2
  (4 panels per half, whole span 100 chords, core 0) with the basic wing's section
  (NACA 64(2)-415) in pitch about its quarter chord, 15 +- 10 deg at
  k = omega c / 2V = 0.05, 0.1 and 0.2 (60 steps a cycle, 3 cycles, the last kept;
  8-chord wake), with the table (`--separation static`) and with memory.  Prints the
  root panel's largest cl against the static cl_max, its loop area in the
  (alpha_eff, cl) plane, the largest distance above and below the static curve through
  the drop (16-19 deg), and the wing's largest CL; draws the loops
  (docs/figures/separation_memory_loops.png).
- roll: paper Fig. 6, Clp + Clbetadot sin(alpha) of the basic wing in forced roll (the
  main job's rig, rigs/roll_osc.toml: 0-40 deg, 15 deg, 0.3 Hz) shortened to ``--cycles``
  cycles of ``--steps`` steps (the first cycle discarded), at the paper's 8 panels and at
  uniform panels (`stall_convergence.refined`), for the paper, the regularised or the spread
  stall model with and without memory (``--models``); draws
  docs/figures/separation_memory_roll-<models>-<panels>.png.
- flights: the four departure scenarios of docs/validation.md section 7
  (`flight_stall_models.py`'s specimens, maneuvers and summaries) at 8 wing panels, with
  and without memory.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "docs" / "scripts"))

from tunnel.aero.options import SolverOptions  # noqa: E402
from tunnel.io.toml import load_specimen  # noqa: E402
from tunnel.rigs.runs import OscillationParameters, run_oscillation  # noqa: E402

FIG = ROOT / "docs" / "figures"
SEPARATIONS = ("static", "memory")


def _two_d(k, separation, steps=60, cycles=3):
    from tests.wings import elliptic_wing
    from tunnel.aero.model import build_model
    from tunnel.rigs.march import Prescribed, march
    from tunnel.rigs.motions import PitchOscillation
    from tunnel.sections.files import read_section_csv

    sec = read_section_csv(ROOT / "specimens" / "sections" / "naca_64_2-415.csv", "naca_64_2_415")
    spec = elliptic_wing(100.0, 4, span=100.0, section=sec)
    aero = build_model(spec, SolverOptions(core_radius=0.0, separation=separation), 1.0, 1.0)
    omega = 2 * k / spec.reference_chord
    rig = PitchOscillation(np.radians(np.array([15.0])), np.radians(10.0), omega, 1.0)
    dt = 2 * math.pi / omega / steps
    hist = march(Prescribed(aero, rig, dt, 1.0), np.arange(cycles * steps + 1) * dt)
    last = slice((cycles - 1) * steps, None)
    alpha_geo = np.array([math.atan2(p.velocity[0, 2], p.velocity[0, 0]) for p in hist.poses])[last]
    return (
        aero,
        hist.alpha_eff[last, 0, 4],
        hist.cl[last, 0, 4],
        alpha_geo,
        hist.coefficients["CL"][last, 0],
        bool(hist.converged.all()),
    )


def loops():
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
    print("2-D limit: elliptic AR 100, NACA 64(2)-415, pitch 15 +- 10 deg, root panel (cl_max static 1.65)\n")
    print(
        "| k | separation | cl max | loop area [rad] | max above static, 16-19 deg up | "
        "max below static, 16-19 deg down | wing CL max | converged |"
    )
    print("|---|---|---|---|---|---|---|---|")
    grid = np.radians(np.linspace(4.0, 26.0, 441))
    for k, colour in ((0.05, "tab:green"), (0.1, "tab:blue"), (0.2, "tab:red")):
        for sep in SEPARATIONS:
            aero, a, cl, ag, CL, ok = _two_d(k, sep)
            st = aero.sections.evaluate(0, a)[0]
            up = np.gradient(a) > 0
            band = (np.degrees(a) > 16.0) & (np.degrees(a) < 19.0)
            area = float(np.sum(0.5 * (cl[1:] + cl[:-1]) * np.diff(a)))
            above = np.max((cl - st)[band & up]) if np.any(band & up) else math.nan
            below = np.max((st - cl)[band & ~up]) if np.any(band & ~up) else math.nan
            print(
                f"| {k:g} | {sep} | {cl.max():.3f} | {area:+.3f} | {above:+.3f} | {below:+.3f} | "
                f"{CL.max():.3f} | {ok} |",
                flush=True,
            )
            style = "-" if sep == "memory" else ":"
            if sep == "memory":
                ax1.plot(np.degrees(a), cl, style, color=colour, label=f"memory, k = {k:g}")
            ax2.plot(np.degrees(ag), CL, style, color=colour, label=f"{sep}, k = {k:g}")
    ax1.plot(np.degrees(grid), aero.sections.evaluate(0, grid)[0], "k-", lw=1.5, label="table (static)")
    ax1.set_xlabel("alpha_eff [deg] (root panel)")
    ax1.set_ylabel("section cl")
    ax1.set_title("Section loop: memory against the table")
    ax2.set_xlabel("alpha [deg]")
    ax2.set_ylabel("CL")
    ax2.set_title("Wing CL: memory (solid) and table (dotted)")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Elliptic AR 100, NACA 64(2)-415, pitch 15 +- 10 deg about c/4")
    fig.tight_layout()
    fig.savefig(FIG / "separation_memory_loops.png", dpi=100)


def roll(panels, cycles, steps, models=("paper", "regularised"), refine_tips=None):
    import matplotlib.pyplot as plt
    from stall_convergence import refined, tip_refined

    alpha = np.arange(0.0, 41.0, 2.0)
    base = load_specimen(ROOT / "specimens" / "basic_wing.toml")
    rows = [(m, s) for m in models for s in SEPARATIONS]
    vals = {}
    for n in panels:
        spec = base if n == 8 else refined(base, n) if refine_tips is None else tip_refined(base, n, refine_tips)
        for model, sep in rows:
            t = time.time()
            run = run_oscillation(
                spec,
                OscillationParameters(kind="roll-osc", alpha_deg=alpha, cycles=cycles, steps_per_cycle=steps),
                SolverOptions(stall_model=model, separation=sep),
            )
            flags = np.array([c.attrs["converged"] for c in run.cases])
            vals[n, model, sep] = (run.reduction["Clp_plus_Clbetadot_sin_alpha"], flags)
            print(
                f"# {n} panels, {model}, {sep}: {time.time() - t:.0f} s, {np.sum(~flags)} cases with "
                "unconverged steps: " + " ".join(f"{v:+.3f}" for v in vals[n, model, sep][0]),
                file=sys.stderr,
                flush=True,
            )
    print(
        f"Roll oscillation Clp + Clbetadot sin(alpha), basic wing, {cycles} cycles of {steps} steps"
        + ("" if refine_tips is None else f", the panels within {refine_tips:g} c of the tips halved (`tip_refined`)")
        + " (* = a step unconverged)\n"
    )
    keys = [(n, m, s) for n in panels for m, s in rows]
    header = [f"{n}, {m}, {s}" for n, m, s in keys]
    print("| alpha deg | " + " | ".join(header) + " |")
    print("|---|" + "---|" * len(keys))
    for i, a in enumerate(alpha):
        cells = [f"{vals[k][0][i]:+.3f}" + ("" if vals[k][1][i] else "*") for k in keys]
        print(f"| {a:g} | " + " | ".join(cells) + " |")
    fig, axes = plt.subplots(1, len(panels), figsize=(6 * len(panels), 4.5), squeeze=False)
    for ax, n in zip(axes[0], panels):
        for model, sep in rows:
            colour = {"paper": "tab:blue", "regularised": "tab:red", "spread": "tab:green"}[model]
            ax.plot(
                alpha,
                vals[n, model, sep][0],
                "-" if sep == "memory" else ":",
                marker="o",
                ms=3,
                color=colour,
                label=f"{model}, {sep}",
            )
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_xlabel("alpha0 [deg]")
        ax.set_ylabel("Clp + Clbetadot sin(alpha)")
        ax.set_title(f"Basic wing, forced roll, {n} panels")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    tips = "" if refine_tips is None else f"-tips{refine_tips:g}"
    fig.savefig(FIG / f"separation_memory_roll-{'-'.join(models)}-{'-'.join(map(str, panels))}{tips}.png", dpi=100)


def flights(model):
    from flight_stall_models import SCENARIOS, mush, outcome

    from tunnel.config.rigs import override, solver_options
    from tunnel.flight.free_flight import run_flight
    from tunnel.io.maneuver import load_flight_rig, maneuver_name

    print("| scenario | stall model | separation | t_stall s | roll | alpha | unconverged steps |")
    print("|---|---|---|---|---|---|---|")
    for label, spec_name, man_name in SCENARIOS:
        for sep in SEPARATIONS:
            t = time.time()
            spec = load_specimen(ROOT / "specimens" / f"{spec_name}.toml")
            path = ROOT / "rigs" / f"{man_name}.toml"
            rig, _ = load_flight_rig(path)
            rig = override(rig, {"stall_model": model, "separation": sep})
            run = run_flight(spec, rig.maneuver(maneuver_name(path)), solver_options(rig))
            case = run.cases[0]
            print(
                f"| {label} | {model} | {sep} | {case.attrs['t_stall']:.2f} | {outcome(case)} | "
                f"{mush(case)} | {case.attrs['unconverged_steps']} |",
                flush=True,
            )
            print(f"# {label} {sep}: {time.time() - t:.0f} s", file=sys.stderr, flush=True)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("part", choices=("loops", "roll", "flights"))
    p.add_argument("--panels", type=int, nargs="+", default=[8, 32], help="roll: panel counts")
    p.add_argument("--cycles", type=int, default=2)
    p.add_argument(
        "--refine-tips",
        type=float,
        default=None,
        help="roll: the meshes above 8 panels with their panels within this distance of the tips "
        "halved [chords] (`tip_refined`)",
    )
    p.add_argument("--steps", type=int, default=60)
    p.add_argument("--model", default="paper", choices=("paper", "regularised", "spread"), help="flights: stall model")
    p.add_argument(
        "--models",
        nargs="+",
        default=["paper", "regularised"],
        choices=("paper", "regularised", "spread"),
        help="roll: stall models",
    )
    args = p.parse_args()
    if args.part == "loops":
        loops()
    elif args.part == "roll":
        roll(args.panels, args.cycles, args.steps, tuple(args.models), args.refine_tips)
    else:
        flights(args.model)


if __name__ == "__main__":
    main()
