"""One step of the aerodynamic state: induce -> solve the lifting line -> loads -> shed.

`step` solves the lifting line in a pose, with a wake; `advance` is the whole
step of the aerodynamic state (`AeroState`: the wake and the previous solution),
the one every rig and free flight run through (`tunnel.march`).

With separation memory (`SolverOptions.separation = "memory"`, the model's
``separation_lag``) the state also holds each panel's separation point f
(`StepResult.separation`).  An unsteady step after a step with a state solves
its lifting line with the section lift of f advanced with the step
(`tunnel.dynamic_stall.StepMemory`: f and alpha_eff of the previous step,
ds = V dt / c with V the panel's kinematic speed in its section plane at the
new pose); a steady solve, and the first step of an impulsive start, use the
table, and their state is the static f_st(alpha_eff) of a section held at its
angle (docs/theory.md section 2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tunnel import guesses, lifting_line
from tunnel.frames import Pose, speeds
from tunnel.influence import induce
from tunnel.loads import loads
from tunnel.recovery import solve_step
from tunnel.wake import WakeState, initial_wake, shed, wake_rows


@dataclass(frozen=True)
class StepResult:
    """What one step produced (per case)."""

    solution: lifting_line.LiftingLineSolution
    force: np.ndarray          # (C, 3) body axes [force]
    moment: np.ndarray         # (C, 3) body axes, about the moment reference point
    coefficients: dict         # CL, CD, CY, Cl, Cm, Cn: (C,)
    stalled: np.ndarray        # (C, n) bool
    shedding: np.ndarray       # (C, n, 2, 3) shedding line S(n), inertial
    separation: np.ndarray | None = None   # (C, n) separation point f at the step's end (memory only)


def step(model, pose: Pose, wake: WakeState, dt: float, alpha_guess, gamma_guess, *,
         steady: bool = False, density: float = 1.0, previous=None) -> StepResult:
    """One solver step: induce -> solve the lifting line -> loads.

    ``steady``: every ring of the wake carries the current circulation (the
    flat-wake steady solution, used for static rigs and initial conditions).
    ``previous``: the previous step's result, whose separation state the step
    advances (with the model's ``separation_lag``, unsteady steps only).
    """
    n = model.lattice.n_panels
    speed = speeds(pose)
    lag = model.separation_lag
    lagged = lag is not None and not steady and previous is not None and previous.separation is not None
    kin, shed_line, A_body, v_fixed, first = induce(model, pose, wake, dt, alpha_guess, gamma_guess, speed, steady,
                                                    fused=not lagged)
    memory = step_memory(model, previous, kin[:, :n], dt) if lagged else None
    sol = solve_step(model, v_fixed[:, :n], A_body[:, :n], speed, alpha_guess, gamma_guess,
                     lambda: guesses.flow_angle(model, kin[:, :n]), first, memory)
    force, moment, coeffs = loads(model, pose, sol, v_fixed[:, n:], A_body[:, n:], density, speed)
    stalled = (sol.alpha_eff > model.stall_pos) | (sol.alpha_eff < model.stall_neg)
    separation = None
    if memory is not None:      # the state at the solution: the same evaluation as the residual's last
        separation = lag.step(memory.index, memory.f_old, memory.alpha_old, sol.alpha_eff, memory.ds)[0]
    elif lag is not None:       # a section held at its angle
        separation = lag.initial_state(model.section_index, sol.alpha_eff)
    return StepResult(sol, force, moment, coeffs, stalled, shed_line, separation)


def step_memory(model, previous: StepResult, kin, dt: float):
    """The separation state before an unsteady step (`tunnel.dynamic_stall.StepMemory`):
    the previous step's f and alpha_eff, and ds = V dt / c per panel, V the kinematic air
    speed at the control point (``kin`` (C, n, 3), body axes) in the section plane."""
    from tunnel.dynamic_stall import StepMemory

    cd, nd = model.chord_dir, model.normal
    uc = kin[..., 0] * cd[:, 0] + kin[..., 1] * cd[:, 1] + kin[..., 2] * cd[:, 2]
    un = kin[..., 0] * nd[:, 0] + kin[..., 1] * nd[:, 1] + kin[..., 2] * nd[:, 2]
    ds = np.sqrt(uc * uc + un * un) * dt / model.chord
    return StepMemory(model.separation_lag, model.section_index, previous.separation,
                      previous.solution.alpha_eff, ds)


@dataclass(frozen=True)
class AeroState:
    """The aerodynamic state between steps: the shed wake, the previous step's result
    (None before the first step) and the number of wake rows kept."""

    wake: WakeState
    previous: StepResult | None
    max_rows: int


def start_state(model, pose: Pose, dt: float, steady: bool) -> AeroState:
    """The state before step 0: a flat wake along the flight path (``steady``, the
    steady start of paper Fig. 2) or none (an impulsive start)."""
    return AeroState(initial_wake(model, pose, dt, steady), None,
                     wake_rows(model, float(np.max(speeds(pose))), dt))


def advance(model, state: AeroState, pose: Pose, dt: float, density: float, *, steady: bool = False,
            asymmetric: bool = False, guess=None) -> tuple[StepResult, AeroState]:
    """One step of the aerodynamic state in ``pose``: the solve and the state after it.

    ``guess``: the starting (alpha, circulation), by default the paper's rule from the
    previous solution (`tunnel.guesses.guess`, with the asymmetric seed if
    ``asymmetric``).  ``steady``: a flat-wake steady solve (the wake's rings all take
    the step's circulation).
    """
    if guess is None:
        guess = guesses.guess(model, state.previous, pose, speeds(pose), asymmetric=asymmetric)
    result = step(model, pose, state.wake, dt, guess[0], guess[1], steady=steady, density=density,
                  previous=state.previous)
    wake = shed(state.wake, result.solution.circulation, result.shedding, state.max_rows, steady)
    return result, AeroState(wake, result, state.max_rows)
