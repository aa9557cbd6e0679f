"""Kills, Ctrl-C and worker lifetimes: regression tests for issue 14, items 1, 8 and 10, and its kill test.

* Ctrl-C while solving gives one line, exit code 130, no traceback and no partial output
  (issue item 10: 116 lines, two tracebacks and numba's CPUDispatcher SystemError).
* A kill at every write point of the output transaction (the state it leaves copied at each event,
  and real SIGKILLs on both sides of the commit point), and SIGKILL at random moments of a real run,
  leave the old output set byte-identical or the new set complete (issue item 1, the kill test).
* SIGKILL of ``tunnel batch --workers 2`` leaves no worker running (issue item 8).
* Two runs with the same ``--out``: the second is refused in one line (issue item 1).
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import h5py
import pytest

from tests.conftest import BASIC, ROOT, TUNNEL

# a run that solves for minutes: interrupted long before it could finish
# (1e6 steps, 10 wake rows; it flies 8.6e5 chords, inside the 1e6 that tunnel.config.rigs admits)
LONG = ["roll-osc", BASIC, "--alpha", "4", "--cycles", "10000", "--steps-per-cycle", "100", "--no-png"]


def _snapshot(directory: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(directory.iterdir()) if p.is_file()}


def _wait_for(predicate, timeout: float, what: str):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if predicate():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def _solving(directory: Path, name: str, proc=None):
    """True once the run holds its output transaction (it has started solving); raises if
    the process ended first."""

    def started():
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"the run ended first (exit {proc.returncode}): {proc.stderr.read()}")
        return any(directory.glob(f".{name}.txn-*"))

    return started


def _is_complete_set(directory: Path, name: str) -> bool:
    """The result file is readable and every figure it lists is there and a whole PNG."""
    from tunnel.io.hdf5 import previous_outputs, read_run

    path = directory / name
    read_run(path)
    for fig in previous_outputs(path):
        data = (directory / fig).read_bytes()
        if not (data.startswith(b"\x89PNG") and data.endswith(b"IEND\xaeB`\x82")):
            return False
    return True


# --------------------------------------------------------------------------- Ctrl-C


@pytest.mark.slow
@pytest.mark.parametrize("existing", [False, True])
def test_ctrl_c_while_solving_is_one_line_and_exit_130(tmp_path, existing):
    out = tmp_path / "o.h5"
    if existing:
        out.write_bytes(b"an earlier result")
    before = _snapshot(tmp_path)
    proc = subprocess.Popen(
        [*TUNNEL, *LONG, "--out", str(out)], cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        _wait_for(_solving(tmp_path, out.name, proc), 240, "the run to start")
        time.sleep(1.0)
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 130, stderr
    expected = f"interrupted; {out} kept as before" if existing else "interrupted; nothing written"
    lines = [l for l in stderr.strip().splitlines() if not l.startswith("compiling the solver's kernels")]
    assert lines == [expected]
    assert "Traceback" not in stdout + stderr and "SystemError" not in stderr
    assert _snapshot(tmp_path) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(before)


@pytest.mark.slow
def test_second_run_on_the_same_out_is_refused(tmp_path):
    out = tmp_path / "o.h5"
    first = subprocess.Popen(
        [*TUNNEL, *LONG, "--out", str(out)], cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        _wait_for(_solving(tmp_path, out.name, first), 240, "the first run to start")
        second = subprocess.run(
            [*TUNNEL, *LONG, "--out", str(out)], cwd=tmp_path, capture_output=True, text=True, timeout=240
        )
        assert second.returncode == 2
        lines = second.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"error: {out}: in use by tunnel process {first.pid}")
    finally:
        first.kill()
        first.wait()


# --------------------------------------------------------------------------- kill test

_KILLER = textwrap.dedent("""
    # Write a result over an existing one, with an action at each write event of the transaction:
    # every rename, file flush, figure save (or write of a figure drawn by a forked child: the
    # children write nothing) and HDF5 dataset write counts.  K > 0: SIGKILL this
    # process at event number K.  K = 0: at every event copy the output directory, as it stands,
    # to <argv[3]>/<event>: what a SIGKILL at that event would leave (the process is stopped
    # while it copies; data it still holds in its own buffers is in neither).
    import os, shutil, signal, sys
    sys.path.insert(0, {tests!r})
    K = int(sys.argv[1])
    out = sys.argv[2]
    count = [0]
    writer = os.getpid()

    def tick():
        if os.getpid() != writer:  # a forked child drawing a figure into memory
            return
        count[0] += 1
        if K == 0:
            shutil.copytree(os.path.dirname(out), os.path.join(sys.argv[3], str(count[0])), symlinks=True)
        elif count[0] == K:
            os.kill(os.getpid(), signal.SIGKILL)

    from tunnel.io import transaction, hdf5
    real_replace, real_fsync = os.replace, transaction._fsync_file
    def replace(a, b):
        tick(); real_replace(a, b); tick()
    def fsync(p):
        tick(); real_fsync(p)
    transaction.os.replace = replace
    transaction._fsync_file = fsync
    real_case = hdf5._write_case
    def write_case(*a):
        tick(); real_case(*a)
    hdf5._write_case = write_case
    real_figure = transaction._write_figure
    def write_figure(*a):
        tick(); real_figure(*a)
    transaction._write_figure = write_figure
    from matplotlib.figure import Figure
    real_save = Figure.savefig
    def savefig(self, *a, **k):
        tick(); real_save(self, *a, **k)
    Figure.savefig = savefig

    from factories import {factory}
    from tunnel.plots.workers import FigureServer, available
    draw = FigureServer().draw if {server} and available() else None
    transaction.write_result(out, {factory}(), "new", dpi=30, draw=draw)
    print("events", count[0])
