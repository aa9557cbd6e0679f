"""The peers' forced-roll rig (benchmarks/run.py section 5) against its own discretisation.

    python benchmarks/peer_convergence.py [--tunnel-only] [--json FILE]

Clp + Clbetadot sin(alpha) at alpha 5 deg on the flat AR 6.1 wing of the PteraSoftware
comparison, +-15 deg at 0.3 Hz, 3 cycles with the last kept, for each code against its own
parameters: the steps per cycle (both), the panels per half span (both) and PteraSoftware's
chordwise rows (its UVLM; `tunnel` is a lifting line and has none).  AVL (`optvl`, the
``avl`` extra), where installed, gives the steady roll-rate derivative dCl'/dp' of the
same lattice (quasi-steady, stability axes) as a third reading.

A damping compared between the codes is meaningful only where each is converged in what
the comparison holds fixed: this prints each code's change per halving so the rig's step can
be chosen on that ground.  Each PteraSoftware case runs in a process of its own, as in
run.py.  No timing is asserted; times are printed for orientation only.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
_spec = importlib.util.spec_from_file_location("benchmarks_run", HERE / "run.py")
assert _spec is not None and _spec.loader is not None
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)

TUNNEL = [(8, 40), (8, 80), (8, 160), (16, 40), (32, 40), (64, 40)]  # (panels per half, steps per cycle)
PTERA = [(8, 40, 1), (8, 80, 1), (8, 160, 1), (8, 40, 2), (8, 40, 4), (8, 80, 4), (16, 40, 1), (32, 40, 1)]
AVL = [(1, 8), (4, 8), (8, 8), (1, 16), (8, 16), (1, 32), (8, 32), (1, 64), (8, 64)]  # (chordwise, per half)


def _tunnel_steady(n_half: int) -> float:
    """`tunnel`'s steady roll-rate derivative of the same wing: Cl at pb/2V = +-0.02 (the static
    rig, AVL's reading of the lattice), alpha 5 deg."""
    import numpy as np

    from tunnel.aero.options import SolverOptions
    from tunnel.rigs.runs import StaticParameters, run_static

    spec = bench.rectangular_wing(
        bench.SPAN / bench.CHORD,
        n_half,
        span=bench.SPAN,
        section=bench.linear_section(linear_to_deg=75.0),
        dihedral=math.radians(bench.DIHEDRAL_DEG),
    )
    cl = []
    for pb2v in (0.02, -0.02):
        params = StaticParameters(alpha_deg=np.array([5.0]), pb2v=pb2v, velocity=bench.V_PT, density=bench.RHO)
        cl.append(float(run_static(spec, params, SolverOptions()).reduction["Cl"][0]))
    return (cl[0] - cl[1]) / 0.04


def _ptera_case(n_half: int, steps: int, chordwise: int) -> dict:
    code = (
        f"import json, sys, importlib.util; sys.path.insert(0, {str(HERE.parent)!r});"
        f"spec = importlib.util.spec_from_file_location('b', {str(HERE / 'run.py')!r});"
        "b = importlib.util.module_from_spec(spec); spec.loader.exec_module(b); import pterasoftware as ps;"
        f"print(json.dumps(b._ptera_roll(ps, 5.0, n_half={n_half}, steps={steps}, chordwise={chordwise})))"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    setup, total, clp = json.loads(r.stdout.strip().splitlines()[-1])
    return {"n_half": n_half, "steps": steps, "chordwise": chordwise, "clp": clp, "seconds": total}


def _avl_case(chordwise: int, n_half: int) -> dict | None:
    if importlib.util.find_spec("optvl") is None:
        return None
    L = bench.SPAN / 2
    y, z = L * math.cos(math.radians(bench.DIHEDRAL_DEG)), L * math.sin(math.radians(bench.DIHEDRAL_DEG))
    c = bench.CHORD
    text = (
        f"peer wing\n0.0\n0 0 0.0\n{bench.SPAN * c:.6f} {c:.6f} {bench.SPAN:.6f}\n{c / 4:.6f} 0 0\n0.0\n"
        f"SURFACE\nwing\n{chordwise} 1.0 {n_half} 0.0\nYDUPLICATE\n0.0\n"
        f"SECTION\n0 0 0 {c:.6f} 0\nSECTION\n0 {y:.6f} {z:.6f} {c:.6f} 0\n"
    )
    code = (
        "import json, sys, optvl; s = optvl.OVLSolver(geo_file=sys.argv[1]); s.set_variable('alpha', 5.0);"
        "s.execute_run(); print(json.dumps(float(s.get_stab_derivs()[\"dCl'/dp'\"])))"
    )
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "wing.avl"
        f.write_text(text)
        r = subprocess.run([sys.executable, "-c", code, str(f)], capture_output=True, text=True, check=True)
    return {"chordwise": chordwise, "n_half": n_half, "clp": json.loads(r.stdout.strip().splitlines()[-1])}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--tunnel-only", action="store_true", help="skip PteraSoftware and AVL")
    ap.add_argument("--json", default=None, help="write the table as JSON here")
    args = ap.parse_args(argv)
    out: dict[str, list] = {"tunnel": [], "pterasoftware": [], "avl": []}
    bench._tunnel_roll([5.0])  # imports and kernels, not counted
    for n_half, steps in TUNNEL:
        seconds, clp = bench._tunnel_roll([5.0], n_half=n_half, steps=steps)
        row = {"n_half": n_half, "steps": steps, "clp": float(clp[0]), "seconds": seconds}
        out["tunnel"].append(row)
        print(f"tunnel         {n_half:3d}/half {steps:4d} steps/cycle            {row['clp']:.5f}", flush=True)
    for n_half in (8, 16, 32):
        clp = _tunnel_steady(n_half)
        out["tunnel_steady"] = out.get("tunnel_steady", []) + [{"n_half": n_half, "clp": clp}]
        print(f"tunnel steady  {n_half:3d}/half                            {clp:.5f}", flush=True)
    if not args.tunnel_only:
        if importlib.util.find_spec("pterasoftware") is not None:
            for n_half, steps, chordwise in PTERA:
                row = _ptera_case(n_half, steps, chordwise)
                out["pterasoftware"].append(row)
                print(
                    f"PteraSoftware  {n_half:3d}/half {steps:4d} steps/cycle {chordwise} chordwise {row['clp']:.5f}",
                    flush=True,
                )
        for chordwise, n_half in AVL:
            row = _avl_case(chordwise, n_half)
            if row is None:
                break
            out["avl"].append(row)
            print(f"AVL (steady)   {n_half:3d}/half            {chordwise} chordwise {row['clp']:.5f}", flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
