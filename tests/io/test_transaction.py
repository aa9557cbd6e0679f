"""The output transaction (tunnel.io.transaction): a result's files replaced together, or not at all.

Regression tests for issue 14, items 1 and 11 (figures written in place, mixed runs, stray
temporary files) and the interrupt behaviour of the writer.  Runs are the synthetic records of
`tests/factories.py`; no solver is run here.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import h5py
import pytest

from tests.factories import roll_osc_run, static_run
from tunnel.io import transaction
from tunnel.io.hdf5 import previous_outputs, read_run
from tunnel.io.transaction import DirectoryLock, OutputBusy, Transaction, recover, write_result, write_run


def _listing(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir())


def _snapshot(directory: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(directory.iterdir()) if p.is_file()}


def test_result_and_figures_installed_together(tmp_path):
    out = tmp_path / "r.h5"
    written = write_result(out, roll_osc_run(), "test", dpi=30)
    assert written[0] == out
    names = [p.name for p in written[1:]]
    assert names and all(n.startswith("r-") and n.endswith(".png") for n in names)
    assert _listing(tmp_path) == sorted(["r.h5", *names])  # no lock, staging or temporary left
    assert previous_outputs(out) == names  # the file records its figures


def test_new_result_without_figures_removes_the_old_figures(tmp_path):
    """A reader must never see a new result beside figures of an older run (issue 14, item 1)."""
    out = tmp_path / "r.h5"
    write_result(out, roll_osc_run(), "test", dpi=30)
    write_result(out, roll_osc_run(), "test", png=False)
    assert _listing(tmp_path) == ["r.h5"]


def test_figures_of_another_result_are_left_alone(tmp_path):
    write_result(tmp_path / "r-fine.h5", roll_osc_run(), "test", dpi=30)
    before = _snapshot(tmp_path)
    write_result(tmp_path / "r.h5", static_run(), "test", dpi=30)
    write_result(tmp_path / "r.h5", static_run(), "test", png=False)
    after = _snapshot(tmp_path)
    assert {k: v for k, v in after.items() if k.startswith("r-fine")} == before


def test_legacy_file_without_figure_list(tmp_path):
    """Files written before the ``figures`` attribute: their figures are found by name,
    less those of a longer-named result in the same directory."""
    out = tmp_path / "r.h5"
    write_run(out, roll_osc_run(), "test")
    with h5py.File(out, "a") as f:
        del f.attrs["figures"]
    for name in ("r-damping.png", "r-loops.png", "r-fine-damping.png"):
        (tmp_path / name).write_bytes(b"png")
    (tmp_path / "r-fine.h5").write_bytes(b"x")
    assert previous_outputs(out) == ["r-damping.png", "r-loops.png"]


def test_failure_while_staging_keeps_the_old_set_byte_identical(tmp_path):
    out = tmp_path / "r.h5"
    write_result(out, roll_osc_run(), "test", dpi=30)
    before = _snapshot(tmp_path)
    calls = []

    def check():
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_result(out, static_run(), "test", dpi=30, check=check)
    assert _snapshot(tmp_path) == before
    assert _listing(tmp_path) == sorted(before)


def test_second_writer_is_refused_in_one_line(tmp_path):
    out = tmp_path / "r.h5"
    with Transaction(out):
        with pytest.raises(OutputBusy) as err:
            Transaction(out)
        assert str(out) in str(err.value) and "\n" not in str(err.value)
        assert f"process {os.getpid()}" in str(err.value)
    with Transaction(out) as txn:  # released: the next writer gets it
        txn.abort()
    assert _listing(tmp_path) == []


def test_lock_is_released_when_its_process_is_killed(tmp_path):
    out = tmp_path / "r.h5"
    code = textwrap.dedent(f"""
        import sys, time
        from tunnel.io.transaction import Transaction
        t = Transaction({str(out)!r})
        print("locked", flush=True)
        time.sleep(60)
    """)
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "locked"
        with pytest.raises(OutputBusy):
            Transaction(out)
    finally:
        proc.kill()
        proc.wait()
    with Transaction(out) as txn:  # the kernel dropped the dead process's lock
        assert txn.staging.is_dir()
    # the dead writer's staging directory was removed by recovery
    assert _listing(tmp_path) == []


def test_directory_lock(tmp_path):
    with DirectoryLock(tmp_path):
        with pytest.raises(OutputBusy, match=str(tmp_path)):
            DirectoryLock(tmp_path).__enter__()
    with DirectoryLock(tmp_path):
        pass
    assert _listing(tmp_path) == []


def test_recovery_rolls_a_committed_set_forward(tmp_path):
    """A writer killed after its commit record: the next writer completes the new set."""
    (tmp_path / "r.h5").write_bytes(b"old result")
    (tmp_path / "r-a.png").write_bytes(b"old a")
    (tmp_path / "r-gone.png").write_bytes(b"old figure the new set drops")
    staging = tmp_path / ".r.h5.txn-1-abcd"
    staging.mkdir()
    (staging / "r-a.png").write_bytes(b"new a")
    (staging / "r.h5").write_bytes(b"new result")
    (staging / "COMMIT").write_text(json.dumps({"install": ["r-a.png", "r.h5"], "remove": ["r-gone.png"]}))
    (tmp_path / ".r.h5.tmp-99-ffff").write_bytes(b"stray temporary of an old writer")
    actions = recover(tmp_path, "r.h5")
    assert len(actions) == 2
    assert _snapshot(tmp_path) == {"r.h5": b"new result", "r-a.png": b"new a"}


def test_recovery_rolls_an_uncommitted_set_back(tmp_path):
    (tmp_path / "r.h5").write_bytes(b"old result")
    staging = tmp_path / ".r.h5.txn-1-abcd"
    staging.mkdir()
    (staging / "r.h5").write_bytes(b"half a new result")
    with Transaction(tmp_path / "r.h5") as txn:
        assert txn.recovered == ["removed the unfinished write .r.h5.txn-1-abcd"]
    assert _snapshot(tmp_path) == {"r.h5": b"old result"}


def test_stray_temporary_files_cleaned_by_the_next_write(tmp_path):
    """Issue 14, item 11: stray ``.X.h5.tmp-*`` files after a kill were never cleaned up."""
    (tmp_path / ".r.h5.tmp-123-0a0b0c0d").write_bytes(b"x")
    (tmp_path / ".other.h5.tmp-123-0a0b0c0d").write_bytes(b"x")  # another result's: not ours to touch
    write_run(tmp_path / "r.h5", static_run(), "test")
    assert _listing(tmp_path) == [".other.h5.tmp-123-0a0b0c0d", "r.h5"]


def test_commit_installs_the_result_file_last(tmp_path, monkeypatch):
    """A reader who sees the new result file also sees its figures."""
    order = []
    real = os.replace

    def spy(src, dst):
        order.append(Path(dst).name)
        real(src, dst)

    monkeypatch.setattr(transaction.os, "replace", spy)
    write_result(tmp_path / "r.h5", roll_osc_run(), "test", dpi=30)
    assert order[0] == "COMMIT" and order[-1] == "r.h5" and len(order) > 2


def test_section_tables_round_trip(tmp_path):
    run = roll_osc_run()
    run.section_tables = {
        "basic": {
            "path": "sections/basic.csv",
            "sha256": "ab" * 32,
            "text": "# source: test\nalpha_deg,cl\n-180,0\n180,0\n",
        }
    }
    back = read_run(write_run(tmp_path / "r.h5", run, "test"))
    assert back.section_tables == run.section_tables
