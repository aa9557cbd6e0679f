"""The CPU and wall time of a run's figures against the number of processes that draw them.

    python benchmarks/figure_processes.py [RESULT.h5] [--rounds 8] [--json FILE]

The run's figures (by default the main job's: `tunnel roll-osc specimens/basic_wing.toml`, run
here first into a temporary directory) are drawn as the figure server draws them: matplotlib
loaded and warmed up in this process (`tunnel.plots.workers.warm_up`), then `ForkedFigures`
with 1, 2, ... processes up to one per figure, each set in turn for ``--rounds`` rounds.  The
wall time is that of `ForkedFigures` from its fork to its last figure; the CPU is that of its
children (``RUSAGE_CHILDREN``, reaped by `collect`).  Every set's PNGs are checked to be the
bytes drawn in this process.  Speed is never asserted; the machine is shared: compare the rows
of one run.  Linux with two or more processors only (`tunnel.plots.workers.available`).
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tunnel.io.hdf5 import read_run  # noqa: E402
from tunnel.plots import workers  # noqa: E402


def _main_job_result(directory: Path) -> Path:
    out = directory / "main.h5"
    subprocess.run(
        [sys.executable, "-m", "tunnel", "roll-osc", "specimens/basic_wing.toml", "--out", str(out), "--no-png"],
        cwd=ROOT,
        check=True,
        capture_output=True,
    )
    return out


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("result", nargs="?", help="a result file (default: the main job, run here first)")
    ap.add_argument("--rounds", type=int, default=8)
    ap.add_argument("--json", help="write the figures to this JSON file")
    args = ap.parse_args(argv)
    if not workers.available():
        sys.exit("figures are drawn in forked processes on Linux with two or more processors only")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(args.result) if args.result else _main_job_result(Path(tmp))
        run = read_run(path)
    from tunnel.plots.render import figure_names, render_png

    names = figure_names(run, "r")
    reference = render_png(run, range(len(names)))  # the bytes drawn here (and matplotlib loaded)
    workers.warm_up()
    counts = sorted(set(range(1, min(len(names), workers.processors()) + 1)) | {len(names)})
    rows: dict[int, list[tuple[float, float]]] = {k: [] for k in counts}
    for _ in range(args.rounds):
        for k in counts:
            cpu = _children_cpu()
            t = time.perf_counter()
            got = workers.ForkedFigures(run, "r", workers=k).collect()
            rows[k].append((time.perf_counter() - t, _children_cpu() - cpu))
            if [png for _, png in got] != reference:
                sys.exit(f"{k} process(es): the PNGs differ from those drawn here")
    print(f"{len(names)} figures of {path.name}, {args.rounds} rounds, {workers.processors()} processors; medians:")
    print("processes   wall s    CPU s")
    out = {"figures": names, "processors": workers.processors(), "rounds": args.rounds, "rows": {}}
    for k, samples in rows.items():
        wall = statistics.median(s[0] for s in samples)
        cpu = statistics.median(s[1] for s in samples)
        print(f"{k:9d} {wall:8.3f} {cpu:8.3f}")
        out["rows"][str(k)] = {"wall_s": wall, "cpu_s": cpu, "samples": samples}
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
