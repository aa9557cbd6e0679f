"""tunnel: a virtual wind tunnel for aircraft at and beyond the stall.

A nonlinear, unsteady lifting line whose wake is a discrete, non-planar vortex
system fixed in the air, driven by constrained-motion rigs (static, forced
pitch and roll oscillation) and by free flight.  Importing the package loads
numpy only; plotting, HDF5 and the command line load their libraries lazily.

The Python interface (`tunnel.api`)::

    import tunnel
    wing = tunnel.load_specimen("specimens/basic_wing.toml")
    result = tunnel.run(wing, "roll-osc", alpha_deg=[0, 10, 20], cycles=2)
    result.reduction            # pandas DataFrame, one row per mean angle
    result.case(0)              # the first case's time history, units in .attrs
    result.save("wing.h5")      # tunnel.open("wing.h5") reads it back
"""

#: What `tunnel` re-exports from `tunnel.api` (imported on first use), and the version.
__all__ = ["load_specimen", "load_rig", "prepare", "Prepared", "run", "open", "configure", "Result", "__version__"]


def _version() -> str:
    """The version, written once, in pyproject.toml: the installed distribution's metadata
    (`importlib.metadata`), else (a checkout on ``sys.path``, not installed) the
    pyproject.toml beside the package."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("tunnel")
    except PackageNotFoundError:
        import tomllib
        from pathlib import Path

        try:
            project = tomllib.loads((Path(__file__).resolve().parents[1] / "pyproject.toml").read_text())["project"]
        except (OSError, KeyError, tomllib.TOMLDecodeError):
            return "0+unknown"
        return str(project["version"]) if project.get("name") == "tunnel" else "0+unknown"


def __getattr__(name: str):
    if name == "__version__":
        value = _version()
        globals()["__version__"] = value  # looked up once
        return value
    if name in __all__:
        from tunnel import api

        return getattr(api, name)
    raise AttributeError(f"module 'tunnel' has no attribute {name!r}")
