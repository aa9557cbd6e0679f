"""Wall and CPU time of each phase of a command, in its own process, and of its children.

    python benchmarks/main_job_phases.py roll-osc specimens/basic_wing.toml [options...]

Runs the command line in this process (``tunnel ARGS``) with the functions of its phases
wrapped: the imports, `prepare_run`, `tunnel.run` (the step loop), the figures drawn here or
the record sent to the figure server (`tunnel.plots.workers`), the HDF5 file, the figures
collected, the commit and the summary.  Prints one line per phase (and per gap between
phases) on stderr: wall and CPU seconds of this process (``time.process_time``: every
thread), then the CPU of its reaped children (the figure server and its figure processes).
A checkout's own tree is imported when run from it with ``PYTHONPATH=.``; the output goes
where ``--out`` says.  The process is set up as the console entry sets up its own
(`tunnel.__main__.start`, then `tunnel.cli.collector`), where the tree has one.
"""

from __future__ import annotations

import resource
import sys
import time

MARKS: list[tuple[str, float, float]] = []
T0_WALL, T0_CPU = time.perf_counter(), time.process_time()


def _entry_start() -> bool:
    """The console entry's set-up of its process (the BLAS threads, the collector), as
    `tunnel` has it; False (nothing done) for an older tree, whose ``tunnel/__main__.py`` runs
    the application when imported (told apart by its file, before anything heavy is imported)."""
    from importlib.util import find_spec
    from pathlib import Path

    spec = find_spec("tunnel")
    if spec is None or spec.origin is None or not (Path(spec.origin).parent / "cli" / "collector.py").is_file():
        return False
    from tunnel.__main__ import start

    start()
    return True


_ENTRY = _entry_start()


def mark(name: str) -> None:
    MARKS.append((name, time.perf_counter(), time.process_time()))


def wrap(owner, name: str, label: str) -> None:
    function = getattr(owner, name)

    def timed(*args, **kwargs):
        mark("before " + label)
        try:
            return function(*args, **kwargs)
        finally:
            mark(label)

    setattr(owner, name, timed)


def main() -> None:
    import numpy  # noqa: F401

    mark("import numpy")
    import tunnel.cli.main as cli

    mark("import tunnel.cli.main")
    import tunnel.api
    import tunnel.io.transaction

    wrap(cli, "prepare_run", "prepare_run")
    wrap(tunnel.api, "run", "tunnel.run")
    wrap(tunnel.io.transaction.Transaction, "commit", "commit")
    wrap(cli, "summary", "summary")
    # the writers, wrapped where they are looked up: imported lazily by the transaction
    import tunnel.io.hdf5
    import tunnel.plots.render

    wrap(tunnel.plots.render, "render_run", "figures drawn here")
    wrap(tunnel.io.hdf5, "write_file", "hdf5")
    try:
        import tunnel.plots.workers as workers
    except ImportError:  # a tree without the figure server
        workers = None
    if workers is not None:
        wrap(workers.FigureServer, "draw", "record sent to the server")
        wrap(workers.ServerFigures, "collect", "figures collected")
    collector = None
    if _ENTRY:
        from tunnel.cli import collector

        collector.own()
    mark("harness")
    try:
        cli.app(prog_name="tunnel", args=sys.argv[1:], standalone_mode=False)
    except SystemExit:
        pass
    finally:
        if collector is not None:
            collector.finish()
    mark("end")
    last_wall, last_cpu = T0_WALL, T0_CPU
    for name, wall, cpu in MARKS:
        label = "  (before " + name[7:] + ")" if name.startswith("before ") else name
        print(f"{label:36s} wall {wall - last_wall:7.3f}  cpu {cpu - last_cpu:7.3f}", file=sys.stderr)
        last_wall, last_cpu = wall, cpu
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    print(f"{'children (reaped), cpu':36s} {children.ru_utime + children.ru_stime:19.3f}", file=sys.stderr)
    print(f"{'this process, total':36s} wall {last_wall - T0_WALL:7.3f}  cpu {last_cpu - T0_CPU:7.3f}", file=sys.stderr)


if __name__ == "__main__":
    main()
