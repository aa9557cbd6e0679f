"""The solver's options: wake length, far wake, vortex core, stall model and Newton controls.

One frozen object, built from the command line, a rig file or a campaign by
`tunnel.config.rigs.solver_options`, and recorded in every result file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from tunnel.aero import dynamic_stall, stall_model

#: The rules for the solution a step takes where its continued branch ends
#: (docs/theory.md section 2, "When the continued branch ends"): "search", the fallback chain
#: and the branch search in their order; "transient", the steady state the circulation's own
#: transient reaches from the step's guess (`tunnel.aero.lifting_line.transient`), the search
#: only where that transient reaches none.
BRANCH_RULES = ("search", "transient")


def default_branch_rule(stall_model_name: str) -> str:
    """The branch rule of a stall model: "transient" for the spread model, "search" for the
    paper's and the regularised model.

    The paper model keeps the paper's procedure: its picks at a fold are those of an
    iteration from the previous state (the paper's Levinsky iteration, a relaxation, as the
    search's fallback chain is), and Fig. 6 is reproduced with them.  The regularised model
    keeps the search because the transient's answer on its stall-cell patterns is not
    converged in the pseudo-time step (docs/notes/solver.md section 6.4).  The spread model
    takes the stated rule: on the tip-resolving basic wing its roll damping under the search
    moved with the time step (72 panels, 36 deg: -0.1781 / -0.1804 / -0.1877 at 60 / 120 /
    240 steps a cycle) where the rule's is converged (-0.18776 / -0.18771 / -0.18770), the
    search's 240-step value (docs/notes/solver.md section 11)."""
    return "transient" if stall_model_name == "spread" else "search"


@dataclass(frozen=True)
class SolverOptions:
    """Options of the aerodynamic solver.

    wake_chords : float
        Retained wake length, in reference chords (paper: about 4 chords for
        1 % accuracy on the wing; the tail needs the wing wake beyond itself).
    far_wake : {"closure", "truncate"}
        Close the retained wake with semi-infinite trailing legs, or not.
    keep_whole_wake : bool
        Never drop wake rings (2-D verification runs).
    core_radius : float or None
        Vortex core radius in reference chords (0 allowed: the singular law);
        None takes the model, `default_core_radius` (trailing-edge
        boundary-layer thickness, capped by a fraction of the panel width).
    stall_model : {"paper", "regularised", "spread"}
        The paper's lifting line, the one regularised on the chord above the
        stall, or the one whose separation past the stall is shared along the
        span over half a chord (`tunnel.aero.stall_model`, docs/theory.md section 2).
    separation : {"static", "memory"}
        The section lift from the table (the flow separation in equilibrium with
        the angle), or with the one-state separation lag of `tunnel.aero.dynamic_stall`
        in every unsteady step (docs/theory.md section 2, "Separation with
        memory"); both, and every stall model, are solved by the compiled Newton where
        the kernels exist (the numpy Newton is the reference, `tunnel.aero.lifting_line`).
    branch_rule : {None, "search", "transient"}
        Where a step's continued branch ends, the solution it takes (docs/theory.md section
        2, "When the continued branch ends"): the fallback chain and branch search in their
        order, or the steady state the flow's own transient reaches.  None: the stall model's
        own (`default_branch_rule`).  ``TUNNEL_BRANCH_RULE`` in the environment overrides
        both (`tunnel.aero.recovery.branch_rule`).
    tolerance, max_newton, max_relaxation : solver controls.
    """

    wake_chords: float = 8.0
    far_wake: str = "closure"
    keep_whole_wake: bool = False
    core_radius: float | None = None
    tolerance: float = 1e-10
    max_newton: int = 30
    max_relaxation: int = 400
    stall_model: str = "paper"
    separation: str = "static"
    branch_rule: str | None = None

    def __post_init__(self):
        if self.far_wake not in ("closure", "truncate"):
            raise ValueError(f"far_wake: must be 'closure' or 'truncate' (got {self.far_wake!r})")
        if not self.wake_chords > 0:
            raise ValueError(f"wake_chords: must be > 0 (got {self.wake_chords})")
        if self.core_radius is not None and not (math.isfinite(self.core_radius) and self.core_radius >= 0):
            raise ValueError(f"core_radius: must be 'auto' or a finite number >= 0 (got {self.core_radius})")
        if self.stall_model not in stall_model.STALL_MODELS:
            raise ValueError(
                f"stall_model: must be one of {', '.join(stall_model.STALL_MODELS)} (got {self.stall_model!r})"
            )
        if self.branch_rule is not None and self.branch_rule not in BRANCH_RULES:
            raise ValueError(f"branch_rule: must be one of {', '.join(BRANCH_RULES)} (got {self.branch_rule!r})")
        if self.separation not in dynamic_stall.SEPARATIONS:
            raise ValueError(
                f"separation: must be one of {', '.join(dynamic_stall.SEPARATIONS)} (got {self.separation!r})"
            )
