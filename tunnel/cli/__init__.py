"""The command line: ``tunnel static | roll-osc | pitch-osc | rotary | spin | fly | modes | batch | compare | report |
show | validate | sections | import | export``; `app` is the typer application, run by the console entry
`tunnel.__main__.main`.

A layer over the interface: a command that runs prepares its run with `tunnel.api.prepare`
and runs it with `tunnel.run`, its progress bar and interrupt check as the callback.

=========================  =========================================================================================
module                     what it is
=========================  =========================================================================================
`tunnel.cli.main`          the application and the rig, compare, report, show and validate commands
`tunnel.cli.flight`        ``fly`` and ``modes``
`tunnel.cli.batch`         ``batch``
`tunnel.cli.sections`      ``sections build``
`tunnel.cli.imports`       ``import avl``
`tunnel.cli.rotary`        ``rotary`` and ``spin`` (the rotary balance, the steady spins from its data)
`tunnel.cli.export`        ``export jsbsim`` (a JSBSim aircraft from result files)
`tunnel.cli.options`       the options the commands share (typer types, help with defaults and units)
`tunnel.cli.setup`         from the options to a prepared run (`tunnel.api.prepare`, errors as one line); a
                           result file read and checked (`check_run`)
`tunnel.cli.execute`       the run-and-write step (`tunnel.run` with the progress bar and interrupt check)
`tunnel.cli.output`        the output's lock and transaction, the writers preloaded during the run
`tunnel.cli.figure_server` the figure server forked before a run is prepared, until the writers take it
`tunnel.cli.summary`       the summary table after a run, --strict
`tunnel.cli.console`       the console and the progress bar
`tunnel.cli.interrupts`    Ctrl-C: one line, exit code 130, never a half-written output
`tunnel.cli.exits`         exit codes and one line per error (`Failure`, `run_command`)
`tunnel.cli.first_run`     the notice of the run that compiles the kernels
`tunnel.cli.collector`     the cyclic collector in the command line's own process
=========================  =========================================================================================
"""

from tunnel.cli.main import app

__all__ = ["app"]
