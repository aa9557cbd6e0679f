"""Issue 14, item 4 on the Dask path: a campaign's tasks die with ``tunnel batch --scheduler``.

Local workers die with the batch process (tests/cli/test_interrupts.py, PR_SET_PDEATHSIG).  On a
Dask cluster the workers are the cluster's and outlive the client by design, and Dask lets a
running task finish even when nobody wants its result any more: a SIGKILLed campaign would
leave its tasks solving for hours and holding their results' locks.  `tunnel.campaign.batch` stops
such a task between two solver steps (`run_task_on_dask`).  Here a one-worker local cluster
(separate processes) runs a long task; the batch is SIGKILLed while the task solves; the task
must let go of its output (staging directory removed, lock free) within 20 s, the result
must not appear, and the cluster's worker must still be alive for other clients.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from tests.conftest import ROOT

CLUSTER = textwrap.dedent("""
    import sys
    from distributed import LocalCluster
    if __name__ == "__main__":
        cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None)
        print(cluster.scheduler_address, flush=True)
        sys.stdin.read()
        cluster.close()
""")


def _wait_for(predicate, timeout: float, what: str):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if predicate():
            return
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


def _children(pid: int) -> list[int]:
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry.name))
    return out


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_sigkill_of_batch_stops_its_dask_tasks(tmp_path):
    from tunnel.io.transaction import DirectoryLock, Transaction

    # the kernels compiled and cached first: with a cold cache the worker's first step compiles
    # them (about 40 s here), and a stop by the progress check waits for that step
    subprocess.run(
        [
            sys.executable,
            "-m",
            "tunnel",
            "roll-osc",
            "specimens/basic_wing.toml",
            "--alpha",
            "4",
            "--cycles",
            "2",
            "--steps-per-cycle",
            "8",
            "--no-png",
            "--out",
            str(tmp_path / "warm.h5"),
        ],
        cwd=ROOT,
        check=True,
        capture_output=True,
    )
    script = tmp_path / "cluster.py"
    script.write_text(CLUSTER)
    cluster = subprocess.Popen(
        [sys.executable, str(script)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
        cwd=tmp_path,
    )
    batch = None
    try:
        address = cluster.stdout.readline().strip()
        assert address.startswith("tcp://"), address
        out = tmp_path / "out"
        campaign = tmp_path / "c.toml"
        campaign.write_text(
            textwrap.dedent(f"""
            name = "dask-orphans"
            root = "{ROOT.as_posix()}"
            out = "{out.as_posix()}"
            specimens = ["specimens/basic_wing.toml"]
            png = false
            [[runs]]
            rig = "rigs/roll_osc.toml"
            alpha_deg = [4]
            cycles = 10000
            steps_per_cycle = 100
        """)
        )
        batch = subprocess.Popen(
            [sys.executable, "-m", "tunnel", "batch", str(campaign), "--scheduler", address],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        staging = lambda: list(out.glob(".*.txn-*")) if out.is_dir() else []  # noqa: E731
        _wait_for(lambda: staging(), 240, "the task solving on the Dask worker")
        workers = [p for p in _children(cluster.pid) if "spawn_main" in Path(f"/proc/{p}/cmdline").read_text()]
        batch.kill()
        batch.wait()
        _wait_for(lambda: not staging(), 20, "the Dask task to stop after its client was killed")
        result = out / "basic_wing-roll-osc.h5"
        with Transaction(result):  # the task's lock is free
            pass
        assert not result.exists()
        with DirectoryLock(out):
            pass
        assert workers and all(Path(f"/proc/{w}").exists() for w in workers), "the cluster's worker died"
    finally:
        if batch is not None and batch.poll() is None:
            batch.kill()
        cluster.stdin.close()
        try:
            cluster.wait(timeout=30)
        except subprocess.TimeoutExpired:
            for p in _children(cluster.pid):
                os.kill(p, signal.SIGKILL)
            cluster.kill()


def test_a_lost_cancellation_stops_the_task_between_two_steps(monkeypatch):
    """The watch's fallback (`tunnel.campaign.batch._DaskCancelWatch`): when the exception raised into
    the task's thread is lost, as it was in about one run in three while a Dask worker compiled
    its kernels, the run's progress check stops the task at the next solver step.  Here the
    raise is made a no-op and the worker's task state is a stand-in: the task is marked
    cancelled 0.5 s into a roll of 10000 cycles, and `TaskCancelled` must come within the
    poll, the fallback's wait and one step (2.5 s plus a margin for a loaded machine)."""
    import ctypes
    import threading
    from types import SimpleNamespace

    import numpy as np

    from tunnel.aero.options import SolverOptions
    from tunnel.campaign import batch
    from tunnel.io.toml import load_specimen
    from tunnel.rigs.runs import OscillationParameters, run_oscillation

    spec = load_specimen(ROOT / "specimens" / "basic_wing.toml")
    run_oscillation(
        spec,
        OscillationParameters(kind="roll-osc", alpha_deg=np.array([4.0]), cycles=2, steps_per_cycle=8),
        SolverOptions(),
    )  # the kernels compiled first
    task_state = SimpleNamespace(state="executing")
    watch = batch._DaskCancelWatch()
    watch._worker = SimpleNamespace(state=SimpleNamespace(tasks={"k": task_state}))
    watch._key = "k"
    monkeypatch.setattr(ctypes.pythonapi, "PyThreadState_SetAsyncExc", lambda *args: 0)  # the raise is lost
    threading.Timer(0.5, lambda: setattr(task_state, "state", "cancelled")).start()
    rig = OscillationParameters(kind="roll-osc", alpha_deg=np.array([4.0]), cycles=10000, steps_per_cycle=100)
    t0 = time.monotonic()
    with pytest.raises(batch.TaskCancelled):
        with watch:
            run_oscillation(spec, rig, SolverOptions(), progress=watch.check)
    assert time.monotonic() - t0 < 10.0
