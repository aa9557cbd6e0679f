"""Mesh convergence above the stall, paper, regularised and spread stall models (docs/validation.md, section 10).

Run from the repository root:

    python docs/scripts/stall_convergence.py static [--model paper|regularised|spread] [--separation static|memory]
        [--increment 1]
    python docs/scripts/stall_convergence.py roll [--model ...] [--separation ...] [--cycles 2] [--steps 60]
        [--panels 16 32 64] [--alpha 0 2 ... 40] [--refine-tips C]
    python docs/scripts/stall_convergence.py cells [--model ...]
    python docs/scripts/stall_convergence.py branches [--model ...]
    python docs/scripts/stall_convergence.py fold [--model ...]
    python docs/scripts/stall_convergence.py steps [--model ...] [--panels 32 64]
    python docs/scripts/stall_convergence.py patterns [--model ...] [--panels 32]
    python docs/scripts/stall_convergence.py tips [--model ...] [--separation ...] [--panels 32 64] [--alpha 34 36 38]
    python docs/scripts/stall_convergence.py tipzone [--model ...] [--panels 32 64 128 256] [--alpha 34 36 38]
    python docs/scripts/stall_convergence.py tiprefine [--model ...] [--panels 32 64] [--alpha 34 36 38]
        [--tip-chords 0.2 0.4 0.8]
    python docs/scripts/stall_convergence.py settled [--model ...] [--separation ...] [--cycles 12]
        [--discard 4] [--steps 60] [--panels 16 32 64] [--alpha 16 18 20] [--seeds 0 5]

The basic wing with uniform panels (8 / 16 / 32 / 64 across the span), everything
else as the main job (rigs/roll_osc.toml, rigs/static.toml: 103 ft/s, sea level,
wake 8 chords, far-wake closure); the roll runs are shortened to ``--cycles``
cycles of ``--steps`` steps (the first cycle discarded).  Each part prints a
Markdown table and writes its figure to docs/figures/.

- static: the up-sweep CL from 0 to 30 deg (continuation from 0 deg), and the
  largest difference between successive panel counts;
- roll: Clp + Clbetadot sin(alpha) from 0 to 40 deg at 16 / 32 / 64 panels (``--refine-tips C``:
  each mesh with its panels within C chords of the tips halved, `tip_refined`);
- cells: the stall cells (runs of adjacent panels past the section's cl_max
  angle) of the static up-sweep at 16, 20 and 30 deg, their count and widths in
  chords, next to the lifting-line stall-cell spacing lambda = pi c |cl'| / 4
  (docs/theory.md section 2) with the section's steepest and mean post-stall slope;
- branches: every static branch at 32 panels from 14 to 20 deg (`tunnel.rigs.branches.map_branches`:
  count, stable, symmetric, CL range), then each stable 32-panel branch as the
  starting guess of a 64-panel steady solve (its angles on the two panels that
  halve each panel): does it converge, does it keep its stall pattern in space,
  and how far does its CL move (the branch's own mesh convergence);
- fold: where the up-sweep leaves the attached branch, from a 0.1-deg sweep
  from 12 to 16 deg at 8 / 16 / 32 / 64 panels: the last angle with every
  panel at or below the section's cl_max angle, and the largest alpha_eff there;
- patterns: the up-sweep's stall pattern at each whole degree 14..30 at one panel
  count (default 32), a character per panel;
- steps: the up-sweep's CL at the whole degrees 14..30 when the sweep advances in
  increments of 1, 0.5, 0.25, 0.1 and 0.05 deg, at each panel count;
- tips: the forced roll at ``--alpha`` (34 36 38) and ``--panels`` (32 64): where along the span
  the damping's in-phase moment sits, and what the three tip panels' angles do over the cycle
  (`tips`);
- tipzone: the static attached zone at the tip at ``--alpha`` (34 36 38) and ``--panels``
  (32 64 128 256): its width in panels and chords, each finer mesh solved from the coarser
  one's solution (`tipzone`);
- tiprefine: the forced roll at ``--alpha`` (34 36 38) on ``--panels`` (32 64) uniform panels and
  on the same meshes with every panel within ``--tip-chords`` (0.2 0.4 0.8) chords of each tip
  halved (`tip_refined`): which part of the span the damping's mesh dependence comes from;
- settled: the forced roll's damping once the response has settled (``--cycles`` cycles,
  the first ``--discard`` dropped), per panel count and asymmetric seed: the mean over
  the kept cycles, its standard error, and the response's period in rig periods.

``--spread-sigma S`` runs the spread model with its Gaussian's sigma S chords instead of 0.5 (a
sensitivity study; its figures carry ``-sigmaS``).
``static --panels 64 128`` sweeps other panel counts (the figure's name then carries them);
``static --increment 0.25 --fine-from 13`` sweeps 0, 4, 8, 12 deg and then 13-30 deg by 0.25
deg (the table keeps the whole degrees; stderr counts the angles from 15 deg whose pattern
holds a one-panel cell past the drop).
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

from tunnel.aero.geometry import discretize  # noqa: E402
from tunnel.aero.options import SolverOptions  # noqa: E402
from tunnel.io.toml import load_specimen  # noqa: E402
from tunnel.rigs.runs import OscillationParameters, StaticParameters, run_oscillation, run_static  # noqa: E402

FIG = ROOT / "docs" / "figures"
#: The figures' suffix for a run with ``--spread-sigma`` (a sensitivity study of the spread model's width).
SIGMA_TAG = ""
#: ``--refine-tips C``: static, cells and branches run on `tip_refined` meshes (None: uniform panels).
REFINE_TIPS = None


def refined(spec, n_panels):
    """The wing with ``n_panels`` equal panels across the span."""
    return spec.with_uniform_panels(0, n_panels // 2)


def tip_refined(spec, n_panels, tip_chords):
    """The wing with ``n_panels`` equal panels across the span, and each panel whose inner
    edge lies within ``tip_chords`` chords of its tip cut in two halves (the specimen key
    ``tip_refinement_chords``, `Surface.with_tips_refined`)."""
    spec = refined(spec, n_panels)
    return spec.with_surface(0, spec.surfaces[0].with_tips_refined(tip_chords))


def tiprefine(model, separation, steps, counts, alpha, tip_chords):
    """The forced roll's damping on uniform meshes and on the same meshes refined near the tips."""
    print(
        f"Forced roll, `--stall-model {model} --separation {separation}`, 2 cycles of {steps} steps "
        "(the first discarded): Clp + Clbetadot sin(alpha) on uniform panels and with the panels "
        "within a distance of each tip halved (* = a step unconverged)\n"
    )
    print("| mesh | panels across the span | tip panel, c | " + " | ".join(f"{a:g} deg" for a in alpha) + " |")
    print("|---|---|---|" + "---|" * len(alpha))
    for n in counts:
        for tc in (0.0,) + tuple(tip_chords):
            spec = tip_refined(_spec(), n, tc) if tc > 0.0 else refined(_spec(), n)
            st = spec.surfaces[0].stations
            t = time.time()
            run = run_oscillation(
                spec,
                OscillationParameters(
                    kind="roll-osc", alpha_deg=np.asarray(alpha, float), cycles=2, steps_per_cycle=steps
                ),
                SolverOptions(stall_model=model, separation=separation),
            )
            vals = run.reduction["Clp_plus_Clbetadot_sin_alpha"]
            ok = [c.attrs["converged"] for c in run.cases]
            name = f"{n} uniform" if tc == 0.0 else f"{n}, halved within {tc:g} c of the tips"
            tip = (st[-1] - st[-2]) * 0.5 * spec.reference_span / spec.reference_chord
            print(
                f"| {name} | {2 * (len(st) - 1)} | {tip:.3f} | "
                + " | ".join(f"{v:+.3f}" + ("" if k else "*") for v, k in zip(vals, ok))
                + " |",
                flush=True,
            )
            print(f"# {name}: {time.time() - t:.0f} s", file=sys.stderr, flush=True)


