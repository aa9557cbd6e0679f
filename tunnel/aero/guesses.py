"""Starting guesses for the lifting-line solve: kinematic angles, Prandtl's downwash,
the paper's continuation rule, and the asymmetric seed."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from tunnel.aero import kernels
from tunnel.frames import Pose, point_velocity

if TYPE_CHECKING:  # pragma: no cover
    from tunnel.aero.model import Model


def flow_angle(model: Model, velocity: np.ndarray) -> np.ndarray:
    """atan2(V.n, -V.c) of air velocities (C, n, 3) at the control points, body axes."""
    uc = -np.sum(velocity * model.lattice.chord_dir, axis=-1)
    un = np.sum(velocity * model.lattice.normal, axis=-1)
    return np.arctan2(un, uc)


def kinematic_alpha(model: Model, pose: Pose) -> np.ndarray:
    """Geometric angle of attack (C, n) at each control point from the motion alone [rad]."""
    n = model.lattice.n_panels
    return flow_angle(model, -point_velocity(pose, model.points[:n]))


def circulation_for(model: Model, alpha: np.ndarray, normal_speed: np.ndarray) -> np.ndarray:
    """Gamma = 1/2 c V_N cl(alpha) (eq. 4): the circulation that goes with guessed angles."""
    cl, _, _, _ = kernels.section_evaluate(model.sections, model.lattice.section, alpha)
    return 0.5 * model.lattice.chord * normal_speed * cl


def first_guess(model: Model, alpha_kin: np.ndarray) -> np.ndarray:
    """Effective angles with no previous solution: Prandtl's uniform downwash.

    alpha = alpha_kin - cl(alpha) / (pi AR), AR = b^2 / S, by five
    fixed-point sweeps (a contraction for attached flow, since
    dcl/dalpha / (pi AR) < 1).  Starting Newton from the kinematic angles
    instead ignores the induced angle, which at high lift puts the guess
    past the stall and lets Newton wander between post-stall branches.
    """
    k = 1.0 / (np.pi * model.reference_span**2 / model.reference_area)
    alpha = np.array(alpha_kin, dtype=float)
    for _ in range(5):
        cl, _, _, _ = kernels.section_evaluate(model.sections, model.lattice.section, alpha)
        alpha = alpha_kin - k * cl
    return alpha


def seed_panels(model: Model) -> np.ndarray:
    """(n,) bool: the panels of the right half of every mirrored surface."""
    lat = model.lattice
    kinds = np.array([lat.surface_kinds[s] for s in lat.surface])
    return (kinds == "mirrored") & (lat.midpoint[:, 1] > 0)


def seeded(model: Model, alpha: np.ndarray) -> np.ndarray:
    """The asymmetric seed: panels of the right half of every mirrored surface
    guessed at least at their section's deep-stall angle."""
    return np.where(seed_panels(model), np.maximum(alpha, model.deep_pos), alpha)


def moves_stalled(model: Model) -> bool:
    """Whether a step's guess follows the paper's rule (`guess`): the panels stalled at the
    previous step moved to the deep-stall angle, where the table's lift has its post-stall
    branch, and the circulation that goes with the angles under the table's lift,
    ``1/2 c V_N cl(alpha)``.  Where the section lift is the table's: the paper's and the
    regularised model (whose smoothing is in the circulation equation).  Under the spread
    model the guess is the previous solution, angles and circulation.

    The spread model's lift past the stall is not the table's (the separation deficit is
    shared along the span), so neither that circulation nor that angle goes with its
    post-stall branch, and the guess started Newton off the branch being followed, which
    moves by the step's change.  On the tip-resolving basic wing
    (specimens/basic_wing_tips.toml) rolled at 24 deg the rule sent 31-61 % of the spread
    model's steps out of the first Newton pass, more as the step shrank, and the damping did
    not converge in the time step (docs/theory.md section 6).  A case with no stalled panel
    gets the paper's guess bit for bit (there the spread lift is the table's).
    """
    return model.system.spread is None


def guess(
    model: Model, previous: Any, alpha_kin: np.ndarray | Pose, speed: np.ndarray, asymmetric: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Starting guess (alpha (C, n) [rad], circulation (C, n)): the paper's default
    (the previous step's solution for unstalled panels, an angle well past the stall
    for stalled ones, and the circulation that goes with those angles under the table's
    lift), under the spread model the previous solution (`moves_stalled`), optionally
    with the asymmetric seed.

    ``previous``: the previous `tunnel.aero.step.StepResult`, or None; ``alpha_kin``: the
    kinematic angles (C, n) [rad], or the Pose to take them from, needed only when
    there is no previous solution (then Prandtl's downwash, `first_guess`).

    With separation memory (a lag with tau1 > 0 on some section, and a previous state) the guess is the
    previous solution as it is: the lift is continuous in the state, so the step's
    solution is within the step's change of it, and an angle moved to the deep stall
    would start Newton far from it (docs/theory.md section 2).
    """
    lag = model.separation_lag
    if (
        previous is not None
        and previous.separation is not None
        and lag is not None
        and lag.has_memory
        and not asymmetric
    ):
        return previous.solution.alpha_eff.copy(), previous.solution.circulation.copy()
    if previous is None:
        if isinstance(alpha_kin, Pose):
            alpha_kin = kinematic_alpha(model, alpha_kin)
        alpha = first_guess(model, alpha_kin)
        vn = np.broadcast_to(speed[:, None], alpha.shape)
    else:
        sol = previous.solution
        alpha = sol.alpha_eff.copy()
        if moves_stalled(model):
            alpha = np.where(previous.stalled & (sol.alpha_eff > 0), model.deep_pos, alpha)
            alpha = np.where(previous.stalled & (sol.alpha_eff < 0), model.deep_neg, alpha)
        V = sol.velocity
        vn = np.sqrt(np.sum(V**2, axis=-1))
    if asymmetric:
        alpha = seeded(model, alpha)
    gamma = circulation_for(model, alpha, vn)
    if previous is not None and not asymmetric and not moves_stalled(model):
        # past the stall the spread lift is not the table's, whose circulation
        # `circulation_for` gives: a case with a stalled panel keeps its solution's
        keep = np.any(previous.stalled, axis=1)
        gamma = np.where(keep[:, None], previous.solution.circulation, gamma)
    return alpha, gamma


def continuation(
    model: Model, previous: Any, pose: Pose, speed: np.ndarray, seeded_cases: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The static sweep's guess: the previous angle's solution as it is (continuation
    along the sweep; Prandtl's downwash at the first angle), with the cases flagged in
    ``seeded_cases`` (C,) bool given the asymmetric seed at the sweep's speed."""
    if previous is None:
        ag, gg = guess(model, None, kinematic_alpha(model, pose), speed)
    else:
        ag, gg = previous.solution.alpha_eff.copy(), previous.solution.circulation.copy()
    if seeded_cases is not None and np.any(seeded_cases):
        sa = seeded(model, ag)
        sg = circulation_for(model, sa, speed[0])
        ag = np.where(seeded_cases[:, None], sa, ag)
        gg = np.where(seeded_cases[:, None], sg, gg)
    return ag, gg
