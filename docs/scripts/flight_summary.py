"""Figures of a free-flight result file for docs/validation.md section 7.

    python docs/scripts/flight_summary.py reports/flight/*.h5

Per flight: stall penetration, the alpha peaks and their spacing (the mush
period), the wing panels stalled at each peak and trough (repeated stall and
unstall), the roll direction and the first time |phi| reaches 90 deg, and the
outboard panels' largest alpha_eff against their stall angle.
"""

from __future__ import annotations

import sys

import numpy as np
from scipy.signal import find_peaks

from tunnel.io.hdf5 import read_run


def summary(path: str) -> None:
    run = read_run(path)
    case = run.cases[0]
    t = case.time
    st = case.state
    stalled = case.panels["stalled"]
    aeff = case.panels["alpha_eff_deg"]
    surf = run.panel_geometry["surface"]
    names = [n.decode() if isinstance(n, bytes) else str(n) for n in run.panel_geometry["surface_names"]]
    t_stall = case.attrs["t_stall"]
    wing = surf == names.index("wing")
    n_wing = int(wing.sum())
    a = st["alpha_deg"]
    peaks, _ = find_peaks(a, prominence=0.5)
    troughs, _ = find_peaks(-a, prominence=0.5)
    print(path)
    print(f"  stall penetration {t_stall:.2f} s; alpha max {a.max():.1f} deg")
    print(
        "  alpha peaks: "
        + ", ".join(
            f"{a[i]:.1f} deg at {t[i]:.2f} s ({stalled[i, wing].sum()}/{n_wing} wing panels stalled)" for i in peaks
        )
    )
    print(
        "  alpha troughs: "
        + ", ".join(f"{a[i]:.1f} deg at {t[i]:.2f} s ({stalled[i, wing].sum()}/{n_wing} stalled)" for i in troughs)
    )
    if len(peaks) > 1:
        print(f"  peak spacing {np.diff(t[peaks]).round(2).tolist()} s")
    phi = st["phi_deg"]
    t90 = case.attrs["t_roll_90"]  # the run's own figure (`tunnel.flight.free_flight.flight_figures`)
    if np.isfinite(t90):
        k = int(np.searchsorted(t, t90))
        print(
            f"  |phi| through 90 deg at {t90:.2f} s ({t90 - t_stall:.2f} s after stall penetration), "
            f"sign {'+ (right wing down)' if phi[k] > 0 else '- (left wing down)'}"
        )
    else:
        k = np.argmax(np.abs(phi))
        print(f"  |phi| max {abs(phi[k]):.1f} deg at {t[k]:.2f} s (never 90 deg)")
    for when in (1.0, 2.0, 3.0):
        i = np.searchsorted(t, when)
        if i < t.size:
            print(
                f"  t {when:.0f} s: phi {phi[i]:+.1f} deg, beta {st['beta_deg'][i]:+.1f} deg, p {st['p'][i]:+.3f} rad/s"
            )
    lateral = max(np.max(np.abs(st[k])) for k in ("phi_deg", "psi_deg", "p", "r", "beta_deg", "y"))
    print(f"  largest lateral state {lateral:.3g}")
    w = np.nonzero(wing)[0]
    outboard = np.concatenate([w[:2], w[-2:]])
    print(
        f"  outboard wing panels: alpha_eff max {aeff[:, outboard].max():.1f} deg, "
        f"steps with any outboard panel stalled {int(stalled[:, outboard].any(axis=1).sum())}/{t.size}"
    )


if __name__ == "__main__":
    for p in sys.argv[1:]:
        summary(p)
