"""One step of the aerodynamic state: induce -> solve the lifting line -> loads -> shed.

`step` solves the lifting line in a pose, with a wake; `advance` is the whole
step of the aerodynamic state (`AeroState`: the wake and the previous solution),
the one every rig and free flight run through (`tunnel.rigs.march`).

With separation memory (`SolverOptions.separation = "memory"`, the model's
``separation_lag``) the state also holds each panel's separation point f
(`StepResult.separation`).  An unsteady step after a step with a state solves
its lifting line with the section lift of f advanced with the step
(`tunnel.aero.dynamic_stall.StepMemory`: f and alpha_eff of the previous step,
ds = V dt / c with V the panel's kinematic speed in its section plane at the
new pose); a steady solve, and the first step of an impulsive start, use the
table, and their state is the static f_st(alpha_eff) of a section held at its
angle (docs/theory.md section 2).  A static sweep's steady step after a step with
a state settles instead (`settle_separation`): the state relaxes at the held
attitude, and the table's steady solve from where it settles gives the step.  An unsteady
step with memory, and a settling one, take the fused compiled step's induction alone (its
Newton budget 0, `tunnel.aero.influence.induce`) and solve from the step's guesses.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from tunnel.aero import guesses, lifting_line, stall_model
from tunnel.aero.influence import compile_first_pass_beside, induce, kinematic_velocity
from tunnel.aero.loads import loads
from tunnel.aero.recovery import solve_step, table_first
from tunnel.aero.wake import WakeState, initial_wake, shed, wake_rows
from tunnel.frames import Pose, speeds

if TYPE_CHECKING:  # pragma: no cover
    from tunnel.aero.controls import Increments
    from tunnel.aero.dynamic_stall import StepMemory
    from tunnel.aero.model import Model


@dataclass(frozen=True)
class StepResult:
    """What one step produced (per case)."""

    solution: lifting_line.LiftingLineSolution
    force: np.ndarray  # (C, 3) body axes [force]
    moment: np.ndarray  # (C, 3) body axes, about the moment reference point
    coefficients: dict  # CL, CD, CY, Cl, Cm, Cn: (C,)
    stalled: np.ndarray  # (C, n) bool
    shedding: np.ndarray  # (C, n, 2, 3) shedding line S(n), inertial
    separation: np.ndarray | None = None  # (C, n) separation point f at the step's end (memory only)
    smoothing: np.ndarray | None = None  # (C, n) the smoothing coefficient of an unsteady step with memory
    deflection: np.ndarray | None = None  # (C, K) the controls' deflections [rad] (None: none given)
    increments: Increments | None = None  # of the control deflections (None: all zero)


def step(
    model: Model,
    pose: Pose,
    wake: WakeState,
    dt: float,
    alpha_guess: np.ndarray,
    gamma_guess: np.ndarray,
    *,
    steady: bool = False,
    density: float = 1.0,
    previous: StepResult | None = None,
    settle: bool = False,
    increments: Increments | None = None,
    speed: np.ndarray | None = None,
) -> StepResult:
    """One solver step: induce -> solve the lifting line -> loads.

    ``steady``: every ring of the wake carries the current circulation (the
    flat-wake steady solution, used for static rigs and initial conditions).
    ``previous``: the previous step's result, whose separation state the step
    advances (with the model's ``separation_lag``, unsteady steps only).
    ``settle`` (a steady step with separation memory and a previous state: the
    static sweep's): the separation state is marched from ``previous`` at this
    pose until it settles (`settle_separation`), and the step is the steady
    solution it settles on.  ``increments``: the control surfaces' per-panel
    increments (`tunnel.aero.controls.Increments`; None: no deflection), the angle
    offsets in every solve of the step and the moment and drag in its loads.  ``speed``: the
    speeds of ``pose`` (`tunnel.frames.speeds`), if the caller has them.
    """
    n = model.lattice.n_panels
    shift = None if increments is None else increments.alpha
    if speed is None:
        speed = speeds(pose)
    lag = model.separation_lag
    held = lag is not None and previous is not None and previous.separation is not None
    lagged = held and not steady
    settling = held and steady and settle
    # the step's separation state: its ds takes the kinematic air speed at the control points
    # (the fused pass's own, bit for bit).  A step with memory takes the compiled step's
    # induction alone (a Newton budget of 0) and solves from the step's guesses with the
    # compiled Newton batch (`tunnel.aero.recovery.solve_step`).  The spread model's first pass
    # solves only the cases `solve_step` takes it for (`recovery.table_first`).
    memory = step_memory(model, previous, kinematic_velocity(model, pose)[:, :n], dt) if lagged else None
    kin, shed_line, A_body, v_fixed, first = induce(
        model,
        pose,
        wake,
        dt,
        alpha_guess,
        gamma_guess,
        speed,
        steady,
        shift=shift,
        newton=0 if (lagged or settling) else None,
        newton_cases=table_first(model, alpha_guess, memory),
    )

    def alpha_kin():  # the kinematic section angles: the flow's, plus the flaps' equivalent angle
        flow = guesses.flow_angle(model, kin[:, :n])
        return flow if shift is None else flow + shift

    solve = functools.partial(solve_step, model, v_fixed[:, :n], A_body[:, :n], speed, alpha_kin=alpha_kin, shift=shift)
    if settling:  # pseudo-steps of SETTLE_STEP reference chords travelled
        held_state = step_memory(model, previous, kin[:, :n], (SETTLE_STEP * model.reference_chord / speed)[:, None])
        sol = settle_separation(
            solve,
            held_state,
            alpha_guess,
            gamma_guess,
            functools.partial(stall_model.memory_coefficient, model.system, held_state.lag),
        )
    else:
        sol = solve(alpha_guess, gamma_guess, first=first, memory=memory)
    force, moment, coeffs = loads(model, pose, sol, v_fixed[:, n:], A_body[:, n:], density, speed, increments)
    stalled = (sol.alpha_eff > model.stall_pos) | (sol.alpha_eff < model.stall_neg)
    separation = smoothing = None
    if memory is not None:  # the state at the solution: the same evaluation as the residual's last
        separation = memory.advance(sol.alpha_eff)
        smoothing = memory.mu
    elif lag is not None:  # a section held at its angle (its coefficient: that of its angle)
        separation = held_separation(model, sol.alpha_eff)
    return StepResult(sol, force, moment, coeffs, stalled, shed_line, separation, smoothing, None, increments)


#: `settle_separation`: the pseudo-step, in reference chords travelled (a twelfth of the
#: separation lag's tau1 = 3 chords; tests/rigs/test_settled_sweep.py shows that halving
#: it does not change the sweep).
SETTLE_STEP = 0.25
#: `settle_separation`: the state has settled when no panel's separation point moves
#: by more than this in a pseudo-step; then the table's steady solve polishes it.
SETTLE_TOLERANCE = 1e-5
#: `settle_separation`: pseudo-steps before a case is reported unsettled (500 chords
#: travelled: over 150 separation time constants).
SETTLE_MAX_STEPS = 2000


def settle_separation(
    solve: Callable[..., lifting_line.LiftingLineSolution],
    memory: StepMemory,
    alpha_guess: np.ndarray,
    gamma_guess: np.ndarray,
    coefficient: Callable[..., Any],
) -> lifting_line.LiftingLineSolution:
    """The steady solution a held attitude settles on, from the separation state ``memory``.

    The attitude is held and the separation point of every panel relaxes by the
    one-state lag (`tunnel.aero.dynamic_stall`), step ``memory.ds`` after step, each
    pseudo-step a lifting-line solve with the lift of the advanced state and the
    wake in its steady (flat) state.  Within a pseudo-step the lagged lift has one
    solution near the state, so where a branch of the table's steady solutions has
    ended the state moves to the branch the separation dynamics lead to, not to
    the one a Newton iteration happens to reach.  The smoothing coefficient relaxes
    with the state (``coefficient(alpha_old, ds, mu_old)``: the next pseudo-step's,
    `tunnel.aero.stall_model.memory_coefficient` of the system and lag).  Once no
    separation point moves by more than SETTLE_TOLERANCE in a pseudo-step, the
    table's steady solve (from the settled state) gives the step.  A case that has not settled after
    SETTLE_MAX_STEPS pseudo-steps, or with a pseudo-step that did not converge,
    is reported unconverged.  The iterations reported are those of every solve.
    """
    mem, ag, gg = memory, alpha_guess, gamma_guess
    iterations = np.zeros(len(mem.f_old), dtype=np.int64)
    solved = np.ones(len(mem.f_old), dtype=bool)
    for _ in range(SETTLE_MAX_STEPS):
        sol = solve(ag, gg, memory=mem)
        iterations += sol.iterations
        solved &= sol.converged
        f_new = mem.advance(sol.alpha_eff)
        settled = np.max(np.abs(f_new - mem.f_old), axis=1) <= SETTLE_TOLERANCE
        mem = dataclasses.replace(
            mem, f_old=f_new, alpha_old=sol.alpha_eff, mu=coefficient(sol.alpha_eff, mem.ds, mem.mu)
        )
        ag, gg = sol.alpha_eff, sol.circulation
        if np.all(settled):
            break
    sol = solve(ag, gg)
    return dataclasses.replace(sol, converged=sol.converged & settled & solved, iterations=sol.iterations + iterations)


def held_separation(model: Model, alpha: np.ndarray) -> np.ndarray:
    """The separation state of sections held at the angles ``alpha`` (C, n): the static
    separation point (`tunnel.aero.dynamic_stall.SeparationLag.initial_state`), under the spread
    stall model the shared one (`tunnel.aero.stall_model.spread_separation`)."""
    if model.system.spread is not None:
        return stall_model.spread_separation(model.system, alpha)[0]
    assert model.separation_lag is not None  # held sections with memory
    return model.separation_lag.initial_state(model.section_index, alpha)


def step_memory(model: Model, previous: StepResult | None, kin: np.ndarray, dt: float | np.ndarray) -> StepMemory:
    """The separation state before an unsteady step (`tunnel.aero.dynamic_stall.StepMemory`):
    the previous step's f and alpha_eff, ds = V dt / c per panel, V the kinematic air
    speed at the control point (``kin`` (C, n, 3), body axes) in the section plane
    (``dt``: a number, or (C, 1) per case), and the step's smoothing coefficient, relaxed
    from the previous step's (`tunnel.aero.stall_model.memory_coefficient`)."""
    from tunnel.aero.dynamic_stall import StepMemory

    cd, nd = model.chord_dir, model.normal
    uc = kin[..., 0] * cd[:, 0] + kin[..., 1] * cd[:, 1] + kin[..., 2] * cd[:, 2]
    un = kin[..., 0] * nd[:, 0] + kin[..., 1] * nd[:, 1] + kin[..., 2] * nd[:, 2]
    ds = np.sqrt(uc * uc + un * un) * dt / model.chord
    # a step with memory after a step with a state
    assert previous is not None and previous.separation is not None and model.separation_lag is not None
    lag, alpha_old = model.separation_lag, previous.solution.alpha_eff
    mu = stall_model.memory_coefficient(model.system, lag, alpha_old, ds, previous.smoothing)
    return StepMemory(
        lag,
        model.section_index,
        previous.separation,
        alpha_old,
        ds,
        mu,
        stall_model.SharedSeparation(model.system) if model.system.spread is not None else None,
    )


@dataclass(frozen=True)
class AeroState:
    """The aerodynamic state between steps: the shed wake, the previous step's result
    (None before the first step) and the number of wake rows kept."""

    wake: WakeState
    previous: StepResult | None
    max_rows: int


def start_state(model: Model, pose: Pose, dt: float, steady: bool) -> AeroState:
    """The state before step 0: a flat wake along the flight path (``steady``, the
    steady start of paper Fig. 2) or none (an impulsive start)."""
    return AeroState(initial_wake(model, pose, dt, steady), None, wake_rows(model, float(np.max(speeds(pose))), dt))


def advance(
    model: Model,
    state: AeroState,
    pose: Pose,
    dt: float,
    density: float,
    *,
    steady: bool = False,
    asymmetric: bool = False,
    guess: tuple[np.ndarray, np.ndarray] | None = None,
    settle: bool = False,
    deflection: np.ndarray | None = None,
) -> tuple[StepResult, AeroState]:
    """One step of the aerodynamic state in ``pose``: the solve and the state after it.

    ``guess``: the starting (alpha, circulation), by default the paper's rule from the
    previous solution (`tunnel.aero.guesses.guess`, with the asymmetric seed if
    ``asymmetric``).  ``steady``: a flat-wake steady solve (the wake's rings all take
    the step's circulation).  ``settle``: see `step`.  ``deflection``: the controls'
    deflections (C, K) [rad] in the order of the model's `tunnel.aero.controls.ControlMap`
    (None: none); the guess's angles move by the change of the controls' angle offsets
    since the previous step.
    """
    speed = speeds(pose)
    # a first run: the Newton's compile begun in a child before the guesses compile theirs
    compile_first_pass_beside(model, speed.shape[0])
    if guess is None:
        guess = guesses.guess(model, state.previous, pose, speed, asymmetric=asymmetric)
    increments = None
    if deflection is not None:
        if model.controls is None:
            raise ValueError("deflection: the model has no control surfaces")
        increments = model.controls.increments(deflection)
    before = None if state.previous is None else state.previous.increments
    if increments is not None or before is not None:
        now = 0.0 if increments is None else increments.alpha
        guess = (guess[0] + (now - (0.0 if before is None else before.alpha)), guess[1])
    result = step(
        model,
        pose,
        state.wake,
        dt,
        guess[0],
        guess[1],
        steady=steady,
        density=density,
        previous=state.previous,
        settle=settle,
        increments=increments,
        speed=speed,
    )
    if deflection is not None:
        result = dataclasses.replace(result, deflection=np.asarray(deflection, dtype=float))
    wake = shed(state.wake, result.solution.circulation, result.shedding, state.max_rows, steady)
    return result, AeroState(wake, result, state.max_rows)
