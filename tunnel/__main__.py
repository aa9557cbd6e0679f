"""The command line's entry: ``python -m tunnel`` and the installed ``tunnel`` script."""

import gc
import os

#: The variables OpenBLAS reads for its thread count, in its order: a user who sets any of them
#: keeps what they set.
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS")


def start() -> None:
    """What the entry does before it imports the command line (numpy with it).

    numpy's and scipy's OpenBLAS get one thread, unless the environment states a count
    (`BLAS_THREAD_VARIABLES`).  The solve runs its BLAS on one thread in any case
    (`tunnel.aero.blas`); the command's other BLAS calls are small.  A threaded OpenBLAS
    starts its threads when it is loaded, and they spin for a while after they start and
    after each call before they sleep: 0.35 s of the main job's 3.3 s of CPU, in its own
    process and in the figure processes it forks (docs/notes/startup.md section 3.11).

    The cyclic collector is turned off; `tunnel.cli.collector` says why, and when it runs
    again.
    """
    if not any(os.environ.get(name) for name in BLAS_THREAD_VARIABLES):
        os.environ["OPENBLAS_NUM_THREADS"] = "1"
    gc.disable()


def main() -> None:
    """Run the command line (`tunnel.cli`) in a process of its own (`start`, then the
    application; `tunnel.cli.collector` before and after it)."""
    start()
    from tunnel.cli import collector
    from tunnel.cli.main import app

    collector.own()
    try:
        app(prog_name="tunnel")
    finally:
        collector.finish()


if __name__ == "__main__":
    main()
