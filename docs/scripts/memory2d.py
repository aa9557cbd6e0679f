"""The separation memory against measured 2-D pitch loops (docs/notes/memory2d.md).

Every loop of tests/data/dynamic_stall/ is run through the lifting line's 2-D limit
(`tunnel.rigs.section_loop.pitch_loop`) with the static polar the section builder makes of its
set's own quasi-static data (or given polar, tests/dynamic_stall_data.py), and measured and
computed loops are reduced alike (`tunnel.results.reduction.stall_loop`).

    python docs/scripts/memory2d.py table [--tf 6 --tp 1.5] [--sets glasgow,nasa,osu] [--csv FILE]
    python docs/scripts/memory2d.py figures [--tf 9 --tp 3] [--out docs/figures]
    python docs/scripts/memory2d.py fit SET [--tf 3,6,9,12,18] [--tp 0,1.5,3,6] [--kmax 0.1]
    python docs/scripts/memory2d.py fig6 [--variants 6,1.5 3,0.75 12,3] [--alpha 0:40:2]

``table`` prints the comparison table (markdown) with the given constants [semichords];
``figures`` draws the loops of every set with the published constants and with the fitted ones
of the note; ``fit`` is the 2-D-only fit of the note ("A fit to the loops"): the RMS lift
difference between the measured and computed loops of a set's runs up to ``--kmax`` (the
quasi-static run excluded) on a grid of (T_f, T_p).  ``fig6`` is paper Fig. 6 with each pair
of constants given to the wing's section (`[sections.naca_64_2_415]` keys ``tau_separation``,
``tau_pressure``): Clp + Clbetadot sin(alpha) of specimens/basic_wing_tips.toml in forced roll
(the main job's rig shortened to 2 cycles of 60 steps, the first discarded), spread + memory;
it draws docs/figures/memory2d_fig6.png.  Run from the repository root; about 5 minutes for
the table on one core, about two minutes for each Fig. 6 variant.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from tests.dynamic_stall_data import sets  # noqa: E402
from tunnel.results.reduction import stall_loop  # noqa: E402
from tunnel.rigs.section_loop import pitch_loop  # noqa: E402
from tunnel.specimen import SectionMemory  # noqa: E402

#: The columns of the table: (key of stall_loop, header, format).
COLUMNS = (
    ("overshoot", "overshoot", "{:+.2f}"),
    ("area", "area [rad]", "{:+.3f}"),
    ("cl_top", "cl top", "{:.2f}"),
    ("cl_bottom", "cl bottom", "{:.2f}"),
    ("alpha_reattach", "reattach [deg]", "{:.1f}"),
)
#: Short names of the sets for the command line.
GROUPS = {"glasgow": "Glasgow", "nasa": "NASA", "osu": "OSU", "naca0015": "NACA 0015"}


def measured_metrics(case) -> dict:
    """stall_loop of every measured cycle, averaged (with the cycles' spread)."""
    a, c = case.polar.static_curve()
    per = [stall_loop(al, cl, a, c) for al, cl in case.loop.cycles]
    out = {
        k: float(np.nanmean([p[k] for p in per])) if not all(math.isnan(p[k]) for p in per) else math.nan
        for k in per[0]
    }
    out["spread"] = {k: float(np.ptp([p[k] for p in per])) for k in per[0]} if len(per) > 1 else {}
    return out


def computed(case, memory: SectionMemory | None, cycles: int = 3, keep: int = 2):
    """The case's loop computed with the time constants ``memory`` (None: the defaults):
    ``cycles`` cycles from the steady start, the last ``keep`` returned."""
    lp = case.loop
    return pitch_loop(
        case.polar.section, lp.mean_deg, lp.amplitude_deg, lp.k, memory=memory, cycles=cycles, keep_cycles=keep
    )


def computed_metrics(case, loop) -> dict:
    a, c = case.polar.static_curve()
    last = stall_loop(*loop.cycle(-1), a, c)
    before = stall_loop(*loop.cycle(-2), a, c)
    last["settled"] = max(abs(last[k] - before[k]) for k in ("area", "cl_max", "cl_top", "cl_bottom"))
    return last


def apparent_mass_area(case) -> float:
    """The loop area the apparent-mass lift pi k A cos(omega t) adds (pitch about the quarter
    chord, Theodorsen): pi^2 k A^2 [rad], A in rad."""
    return math.pi**2 * case.loop.k * math.radians(case.loop.amplitude_deg) ** 2


def _strokes(alpha, cl, grid):
    """The loop's upstroke and downstroke interpolated onto ``grid`` (NaN outside each)."""
    n = alpha.size
    i0, i1 = int(np.argmin(alpha)), int(np.argmax(alpha))
    up = (i0 + np.arange((i1 - i0) % n + 1)) % n
    dn = (i1 + np.arange((i0 - i1) % n + 1)) % n
    out = []
    for idx in (up, dn):
        a, c = alpha[idx], cl[idx]
        order = np.argsort(a)
        a, c = a[order], c[order]
        out.append(np.where((grid >= a[0]) & (grid <= a[-1]), np.interp(grid, a, c), np.nan))
    return out


def loop_rms(case, loop) -> float:
    """RMS lift difference between the measured and the computed loop, both strokes on a
    0.25-deg grid over the measured range (the fit's residual)."""
    al, cl = case.loop.cycles[0]
    grid = np.arange(math.ceil(al.min() * 4) / 4, al.max(), 0.25)
    m = np.concatenate(_strokes(al, cl, grid))
    c = np.concatenate(_strokes(*loop.cycle(-1), grid))
    ok = np.isfinite(m) & np.isfinite(c)
    return float(np.sqrt(np.mean((m[ok] - c[ok]) ** 2)))


def selected(groups: str | None):
    out = {}
    for name, cases in sets().items():
        if groups is None or any(GROUPS[g] in name for g in groups.split(",")):
            out[name] = cases
    return out


def table(args) -> None:
    memory = SectionMemory(args.tf, args.tp)
    rows = []
    for name, cases in selected(args.sets).items():
        print(f"\n**{name}** (static polar: {cases[0].polar.how}; T_f = {args.tf:g}, T_p = {args.tp:g})\n")
        head = " | ".join(f"{h} meas. / comp." for _, h, _ in COLUMNS)
        print(f"| k | motion [deg] | {head} | apparent-mass area | loop RMS | note |")
        print("|---" * (len(COLUMNS) + 5) + "|")
        for case in cases:
            loop = computed(case, memory)
            m, c = measured_metrics(case), computed_metrics(case, loop)
            cells = []
            for key, _, fmt in COLUMNS:
                f = lambda v, fmt=fmt: "-" if math.isnan(v) else fmt.format(v)
                cells.append(f"{f(m[key])} / {f(c[key])}")
            note = case.note
            if not loop.converged:
                note += " UNCONVERGED"
            if c["settled"] > 0.01:
                note += f" not periodic ({c['settled']:.3f})"
            rms = loop_rms(case, loop)
            motion = f"{case.loop.mean_deg:.1f} +- {case.loop.amplitude_deg:.1f}"
            am = apparent_mass_area(case)
            print(f"| {case.loop.k:.3f} | {motion} | {' | '.join(cells)} | {am:.3f} | {rms:.3f} | {note} |")
            rows.append(
                {
                    "set": name,
                    "k": case.loop.k,
                    "rms": rms,
                    **{f"m_{k}": m[k] for k, _, _ in COLUMNS},
                    **{f"c_{k}": c[k] for k, _, _ in COLUMNS},
                }
            )
    if args.csv:
        import pandas as pd

        pd.DataFrame(rows).to_csv(args.csv, index=False)


def fit(args) -> None:
    cases = [c for c in sets()[args.set] if c.loop.k > 0.012 and c.loop.k <= args.kmax]
    tfs = [float(x) for x in args.tf_grid.split(",")]
    tps = [float(x) for x in args.tp_grid.split(",")]
    print(f"{args.set}: runs k = {', '.join(f'{c.loop.k:.3f}' for c in cases)}")
    print("| T_f \\ T_p | " + " | ".join(f"{tp:g}" for tp in tps) + " |")
    print("|---" * (len(tps) + 1) + "|")
    best = (math.inf, None)
    for tf in tfs:
        cells = []
        for tp in tps:
            # two cycles, the last kept: at k <= 0.1 a cycle is 31 chords or more, ten times tau1
            r = [loop_rms(c, computed(c, SectionMemory(tf, tp), cycles=2, keep=1)) for c in cases]
            rms = float(np.sqrt(np.mean(np.square(r))))
            best = min(best, (rms, (tf, tp)))
            cells.append(f"{rms:.4f}")
        print(f"| {tf:g} | " + " | ".join(cells) + " |", flush=True)
    print(f"least RMS {best[0]:.4f} at T_f = {best[1][0]:g}, T_p = {best[1][1]:g}")


def figures(args) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(args.out)
    constants = [(SectionMemory(6.0, 1.5), "computed, published T_f 6, T_p 1.5", "C1")]
    if args.tf is not None:
        constants.append((SectionMemory(args.tf, args.tp), f"computed, T_f {args.tf:g}, T_p {args.tp:g}", "C2"))
    for name, cases in selected(args.sets).items():
        n = len(cases)
        cols = min(n, 4)
        rows = math.ceil(n / cols)
        fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 3.0 * rows), squeeze=False, constrained_layout=True)
        sa, sc = cases[0].polar.static_curve()
        for ax, case in zip(axes.ravel(), cases):
            lp = case.loop
            lo, hi = lp.mean_deg - lp.amplitude_deg - 1, lp.mean_deg + lp.amplitude_deg + 1
            win = (sa >= lo) & (sa <= hi)
            ax.plot(sa[win], sc[win], color="0.6", lw=1.0, label="static (built polar)")
            for i, (al, cl) in enumerate(lp.cycles):
                ax.plot(np.append(al, al[0]), np.append(cl, cl[0]), "k-", lw=0.8, label="measured" if i == 0 else None)
            for mem, label, color in constants:
                al, cl = computed(case, mem).cycle(-1)
                ax.plot(np.append(al, al[0]), np.append(cl, cl[0]), color=color, lw=1.3, label=label)
            ax.set_title(f"k = {lp.k:.3f}", fontsize=9)
            ax.grid(alpha=0.3)
            ax.set_xlabel("alpha [deg]", fontsize=8)
            ax.set_ylabel("cl", fontsize=8)
        for ax in axes.ravel()[n:]:
            ax.axis("off")
        axes[0, 0].legend(fontsize=6, loc="upper left")
        fig.suptitle(name, fontsize=10)
        slug = "".join(ch if ch.isalnum() else "_" for ch in name.lower()).strip("_")
        while "__" in slug:
            slug = slug.replace("__", "_")
        path = out / f"memory2d_{slug}.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        print(path)