def _spec():
    return load_specimen(ROOT / "specimens" / "basic_wing.toml")


def mesh(spec, n_panels):
    """The static parts' mesh: ``n_panels`` uniform panels, or with ``--refine-tips`` the
    `tip_refined` mesh built on them."""
    return refined(spec, n_panels) if REFINE_TIPS is None else tip_refined(spec, n_panels, REFINE_TIPS)


def _mesh_text():
    return (
        ""
        if REFINE_TIPS is None
        else f", each mesh's panels within {REFINE_TIPS:g} c of the tips halved (the column's count is before halving)"
    )


def _tips_tag():
    return "" if REFINE_TIPS is None else f"-tips{REFINE_TIPS:g}"


def _static(model, n_panels, alpha, separation="static"):
    spec = mesh(_spec(), n_panels)
    return spec, run_static(
        spec, StaticParameters(alpha_deg=alpha, direction="up"), SolverOptions(stall_model=model, separation=separation)
    )


def _table(header, alpha, columns, fmt):
    print("| alpha deg | " + " | ".join(header) + " |")
    print("|---|" + "---|" * len(header))
    for i, a in enumerate(alpha):
        print(f"| {a:g} | " + " | ".join(fmt(col[i]) for col in columns) + " |")


def one_panel_cells(alpha_eff_deg):
    """Whether a stall pattern holds a cell (a run of panels past cl_max, 15 deg, `cell_runs`)
    one panel wide with its panel past the drop (19 deg), and the number of cells."""
    runs = cell_runs(alpha_eff_deg > 15.0)
    return any(length == 1 and alpha_eff_deg[start] > 19.0 for start, length in runs), len(runs)