""")


def _recovered_outcome(directory: Path, old: dict[str, bytes], where) -> str:
    """Check the directory a killed writer left, recover it as the next writer does, and say
    which set it holds: "old" (byte for byte) or "new" (complete)."""
    from tunnel.io.hdf5 import previous_outputs
    from tunnel.io.transaction import Transaction

    for name, data in _snapshot(directory).items():  # never a truncated figure, even before recovery
        if name.endswith(".png"):
            assert data.endswith(b"IEND\xaeB`\x82"), (where, name)
    Transaction(directory / "r.h5").abort()  # the next writer: recovers, then gives up
    after = _snapshot(directory)
    assert not any(p.name.startswith(".") for p in directory.iterdir()), where
    if after == old:
        return "old"
    assert _is_complete_set(directory, "r.h5"), where
    assert h5py.File(directory / "r.h5").attrs["tunnel_version"] == "new", where
    assert set(after) == {"r.h5", *previous_outputs(directory / "r.h5")}, where
    return "new"


def _fresh_copy(directory: Path, old: dict[str, bytes]) -> None:
    import shutil

    if directory.exists():
        shutil.rmtree(directory)
    directory.mkdir()
    for name, data in old.items():
        (directory / name).write_bytes(data)


@pytest.mark.parametrize("server", [False, True], ids=["figures-here", "figures-forked"])
def test_sigkill_at_every_write_point_leaves_old_or_new_set(tmp_path, server):
    """The kill test, deterministic part: a kill at each of the transaction's write events in
    turn.  After the next writer's recovery the directory holds the old set byte for byte or
    the new set complete; before recovery no figure is ever truncated.

    One writer copies the directory at every event (the state a SIGKILL there leaves, recovered
    and checked one copy at a time), and real SIGKILLs at the last event that leaves the old set
    and the first that leaves the new one must give the same outcomes as the copies.  With
    ``server`` the figures are drawn by a forked figure server's children (the command line's
    way, `tunnel.plots.workers.FigureServer`) and written by the writer."""
    from factories import roll_osc_run

    from tunnel.io.transaction import write_result

    base = tmp_path / "base"
    write_result(base / "r.h5", roll_osc_run(alphas_deg=(0.0, 30.0)), "old", dpi=30)
    old = _snapshot(base)
    script = tmp_path / "killer.py"
    script.write_text(_KILLER.format(tests=str(ROOT / "tests"), factory="roll_osc_run", server=server))

    out_dir, states = tmp_path / "out", tmp_path / "states"
    _fresh_copy(out_dir, old)
    res = subprocess.run(
        [sys.executable, str(script), "0", str(out_dir / "r.h5"), str(states)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == 0 and res.stdout.startswith("events"), res.stderr
    events = int(res.stdout.split()[1])
    assert sorted(int(p.name) for p in states.iterdir()) == list(range(1, events + 1))
    outcomes = [_recovered_outcome(states / str(k), old, k) for k in range(1, events + 1)]
    assert "old" in outcomes and "new" in outcomes  # both sides of the commit point hit
    assert outcomes == sorted(outcomes, reverse=True)  # the old set up to the commit point, the new after it

    last_old = outcomes.index("new")  # event numbers start at 1
    for k in (last_old, last_old + 1):
        _fresh_copy(out_dir, old)
        res = subprocess.run(
            [sys.executable, str(script), str(k), str(out_dir / "r.h5")], capture_output=True, text=True, timeout=300
        )
        assert res.returncode == -signal.SIGKILL, res.stderr
        assert _recovered_outcome(out_dir, old, f"SIGKILL at event {k}") == outcomes[k - 1]


@pytest.mark.slow
def test_sigkill_at_random_moments_of_a_real_run(tmp_path):
    """The kill test on the command line: the main job's roll oscillation, small (S of the issue,
    with figures), killed at seeded random moments over its duration; each time the old complete
    set survives byte-identical, or (after recovery) the new set is complete."""
    from tunnel.io.transaction import Transaction

    args = [*TUNNEL, "roll-osc", BASIC, "--alpha", "0,10", "--cycles", "2", "--steps-per-cycle", "16", "--out", "o.h5"]
    t0 = time.monotonic()
    subprocess.run(args, cwd=tmp_path, check=True, capture_output=True, timeout=600)
    duration = time.monotonic() - t0
    old = _snapshot(tmp_path)
    assert len(old) > 3
    rng = random.Random(14)
    outcomes = []
    for _ in range(3):
        proc = subprocess.Popen(args, cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(rng.uniform(0.5, 1.0) * duration)
        proc.kill()
        proc.wait()
        Transaction(tmp_path / "o.h5").abort()  # the next writer: recovers, then gives up
        now = _snapshot(tmp_path)
        if now == old:
            outcomes.append("old")
        else:
            assert _is_complete_set(tmp_path, "o.h5")
            outcomes.append("new")
            old = now
        assert not any(p.name.startswith(".") for p in tmp_path.iterdir())
    assert len(outcomes) == 3


# --------------------------------------------------------------------------- batch workers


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


def _alive(pid: int) -> bool:
    try:
        state = (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_sigkill_of_batch_leaves_no_workers(tmp_path):
    campaign = tmp_path / "c.toml"
    campaign.write_text(
        textwrap.dedent(f"""
        name = "orphans"
        root = "{ROOT.as_posix()}"
        out = "{(tmp_path / "out").as_posix()}"
        specimens = ["specimens/basic_wing.toml"]
        png = false
        [[runs]]
        rig = "rigs/roll_osc.toml"
        alpha_deg = [4]
        cycles = 10000
        steps_per_cycle = 100
        frequency_hz = [0.3, 0.4]
    """)
    )
    proc = subprocess.Popen(
        [*TUNNEL, "batch", str(campaign), "--workers", "2"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    try:
        _wait_for(
            lambda: len(_children(proc.pid)) >= 2 and any((tmp_path / "out").glob(".*.txn-*")),
            240,
            "two workers solving",
        )
        workers = _children(proc.pid)
        proc.kill()
        proc.wait()
        _wait_for(lambda: not any(_alive(w) for w in workers), 20, "the workers to die with their parent")
    finally:
        proc.kill()
        for w in _children(proc.pid):
            os.kill(w, signal.SIGKILL)
    # a second campaign into the same directory is not refused by a lock of the dead one
    from tunnel.io.transaction import DirectoryLock

    with DirectoryLock(tmp_path / "out"):
        pass


def test_two_campaigns_into_one_directory(tmp_path):
    """Issue 14, item 3: the second campaign writing into a directory in use is refused."""
    from tunnel.cli.batch import run_batch
    from tunnel.io.transaction import DirectoryLock

    campaign = tmp_path / "c.toml"
    campaign.write_text(
        textwrap.dedent(f"""
        name = "second"
        root = "{ROOT.as_posix()}"
        out = "{(tmp_path / "out").as_posix()}"
        specimens = ["specimens/basic_wing.toml"]
        png = false
        [[runs]]
        rig = "rigs/roll_osc.toml"
        alpha_deg = [4]
    """)
    )
    with DirectoryLock(tmp_path / "out"):
        assert run_batch(campaign, 1, None, None) == 2
    assert not any((tmp_path / "out").glob("*.h5"))
