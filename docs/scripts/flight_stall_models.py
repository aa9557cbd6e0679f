"""The paper's four departure scenarios under a stall model, at the paper's 8 wing panels and at 16
(docs/validation.md section 10, "Free flight").

Run from the repository root:

    python docs/scripts/flight_stall_models.py [--model regularised|paper|spread] [--wing-panels 8 16]
        [--separation static|memory]

Each wing panel of the specimen is split into ``wing-panels / 8`` equal panels
(same chord, same section: the drooped airplane keeps its droop on the outboard
half of each semi-span); the tail, the fin and everything else are the
specimens' (specimens/yankee.toml, yankee_drooped.toml) and the maneuvers'
(rigs/departure_*.toml: 6 s at dt 0.01 s).  Prints one Markdown row per flight:
stall penetration, the roll outcome (the first time |phi| reaches 90 deg, or
the largest |phi|), the alpha peaks (their number, the first, their mean
spacing, the last trough: a mush stalls and unstalls), and the solver's
unconverged steps.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from scipy.signal import find_peaks

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from tunnel.config.rigs import override, solver_options  # noqa: E402
from tunnel.flight.free_flight import run_flight  # noqa: E402
from tunnel.io.maneuver import load_flight_rig, maneuver_name  # noqa: E402
from tunnel.io.toml import load_specimen  # noqa: E402

SCENARIOS = (
    ("(a) symmetric", "yankee", "departure_symmetric"),
    ("(b) seeded", "yankee", "departure_seeded"),
    ("(c) beta -5 deg", "yankee", "departure_sideslip"),
    ("(d) drooped, seeded", "yankee_drooped", "departure_seeded"),
)


def outcome(case) -> str:
    a = case.attrs
    st = case.state
    t90 = a["t_roll_90"]
    if np.isfinite(t90):
        k = int(np.searchsorted(case.time, t90))
        side = "right" if st["phi_deg"][min(k, case.time.size - 1)] > 0 else "left"
        return f"drop to the {side}, through 90 deg at {t90:.2f} s"
    phi = np.abs(st["phi_deg"])
    return f"no drop, largest \\|phi\\| {phi.max():.1f} deg"


def mush(case) -> str:
    """The alpha peaks (prominence 0.5 deg, as flight_summary.py) and the wing panels stalled at
    the first peak and at the last trough: the repeated stall and unstall of a mush."""
    a = case.state["alpha_deg"]
    t = case.time
    peaks, _ = find_peaks(a, prominence=0.5)
    troughs, _ = find_peaks(-a, prominence=0.5)
    if peaks.size == 0:
        return "no alpha peak"
    out = f"{peaks.size} peaks, first {a[peaks[0]]:.1f} deg at {t[peaks[0]]:.2f} s"
    if peaks.size > 1:
        out += f", spacing {np.diff(t[peaks]).mean():.2f} s"
    if troughs.size:
        out += f"; trough {a[troughs[-1]]:.1f} deg"
    return out


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--model", default="regularised", choices=("paper", "regularised", "spread"))
    p.add_argument("--wing-panels", type=int, nargs="+", default=[8, 16])
    p.add_argument("--separation", default="static", choices=("static", "memory"))
    args = p.parse_args()
    print("| scenario | wing panels | stall model | separation | t_stall s | roll | alpha | unconverged steps |")
    print("|---|---|---|---|---|---|---|---|")
    for label, spec_name, man_name in SCENARIOS:
        for n in args.wing_panels:
            t = time.time()
            spec = load_specimen(ROOT / "specimens" / f"{spec_name}.toml")
            spec = spec.with_split_panels("wing", n // 8)
            path = ROOT / "rigs" / f"{man_name}.toml"
            rig, _ = load_flight_rig(path)
            rig = override(rig, {"stall_model": args.model, "separation": args.separation})
            run = run_flight(spec, rig.maneuver(maneuver_name(path)), solver_options(rig))
            case = run.cases[0]
            print(
                f"| {label} | {n} | {args.model} | {args.separation} | {case.attrs['t_stall']:.2f} | {outcome(case)} | "
                f"{mush(case)} | {case.attrs['unconverged_steps']} |",
                flush=True,
            )
            print(f"# {label} {n}: {time.time() - t:.0f} s", file=sys.stderr, flush=True)


if __name__ == "__main__":
    main()
