"""Time-step convergence of free flight (docs/validation.md section 7).

The paper's entry (103 ft/s, alpha 10 deg, tail -9 deg, no seed) flown with
dt = 0.02, 0.01, 0.005 s and both load-coupling orders; prints the largest
differences in alpha, q and V between successive step sizes over the
approach to the stall (t <= 0.45 s; stall penetration is at 0.48-0.50 s) and over
the first second (through the stall).  Usage:

    python docs/scripts/flight_dt_study.py [--wake-chords 4]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from tunnel.aero.options import SolverOptions
from tunnel.config.maneuver import ControlStep, Maneuver
from tunnel.flight.free_flight import flight_state, fly
from tunnel.io.toml import load_specimen

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wake-chords", type=float, default=4.0)
    args = ap.parse_args()
    yankee = load_specimen(ROOT / "specimens" / "yankee.toml")
    opts = SolverOptions(wake_chords=args.wake_chords)
    steps = (0.02, 0.01, 0.005)
    for integrator in ("extrapolated", "frozen"):
        runs = {}
        for dt in steps:
            man = Maneuver(
                tail_incidence_deg=-9.0,
                schedule=(ControlStep(-15.0, event="stall"),),
                duration=1.0,
                dt=dt,
                integrator=integrator,
            )
            res = fly(yankee, man, opts)
            st = flight_state(res)
            runs[dt] = (res, st)
            print(f"{integrator:12s} dt {dt:5.3f}: stall penetration at {res.history.time[res.stall_step]:.3f} s")
        for window in (0.45, 1.0):
            tc = np.arange(0.0, window + 1e-9, 0.02)
            for coarse, fine in zip(steps[:-1], steps[1:]):
                d = {}
                for k in ("alpha_deg", "q", "V"):
                    a = np.interp(tc, runs[coarse][0].history.time, runs[coarse][1][k])
                    b = np.interp(tc, runs[fine][0].history.time, runs[fine][1][k])
                    d[k] = np.max(np.abs(a - b))
                print(
                    f"{integrator:12s} t <= {window:.2f} s, dt {coarse} -> {fine}: "
                    f"alpha {d['alpha_deg']:.4f} deg, q {d['q']:.5f} rad/s, V {d['V']:.4f} ft/s"
                )


if __name__ == "__main__":
    main()
