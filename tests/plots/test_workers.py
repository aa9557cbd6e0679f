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
EXPECTED = ["damping", "derivatives", "loops", "time-history", "span-load-cycle"]  # a roll run's figures


@pytest.fixture(scope="module")
def run():
    return factories.roll_osc_run(alphas_deg=(0.0, 20.0))


@pytest.fixture(scope="module")
def serial(run):
    """The reference: every figure of ``run`` drawn in this process (`render_png`), once for
    the module; the bytes do not depend on what this process drew before (the first test
    also compares them with `render_run`'s files)."""
    return render_png(run, range(len(figure_names(run, "r"))), dpi=DPI)


def test_forked_figures_are_the_bytes_drawn_here(run, serial, tmp_path):
    files = render_run(run, tmp_path, "r", dpi=DPI)
    assert [p.read_bytes() for p in files] == serial  # to a file or to memory: the same bytes
    workers.warm_up(DPI)
    drawing = workers.ForkedFigures(run, "r", dpi=DPI)
    assert drawing.names == figure_names(run, "r") == [p.name for p in files]
    got = drawing.collect()
    assert [name for name, _ in got] == drawing.names
    assert [png for _, png in got] == serial


@pytest.mark.parametrize("count", [1, 2, 3])
def test_children_taking_figures_from_one_queue_send_the_bytes_drawn_here(run, serial, count):
    """`count` children share the five figures (one child draws all five in turn): each
    figure's bytes are those drawn here, whichever child drew it and after whichever others."""
    workers.warm_up(DPI)
    drawing = workers.ForkedFigures(run, "r", dpi=DPI, workers=count)
    assert len(drawing._children) == count
    assert [png for _, png in drawing.collect()] == serial
    assert not drawing._children


def test_the_other_children_draw_what_a_failed_child_leaves(run, monkeypatch):
    """A child that dies at one figure loses that figure only: the other child goes on taking
    figures from the queue, and the lost one is drawn here."""
    parent = os.getpid()
    lost = 1

    def dies_at_one(run_, which, **kwargs):
        if os.getpid() == parent:
            return render_png(run_, which, **kwargs)
        (i,) = which
        if i == lost:
            os._exit(7)
        return [workers._PNG_START + b"child %d" % i + workers._PNG_END]

    monkeypatch.setattr(workers, "render_png", dies_at_one)
    got = [png for _, png in workers.ForkedFigures(run, "r", dpi=DPI, workers=2).collect()]
    assert got[lost] == render_png(run, [lost], dpi=DPI)[0]
    assert [png for i, png in enumerate(got) if i != lost] == [
        workers._PNG_START + b"child %d" % i + workers._PNG_END for i in range(len(got)) if i != lost
    ]


def test_a_failing_child_is_replaced_by_drawing_here(run, serial, monkeypatch):
    parent = os.getpid()

    def fails_in_a_child(run_, which, **kwargs):
        if os.getpid() != parent:
            os._exit(7)  # as a crash would: no bytes, a bad status
        return render_png(run_, which, **kwargs)

    monkeypatch.setattr(workers, "render_png", fails_in_a_child)
    got = workers.ForkedFigures(run, "r", dpi=DPI).collect()
    assert [png for _, png in got[:2]] == serial[:2]


def test_a_child_draws_math_text_with_fonts_of_its_own(run, monkeypatch):
    """The math texts the parent parsed (the warm-up's) hold its FreeType font objects, which
    read their files through descriptors whose offsets a forked child shares with its
    siblings: drawing glyphs from them at once failed in about one child in twenty
    ("invalid outline") or drew a wrong glyph.  A child starts with that cache empty."""
    from matplotlib.mathtext import MathTextParser

    workers.warm_up(DPI)
    assert MathTextParser._parse_cached.cache_info().currsize > 0  # the parent's, with its fonts
    parent = os.getpid()

    def cached_in_the_child(run_, which, **kwargs):
        if os.getpid() == parent:
            return [b"drawn in the parent"]
        size = MathTextParser._parse_cached.cache_info().currsize
        return [workers._PNG_START + str(size).encode() + workers._PNG_END]

    monkeypatch.setattr(workers, "render_png", cached_in_the_child)
    got = workers.ForkedFigures(run, "r", dpi=DPI).collect()
    assert [png for _, png in got] == [workers._PNG_START + b"0" + workers._PNG_END] * len(got)