def static(model, separation="static", increment=1.0, counts=(8, 16, 32, 64), fine_from=None):
    import matplotlib.pyplot as plt

    if fine_from is None:
        sweep = np.round(np.arange(0.0, 30.0 + 1e-9, increment), 9)
    else:  # 0, 4, 8, ... below ``fine_from`` (the attached branch, unique there), then ``increment``
        sweep = np.round(
            np.concatenate([np.arange(0.0, fine_from - 1e-9, 4.0), np.arange(fine_from, 30.0 + 1e-9, increment)]), 9
        )
    whole = np.isclose(sweep, np.round(sweep)) & (sweep >= (0.0 if fine_from is None else fine_from))
    alpha = sweep[whole]
    post = sweep >= 15.0
    cls, flags = {}, {}
    for n in counts:
        t = time.time()
        _, run = _static(model, n, sweep, separation)
        cls[n] = run.reduction["CL"][whole]
        flags[n] = np.array([c.attrs["converged"] for c in run.cases])[whole]
        pats = [one_panel_cells(c.panels["alpha_eff_deg"][-1]) for c in run.cases]
        print(
            f"# {n} panels: {time.time() - t:.0f} s, {np.sum(~flags[n])} unconverged, one-panel cells past the "
            f"drop at {sum(p[0] for p, q in zip(pats, post) if q)} of {int(post.sum())} angles from 15 deg, "
            f"up to {max(p[1] for p in pats)} cells: " + " ".join(f"{a:g}:{v:.4f}" for a, v in zip(alpha, cls[n])),
            file=sys.stderr,
            flush=True,
        )
    print(
        f"Static up-sweep CL, basic wing, `--stall-model {model} --separation {separation}`, "
        f"increments of {increment:g} deg"
        + ("" if fine_from is None else f" from {fine_from:g} deg")
        + _mesh_text()
        + " (* = unconverged)\n"
    )
    cols = [[f"{v:.4f}" + ("" if ok else "*") for v, ok in zip(cls[n], flags[n])] for n in counts]
    diffs = [np.abs(cls[b] - cls[a]) for a, b in zip(counts[:-1], counts[1:])]
    cols += [[f"{d:.4f}" for d in dd] for dd in diffs]
    _table([f"{n} panels" for n in counts] + [f"|{a}-{b}|" for a, b in zip(counts[:-1], counts[1:])], alpha, cols, str)
    print(
        "\nlargest differences: "
        + ", ".join(
            f"{a} -> {b}: {np.max(d):.4f} (at {alpha[np.argmax(d)]:g} deg)"
            for (a, b), d in zip(zip(counts[:-1], counts[1:]), diffs)
        )
    )
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for n in counts:
        ax.plot(alpha, cls[n], marker=".", label=f"{n} panels")
    ax.set_xlabel("alpha [deg]")
    ax.set_ylabel("CL")
    ax.set_title(f"Basic wing, static up-sweep, {model} stall model, {separation} separation")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    memory = "" if separation == "static" else f"-{separation}"
    tag = "" if tuple(counts) == (8, 16, 32, 64) else "-" + "-".join(str(n) for n in counts)
    tag += "" if increment == 1.0 else f"-inc{increment:g}"
    fig.savefig(FIG / f"stall_static_{model}{memory}{tag}{_tips_tag()}{SIGMA_TAG}.png", dpi=100)


