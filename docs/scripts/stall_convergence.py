"""Mesh convergence above the stall, paper and regularised stall models (docs/validation.md, section 8).

Run from the repository root:

    python docs/scripts/stall_convergence.py static [--model paper|regularised]
    python docs/scripts/stall_convergence.py roll [--model ...] [--cycles 2] [--steps 60] [--panels 16 32 64]
    python docs/scripts/stall_convergence.py cells [--model ...]

The basic wing with uniform panels (8 / 16 / 32 / 64 across the span), everything
else as the main job (rigs/roll_osc.toml, rigs/static.toml: 103 ft/s, sea level,
wake 8 chords, far-wake closure); the roll runs are shortened to ``--cycles``
cycles of ``--steps`` steps (the first cycle discarded).  Each part prints a
Markdown table and writes its figure to docs/figures/.

- static: the up-sweep CL from 0 to 30 deg (continuation from 0 deg), and the
  largest difference between successive panel counts;
- roll: Clp + Clbetadot sin(alpha) from 0 to 40 deg at 16 / 32 / 64 panels;
- cells: the stall cells (runs of adjacent panels past the section's cl_max
  angle) of the static up-sweep at 16, 20 and 30 deg, their count and widths in
  chords, next to the lifting-line stall-cell spacing lambda = pi c |cl'| / 4
  (docs/theory.md section 2) with the section's steepest and mean post-stall slope.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from tunnel.geometry import discretize  # noqa: E402
from tunnel.io.toml import load_specimen  # noqa: E402
from tunnel.runs import OscillationParameters, StaticParameters, run_oscillation, run_static  # noqa: E402
from tunnel.options import SolverOptions  # noqa: E402

FIG = ROOT / "docs" / "figures"


def refined(spec, n_panels):
    s = spec.surfaces[0]
    n_half = n_panels // 2
    return spec.with_surface(0, dataclasses.replace(s, stations=np.linspace(0, 1, n_half + 1),
                                                    chords=np.full(2 * n_half, s.chords[0]),
                                                    sections=(s.sections[0],) * (2 * n_half)))


def _spec():
    return load_specimen(ROOT / "specimens" / "basic_wing.toml")


def _static(model, n_panels, alpha):
    spec = refined(_spec(), n_panels)
    return spec, run_static(spec, StaticParameters(alpha_deg=alpha, direction="up"), SolverOptions(stall_model=model))


def _table(header, alpha, columns, fmt):
    print("| alpha deg | " + " | ".join(header) + " |")
    print("|---|" + "---|" * len(header))
    for i, a in enumerate(alpha):
        print(f"| {a:g} | " + " | ".join(fmt(col[i]) for col in columns) + " |")


def static(model):
    import matplotlib.pyplot as plt

    alpha = np.arange(0.0, 31.0, 1.0)
    counts = (8, 16, 32, 64)
    cls, flags = {}, {}
    for n in counts:
        t = time.time()
        _, run = _static(model, n, alpha)
        cls[n] = run.reduction["CL"]
        flags[n] = np.array([c.attrs["converged"] for c in run.cases])
        print(f"# {n} panels: {time.time() - t:.0f} s, {np.sum(~flags[n])} unconverged", file=sys.stderr)
    print(f"Static up-sweep CL, basic wing, `--stall-model {model}` (* = unconverged)\n")
    cols = [[f"{v:.4f}" + ("" if ok else "*") for v, ok in zip(cls[n], flags[n])] for n in counts]
    diffs = [np.abs(cls[b] - cls[a]) for a, b in zip(counts[:-1], counts[1:])]
    cols += [[f"{d:.4f}" for d in dd] for dd in diffs]
    _table([f"{n} panels" for n in counts] + [f"|{a}-{b}|" for a, b in zip(counts[:-1], counts[1:])],
           alpha, cols, str)
    print("\nlargest differences: " + ", ".join(f"{a} -> {b}: {np.max(d):.4f} (at {alpha[np.argmax(d)]:g} deg)"
                                                for (a, b), d in zip(zip(counts[:-1], counts[1:]), diffs)))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for n in counts:
        ax.plot(alpha, cls[n], marker=".", label=f"{n} panels")
    ax.set_xlabel("alpha [deg]")
    ax.set_ylabel("CL")
    ax.set_title(f"Basic wing, static up-sweep, {model} stall model")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(FIG / f"stall_static_{model}.png", dpi=100)


def roll(model, cycles, steps, counts=(16, 32, 64)):
    import matplotlib.pyplot as plt

    alpha = np.arange(0.0, 41.0, 2.0)
    vals, flags = {}, {}
    for n in counts:
        t = time.time()
        run = run_oscillation(refined(_spec(), n), OscillationParameters(kind="roll-osc", alpha_deg=alpha,
                                                                          cycles=cycles, steps_per_cycle=steps),
                              SolverOptions(stall_model=model))
        vals[n] = run.reduction["Clp_plus_Clbetadot_sin_alpha"]
        flags[n] = np.array([c.attrs["converged"] for c in run.cases])
        print(f"# {n} panels: {time.time() - t:.0f} s, {np.sum(~flags[n])} cases with unconverged steps",
              file=sys.stderr)
    print(f"Roll oscillation Clp + Clbetadot sin(alpha), basic wing, `--stall-model {model}`, "
          f"{cycles} cycles of {steps} steps (* = a step unconverged)\n")
    cols = [[f"{v:+.3f}" + ("" if ok else "*") for v, ok in zip(vals[n], flags[n])] for n in counts]
    diffs = [np.abs(vals[b] - vals[a]) for a, b in zip(counts[:-1], counts[1:])]
    cols += [[f"{d:.3f}" for d in dd] for dd in diffs]
    _table([f"{n} panels" for n in counts] + [f"|{a}-{b}|" for a, b in zip(counts[:-1], counts[1:])],
           alpha, cols, str)
    print("\nlargest differences: " + ", ".join(f"{a} -> {b}: {np.max(d):.3f} (at {alpha[np.argmax(d)]:g} deg)"
                                                for (a, b), d in zip(zip(counts[:-1], counts[1:]), diffs)))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for n in counts:
        ax.plot(alpha, vals[n], marker="o", label=f"{n} panels")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("alpha0 [deg]")
    ax.set_ylabel("Clp + Clbetadot sin(alpha)")
    ax.set_title(f"Basic wing, forced roll, {model} stall model")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(FIG / f"stall_roll_{model}-{'-'.join(map(str, counts))}.png", dpi=100)


def cell_runs(stalled):
    """(start, length) of each run of adjacent stalled panels."""
    runs, i, n = [], 0, len(stalled)
    while i < n:
        if stalled[i]:
            j = i
            while j < n and stalled[j]:
                j += 1
            runs.append((i, j - i))
            i = j
        else:
            i += 1
    return runs


def spacing():
    """The lifting-line stall-cell spacing pi c |cl'| / 4 for the section's steepest and
    mean negative slope (between cl_max and the end of the drop)."""
    spec = _spec()
    section = next(iter(spec.sections.values()))
    a = np.radians(np.arange(10.0, 30.0, 0.01))
    cl, dcl, _, _ = section.evaluate(a)
    neg = dcl < 0
    steep = -np.min(dcl)
    lo, hi = a[neg][0], a[neg][-1]
    mean = -(section.evaluate(hi)[0] - section.evaluate(lo)[0]) / (hi - lo)
    return steep, float(mean), math.degrees(lo), math.degrees(hi)


def cells(model):
    steep, mean, lo, hi = spacing()
    c = 4.0
    print(f"Section: dcl/dalpha < 0 from {lo:.1f} to {hi:.1f} deg; steepest {steep:.2f}/rad, mean {mean:.2f}/rad; "
          f"spacing pi c |cl'|/4 = {math.pi * steep / 4:.1f} c (steepest), {math.pi * mean / 4:.1f} c (mean); "
          f"span 6.1 c\n")
    print(f"Stall cells of the static up-sweep, `--stall-model {model}` (runs of adjacent panels past cl_max; "
          f"widths in chords, left to right)\n")
    print("| alpha deg | panels | cells | widths [c] |")
    print("|---|---|---|---|")
    for n in (8, 16, 32, 64):
        spec, run = _static(model, n, np.arange(0.0, 31.0, 1.0))
        lat = discretize(spec)
        stall = next(iter(spec.sections.values())).alpha_stall_pos
        for case in run.cases:
            a = case.attrs["alpha_deg"]
            if a not in (16.0, 20.0, 30.0):
                continue
            st = np.radians(case.panels["alpha_eff_deg"][-1]) > stall
            runs = cell_runs(st)
            widths = [float(np.sum(lat.width[s:s + k])) / c for s, k in runs]
            print(f"| {a:g} | {n} | {len(runs)} | " + ", ".join(f"{w:.2f}" for w in widths) + " |")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("part", choices=("static", "roll", "cells"))
    p.add_argument("--model", default="regularised", choices=("paper", "regularised"))
    p.add_argument("--cycles", type=int, default=2)
    p.add_argument("--steps", type=int, default=60)
    p.add_argument("--panels", type=int, nargs="+", default=[16, 32, 64], help="roll: panel counts")
    a = p.parse_args()
    if a.part == "static":
        static(a.model)
    elif a.part == "roll":
        roll(a.model, a.cycles, a.steps, tuple(a.panels))
    else:
        cells(a.model)


if __name__ == "__main__":
    main()
