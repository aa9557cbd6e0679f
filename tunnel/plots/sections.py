"""Section-table figure: cl, cd and cm against alpha over -180..180 deg, each piece shaded
with what it is and where it comes from (`tunnel.sections.builder.SectionTable.ranges`)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from tunnel.sections.builder import SectionTable

__all__ = ["plot_section_table"]


def plot_section_table(table: SectionTable, path, title: str = "") -> None:
    """PNG of cl, cd, cm against alpha over -180..180 deg, each piece of the table shaded and
    labelled with what it is and where it comes from (``table.ranges``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(11, 9.5), sharex=True)
    kinds = list(dict.fromkeys(r[2] for r in table.ranges))
    cmap = plt.get_cmap("tab10")
    colour = {k: cmap(i % 10) for i, k in enumerate(kinds)}
    for ax, key, label in zip(axes, ("cl", "cd", "cm"), ("cl", "cd", "cm (c/4)")):
        for lo, hi, what in table.ranges:
            ax.axvspan(lo, hi, color=colour[what], alpha=0.15, lw=0)
        ax.plot(table.alpha_deg, table[key], "k-", lw=1.3)
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set_ylabel(label)
        ax.grid(True, lw=0.3)
    from matplotlib.patches import Patch

    handles = [Patch(color=colour[k], alpha=0.35, label=k) for k in kinds]
    axes[0].legend(handles=handles, loc="lower right", fontsize=7, framealpha=0.9)
    axes[-1].set_xlabel("alpha [deg]")
    axes[-1].set_xlim(-180, 180)
    axes[-1].set_xticks(np.arange(-180, 181, 30))
    head = title or table.header_lines[0].removeprefix("source: ")
    fig.suptitle(head if len(head) <= 110 else head[:107] + "...", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