def roll(model, cycles, steps, counts=(16, 32, 64), alpha=None, separation="static", refine_tips=None):
    import matplotlib.pyplot as plt

    alpha = np.arange(0.0, 41.0, 2.0) if alpha is None else np.asarray(alpha, dtype=float)
    vals, flags = {}, {}
    for n in counts:
        t = time.time()
        spec = refined(_spec(), n) if refine_tips is None else tip_refined(_spec(), n, refine_tips)
        run = run_oscillation(
            spec,
            OscillationParameters(kind="roll-osc", alpha_deg=alpha, cycles=cycles, steps_per_cycle=steps),
            SolverOptions(stall_model=model, separation=separation),
        )
        vals[n] = run.reduction["Clp_plus_Clbetadot_sin_alpha"]
        flags[n] = np.array([c.attrs["converged"] for c in run.cases])
        print(
            f"# {n} panels: {time.time() - t:.0f} s, {np.sum(~flags[n])} cases with unconverged steps: "
            + " ".join(f"{a:g}:{v:+.3f}" for a, v in zip(alpha, vals[n])),
            file=sys.stderr,
            flush=True,
        )
    mesh = (
        ""
        if refine_tips is None
        else f", each mesh's panels within {refine_tips:g} c of the tips halved (the column names the uniform mesh)"
    )
    print(
        f"Roll oscillation Clp + Clbetadot sin(alpha), basic wing, `--stall-model {model}"
        f" --separation {separation}`, "
        f"{cycles} cycles of {steps} steps{mesh} (* = a step unconverged)\n"
    )
    cols = [[f"{v:+.3f}" + ("" if ok else "*") for v, ok in zip(vals[n], flags[n])] for n in counts]
    diffs = [np.abs(vals[b] - vals[a]) for a, b in zip(counts[:-1], counts[1:])]
    cols += [[f"{d:.3f}" for d in dd] for dd in diffs]
    _table([f"{n} panels" for n in counts] + [f"|{a}-{b}|" for a, b in zip(counts[:-1], counts[1:])], alpha, cols, str)
    print(
        "\nlargest differences: "
        + ", ".join(
            f"{a} -> {b}: {np.max(d):.3f} (at {alpha[np.argmax(d)]:g} deg)"
            for (a, b), d in zip(zip(counts[:-1], counts[1:]), diffs)
        )
    )
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for n in counts:
        ax.plot(alpha, vals[n], marker="o", label=f"{n} panels")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("alpha0 [deg]")
    ax.set_ylabel("Clp + Clbetadot sin(alpha)")
    ax.set_title(
        f"Basic wing, forced roll, {model} stall model, {separation} separation"
        + ("" if refine_tips is None else f",\npanels within {refine_tips:g} c of the tips halved")
    )
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    memory = "" if separation == "static" else f"-{separation}"
    tips = "" if refine_tips is None else f"-tips{refine_tips:g}"
    fig.savefig(FIG / f"stall_roll_{model}{memory}-{'-'.join(map(str, counts))}{tips}{SIGMA_TAG}.png", dpi=100)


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
    print(
        f"Section: dcl/dalpha < 0 from {lo:.1f} to {hi:.1f} deg; steepest {steep:.2f}/rad, mean {mean:.2f}/rad; "
        f"spacing pi c |cl'|/4 = {math.pi * steep / 4:.1f} c (steepest), {math.pi * mean / 4:.1f} c (mean); "
        f"span 6.1 c\n"
    )
    print(
        f"Stall cells of the static up-sweep, `--stall-model {model}`{_mesh_text()} "
        "(runs of adjacent panels past cl_max; "
        f"widths in chords, left to right)\n"
    )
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
            widths = [float(np.sum(lat.width[s : s + k])) / c for s, k in runs]
            print(f"| {a:g} | {n} | {len(runs)} | " + ", ".join(f"{w:.2f}" for w in widths) + " |")


def branches(model):
    from tunnel.aero.guesses import circulation_for
    from tunnel.aero.model import build_model
    from tunnel.rigs.branches import _solve, map_branches

    V, rho = 103.0, 0.002377
    t = time.time()
    run = map_branches(
        mesh(_spec(), 32), np.arange(14.0, 21.0, 1.0), SolverOptions(stall_model=model), velocity=V, density=rho
    )
    print(f"# map: {time.time() - t:.0f} s", file=sys.stderr)
    red = run.reduction
    a = red["alpha_deg"]
    st = red["stable"].astype(bool)
    sym = np.abs(red["Cl"]) < 1e-12
    print(f"Static branches of the basic wing at 32 panels, `--stall-model {model}`{_mesh_text()}\n")
    print("| alpha deg | branches | stable | stable symmetric | CL of the stable ones | stalled panels |")
    print("|---|---|---|---|---|---|")
    for x in np.unique(a):
        m = a == x
        ns = red["stalled_panels"][m]
        cl = red["CL"][m & st]
        span = f"{cl.min():.3f} - {cl.max():.3f}" if cl.size else "(none stable)"
        print(f"| {x:g} | {m.sum()} | {(m & st).sum()} | {(m & st & sym).sum()} | {span} | {ns.min()} - {ns.max()} |")
    spec = mesh(_spec(), 64)
    model_64 = build_model(spec, SolverOptions(stall_model=model), V, rho)
    dt = spec.reference_chord / (4 * V)
    stall = math.radians(15.0)  # the section's cl_max angle (NACA 64(2)-415 table)
    y32, y64 = (discretize(m).midpoint[:, 1] for m in (mesh(_spec(), 32), spec))  # the panels' mid-spans
    print("\nThe stable 32-panel branches as 64-panel starting guesses\n")
    print("| alpha deg | stable at 32 | converged at 64 | same stall pattern | \\|CL64 - CL32\\| median | max |")
    print("|---|---|---|---|---|---|")
    for x in (14.0, 16.0, 18.0, 20.0):
        idx = np.flatnonzero((a == x) & st)
        if idx.size == 0:
            print(f"| {x:g} | 0 | - | - | - | - |")
            continue
        ga = np.radians(np.array([run.cases[i].panels["alpha_eff_deg"][-1] for i in idx]))
        if REFINE_TIPS is None:  # each 32-panel angle on its two halves
            ga = np.repeat(ga, 2, axis=1)
        else:  # interpolated at the finer mesh's mid-spans
            ga = np.array([np.interp(y64, y32, g) for g in ga])
        pose, res = _solve(model_64, math.radians(x), 0.0, V, dt, rho, ga, circulation_for(model_64, ga, V))
        sol = res.solution
        if REFINE_TIPS is None:
            same = np.array(
                [
                    np.array_equal(np.repeat(run.cases[i].panels["stalled"][-1], 2), sol.alpha_eff[r] > stall)
                    for r, i in enumerate(idx)
                ]
            )
        else:
            same = np.array([np.array_equal(ga[r] > stall, sol.alpha_eff[r] > stall) for r in range(idx.size)])
        ok = sol.converged & same
        d = np.abs(res.coefficients["CL"] - red["CL"][idx])[ok]
        gap = f"{np.median(d):.4f} | {d.max():.4f}" if d.size else "- | -"
        print(f"| {x:g} | {idx.size} | {int(sol.converged.sum())} | {int(ok.sum())} | {gap} |")