def test_an_error_in_the_parent_leaves_no_child(run):
    drawing = workers.ForkedFigures(run, "r", dpi=DPI)
    pids = [pid for pid, _ in drawing._children.values()]
    assert len(pids) == min(len(drawing.names), workers.processors())

    def interrupted():
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        drawing.collect(interrupted)
    assert not drawing._children
    for pid in pids:  # reaped: no such child any more
        with pytest.raises(ChildProcessError):
            os.waitpid(pid, os.WNOHANG)


@pytest.mark.parametrize("how", ["forked", "server"])
def test_write_result_with_figures_drawn_elsewhere_writes_the_same_set(run, tmp_path, how):
    from tunnel.io.hdf5 import read_metadata
    from tunnel.io.transaction import write_result

    draw = workers.ForkedFigures if how == "forked" else workers.FigureServer().draw
    one = write_result(tmp_path / "one" / "r.h5", run, "v", dpi=DPI)
    two = write_result(tmp_path / "two" / "r.h5", run, "v", dpi=DPI, draw=draw)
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


def _children_of(pid: int) -> list[int]:
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as handle:
                    if int(handle.read().rsplit(")", 1)[1].split()[1]) == pid:
                        out.append(int(entry))
            except OSError:
                continue
    return out


@pytest.mark.parametrize("how", ["forked", "server"])
def test_every_drawing_process_dies_with_the_writer(tmp_path, how):
    """The children drawing when their parent, the writer, is SIGKILLed are killed too
    (PR_SET_PDEATHSIG), and so are a figure server and its own children."""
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
        run = factories.roll_osc_run(alphas_deg=(0.0,))
        if {how!r} == "server":
            server = workers.FigureServer()
            server.draw(run, "r", dpi=20)
            print(server.pid, flush=True)
        else:
            drawing = workers.ForkedFigures(run, "r", dpi=20)
            print(os.getpid(), flush=True)
        time.sleep(600)
        """)
    )
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    try:
        top = int(proc.stdout.readline())
        deadline = time.monotonic() + 60
        expected = min(len(EXPECTED), workers.processors())  # one drawing process per processor
        while time.monotonic() < deadline and len(_children_of(top)) < expected:
            time.sleep(0.05)
        drawing = [top] if how == "server" else []
        drawing += _children_of(top)
        assert len(drawing) >= expected
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and any(_alive(pid) for pid in drawing):
            time.sleep(0.05)
        assert not any(_alive(pid) for pid in drawing)
    finally:
        proc.kill()


# --------------------------------------------------------------------------- the figure server


def test_the_server_draws_the_bytes_drawn_here(run, serial):
    server = workers.FigureServer()
    drawing = server.draw(run, "r", dpi=DPI)
    assert drawing.names == figure_names(run, "r")
    got = drawing.collect()
    assert [png for _, png in got] == serial and not drawing.failed
    assert server.pid == 0  # ended and reaped


def test_a_dead_server_is_replaced_by_drawing_here(run, serial):
    import signal

    server = workers.FigureServer()
    os.kill(server.pid, signal.SIGKILL)
    got = server.draw(run, "r", dpi=DPI).collect()
    assert [png for _, png in got] == serial


def test_an_unused_server_is_closed(run):
    server = workers.FigureServer()
    pid = server.pid
    server.close()
    with pytest.raises(ChildProcessError):
        os.waitpid(pid, os.WNOHANG)
    server.close()  # idempotent


def test_an_error_in_the_parent_ends_the_server_and_its_children(run):
    server = workers.FigureServer()
    pid = server.pid
    drawing = server.draw(run, "r", dpi=DPI)

    def interrupted():
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        drawing.collect(interrupted)
    assert server.pid == 0
    with pytest.raises(ChildProcessError):
        os.waitpid(pid, os.WNOHANG)


def test_a_silent_server_is_given_up_and_replaced(run, serial, monkeypatch):
    """A server whose figures never come (a hang) is taken for dead after SERVER_TIMEOUT: the
    figures are drawn here, the same bytes, and the server is killed."""
    import time

    parent = os.getpid()

    def hangs_elsewhere(run_, which, **kwargs):
        if os.getpid() != parent:
            time.sleep(600)
        return render_png(run_, which, **kwargs)

    monkeypatch.setattr(workers, "render_png", hangs_elsewhere)
    monkeypatch.setattr(workers, "SERVER_TIMEOUT", 1.0)
    server = workers.FigureServer()
    pid = server.pid
    got = server.draw(run, "r", dpi=DPI).collect()
    assert [png for _, png in got] == serial
    with pytest.raises(ChildProcessError):
        os.waitpid(pid, os.WNOHANG)
