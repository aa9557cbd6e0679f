"""The command line's entry: ``python -m tunnel`` and the installed ``tunnel`` script."""

import gc


def main() -> None:
    """Run the command line (`tunnel.cli`) in a process of its own.

    The cyclic collector is off while the command line is imported; `tunnel.cli.collector`
    says why, and when it runs again.
    """
    gc.disable()
    from tunnel.cli import collector
    from tunnel.cli.main import app

    collector.own()
    try:
        app(prog_name="tunnel")
    finally:
        collector.finish()


if __name__ == "__main__":
    main()