def fold(model):
    alpha = np.round(np.arange(12.0, 16.001, 0.1), 3)
    print(f"Where the up-sweep leaves the attached branch, `--stall-model {model}`\n")
    print("| panels | last attached alpha deg | CL there | largest alpha_eff deg (panel) | CL at 16 deg |")
    print("|---|---|---|---|---|")
    for n in (8, 16, 32, 64):
        spec, run = _static(model, n, alpha)
        stall = next(iter(spec.sections.values())).alpha_stall_pos
        last = None
        for case in run.cases:
            ae = case.panels["alpha_eff_deg"][-1]
            if np.all(np.radians(ae) <= stall):
                last = (case.attrs["alpha_deg"], case.coefficients["CL"][-1], ae.max(), int(np.argmax(ae)))
        print(f"| {n} | {last[0]:.1f} | {last[1]:.4f} | {last[2]:.3f} ({last[3]}) | {run.reduction['CL'][-1]:.4f} |")


def steps(model, counts=(32, 64), increments=(1.0, 0.5, 0.25, 0.1, 0.05)):
    """The up-sweep's dependence on its own angle increment: 0..30 deg in steps of each
    ``increments`` at each panel count, CL at the whole degrees 14..30, the largest
    difference between successive increments and between successive panel counts at
    the finest two increments."""
    whole = np.arange(14.0, 31.0, 1.0)
    cl = {}
    for n in counts:
        for inc in increments:
            t = time.time()
            alpha = np.round(np.arange(0.0, 30.0 + inc / 2, inc), 6)
            _, run = _static(model, n, alpha)
            bad = sum(not c.attrs["converged"] for c in run.cases)
            red = dict(zip(np.round(alpha, 6), run.reduction["CL"]))
            cl[n, inc] = np.array([red[a] for a in whole])
            print(f"# {n} panels, {inc:g} deg: {time.time() - t:.0f} s, {bad} unconverged", file=sys.stderr)
    print(f"Static up-sweep CL against the sweep's angle increment, basic wing, `--stall-model {model}`\n")
    for n in counts:
        print(f"{n} panels:\n")
        _table([f"{inc:g} deg" for inc in increments], whole, [cl[n, inc] for inc in increments], lambda v: f"{v:.4f}")
        print(
            "\nlargest difference between successive increments: "
            + ", ".join(
                f"{a:g} -> {b:g}: {np.max(np.abs(cl[n, b] - cl[n, a])):.4f}"
                for a, b in zip(increments[:-1], increments[1:])
            )
            + "\n"
        )
    for inc in increments[-2:]:
        print(
            f"increment {inc:g} deg, largest difference between panel counts: "
            + ", ".join(
                f"{a} -> {b}: {np.max(np.abs(cl[b, inc] - cl[a, inc])):.4f}"
                f" (at {whole[np.argmax(np.abs(cl[b, inc] - cl[a, inc]))]:g} deg)"
                for a, b in zip(counts[:-1], counts[1:])
            )
        )


