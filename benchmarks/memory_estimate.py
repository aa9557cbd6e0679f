"""The resource estimate (tunnel.config.resources) against measured peak memory and run time.

Runs the basic wing re-panelled to N equal panels per half (the paper's section) as
separate processes, reads each process's peak resident size (``wait4``'s ``ru_maxrss``) and
its CPU time, and prints them beside the estimate `tunnel validate` and the run summary show:

    python benchmarks/memory_estimate.py [static|roll] [N ...]

``static``: one steady angle (4 deg, up), the steady solve on N panels (the panel system and
the Newton Jacobians dominate).  ``roll``: a forced roll at 2 angles, 2 cycles of 16 steps
(the wake and the histories grow).  Figures are recorded in docs/validation.md section 9.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BASIC = ROOT / "specimens" / "basic_wing.toml"


def specimen(directory: Path, panels: int) -> Path:
    text = BASIC.read_text(encoding="utf-8")
    text = re.sub(
        r"chords = \[[^\]]*\].*\n",
        f'panels = {panels}\nspacing = "uniform"\nstations = [0.0, 1.0]\nstation_chords = [4.0, 4.0]\n',
        text,
    )
    text = text.replace('table = "sections/', f'table = "{ROOT.as_posix()}/specimens/sections/')
    path = directory / f"wing{panels}.toml"
    path.write_text(text, encoding="utf-8")
    return path


ARGS = {
    "static": ["static", "--alpha", "4", "--direction", "up", "--no-png"],
    "roll": ["roll-osc", "--alpha", "0,10", "--cycles", "2", "--steps-per-cycle", "16", "--no-png"],
}


def estimate(kind: str, spec: Path):
    from tunnel.aero.options import SolverOptions
    from tunnel.config.resources import oscillation_estimate, static_estimate
    from tunnel.config.rigs import override, rig_for
    from tunnel.io.toml import load_specimen

    s = load_specimen(spec)
    if kind == "static":
        rig = override(rig_for("static"), {"alpha_deg": "4", "direction": "up"})
        return static_estimate(s, rig, SolverOptions())
    rig = override(rig_for("roll-osc"), {"alpha_deg": "0,10", "cycles": 2, "steps_per_cycle": 16})
    return oscillation_estimate(s, rig, SolverOptions())


def measure(kind: str, spec: Path, out: Path) -> tuple[float, float, float]:
    """Peak RSS [bytes], CPU seconds (user + system) and wall seconds of one run."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [sys.executable, "-m", "tunnel", ARGS[kind][0], str(spec), *ARGS[kind][1:], "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise RuntimeError(f"{kind} {spec.name}: exit {proc.returncode}: {proc.stderr.read().decode()[-400:]}")
    return usage.ru_maxrss * 1024.0, usage.ru_utime + usage.ru_stime, wall


def main(argv: list[str]) -> int:
    from tunnel.config.resources import format_bytes

    kind = argv[1] if len(argv) > 1 else "static"
    sizes = [int(a) for a in argv[2:]] or ([100, 200, 400] if kind == "static" else [25, 50, 100])
    print(
        f"{'panels':>7} {'estimate':>10} {'peak RSS':>10} {'est/peak':>8} {'work':>9} {'newton':>9} "
        f"{'CPU s':>7} {'wall s':>7}"
    )
    with tempfile.TemporaryDirectory() as tmp:
        for n_half in sizes:
            spec = specimen(Path(tmp), n_half)
            e = estimate(kind, spec)
            rss, cpu, wall = measure(kind, spec, Path(tmp) / f"o{n_half}.h5")
            print(
                f"{e.panels:>7} {format_bytes(e.memory):>10} {format_bytes(rss):>10} {e.memory / rss:>8.2f} "
                f"{e.work:>9.2g} {e.work_terms.get('newton', 0.0):>9.2g} {cpu:>7.1f} {wall:>7.1f}",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
