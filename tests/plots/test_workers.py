"""Figures drawn in forked processes (tunnel.plots.workers): the same bytes as drawn here, a
failing child replaced, no child left behind.

The reference is the serial drawing in this process (`render_png`, which is what
`render_run` writes): a forked child runs the same code on the same data, so its PNG must be
byte for byte the same, whatever the warm-up before the fork.
"""

from __future__ import annotations

import os
import sys

import pytest

from tests import factories
from tunnel.plots import workers
from tunnel.plots.render import figure_names, render_png, render_run

pytestmark = pytest.mark.skipif(not workers.available(), reason="figures are forked on Linux with 2+ processors only")

DPI = 40


@pytest.fixture(scope="module")
def run():
    return factories.roll_osc_run(alphas_deg=(0.0, 20.0))


def test_forked_figures_are_the_bytes_drawn_here(run, tmp_path):
    serial = render_png(run, range(len(figure_names(run, "r"))), dpi=DPI)
    files = render_run(run, tmp_path, "r", dpi=DPI)
    assert [p.read_bytes() for p in files] == serial  # to a file or to memory: the same bytes
    workers.warm_up(DPI)
    drawing = workers.ForkedFigures(run, "r", dpi=DPI)
    assert drawing.names == figure_names(run, "r") == [p.name for p in files]
    got = drawing.collect()
    assert [name for name, _ in got] == drawing.names
    assert [png for _, png in got] == serial


def test_a_failing_child_is_replaced_by_drawing_here(run, monkeypatch):
    serial = render_png(run, [0, 1], dpi=DPI)
    parent = os.getpid()

    def fails_in_a_child(run_, which, **kwargs):
        if os.getpid() != parent:
            os._exit(7)  # as a crash would: no bytes, a bad status
        return render_png(run_, which, **kwargs)

    monkeypatch.setattr(workers, "render_png", fails_in_a_child)
    got = workers.ForkedFigures(run, "r", dpi=DPI).collect()
    assert [png for _, png in got[:2]] == serial


def test_an_error_in_the_parent_leaves_no_child(run):
    drawing = workers.ForkedFigures(run, "r", dpi=DPI)
    pids = [pid for pid, _ in drawing._children.values()]
    assert len(pids) == len(drawing.names)

    def interrupted():
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        drawing.collect(interrupted)
    assert not drawing._children
    for pid in pids:  # reaped: no such child any more
        with pytest.raises(ChildProcessError):
            os.waitpid(pid, os.WNOHANG)


def test_write_result_with_forked_figures_writes_the_same_set(run, tmp_path):
    from tunnel.io.hdf5 import read_metadata
    from tunnel.io.transaction import write_result

    one = write_result(tmp_path / "one" / "r.h5", run, "v", dpi=DPI)
    two = write_result(tmp_path / "two" / "r.h5", run, "v", dpi=DPI, fork=True)
    assert [p.name for p in one] == [p.name for p in two]
    for a, b in zip(one[1:], two[1:]):
        assert a.read_bytes() == b.read_bytes(), a.name
    assert list(read_metadata(one[0])["figures"]) == list(read_metadata(two[0])["figures"])
    assert sorted(p.name for p in (tmp_path / "two").iterdir()) == sorted(p.name for p in two)


def _alive(pid: int) -> bool:
    """Running (a zombie waiting for its new parent to reap it is dead)."""
    try:
        with open(f"/proc/{pid}/stat") as handle:
            return handle.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="prctl")
def test_a_child_dies_with_its_parent(tmp_path):
    """A child drawing when its parent is SIGKILLed is killed too (PR_SET_PDEATHSIG)."""
    import signal
    import subprocess
    import textwrap
    import time

    script = tmp_path / "parent.py"
    script.write_text(
        textwrap.dedent(f"""
        import os, sys, time
        sys.path.insert(0, {str(factories.__file__).rsplit("/", 1)[0]!r})
        from tunnel.plots import workers
        import factories

        def slow(run, which, **kwargs):
            time.sleep(600)

        workers.render_png = slow
        drawing = workers.ForkedFigures(factories.roll_osc_run(alphas_deg=(0.0,)), "r", dpi=20)
        print(" ".join(str(pid) for pid, _ in drawing._children.values()), flush=True)
        time.sleep(600)
        """)
    )
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    try:
        children = [int(p) for p in proc.stdout.readline().split()]
        assert children
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and any(_alive(pid) for pid in children):
            time.sleep(0.05)
        assert not any(_alive(pid) for pid in children)
    finally:
        proc.kill()
