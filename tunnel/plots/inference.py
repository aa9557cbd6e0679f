"""The figure of `tunnel sections infer`: measured, reproduced and prior static curves, and the
inferred section curves with their band and the angles the data do not determine."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_inference"]


def plot_inference(result, path: str | Path, *, title: str = "", dpi: int = 110) -> Path:
    """Draw `tunnel.rigs.inference.InferenceResult` ``result`` to ``path`` (PNG).

    Top row, per measured coefficient: the data (markers), the model's static sweep
    with the inferred tables (line) and with the prior tables (dashed).  Below, per
    unknown function: the prior and the inferred section curve, the band (two
    posterior standard deviations) and, shaded, the angles the data do not determine.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from tunnel.results.comparison import select_rows, simulation_curve

    coefficients = list(result.reproduction)
    unknowns = list(result.unknowns)
    ncol = max(len(coefficients), 1)
    nrow = 1 + int(np.ceil(len(unknowns) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.4 * ncol, 3.4 * nrow), squeeze=False)
    for k, name in enumerate(coefficients):
        ax = axes[0, k]
        rep = result.reproduction[name]
        for direction, marker in (("up", "o"), ("down", "v")):
            m = rep["direction"] == direction
            if not np.any(m):
                continue
            ax.plot(rep["alpha_deg"][m], rep["measured"][m], marker, color="k", ms=4, label=f"measured ({direction})")
            for run, style, label in ((result.sweep, "-", "inferred"), (result.prior_sweep, "--", "prior")):
                rows, _ = select_rows(run, direction)
                a, v = simulation_curve(run, name, rows)
                ax.plot(a, v, style, lw=1.2, label=f"{label} tables ({direction})")
        ax.set_xlabel("alpha [deg]")
        ax.set_ylabel(name)
        ax.set_title(f"{name}: RMS {rep['rms']:.4f} (prior {result.prior_reproduction[name]['rms']:.4f})", fontsize=9)
        ax.grid(alpha=0.3)
        if k == 0:
            ax.legend(fontsize=7)
    for j in range(len(coefficients), ncol):
        axes[0, j].axis("off")
    lo = min(float(np.min(r["alpha_deg"])) for r in result.reproduction.values()) - 15.0
    hi = max(float(np.max(r["alpha_deg"])) for r in result.reproduction.values()) + 15.0
    for i, u in enumerate(unknowns):
        ax = axes[1 + i // ncol, i % ncol]
        table = result.tables[u.section]
        prior = result.prior[u.section]
        band = result.band[u.section][u.function]
        a = table["alpha_deg"]
        keep = (a >= lo) & (a <= hi)
        ab = band["alpha_deg"]
        kb = (ab >= lo) & (ab <= hi)
        inner = np.searchsorted(a, ab)
        value = table[u.function][inner]
        ax.fill_between(
            ab[kb],
            (value - 2 * band["sigma"])[kb],
            (value + 2 * band["sigma"])[kb],
            color="C0",
            alpha=0.25,
            lw=0,
            label="band (2 sigma)",
        )
        for a0, a1 in result.undetermined[u.section][u.function]:
            if a1 >= lo and a0 <= hi:
                ax.axvspan(max(a0 - 0.5, lo), min(a1 + 0.5, hi), color="0.85", lw=0, zorder=0)
        ax.plot(a[keep], prior[u.function][keep], "--", color="0.4", lw=1.0, label="prior")
        ax.plot(a[keep], table[u.function][keep], "-", color="C0", lw=1.4, label="inferred")
        ax.set_xlim(lo, hi)
        ax.set_xlabel("section alpha [deg]")
        ax.set_ylabel(u.function)
        ax.set_title(f"{u.section} ({', '.join(u.surfaces)}): {u.function}; grey: not determined", fontsize=8)
        ax.grid(alpha=0.3)
        if i == 0:
            ax.legend(fontsize=7)
    for j in range(len(unknowns), (nrow - 1) * ncol):
        axes[1 + j // ncol, j % ncol].axis("off")
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path
