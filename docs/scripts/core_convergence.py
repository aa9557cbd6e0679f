"""Mesh convergence of CL_alpha and steady-rate Clp with the model core and with none
(docs/validation.md section 2b).

The rectangular AR 6.115 wing of tests/wings.py (linear 2 pi section), alpha 2 deg,
Clp from steady rolling at pb/2V = +-0.02, V 30 m/s, rho 1.225 kg/m^3.  Run from the
repository root: ``python docs/scripts/core_convergence.py``; prints a Markdown table
with the Richardson-extrapolated values of the uniform meshes (first order in the
panel width, as the table shows).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from tests.wings import rectangular_wing  # noqa: E402
from tunnel.aero.model import build_model  # noqa: E402
from tunnel.aero.options import SolverOptions  # noqa: E402
from tunnel.rigs.runs import StaticParameters, run_static  # noqa: E402

ASPECT_RATIO = 6.115
VELOCITY, DENSITY = 30.0, 1.225


def coefficients(n_half: int, spacing: str, core_radius):
    """CL_alpha [1/rad], Clp [1/rad] and the largest core / panel width of one mesh."""
    spec = rectangular_wing(ASPECT_RATIO, n_half, spacing=spacing)
    opts = SolverOptions(core_radius=core_radius)
    run = run_static(spec, StaticParameters(alpha_deg=np.array([2.0]), velocity=VELOCITY, density=DENSITY), opts)
    cl_alpha = run.reduction["CL"][0] / math.radians(2.0)  # CL(0) = 0: symmetric section, no twist
    cl = []
    for pb2v in (0.02, -0.02):
        r = run_static(
            spec, StaticParameters(alpha_deg=np.array([2.0]), pb2v=pb2v, velocity=VELOCITY, density=DENSITY), opts
        )
        assert all(c.attrs["converged"] for c in r.cases)
        cl.append(r.reduction["Cl"][0])
    aero = build_model(spec, opts, VELOCITY, DENSITY)
    ratio = float(np.max(aero.core / aero.lattice.width))
    return cl_alpha, (cl[0] - cl[1]) / 0.04, ratio


def main():
    meshes = [(8, "uniform"), (16, "uniform"), (32, "uniform"), (64, "uniform"), (128, "uniform"), (64, "cosine")]
    rows = {}
    for n_half, spacing in meshes:
        rows[(n_half, spacing)] = (coefficients(n_half, spacing, None), coefficients(n_half, spacing, 0.0))
    print(
        "| panels/half, spacing | CL_alpha, model core | CL_alpha, core 0 | diff | "
        "Clp, model core | Clp, core 0 | diff | max rc/w |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for (n_half, spacing), ((a, p, ratio), (a0, p0, _)) in rows.items():
        print(
            f"| {n_half} {spacing} | {a:.4f} | {a0:.4f} | {100 * (a / a0 - 1):+.2f} % | {p:.4f} | {p0:.4f} | "
            f"{100 * (p / p0 - 1):+.2f} % | {ratio:.3f} |"
        )
    for label, k in (("model core", 0), ("core 0", 1)):
        a64, p64 = rows[(64, "uniform")][k][:2]
        a128, p128 = rows[(128, "uniform")][k][:2]
        a32, p32 = rows[(32, "uniform")][k][:2]
        print(
            f"\n{label}: changes 32->64 / 64->128: CL_alpha {a64 - a32:+.4f} / {a128 - a64:+.4f}, "
            f"Clp {p64 - p32:+.4f} / {p128 - p64:+.4f}; Richardson (first order, 64 and 128): "
            f"CL_alpha {2 * a128 - a64:.4f}, Clp {2 * p128 - p64:.4f}"
        )


if __name__ == "__main__":
    main()
