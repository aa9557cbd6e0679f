"""The figure server a command forks before it prepares its run, until its output writers
take it (`tunnel.cli.output.PreloadWriters`)."""

from __future__ import annotations

from typing import Any


class _Waiting:
    """The figure server forked before the run's preparation (`start_figure_server`), until
    the command's `PreloadWriters` takes it."""

    server: Any = None


def start_figure_server() -> None:
    """Fork the figure server now (`tunnel.plots.workers.FigureServer`), before the run is
    prepared: its matplotlib then loads on the other processor while this one imports the
    solver's kernels and checks the configuration, instead of beside the run's first steps.
    The command's `PreloadWriters` takes it; a command that ends before (bad input) ends it
    (`discard_figure_server`, from `tunnel.cli.exits.run_command`).  Nothing where figures
    are not drawn in other processes (`tunnel.plots.workers.available`), or one is waiting."""
    from tunnel.plots.workers import FigureServer, available

    if _Waiting.server is None and available():
        try:
            _Waiting.server = FigureServer()
        except OSError:  # no process to spare: the figures are drawn here
            _Waiting.server = None


def discard_figure_server() -> None:
    """End the server `start_figure_server` forked, if no command took it; idempotent."""
    server, _Waiting.server = _Waiting.server, None
    if server is not None:
        server.close()


def take_figure_server() -> Any:
    """The server `start_figure_server` forked, else one forked now (None where figures are
    not drawn in other processes); the caller owns it from here."""
    start_figure_server()
    server, _Waiting.server = _Waiting.server, None
    return server
