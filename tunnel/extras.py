"""The optional extras: the libraries a few commands need beyond the core install.

===========  ===============================  ================================================
extra        libraries                        what needs them
===========  ===============================  ================================================
``batch``    dask, distributed                campaigns on a Dask cluster (``tunnel batch
                                              --scheduler``); local workers need neither
``sections`` neuralfoil, aerosandbox          section tables from an airfoil (``tunnel
                                              sections build`` with ``method = "airfoil"``,
                                              ``tunnel import avl``)
===========  ===============================  ================================================

`require` checks that an extra's libraries are installed (without importing them) and
raises `MissingExtra`, one line naming the extra and the install command; the command
line prints it and exits with code 2.
"""

from __future__ import annotations

import importlib.util

__all__ = ["EXTRAS", "MissingExtra", "require"]

#: The libraries of each optional extra (pyproject.toml, ``[project.optional-dependencies]``).
EXTRAS: dict[str, tuple[str, ...]] = {
    "batch": ("dask", "distributed"),
    "sections": ("neuralfoil", "aerosandbox"),
}


class MissingExtra(ImportError):
    """A library of an optional extra is not installed.

    Attributes ``extra`` (its name), ``module`` (the library missing) and ``needed_by``
    (what needs it) carry what the one-line message says.
    """

    def __init__(self, extra: str, module: str, needed_by: str) -> None:
        self.extra, self.module, self.needed_by = extra, module, needed_by
        super().__init__(
            f"{needed_by} needs the optional extra [{extra}] ({module} is not installed): "
            f"pip install 'tunnel[{extra}]'",
            name=module,
        )


def require(extra: str, needed_by: str) -> None:
    """Check that every library of ``extra`` (`EXTRAS`) is installed; raise `MissingExtra`
    naming the first one that is not.  ``needed_by`` names the command or function."""
    for module in EXTRAS[extra]:
        try:
            found = importlib.util.find_spec(module) is not None
        except (ImportError, ValueError):  # a parent package missing, or a module without a spec
            found = False
        if not found:
            raise MissingExtra(extra, module, needed_by)