def patterns(model, n_panels=32):
    """The static up-sweep's stall pattern at each whole degree 14..30, one character per
    panel from the left tip: '.' attached (alpha_eff below the section's cl_max angle,
    15 deg), 'd' in the drop (15-19 deg, negative tangent slope), 'S' past the drop."""
    alpha = np.arange(0.0, 31.0, 1.0)
    _, run = _static(model, n_panels, alpha)
    print(f"Static up-sweep stall patterns, basic wing, {n_panels} panels, `--stall-model {model}`\n")
    print("| alpha deg | CL | pattern |")
    print("|---|---|---|")
    for a, case in zip(alpha, run.cases):
        if a < 14:
            continue
        ae = case.panels["alpha_eff_deg"][-1]
        pat = "".join("." if x < 15.0 else ("d" if x < 19.0 else "S") for x in ae)
        print(f"| {a:g} | {case.coefficients['CL'][-1]:.4f} | `{pat}` |")


def settled(model, separation, cycles, discard, steps, counts, alpha, seeds):
    """The forced roll's damping once the response has settled: ``cycles`` cycles, the first
    ``discard`` dropped, for each panel count and asymmetric seed (steps from the start); the
    mean over the kept cycles, its standard error over them, and the response's period in
    rig periods (the smallest p with every kept cycle's damping equal, within 2e-3, to the
    one p cycles before; '-' if none up to 4)."""
    from tunnel.results.reduction import harmonic_components

    alpha = np.array([16.0, 18.0, 20.0]) if alpha is None else np.asarray(alpha, dtype=float)
    print(
        f"Settled forced roll, basic wing, `--stall-model {model} --separation {separation}`, "
        f"{cycles} cycles of {steps} steps, the first {discard} discarded\n"
    )
    print("| panels | seed | " + " | ".join(f"{a:g} deg" for a in alpha) + " |")
    print("|---|---|" + "---|" * len(alpha))
    for n in counts:
        for seed in seeds:
            t = time.time()
            params = OscillationParameters(
                kind="roll-osc",
                alpha_deg=alpha,
                cycles=cycles,
                discard_cycles=discard,
                steps_per_cycle=steps,
                seed_steps=seed,
            )
            run = run_oscillation(refined(_spec(), n), params, SolverOptions(stall_model=model, separation=separation))
            red = run.reduction
            k, amp = red["reduced_frequency"][0], np.radians(red["amplitude_deg"][0])
            cl = np.stack([c.coefficients["Cl"] for c in run.cases])
            per = harmonic_components(run.cases[0].time, cl, 2 * np.pi * red["frequency_hz"][0], discard)[
                "out_of_phase_per_cycle"
            ] / (k * amp)
            cells = []
            for value, sem, pc, case in zip(
                red["Clp_plus_Clbetadot_sin_alpha"], red["Clp_plus_Clbetadot_sin_alpha_sem"], per, run.cases
            ):
                period = next((q for q in range(1, 5) if q < pc.size and np.max(np.abs(pc[q:] - pc[:-q])) < 2e-3), None)
                cells.append(
                    f"{value:+.3f}{'' if case.attrs['converged'] else '*'} (s.e. {sem:.3f}, period {period or '-'})"
                )
            print(f"| {n} | {seed} | " + " | ".join(cells) + " |", flush=True)
            print(f"# {n} panels, seed {seed}: {time.time() - t:.0f} s", file=sys.stderr, flush=True)


#: `tips`: the regions of each semi-span, in |y| / (b/2).
TIP_REGIONS = ((0.0, 0.5), (0.5, 0.8), (0.8, 0.9), (0.9, 1.0))


