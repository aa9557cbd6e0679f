"""The AA-1 exported to JSBSim and flown beside tunnel fly (docs/notes/jsbsim.md).

Makes the runs of the export in DIR (static sweeps 0..40 deg at 1-deg steps at beta 0 and 5,
at tail incidences -15, -9, -5 and 5 deg, with r b/2V = 0.05, and with the aileron and the rudder
at -15 and 15 deg; roll and pitch oscillations and the rotary balance at 0..40 deg), exports
them (tunnel export jsbsim), starts JSBSim from the 130-ft/s trim of tunnel.flight.trim and flies
the paper's seeded departure
(rigs/departure_seeded.toml) in JSBSim and in tunnel fly; prints the numbers and writes
docs/figures/jsbsim-departure.png.  Usage:

    python docs/scripts/jsbsim_departure.py DIR [--reuse]
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
YANKEE = ROOT / "specimens" / "yankee.toml"


def tunnel_cli(*args) -> None:
    subprocess.run([sys.executable, "-m", "tunnel", *map(str, args)], check=True, cwd=ROOT, stdout=subprocess.DEVNULL)


def make_runs(d: Path) -> list[Path]:
    files = []

    def static(name, *extra):
        files.append(d / f"{name}.h5")
        tunnel_cli("static", YANKEE, "--alpha", "0:40:1", "--direction", "up", *extra, "--out", files[-1], "--no-png")

    static("static")
    static("static-b5", "--beta", "5")
    for it in (-15, -9, -5, 5):
        static(f"static-t{it}", "--tail-incidence", it)
    static("static-r", "--rb2v", "0.05")
    for deflection in (-15, 15):
        static(f"static-aileron{deflection}", "--control", f"aileron={deflection}")
        static(f"static-rudder{deflection}", "--control", f"rudder={deflection}")
    for kind in ("roll-osc", "pitch-osc"):
        files.append(d / f"{kind}.h5")
        tunnel_cli(kind, YANKEE, "--alpha", "0:40:4", "--out", files[-1], "--no-png")
    files.append(d / "rotary.h5")
    tunnel_cli("rotary", YANKEE, "--alpha", "0:40:5", "--out", files[-1], "--no-png")
    return files


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir", type=Path)
    ap.add_argument("--reuse", action="store_true", help="the runs are in DIR already")
    args = ap.parse_args()
    args.dir.mkdir(parents=True, exist_ok=True)
    names = ["static", "static-b5", "static-t-15", "static-t-9", "static-t-5", "static-t5", "static-r",
             "static-aileron-15", "static-aileron15", "static-rudder-15", "static-rudder15",
             "roll-osc", "pitch-osc", "rotary"]  # fmt: skip
    files = [args.dir / f"{n}.h5" for n in names] if args.reuse else make_runs(args.dir)
    tunnel_cli("export", "jsbsim", YANKEE, *files, "--out", args.dir / "aa1", "--name", "aa1")
    xml = args.dir / "aa1" / "aa1.xml"

    from tunnel.config.maneuver import Maneuver
    from tunnel.flight.free_flight import flight_figures, flight_state, fly
    from tunnel.flight.trim import trim
    from tunnel.io.jsbsim_flight import fly_jsbsim
    from tunnel.io.maneuver import load_flight_rig
    from tunnel.io.toml import load_specimen
    from tunnel.plots.flight import plot_flight_comparison

    yankee = load_specimen(YANKEE)
    tr = trim(yankee, 130.0, 3000.0, mode="level")
    man = Maneuver(velocity=130.0, altitude=3000.0, alpha_deg=math.degrees(tr.alpha),
                   tail_incidence_deg=tr.tail_incidence_deg, duration=5.0, dt=0.01)  # fmt: skip
    hold = fly_jsbsim(xml, man, thrust=tr.thrust)
    st = hold.state
    print(f"trim 130 ft/s: alpha {math.degrees(tr.alpha):.4f} deg, tail {tr.tail_incidence_deg:.4f} deg, "
          f"thrust {tr.thrust:.2f} lbf")  # fmt: skip
    print(
        f"  JSBSim over 5 s: |d alpha| {np.max(np.abs(st['alpha_deg'] - math.degrees(tr.alpha))):.4f} deg, "
        f"|d theta| {np.max(np.abs(st['theta_deg'] - math.degrees(tr.alpha))):.4f} deg, "
        f"|dV| {np.max(np.abs(st['V'] - 130)):.3f} ft/s, |dh| {np.max(np.abs(st['altitude'] - 3000)):.2f} ft"
    )

    rig, _ = load_flight_rig(ROOT / "rigs" / "departure_seeded.toml")
    man = rig.maneuver("departure_seeded")
    tf = fly(yankee, man)
    ts = flight_state(tf)
    js = fly_jsbsim(xml, man)
    figs = flight_figures(tf)
    phi = np.abs(js.state["phi_deg"])
    print(
        f"departure: tunnel stall at {tf.t_stall:.2f} s, |phi| 90 deg at {figs['t_roll_90']:.2f} s, "
        f"max |phi| {figs['phi_max_deg']:.1f} deg"
    )
    print(f"           JSBSim stall event at {js.t_stall:.2f} s, max |phi| {phi.max():.3f} deg (no drop)")
    t = js.time
    for t_end in (0.25, 0.45, 1.0, 2.0, 3.0):
        sel = t <= t_end + 1e-9
        da = np.max(np.abs(js.state["alpha_deg"][sel] - ts["alpha_deg"][sel]))
        dth = np.max(np.abs(js.state["theta_deg"][sel] - ts["theta_deg"][sel]))
        print(f"  to {t_end:.2f} s: |d alpha| {da:.2f} deg, |d theta| {dth:.2f} deg")
    for name in ("alpha_deg", "theta_deg"):
        i, j = int(np.argmax(ts[name][t < 2])), int(np.argmax(js.state[name][t < 2]))
        print(
            f"  first peak of {name}: tunnel {ts[name][i]:.2f} at {t[i]:.2f} s, "
            f"JSBSim {js.state[name][j]:.2f} at {t[j]:.2f} s"
        )
    fig = plot_flight_comparison(t, {"tunnel fly": ts, "JSBSim (exported tables)": js.state},
                                 title="AA-1, the seeded departure (rigs/departure_seeded.toml)")  # fmt: skip
    fig.savefig(ROOT / "docs" / "figures" / "jsbsim-departure.png", dpi=90)


if __name__ == "__main__":
    main()