def fig6(args) -> None:
    import dataclasses

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from tunnel.aero.options import SolverOptions
    from tunnel.io.toml import load_specimen, parse_alpha_list
    from tunnel.rigs.runs import OscillationParameters, run_oscillation

    base = load_specimen(ROOT / "specimens" / "basic_wing_tips.toml")
    alpha = parse_alpha_list(args.alpha)
    variants = [tuple(float(x) for x in v.split(",")) for v in args.variants]
    cols = {}
    for tf, tp in variants:
        spec = dataclasses.replace(base, section_memory={"naca_64_2_415": SectionMemory(tf, tp)})
        run = run_oscillation(
            spec,
            OscillationParameters(kind="roll-osc", alpha_deg=alpha, cycles=2, steps_per_cycle=60),
            SolverOptions(stall_model="spread", separation="memory"),
        )
        ok = np.array([c.attrs["converged"] for c in run.cases])
        cols[tf, tp] = (run.reduction["Clp_plus_Clbetadot_sin_alpha"], ok)
        print(f"# T_f {tf:g}, T_p {tp:g}: {np.sum(~ok)} cases with unconverged steps", file=sys.stderr, flush=True)
    print("| alpha deg | " + " | ".join(f"T_f {tf:g}, T_p {tp:g}" for tf, tp in variants) + " |")
    print("|---|" + "---|" * len(variants))
    for i, a in enumerate(alpha):
        cells = [f"{cols[v][0][i]:+.3f}" + ("" if cols[v][1][i] else "*") for v in variants]
        print(f"| {a:g} | " + " | ".join(cells) + " |")
    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    for v in variants:
        ax.plot(alpha, cols[v][0], marker="o", ms=3, label=f"T_f {v[0]:g}, T_p {v[1]:g} semichords")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("alpha0 [deg]")
    ax.set_ylabel("Clp + Clbetadot sin(alpha)")
    ax.set_title("basic_wing_tips.toml, forced roll, spread + memory (2 cycles of 60 steps)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(Path(args.out) / "memory2d_fig6.png", dpi=100)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    t = sub.add_parser("table")
    t.add_argument("--tf", type=float, default=6.0)
    t.add_argument("--tp", type=float, default=1.5)
    t.add_argument("--sets", default=None)
    t.add_argument("--csv", default=None)
    f = sub.add_parser("figures")
    f.add_argument("--out", default=str(ROOT / "docs" / "figures"))
    f.add_argument("--sets", default=None)
    f.add_argument("--tf", type=float, default=None)
    f.add_argument("--tp", type=float, default=1.5)
    g = sub.add_parser("fit")
    g.add_argument("set")
    g.add_argument("--tf", dest="tf_grid", default="3,6,9,12,18")
    g.add_argument("--tp", dest="tp_grid", default="0,1.5,3,6")
    g.add_argument("--kmax", type=float, default=0.1)
    h = sub.add_parser("fig6")
    h.add_argument("--variants", nargs="+", default=["6,1.5", "3,0.75", "12,3"])
    h.add_argument("--alpha", default="0:40:2")
    h.add_argument("--out", default=str(ROOT / "docs" / "figures"))
    args = p.parse_args()
    {"table": table, "figures": figures, "fit": fit, "fig6": fig6}[args.cmd](args)


if __name__ == "__main__":
    main()