def tips(model, separation, steps, counts, alpha):
    """Where along the span the forced roll's damping moves with the mesh, and what the tip
    panels do: per mean angle and panel count (the last of 2 cycles), the part of the bound
    circulation's roll moment sum_i Gamma_i y_i w_i in phase with the roll rate
    (p = A omega cos omega t) from each region of `TIP_REGIONS`, the outermost three panels'
    angles over the cycle, the largest change of a panel's angle from one step to the next
    and the panels where it exceeds 2.5 deg, and the panel-steps in the drop (15-19 deg) and
    in its negative fixed-separation-slope band (17.23-18.64 deg, docs/theory.md section 2)."""
    for n in counts:
        spec = refined(_spec(), n)
        lat = discretize(spec)
        y = np.asarray(lat.midpoint, dtype=float)[:, 1]
        w = np.asarray(lat.width, dtype=float)
        eta = np.abs(y) / (0.5 * spec.reference_span)
        run = run_oscillation(
            spec,
            OscillationParameters(
                kind="roll-osc", alpha_deg=np.asarray(alpha, dtype=float), cycles=2, steps_per_cycle=steps
            ),
            SolverOptions(stall_model=model, separation=separation),
        )
        for k, a0 in enumerate(alpha):
            c = run.cases[k]
            g = c.panels["gamma"][-steps:]
            ae = c.panels["alpha_eff_deg"][-steps:]
            ph = 2.0 * np.pi * np.arange(1, steps + 1) / steps
            basis = np.stack([np.ones(steps), np.sin(ph), np.cos(ph)], axis=1)
            parts = []
            for lo, hi in TIP_REGIONS:
                sel = (eta >= lo) & (eta < hi) if hi < 1.0 else (eta >= lo)
                coef = np.linalg.lstsq(basis, (g[:, sel] * y[sel] * w[sel]).sum(axis=1), rcond=None)[0]
                parts.append(f"{lo:g}-{hi:g}: {coef[2]:+.1f}")
            jump = np.abs(np.diff(c.panels["alpha_eff_deg"][-steps - 1 :], axis=0))
            where = np.nonzero(np.any(jump > 2.5, axis=0))[0]
            print(
                f"| {a0:g} | {n} | {run.reduction['Clp_plus_Clbetadot_sin_alpha'][k]:+.3f} | "
                + "; ".join(parts)
                + f" | {ae[:, 0].min():.1f}-{ae[:, 0].max():.1f}, {ae[:, 1].min():.1f}-{ae[:, 1].max():.1f}, "
                f"{ae[:, 2].min():.1f}-{ae[:, 2].max():.1f} | "
                f"{jump.max():.1f} ({', '.join(map(str, where)) or 'none'}) | "
                f"{int(np.sum((ae > 15.0) & (ae < 19.0)))} / {int(np.sum((ae > 17.23) & (ae < 18.64)))} of {ae.size} |",
                flush=True,
            )


