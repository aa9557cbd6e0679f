"""The AA-1's rotary-balance curves, its steady spins and a free flight from each (docs/notes/rotary.md).

Runs the rotary rig on specimens/yankee.toml with its defaults and sideslips -5, 0, 5 deg (or
reads a rotary result file), draws the curves in the NASA layout, finds the steady spins at sea
level, flies 3 s from each mode and writes the figures into docs/figures/.  Usage:

    python docs/scripts/rotary_spin.py [--rotary FILE.h5] [--out DIR]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from tunnel.aero.options import SolverOptions
from tunnel.flight.spin import SpinCoefficients, check_in_flight, inertia_factors, spin_curves, spin_modes
from tunnel.io.toml import load_specimen
from tunnel.plots.rotary import plot_rotary_coefficients, plot_rotary_moments, plot_spin_balances, plot_spin_flight
from tunnel.results.rotary import rotary_grid

ROOT = Path(__file__).resolve().parents[2]
RHO = 0.002377  # slug/ft^3, sea level, the rig's


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rotary", type=Path, default=None)
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "figures")
    args = ap.parse_args()
    yankee = load_specimen(ROOT / "specimens" / "yankee.toml")
    if args.rotary is None:
        import tunnel

        run = tunnel.run(yankee, "rotary", beta_deg=[-5.0, 0.0, 5.0]).record
    else:
        from tunnel.io.hdf5 import read_run

        run = read_run(args.rotary)
    red = run.reduction
    bad = [i for i, s in enumerate(red["settled"]) if not s]
    print(f"{len(red['settled'])} cases, {len(bad)} not settled (largest change {max(red['settle_change']):.2g})")
    for i in bad:
        print(f"  alpha {red['alpha_deg'][i]:g} beta {red['beta_deg'][i]:g} W {red['omega_b2v'][i]:g}: "
              f"{red['settle_change'][i]:.2g}")  # fmt: skip
    args.out.mkdir(parents=True, exist_ok=True)
    plot_rotary_coefficients(run).savefig(args.out / "rotary-yankee-coefficients.png", dpi=90)
    plot_rotary_moments(run).savefig(args.out / "rotary-yankee-moments.png", dpi=90)
    grid = rotary_grid(run)
    k = inertia_factors(yankee, RHO)
    print("K_m {K_m:.3f} K_l {K_l:.3f} K_n {K_n:.3f}".format(**k))
    modes = spin_modes(grid, yankee, RHO)
    curves = spin_curves(SpinCoefficients(grid), yankee, RHO)
    plot_spin_balances(run, curves, modes).savefig(args.out / "rotary-yankee-spin.png", dpi=90)
    for m in modes:
        print(
            f"{m.direction}: alpha {m.alpha_deg:.2f} beta {m.beta_deg:.2f} W {m.omega_b2v:.4f} "
            f"Omega {math.degrees(m.omega):.1f} deg/s turn {m.turn_time:.2f} s V {m.velocity:.1f} ft/s "
            f"R {m.radius:.2f} ft helix {m.helix_deg:.2f} deg CD {m.CD:.3f} rate {m.rate_slope:+.4f} "
            f"pitch {m.pitch_slope:+.5f}/deg residual {m.residual:.1e}"
        )
    for m in modes[:1]:
        chk = check_in_flight(yankee, m, RHO, SolverOptions(), duration=3.0, settle=0.0)
        plot_spin_flight(chk).savefig(args.out / "rotary-yankee-spin-flight.png", dpi=90)
        for t_end in (0.1, 0.2, 0.3, 0.5, 1.0):
            sel = chk.time <= t_end + 1e-9
            print(
                f"  flight to {t_end:.1f} s: |d alpha| {abs(chk.alpha_deg[sel] - m.alpha_deg).max():.2f} deg, "
                f"|d beta| {abs(chk.beta_deg[sel] - m.beta_deg).max():.2f} deg, "
                f"|d W| {abs(chk.omega_b2v[sel] - m.omega_b2v).max():.4f}, "
                f"|dV|/V {abs(chk.velocity[sel] - m.velocity).max() / m.velocity:.3f}"
            )
        print(f"  at 3 s: alpha {chk.alpha_deg[-1]:.2f} deg, W {chk.omega_b2v[-1]:.4f}, V {chk.velocity[-1]:.1f}")


if __name__ == "__main__":
    main()
