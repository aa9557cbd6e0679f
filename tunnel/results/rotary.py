"""Rotary-balance data as a grid: the coefficients of a rotary run against alpha, beta and Omega b/2V.

A rotary run (`tunnel.rigs.rotary.run_rotary`) has one `/reduction` row per case.  `rotary_grid`
puts those rows on the grid of the three axes the rig swept, which the figures
(`tunnel.plots.rotary`), the steady-spin analysis (`tunnel.flight.spin`) and the JSBSim export
read.  No file access, no printing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tunnel.results.records import RunRecord

__all__ = ["ROTARY_COEFFICIENTS", "RotaryGrid", "rotary_grid"]

#: The coefficients a rotary grid holds: the six body-axis ones and the wind-axis lift and drag.
ROTARY_COEFFICIENTS = ("CX", "CY", "CZ", "Cl", "Cm", "Cn", "CL", "CD")


@dataclass(frozen=True)
class RotaryGrid:
    """Rotary-balance coefficients on the grid of the rig's axes.

    alpha_deg (nA,), beta_deg (nB,), omega_b2v (nW,): the axes, each increasing.
    values: coefficient name -> (nA, nB, nW) array (`ROTARY_COEFFICIENTS`).
    settled, converged: (nA, nB, nW) bool, per case.
    """

    alpha_deg: np.ndarray
    beta_deg: np.ndarray
    omega_b2v: np.ndarray
    values: dict
    settled: np.ndarray
    converged: np.ndarray

    def at_beta(self, beta_deg: float = 0.0) -> dict:
        """The (nA, nW) slice of every coefficient at the sideslip ``beta_deg`` (one of the grid's)."""
        k = int(np.argmin(np.abs(self.beta_deg - beta_deg)))
        if abs(self.beta_deg[k] - beta_deg) > 1e-9:
            raise ValueError(f"the rotary run has no cases at beta = {beta_deg:g} deg")
        return {name: v[:, k, :] for name, v in self.values.items()}


def rotary_grid(run: RunRecord) -> RotaryGrid:
    """The coefficients of a rotary run on its (alpha, beta, Omega b/2V) grid.

    Raises ValueError (one line) if the run is not a rotary run or its rows do not fill
    the grid exactly once (a file edited by hand, or a run of another layout).
    """
    if run.rig_kind != "rotary":
        raise ValueError(f"not a rotary run (rig kind {run.rig_kind!r})")
    red = run.reduction
    missing = [k for k in ("alpha_deg", "beta_deg", "omega_b2v", *ROTARY_COEFFICIENTS) if k not in red]
    if missing:
        raise ValueError(f"reduction/{missing[0]} is missing")
    a, b, w = (np.asarray(red[k], float) for k in ("alpha_deg", "beta_deg", "omega_b2v"))
    axes = [np.unique(x) for x in (a, b, w)]
    shape = tuple(len(x) for x in axes)
    index = tuple(np.searchsorted(ax, x) for ax, x in zip(axes, (a, b, w)))
    count = np.zeros(shape, dtype=np.int64)
    np.add.at(count, index, 1)
    if np.any(count != 1):
        raise ValueError(
            f"the {len(a)} rows do not fill the {shape[0]} x {shape[1]} x {shape[2]} grid of "
            "alpha_deg x beta_deg x omega_b2v once each"
        )

    def on_grid(column) -> np.ndarray:
        out = np.empty(shape, dtype=np.asarray(column).dtype)
        out[index] = column
        return out

    settled = on_grid(np.asarray(red.get("settled", np.ones(len(a), bool)), bool))
    converged = on_grid(np.array([bool(c.attrs.get("converged", True)) for c in run.cases]))
    values = {name: on_grid(np.asarray(red[name], float)) for name in ROTARY_COEFFICIENTS}
    return RotaryGrid(axes[0], axes[1], axes[2], values, settled, converged)