def tipzone(model, alpha, counts=(32, 64, 128, 256)):
    """The static tip zone at ``alpha`` and each panel count: the up-sweep from 0 deg in 1-deg
    steps at up to 64 panels (seconds), and above that the steady solve from the previous
    count's solution (each panel's angle on the two panels that halve it; an up-sweep at
    128 panels takes half an hour).  Per angle and count:
    the lift coefficient, converged or not, the attached zone at the right tip (the
    panels from the tip inward below the section's cl_max angle, 15 deg) in panels and in
    chords, and the four outermost panels' effective angles."""
    from tunnel.aero.guesses import circulation_for
    from tunnel.aero.model import build_model
    from tunnel.rigs.branches import _solve

    V, rho = 103.0, 0.002377
    stall = 15.0  # the section's cl_max angle (NACA 64(2)-415 table)
    alpha = list(alpha)
    print(f"Static tip zone, basic wing, `--stall-model {model}`\n")
    print("| alpha deg | panels | CL | converged | tip zone, panels | tip zone, chords | outer four alpha_eff deg |")
    print("|---|---|---|---|---|---|---|")
    prev = {}
    for n in counts:
        t = time.time()
        spec = refined(_spec(), n)
        lat = discretize(spec)
        y = np.asarray(lat.midpoint, dtype=float)[:, 1]
        right = np.flatnonzero(y > 0)[np.argsort(y[y > 0])]
        w = np.asarray(lat.width, dtype=float)[right] / spec.reference_chord
        if n <= 64 or not prev:
            sweep = np.arange(0.0, max(alpha) + 0.5, 1.0)
            run = run_static(spec, StaticParameters(alpha_deg=sweep, direction="up"), SolverOptions(stall_model=model))
            rows = [run.cases[int(np.argmin(np.abs(sweep - a)))] for a in alpha]
            out = [
                (np.radians(c.panels["alpha_eff_deg"][-1]), c.coefficients["CL"][-1], bool(c.attrs["converged"]))
                for c in rows
            ]
        else:
            aero = build_model(spec, SolverOptions(stall_model=model), V, rho)
            dt = spec.reference_chord / (4 * V)
            out = []
            for a in alpha:
                ga = np.repeat(prev[a][None], n // prev[a].size, axis=1)
                _, res = _solve(aero, math.radians(a), 0.0, V, dt, rho, ga, circulation_for(aero, ga, V))
                out.append((res.solution.alpha_eff[0], res.coefficients["CL"][0], bool(res.solution.converged[0])))
        for a, (ae, cl, conv) in zip(alpha, out):
            prev[a] = ae
            deg = np.degrees(ae[right])
            m = 0
            while m < deg.size and deg[::-1][m] < stall:
                m += 1
            print(
                f"| {a:g} | {n} | {cl:.4f} | {'yes' if conv else 'no'} | {m} | {w[::-1][:m].sum():.2f} | "
                + ", ".join(f"{x:.1f}" for x in deg[-4:])
                + " |",
                flush=True,
            )
        print(f"# {n} panels: {time.time() - t:.0f} s", file=sys.stderr, flush=True)


def main():
    p = argparse.ArgumentParser()
    p.add_argument(
        "part",
        choices=(
            "static",
            "roll",
            "cells",
            "branches",
            "fold",
            "steps",
            "patterns",
            "settled",
            "tips",
            "tipzone",
            "tiprefine",
        ),
    )
    p.add_argument("--model", default="regularised", choices=("paper", "regularised", "spread"))
    p.add_argument("--cycles", type=int, default=None, help="roll: cycles (2); settled: (12)")
    p.add_argument("--steps", type=int, default=60)
    p.add_argument(
        "--panels",
        type=int,
        nargs="+",
        default=None,
        help="static: panel counts (8 16 32 64); roll, settled: (16 32 64); steps: (32 64)",
    )
    p.add_argument("--alpha", type=float, nargs="+", default=None, help="roll: mean angles [deg] (0 2 ... 40)")
    p.add_argument("--increment", type=float, default=1.0, help="static: the sweep's increment [deg] (1)")
    p.add_argument(
        "--fine-from",
        type=float,
        default=None,
        help="static: sweep 0, 4, 8, ... below this angle [deg], then by --increment",
    )
    p.add_argument("--discard", type=int, default=4, help="settled: leading cycles discarded (4)")
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 5], help="settled: asymmetric-seed steps (0 5)")
    p.add_argument(
        "--separation",
        default="static",
        choices=("static", "memory"),
        help="static, roll: the separation option (memory: a static sweep settles at each angle)",
    )
    p.add_argument(
        "--tip-chords",
        type=float,
        nargs="+",
        default=[0.2, 0.4, 0.8],
        help="tiprefine: halve the panels within these distances of the tips [chords] (0.2 0.4 0.8)",
    )
    p.add_argument(
        "--refine-tips",
        type=float,
        default=None,
        help="roll, static, cells, branches: halve each mesh's panels within this distance of the "
        "tips [chords] (`tip_refined`)",
    )
    p.add_argument(
        "--spread-sigma",
        type=float,
        default=None,
        help="spread model: the Gaussian's sigma in chords, for a sensitivity study (the model's: 0.5)",
    )
    a = p.parse_args()
    if a.spread_sigma is not None:
        global SIGMA_TAG
        from tunnel.aero import stall_model

        stall_model.SPREAD_SIGMA_CHORDS = a.spread_sigma
        SIGMA_TAG = f"-sigma{a.spread_sigma:g}"
        print(f"# spread model with sigma = {a.spread_sigma:g} chords (a sensitivity study)", file=sys.stderr)
    if a.refine_tips is not None and a.part != "roll":
        global REFINE_TIPS
        REFINE_TIPS = a.refine_tips
    if a.part == "static":
        static(a.model, a.separation, a.increment, tuple(a.panels or (8, 16, 32, 64)), a.fine_from)
    elif a.part == "settled":
        settled(
            a.model, a.separation, a.cycles or 12, a.discard, a.steps, tuple(a.panels or (16, 32, 64)), a.alpha, a.seeds
        )
    elif a.part == "roll":
        roll(a.model, a.cycles or 2, a.steps, tuple(a.panels or (16, 32, 64)), a.alpha, a.separation, a.refine_tips)
    elif a.part == "tips":
        print(
            f"Forced roll, `--stall-model {a.model} --separation {a.separation}`, the second of 2 cycles of "
            f"{a.steps} steps: the bound circulation's roll moment in phase with the rate by region of |y|/(b/2), "
            "the three tip panels' angle ranges [deg], the largest step-to-step change of a panel's angle "
            "(panels over 2.5 deg, 0 = the left tip), and panel-steps in the drop / in 17.23-18.64 deg\n"
        )
        print(
            "| alpha0 deg | panels | damping | in-phase moment by region | tip panels 1, 2, 3 | largest jump deg "
            "(panels) | in the drop / band |"
        )
        print("|---|---|---|---|---|---|---|")
        tips(a.model, a.separation, a.steps, tuple(a.panels or (32, 64)), a.alpha or [34.0, 36.0, 38.0])
    elif a.part == "tipzone":
        tipzone(a.model, a.alpha or [34.0, 36.0, 38.0], tuple(a.panels or (32, 64, 128, 256)))
    elif a.part == "tiprefine":
        tiprefine(
            a.model, a.separation, a.steps, tuple(a.panels or (32, 64)), a.alpha or [34.0, 36.0, 38.0], a.tip_chords
        )
    elif a.part == "patterns":
        patterns(a.model, (a.panels or [32])[0])
    elif a.part == "steps":
        steps(a.model, tuple(a.panels or (32, 64)))
    elif a.part == "cells":
        cells(a.model)
    elif a.part == "branches":
        branches(a.model)
    else:
        fold(a.model)


if __name__ == "__main__":
    main()
