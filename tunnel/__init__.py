"""tunnel: a virtual wind tunnel for aircraft at and beyond the stall.

A nonlinear, unsteady lifting line whose wake is a discrete, non-planar vortex
system fixed in the air, driven by constrained-motion rigs (static, forced
pitch and roll oscillation) and by free flight.  Importing the package loads
numpy only; plotting, HDF5 and the command line load their libraries lazily.
"""

__version__ = "0.1.0"
