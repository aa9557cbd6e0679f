"""The AA-1's roll control power Cl_delta_a (docs/notes/controls.md).

    PYTHONPATH=. python docs/scripts/roll_control_power.py

Static sweeps of specimens/yankee.toml (its assumed aileron: the outboard half of each
semi-span, c_f/c 0.25) at 130 ft/s, sea level, with the aileron at +-5 and +-15 deg;
Cl_delta_a = (Cl(+d) - Cl(-d)) / 2d and the adverse yaw Cn_delta_a the same way, per rad.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import tunnel

ROOT = Path(__file__).resolve().parents[2]
ALPHA = [0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0]


def derivatives(spec, deg: float):
    runs = [
        tunnel.run(spec, "static", alpha_deg=ALPHA, direction="up", velocity=130.0, controls={"aileron": s * deg})
        for s in (1, -1)
    ]
    red = [r.reduction for r in runs]
    ok = all(all(c["converged"] for c in r.cases) for r in runs)
    d = math.radians(2 * deg)
    return (
        (red[0]["Cl"].to_numpy() - red[1]["Cl"].to_numpy()) / d,
        (red[0]["Cn"].to_numpy() - red[1]["Cn"].to_numpy()) / d,
        red[0]["CL"].to_numpy(),
        ok,
    )


def main():
    spec = tunnel.load_specimen(ROOT / "specimens" / "yankee.toml")
    five = derivatives(spec, 5.0)
    fifteen = derivatives(spec, 15.0)
    print("alpha  CL(+5)  Cl_da(+-5) /rad  Cn_da(+-5) /rad  Cl_da(+-15) /rad  converged")
    for k, a in enumerate(ALPHA):
        print(
            f"{a:5.1f}  {five[2][k]:6.3f}  {five[0][k]:15.4f}  {five[1][k]:15.4f}  {fifteen[0][k]:16.4f}  "
            f"{five[3] and fifteen[3]}"
        )
    print(f"K'(15 deg, 0.25) = {float(tunnel.sections.flaps.k_prime(np.radians(15.0), 0.25)):.3f}")


if __name__ == "__main__":
    main()
