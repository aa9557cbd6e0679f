"""Where a first run's compilation goes: the kernels compiled, their times, the child compile.

    python benchmarks/compile_profile.py events -- roll-osc specimens/basic_wing.toml --alpha 10 --no-png --out r.h5
    python benchmarks/compile_profile.py kernels -- roll-osc specimens/basic_wing.toml --alpha 10 --no-png --out r.h5

``events`` runs the command in this process on an empty kernel cache (a new ``NUMBA_CACHE_DIR``)
and prints, from numba's event recorder (``numba:compile``, ``numba:llvm_lock``), each compiled
function's own compile time (without the functions it compiled on the way) and its total, the
time under LLVM's lock, and the timeline of the Newton compiled beside the run
(`tunnel.aero.kernels.compile_beside`: when the child was forked, when the first Newton pass
began to wait for it and when it had it) with this process's CPU at each mark; the child's CPU
is the children's line at the end.  The times are wall times of this process: on a loaded
machine read the shares.

``kernels`` runs the command the same way, keeps the signatures of the two kernels of the
step (`newton_batch_serial`, `step_induction`), then compiles each of them alone in a new
process on another empty cache (``Dispatcher.compile``), and prints its CPU time and numba's
pass times: the compile of one kernel for the run's signature, without the rest of the run.
Run it on two checkouts in turn (``PYTHONPATH`` each's) to compare them.
"""

from __future__ import annotations

import os
import pickle
import resource
import subprocess
import sys
import tempfile
import time

KERNELS = {
    "newton_batch_serial": ("tunnel.aero.kernels._compiled_newton", "newton_batch_serial"),
    "step_induction": ("tunnel.aero.kernels._compiled_step", "step_induction"),
}


def _cpu() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_utime


def _run_command(argv: list[str]) -> None:
    from tunnel.cli.main import app

    try:
        app(argv, standalone_mode=False)
    except SystemExit:
        pass


def _own_times(buffer) -> dict[str, list[float]]:
    """name -> [count, total, own] from a recorder's (timestamp, event) pairs, nested."""
    stack: list[list] = []
    rows: dict[str, list[float]] = {}
    for ts, ev in buffer:
        try:
            name = ev.data["dispatcher"].py_func.__qualname__
        except (KeyError, AttributeError, TypeError):
            name = "?"
        if ev.is_start:
            stack.append([name, ts, 0.0])
            continue
        n, t, child = stack.pop()
        d = ts - t
        r = rows.setdefault(n, [0, 0.0, 0.0])
        r[0] += 1
        r[1] += d
        r[2] += d - child
        if stack:
            stack[-1][2] += d
    return rows


def events(argv: list[str], top: int = 30) -> None:
    os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="tunnel-nbc-")
    from numba.core import event

    compiles, lock = event.RecordingListener(), event.RecordingListener()
    event.register("numba:compile", compiles)
    event.register("numba:llvm_lock", lock)
    from tunnel.aero import kernels, lifting_line

    marks: list[tuple[str, float, float]] = []
    t0 = time.perf_counter()
    beside, wait = kernels.compile_beside, kernels.await_compiled

    def compile_beside(dispatcher, args, also=()):
        started = beside(dispatcher, args, also=also)
        if started:
            marks.append(("forked", time.perf_counter() - t0, _cpu()))
        return started

    def await_compiled(dispatcher, timeout=None):
        pending = kernels._kernel_name(dispatcher) in kernels._BESIDE
        if pending:
            marks.append(("waits", time.perf_counter() - t0, _cpu()))
        wait(dispatcher, timeout)
        if pending:
            marks.append(("has it", time.perf_counter() - t0, _cpu()))

    kernels.compile_beside = compile_beside
    lifting_line.await_compiled = await_compiled
    _run_command(argv)
    wall = time.perf_counter() - t0
    rows = _own_times(compiles.buffer)
    total = sum(r[2] for r in rows.values())
    llvm, start = 0.0, 0.0
    for ts, ev in lock.buffer:
        if ev.is_start:
            start = ts
        else:
            llvm += ts - start
    out = sys.stdout
    print(f"compile events {total:.1f} s wall in this process, {llvm:.1f} s of it under LLVM's lock", file=out)
    print(f"{'own s':>7} {'share':>6} {'total s':>8} count  function", file=out)
    for name, (count, inc, own) in sorted(rows.items(), key=lambda x: -x[1][2])[:top]:
        print(f"{own:7.2f} {100 * own / total:5.1f}% {inc:8.2f} x{int(count):<4d} {name}", file=out)
    for label, at, cpu in marks[:3]:
        print(f"{label:8s} at {at:6.2f} s wall, this process {cpu:6.2f} s CPU", file=out)
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    print(
        f"end      at {wall:6.2f} s wall; this process {me.ru_utime:.2f} s user {me.ru_stime:.2f} s sys, "
        f"its children {kids.ru_utime:.2f} s user {kids.ru_stime:.2f} s sys",
        file=out,
    )


def _compile_one(name: str, path: str) -> None:
    """In a new process on an empty cache: compile kernel ``name`` for the signatures in ``path``."""
    import importlib

    os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="tunnel-nbc-")
    from tunnel.aero.kernels import _compiled  # noqa: F401 - the cache's location and guard

    module, attr = KERNELS[name]
    dispatcher = getattr(importlib.import_module(module), attr)
    with open(path, "rb") as f:
        signatures = pickle.load(f)[name]
    c0, t0 = _cpu(), time.perf_counter()
    for sig in signatures:
        dispatcher.compile(sig)
    print(f"{name}: {_cpu() - c0:.2f} s CPU, {time.perf_counter() - t0:.2f} s wall")
    for md in dispatcher.get_metadata().values():
        for passes in md.get("pipeline_times", {}).values():
            slow = sorted(((v.run, k) for k, v in passes.items()), reverse=True)[:5]
            print("   numba passes (s wall, callees' compiles inside):", ", ".join(f"{k} {t:.2f}" for t, k in slow))


def kernels_alone(argv: list[str]) -> None:
    import importlib

    os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="tunnel-nbc-")
    _run_command(argv)
    signatures = {}
    for name, (module, attr) in KERNELS.items():
        signatures[name] = list(getattr(importlib.import_module(module), attr).signatures)
    fd, path = tempfile.mkstemp(suffix=".pkl")
    with os.fdopen(fd, "wb") as f:
        pickle.dump(signatures, f)
    try:
        for name in KERNELS:
            subprocess.run([sys.executable, __file__, "_one", name, path], check=True)
    finally:
        os.unlink(path)


def main() -> int:
    args = sys.argv[1:]
    if args[:1] == ["_one"]:
        _compile_one(args[1], args[2])
        return 0
    if len(args) < 2 or args[0] not in ("events", "kernels") or "--" not in args:
        print(__doc__, file=sys.stderr)
        return 2
    argv = args[args.index("--") + 1 :]
    (events if args[0] == "events" else kernels_alone)(argv)
    return 0


if __name__ == "__main__":
    sys.exit(main())
