"""A picture of the panels, control points and the initial wake (paper Figs. 1-2).

The wake rows come from `tunnel.rigs.initial_wake.initial_wake_rows`; this module only draws.
"""

from __future__ import annotations

import numpy as np

from tunnel.rigs.initial_wake import initial_wake_rows

__all__ = ["plot_specimen"]


def plot_specimen(specimen, alpha_deg: float = 10.0, wake_chords: float = 4.0, rows_per_chord: float = 1.0):
    """Three views of the lattice and the steady initial wake at ``alpha_deg``.

    Bound vortices (quarter-chord lines), control points (75 % chord), panel
    outlines and the flat initial wake rings laid along the free stream, in
    body axes, as in the paper's Figs. 1-2.
    """
    from matplotlib.figure import Figure

    lat, body = initial_wake_rows(specimen, alpha_deg, wake_chords, rows_per_chord)
    fig = Figure(figsize=(12, 8))
    views = [("top view (x forward, y right)", 1, 0, False), ("front view", 1, 2, True), ("side view", 0, 2, True)]
    axes = [fig.add_subplot(2, 2, k + 1) for k in range(3)]
    le = 0.25 * lat.chord[:, None] * lat.chord_dir
    te = -0.75 * lat.chord[:, None] * lat.chord_dir
    for ax, (title, i, j, flip) in zip(axes, views):
        for p in range(lat.n_panels):
            outline = np.array(
                [lat.a[p] + le[p], lat.b[p] + le[p], lat.b[p] + te[p], lat.a[p] + te[p], lat.a[p] + le[p]]
            )
            ax.plot(outline[:, i], outline[:, j], color="0.6", lw=0.6)
            ax.plot([lat.a[p, i], lat.b[p, i]], [lat.a[p, j], lat.b[p, j]], color="C3", lw=1.4)
        ax.plot(lat.control[:, i], lat.control[:, j], "o", color="C0", ms=3, label="control points (75 % c)")
        for r in range(body.shape[0]):
            for p in range(lat.n_panels):
                seg = body[r, p]
                ax.plot(seg[:, i], seg[:, j], color="C2", lw=0.5)
        for p in range(lat.n_panels):
            for side, start in ((0, lat.a[p]), (1, lat.b[p])):
                leg = np.vstack([start, body[:, p, side]])  # bound-ring leg, then the wake's side
                ax.plot(leg[:, i], leg[:, j], color="C2", lw=0.5)
        ax.set_title(title)
        ax.set_aspect("equal", adjustable="datalim")
        if flip:
            ax.invert_yaxis()
        ax.set_xlabel("xyz"[i])
        ax.set_ylabel("xyz"[j] + (" (down)" if j == 2 else ""))
    axes[0].legend(loc="upper right", fontsize=8)
    info = fig.add_subplot(2, 2, 4)
    info.axis("off")
    lines = [
        f"{specimen.name}",
        f"{lat.n_panels} panels; bound vortices (red) on the quarter-chord lines",
        f"initial wake (green): steady flat rings along the free stream at alpha = {alpha_deg:g} deg,",
        f"{body.shape[0] - 1} rows over {wake_chords:g} reference chords, then the far-wake closure",
    ]
    info.text(0.0, 0.9, "\n".join(lines), va="top", fontsize=10)
    fig.suptitle("Lattice and initial vortex geometry (body axes)")
    fig.tight_layout()
    return fig
