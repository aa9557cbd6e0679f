"""The numbers of docs/validation.md sections 1 and 2: the steady lifting line against
theory and the unsteady 2-D limit, computed as the verification tests compute them.

Run from the repository root: ``python docs/scripts/verification_tables.py``.  The
tests (tests/aero/test_verification_steady.py, tests/aero/test_verification_unsteady.py) check
these against their bounds; this script prints the values the record quotes.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from tests import test_verification_steady as vs  # noqa: E402
from tests import test_verification_unsteady as vu  # noqa: E402
from tests.wings import elliptic_wing, rectangular_wing  # noqa: E402


def steady_table():
    print("| case | tunnel | lifting surface (vortex lattice, in the test) | Prandtl / Glauert |")
    print("|---|---|---|---|")
    span = 10.0
    for ar in (4.0, 6.0, 8.0, 12.0):
        cla = vs.lift_slope(elliptic_wing(ar, 40, span=span))
        c0 = 4 * span / (np.pi * ar)
        chord = lambda y, c0=c0: c0 * np.sqrt(np.clip(1 - (2 * y / span) ** 2, 0, None))
        vlm = vs.vortex_lattice_lift_slope(chord, span)
        print(
            f"| elliptic AR {ar:g}, 40 panels/half, CL_alpha /rad | {cla:.3f} | {vlm:.2f} | "
            f"{vs.TWO_PI / (1 + 2 / ar):.2f} |"
        )
    cla = vs.lift_slope(elliptic_wing(40.0, 32))
    prandtl = vs.TWO_PI / (1 + 2 / 40.0)
    print(f"| elliptic AR 40, 32/half | {cla:.3f} | - | {prandtl:.3f} ({100 * (cla / prandtl - 1):+.2f} %) |")
    ratios = []
    for n in (8, 16, 32, 64):
        red = vs.steady(elliptic_wing(40.0, n), 4.0)
        ratios.append(red["CD"][0] / (red["CL"][0] ** 2 / (np.pi * 40.0)))
    print(
        "| elliptic AR 40: CDi / (CL^2/pi AR) at 8, 16, 32, 64 per half | "
        + ", ".join(f"{r:.3f}" for r in ratios)
        + " | - | 1 |"
    )
    ar, b = 6.115, 24.46
    g_cla, g_clp = vs.glauert_rectangular(ar)
    vlm = vs.vortex_lattice_lift_slope(lambda y: np.full_like(y, b / ar), b)
    halves = (4, 8, 16, 40, 80)
    clas = [vs.lift_slope(rectangular_wing(ar, n, span=b)) for n in halves]
    clps = [vs.steady(rectangular_wing(ar, n, span=b), 0.0, pb2v=0.01)["Cl"][0] / 0.01 for n in halves]
    counts = " / ".join(str(2 * n) for n in halves)
    print(
        f"| rectangular AR {ar:g}, CL_alpha at {counts} panels | "
        + " / ".join(f"{v:.3f}" for v in clas)
        + f" | {vlm:.2f} | {g_cla:.3f} (Glauert) |"
    )
    print(
        f"| rectangular AR {ar:g}, quasi-steady Clp (static rig, pb/2V = 0.01) at {counts} panels | "
        + " / ".join(f"{v:.3f}" for v in clps)
        + f" | -0.435 | {g_clp:.3f} (Glauert) |"
    )


def unsteady():
    s, ratio, _ = vu.impulsive_start()
    print("\nImpulsive start, lift / steady lift against Wagner:")
    for x in (0.0, 1.0, 3.0, 10.0, 20.0):
        k = int(np.argmin(np.abs(s - x)))
        print(
            f"  s = {x:g}: {ratio[k]:.3f} vs {vu.wagner(np.array([s[k]]))[0]:.3f}"
            if x > 0
            else f"  s = 0: {ratio[k]:.3f}"
        )
    late = s >= 3
    print(
        f"  largest relative difference for s >= 3: {100 * np.max(np.abs(ratio[late] / vu.wagner(s[late]) - 1)):.1f} %"
    )
    print("\n| k | amplitude error | phase difference |\n|---|---|---|")
    for k in (0.05, 0.1, 0.2, 0.5):
        r = vu.pitch_response(k) / vu.theodorsen(k)
        print(f"| {k:g} | {100 * (abs(r) - 1):+.1f} % | {math.degrees(np.angle(r)):+.1f} deg |")


if __name__ == "__main__":
    steady_table()
    unsteady()
