"""The seeded departure with and without the recovery (docs/notes/controls.md).

    PYTHONPATH=. python docs/scripts/recovery.py [--out docs/figures]

Flies the AA-1 (specimens/yankee.toml) through four maneuvers: the paper's seeded
departure (rigs/departure_seeded.toml), the recovery of rigs/recovery_seeded.toml
(opposite aileron and rudder at the wing drop, forward stick 0.5 s later), and the
recovery's two parts alone (the aileron and rudder without the forward stick, the
forward stick without them).  Prints one line per flight and draws the bank, angle of
attack, roll rate and stalled wing panels against time (controls-recovery.png).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

import tunnel
from tunnel.config.rigs import override

ROOT = Path(__file__).resolve().parents[2]


def flights():
    """(label, configuration) of the four maneuvers."""
    dep = tunnel.load_rig(ROOT / "rigs" / "departure_seeded.toml")
    rec = tunnel.load_rig(ROOT / "rigs" / "recovery_seeded.toml")
    stall_only = [{"event": "stall", "tail_incidence_deg": -15.0}]
    return [
        ("no recovery (departure_seeded)", dep),
        ("recovery: aileron + rudder, then forward stick", rec),
        ("aileron + rudder only", override(rec, {"tail_schedule": stall_only})),
        ("forward stick only", override(rec, {"controls": []})),
    ]


def summary(result) -> dict:
    """The numbers of one flight: drop, largest bank, through 90 deg, wing unstalled for good."""
    case = result.record.cases[0]
    t = case.time
    stalled = case.panels["stalled"][:, :8].any(axis=1)  # the wing's 8 panels
    last = np.nonzero(stalled)[0]
    unstalled = float(t[last[-1] + 1]) if last.size and last[-1] + 1 < t.size else math.nan
    phi = case.state["phi_deg"]
    return {
        "t_stall": case.attrs["t_stall"],
        "t_drop": case.attrs.get("t_drop", math.nan),
        "phi_max": float(np.max(np.abs(phi))),
        "t_phi_max": float(t[np.argmax(np.abs(phi))]),
        "t_roll_90": case.attrs["t_roll_90"],
        "wing_unstalled_from": unstalled,
        "phi_end": float(phi[-1]),
        "V_end": float(case.state["V"][-1]),
        "converged": bool(case.attrs["converged"]),
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "figures")
    args = ap.parse_args()
    spec = tunnel.load_specimen(ROOT / "specimens" / "yankee.toml")
    runs = []
    for label, rig in flights():
        res = tunnel.run(spec, rig)
        s = summary(res)
        runs.append((label, res, s))
        print(
            f"{label:48s} drop {s['t_drop']:.2f} s  |phi| max {s['phi_max']:6.1f} deg at {s['t_phi_max']:.2f} s  "
            f"through 90 deg {s['t_roll_90']:.2f} s  wing unstalled from {s['wing_unstalled_from']:.2f} s  "
            f"phi(6 s) {s['phi_end']:7.1f} deg  V(6 s) {s['V_end']:.0f} ft/s  converged {s['converged']}"
        )
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    for label, res, _ in runs:
        c = res.record.cases[0]
        t = c.time
        axes[0].plot(t, c.state["phi_deg"], label=label)
        axes[1].plot(t, c.state["alpha_deg"])
        axes[2].plot(t, np.degrees(c.state["p"]))
        axes[3].plot(t, c.panels["stalled"][:, :8].sum(axis=1))
    rec = runs[1][1].record.cases[0]
    for ax in axes:
        ax.axvline(rec.attrs["t_drop"], color="0.6", lw=0.8, ls=":")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("bank phi [deg]")
    axes[1].set_ylabel("alpha [deg]")
    axes[2].set_ylabel("roll rate p [deg/s]")
    axes[3].set_ylabel("stalled wing panels")
    axes[3].set_xlabel("time [s] (dotted: the wing drop, |phi| > 15 deg)")
    axes[0].legend(fontsize=8)
    axes[0].set_title("AA-1 seeded departure (paper), with and without the recovery")
    fig.tight_layout()
    args.out.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out / "controls-recovery.png", dpi=110)
    print(f"wrote {args.out / 'controls-recovery.png'}")


if __name__ == "__main__":
    main()
