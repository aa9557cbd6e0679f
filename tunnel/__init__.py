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

__version__ = "0.1.0"

#: What `tunnel` re-exports from `tunnel.api` (imported on first use).
__all__ = ["load_specimen", "load_rig", "run", "open", "configure", "Result", "__version__"]


def __getattr__(name):
    if name in __all__ and name != "__version__":
        from tunnel import api

        return getattr(api, name)
    raise AttributeError(f"module 'tunnel' has no attribute {name!r}")
