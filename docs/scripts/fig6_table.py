"""The paper's Fig. 6 set: roll-damping curves of the three configurations (docs/validation.md, section 4).

Run from the repository root: ``python docs/scripts/fig6_table.py``.  Runs the
main job's rig on specimens/basic_wing.toml, drooped_wing.toml and
yankee.toml (the same as ``tunnel roll-osc SPECIMEN``), prints the Markdown
table (``*`` marks angles with unconverged steps) and copies the damping
figures to docs/figures/; the basic wing's span load through a cycle and its loops are
drawn from the same rig at 60 steps per cycle, where 18 deg autorotates.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import h5py

ROOT = Path(__file__).resolve().parents[2]
SPECIMENS = ("basic_wing", "drooped_wing", "yankee")


def main():
    columns = {}
    with tempfile.TemporaryDirectory() as tmp:
        for stem in SPECIMENS:
            out = Path(tmp) / f"{stem}-roll-osc.h5"
            subprocess.run(
                [sys.executable, "-m", "tunnel", "roll-osc", f"specimens/{stem}.toml", "--out", str(out)],
                cwd=ROOT,
                check=True,
                capture_output=True,
            )
            with h5py.File(out) as f:
                alpha = f["reduction/alpha_deg"][()]
                values = f["reduction/Clp_plus_Clbetadot_sin_alpha"][()]
                conv = [bool(f[f"cases/{k}"].attrs["converged"]) for k in sorted(f["cases"])]
            columns[stem] = [f"{v:+.3f}" + ("" if ok else "*") for v, ok in zip(values, conv)]
            png = Path(tmp) / f"{stem}-roll-osc-damping.png"
            shutil.copy(png, ROOT / "docs" / "figures" / png.name)
        # the span load through a cycle and the loops: the basic wing at 60 steps per cycle, where
        # 18 deg takes the autorotative branch (+0.154; at the main job's 120 steps it stays damped)
        out = Path(tmp) / "60" / "basic_wing-roll-osc.h5"
        out.parent.mkdir()
        subprocess.run(
            [
                sys.executable,
                "-m",
                "tunnel",
                "roll-osc",
                "specimens/basic_wing.toml",
                "--steps-per-cycle",
                "60",
                "--out",
                str(out),
            ],
            cwd=ROOT,
            check=True,
            capture_output=True,
        )
        for what in ("span-load-cycle", "loops"):
            shutil.copy(out.parent / f"basic_wing-roll-osc-{what}.png", ROOT / "docs" / "figures")
    print("| alpha0 deg | basic wing | drooped outboard wing | complete configuration |")
    print("|---|---|---|---|")
    for i, a in enumerate(alpha):
        print(f"| {a:.0f} | " + " | ".join(columns[s][i] for s in SPECIMENS) + " |")


if __name__ == "__main__":
    main()
