"""Speedup of `tunnel batch` with 2 local workers over 1 (whole-process wall time).

    python benchmarks/batch_speedup.py [--campaign benchmarks/campaign_speedup.toml] [--workers 2]

Runs the campaign twice as separate `tunnel batch` processes, each into a fresh
temporary output directory (so no task is skipped): once with --workers 1,
once with --workers N; prints both wall times and the ratio.  Recorded
figures: benchmarks/BATCH.md.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def timed_batch(campaign: Path, workers: int) -> float:
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, "-m", "tunnel", "batch", str(campaign), "--workers", str(workers), "--out", out]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            sys.exit(f"tunnel batch --workers {workers} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
        n = len(list(Path(out).glob("*.h5")))
    print(f"--workers {workers}: {wall:6.1f} s wall, {n} result files")
    return wall


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--campaign", type=Path, default=ROOT / "benchmarks" / "campaign_speedup.toml")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    print(f"{args.campaign.name}; {os.cpu_count()} CPU(s); python {sys.version.split()[0]}")
    one = timed_batch(args.campaign, 1)
    many = timed_batch(args.campaign, args.workers)
    print(f"speedup {args.workers} workers / 1 worker: {one / many:.2f}x")


if __name__ == "__main__":
    main()
