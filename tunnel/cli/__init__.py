"""The command line: ``tunnel static | roll-osc | pitch-osc | fly | modes | batch | compare | report | show | validate |
sections | import``, one module per group of commands; `app` is the typer application (`tunnel.cli:app`)."""

from tunnel.cli.main import app

__all__ = ["app"]
