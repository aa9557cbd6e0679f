"""The step's geometry and induction: the bound rings, the wake's velocity, and the two kernel paths.

Each panel's unknown circulation Gamma_j(n) is carried by two rings: the chord
ring, bound vortex a -> b on the quarter-chord line with trailing legs along the
chord to the trailing edge, in the panel's plane; and the near-wake ring from the
trailing edge to the shedding line, whose rear edge is the newest shed segment
(the legs turn at the trailing edge: docs/theory.md).

`induce` is the one entry: the fused compiled step (geometry and induction in one
compiled call, then the first Newton pass) where the compiled kernels exist, the call-by-call
path otherwise, and the call-by-call path again when the fused pass meets a
singular Jacobian.  The two paths give the same values (tests/aero/test_kernels.py).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from tunnel.aero import kernels, lifting_line
from tunnel.aero.wake import CLOSURE_LENGTH_SPANS, WakeState, flight_direction, shedding_line, wake_rings
from tunnel.frames import Pose, inertial_points, point_velocity, rotate_back

if TYPE_CHECKING:  # pragma: no cover
    from tunnel.aero.model import Model


def bound_rings(model: Model, pose: Pose, shed: np.ndarray) -> np.ndarray:
    """The two rings of each panel's unknown circulation, inertial, (C, 2, n, 4, 3): the
    chord ring a -> b -> TE_b -> TE_a over the panel, in its plane, and the near-wake
    ring TE_a -> TE_b -> S_b -> S_a from the trailing edge to the shedding line (their
    trailing-edge segments cancel: the trailing legs turn at the trailing edge)."""
    a = inertial_points(pose, model.bound_a)
    b = inertial_points(pose, model.bound_b)
    te = inertial_points(pose, model.trailing_edge)
    chord = np.stack([a, b, te[:, :, 1], te[:, :, 0]], axis=2)
    near = np.stack([te[:, :, 0], te[:, :, 1], shed[:, :, 1], shed[:, :, 0]], axis=2)
    return np.stack([chord, near], axis=1)


def ring_field(
    model: Model, points: np.ndarray, corners: np.ndarray, field: Callable[..., np.ndarray] | None = None
) -> np.ndarray:
    """Unit-strength velocities (C, P, R, n, 3) of rings (C, R, n, 4, 3) at points (C, P, 3),
    each ring with its panel's core (``field``: a ring-field function of (points, corners
    (C, R, 4, 3), core (R,)), default `kernels.ring_field`)."""
    C, R, n = corners.shape[:3]
    flat = np.ascontiguousarray(corners.reshape(C, R * n, 4, 3))
    core = np.ascontiguousarray(np.broadcast_to(model.core, (R, n)).reshape(R * n))
    v = (field or kernels.ring_field)(points, flat, core)
    return v.reshape(C, points.shape[1], R, n, 3)


def bound_field(
    model: Model, points: np.ndarray, bound: np.ndarray, field: Callable[..., np.ndarray] | None = None
) -> np.ndarray:
    """Unit-strength velocity (C, P, n, 3) of each panel's bound rings at points (C, P, 3):
    the chord ring's plus the near-wake ring's."""
    v = ring_field(model, points, bound, field)
    return v[:, :, 0] + v[:, :, 1]


def wake_velocity(model: Model, points: np.ndarray, corners: np.ndarray, strength: np.ndarray) -> np.ndarray:
    """Velocity induced at points (C, P, 3) by rings with known strengths, inertial axes.

    Mirror pairs summed first, then rows in order (`tunnel.aero.kernels.wake_velocity_sum`,
    compiled or numpy)."""
    return kernels.wake_velocity_sum(points, corners, strength, model.core, model.lattice.pairs, model.system.singles)


def kinematic_velocity(model: Model, pose: Pose) -> np.ndarray:
    """Air velocity (C, 2n, 3) at the control points and midpoints from the motion alone, body axes."""
    return -point_velocity(pose, model.points)


def induce_call_by_call(
    model: Model, compiled: Any, pose: Pose, wake: WakeState, dt: float, speed: np.ndarray, steady: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The step's geometry and induction call by call (compiled kernels, or numpy when
    ``compiled`` is None).

    Returns kin (C, 2n, 3): the kinematic air velocity at the control points and
    midpoints; shed (C, n, 2, 3): the shedding line; A_body (C, 2n, n, 3): the
    unit-strength velocity of each panel's bound rings (and, steady, its whole flat
    wake) there; v_fixed (C, 2n, 3): kin plus the known wake's velocity; body axes.
    """
    C = pose.rotation.shape[0]
    n = model.lattice.n_panels
    flight_dir = flight_direction(pose, speed)
    if compiled is not None:  # the same operations as below, in one compiled call
        points_in, kin, shed, bound = compiled.step_geometry(
            pose.rotation,
            pose.position,
            pose.velocity,
            pose.rates,
            model.points,
            model.trailing_edge,
            model.bound_a,
            model.bound_b,
            float(dt),
        )
    else:
        shed = shedding_line(model, pose, dt)
        points_in = inertial_points(pose, model.points)  # (C, 2n, 3)
        bound = bound_rings(model, pose, shed)
        kin = kinematic_velocity(model, pose)
    corners, strength = wake_rings(model, wake, shed, flight_dir)
    A = bound_field(model, points_in, bound)  # (C, 2n, n, 3)
    if steady:
        if corners.shape[1]:
            unit = ring_field(model, points_in, corners)  # (C, 2n, R, n, 3)
            acc = A
            for r in range(unit.shape[2]):
                acc = acc + unit[:, :, r]
            A = acc
        w_known = np.zeros((C, 2 * n, 3))
    else:
        w_known = wake_velocity(model, points_in, corners, strength)
    back = compiled.rotate_back if compiled is not None else rotate_back
    A_body = back(pose.rotation, np.ascontiguousarray(A.reshape(C, 2 * n * n, 3))).reshape(C, 2 * n, n, 3)
    w_body = back(pose.rotation, np.ascontiguousarray(w_known))
    return kin, shed, A_body, kin + w_body


def _induction_arguments(
    model: Model,
    compiled: Any,
    pose: Pose,
    wake: WakeState,
    dt: float,
    speed: np.ndarray,
    steady: bool,
    closure: bool,
) -> tuple[tuple, tuple]:
    """`step_induction`'s geometry arguments and its outputs, allocated, for the step's
    cases (`induce_fused`; `compile_first_pass_beside` on zeros of the step's shapes)."""
    C, n = pose.rotation.shape[0], model.lattice.n_panels
    P = 2 * n
    f64 = np.ascontiguousarray
    nodes = f64(wake.nodes, dtype=float)
    points_in, kin, v_fixed = np.empty((C, P, 3)), np.empty((C, P, 3)), np.empty((C, P, 3))
    shed, A_body = np.empty((C, n, 2, 3)), np.empty((C, P, n, 3))
    lines = np.zeros(compiled.step_lines_size(C, n, nodes.shape[1], closure))
    geometry = (
        f64(pose.rotation, dtype=float),
        f64(pose.position, dtype=float),
        f64(pose.velocity, dtype=float),
        f64(pose.rates, dtype=float),
        speed,
        model.points,
        model.trailing_edge,
        model.bound_a,
        model.bound_b,
        float(dt),
        nodes,
        f64(wake.strength, dtype=float),
        closure,
        CLOSURE_LENGTH_SPANS * model.reference_span,
        model.core,
        model.pairs,
        model.singles,
        bool(steady),
    )
    return geometry, (points_in, kin, shed, lines, A_body, v_fixed)


def induce_fused(
    model: Model,
    compiled: Any,
    pose: Pose,
    wake: WakeState,
    dt: float,
    alpha_guess: np.ndarray,
    gamma_guess: np.ndarray,
    speed: np.ndarray,
    steady: bool,
    shift: np.ndarray | None = None,
    newton: int | None = None,
    newton_cases: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, tuple | None]:
    """Geometry and induction of every case in one compiled call
    (`tunnel.aero.kernels._compiled.step_induction`), then the first Newton pass
    (`newton_batch_serial`, the one compiled Newton entry): the values of
    `induce_call_by_call`, and the Newton state for `lifting_line.resume`.  The pass solves
    the table's lift (the paper's and the regularised model's; the spread model's first
    solve, `recovery.solve_step`; ``shift``: the controls' angle offsets (C, n),
    `tunnel.aero.lifting_line.solve`).  ``newton``: the pass's iteration budget (None: the
    options' ``max_newton``; 0: the induction alone, and the state None, as on the
    call-by-call path: a step with separation memory solves from its guesses);
    ``newton_cases`` (C,) bool: the cases the pass solves (None: every case; the others' rows of
    the state are left unset: the spread model's cases that `recovery.solve_step` solves from
    their guesses, `recovery.table_first`).  Above a
    work threshold (`tunnel.aero.kernels.parallel_worth`) both calls are shared among
    threads (`tunnel.aero.kernels.in_threads`): by cases, or the induction of a
    single case by points; every case and point writes only its own rows, so the values do
    not depend on the sharing.  On a first run the induction and the Newton are compiled in
    child processes (`compile_first_pass_beside`, `tunnel.aero.kernels.compile_beside`) and
    loaded here from the cache."""
    C, n = alpha_guess.shape
    P = 2 * n
    K = wake.nodes.shape[1]
    closure = bool(wake.closed and model.options.far_wake == "closure")
    ring_rows = 2 + K + closure  # chord and near-wake rings, rows, closure
    threshold = kernels.STEP_PARALLEL_WORK if C >= kernels.STEP_PARALLEL_CASES else kernels.STEP_PARALLEL_WORK_FEW
    parts = kernels.threads() if kernels.parallel_worth(C * P * ring_rows * n, threshold) else 1
    geometry, outputs = _induction_arguments(model, compiled, pose, wake, dt, speed, steady, closure)
    _, kin, shed, _, A_body, v_fixed = outputs
    everyone = np.arange(C, dtype=np.int64)
    if newton != 0:
        # the first Newton pass's arguments (its unknowns from the guesses; v_fixed and A_body
        # the induction's outputs), known before the induction: a first run compiles the
        # Newton in a child process meanwhile (`compile_first_pass_beside`, asked by the first
        # step before its guesses, or here)
        arguments, everything, state, rest = _first_pass(
            model, alpha_guess, gamma_guess, speed, v_fixed, A_body, shift, newton, newton_cases
        )
        g, alpha = arguments[0], arguments[1]
        V, cl, dcl, gamma, res, its, stuck = state
        if not kernels.beside_idle(compiled.newton_batch_serial):
            _compile_beside(model, compiled, (*arguments, everything, *state, *rest), v_fixed, A_body)

    def induction(cases, lo, hi, setup):
        return lambda: compiled.step_induction(*geometry, cases, lo, hi, setup, *outputs)

    kernels.await_compiled(compiled.step_induction)  # a first run's child compiling it
    if parts == 1:
        induction(everyone, 0, P, True)()
    elif C > 1:
        kernels.in_threads([induction(cases, 0, P, True) for cases in kernels.shares(C, parts)])
    else:  # one case: its set-up, then its points shared
        induction(everyone, 0, 0, True)()
        bounds = np.linspace(0, P, parts + 1).astype(int)
        kernels.in_threads([induction(everyone, lo, hi, False) for lo, hi in zip(bounds[:-1], bounds[1:])])
    if newton == 0:
        return kin, shed, A_body, v_fixed, None
    lifting_line.newton_passes(compiled, arguments, everything, state, rest, parts)
    return kin, shed, A_body, v_fixed, (g, alpha, V, cl, dcl, gamma, res, its)


def _first_pass(model, alpha_guess, gamma_guess, speed, v_fixed, A_body, shift, newton, newton_cases):
    """The first Newton pass's (arguments, cases, state, rest) (`newton_batch_serial`'s, as
    `lifting_line.newton_passes` takes them), its unknowns from the guesses."""
    C, n = alpha_guess.shape
    system = model.table_system
    o = model.options
    scale = (0.5 * model.chord)[None, :] * speed[:, None]  # (0.5 c_j) v_ref, the Newton's unit
    arguments = (
        gamma_guess / scale,
        np.array(alpha_guess, dtype=float),
        v_fixed,
        A_body,
        model.chord_dir,
        model.normal,
        model.section_index,
        model.sections.rows,
        model.table_points,
        model.table_step,
        scale,
        speed,
        model.pairs,
        model.singles,
        system.basis,
        system.basis_inv,
        system.basis_nonzeros,
        float(o.tolerance),
        int(o.max_newton if newton is None else newton),
    )
    rest = (
        *lifting_line.smoothing_kernel_arguments(model.smoothing),
        lifting_line.shift_argument(shift, (C, n)),
        lifting_line.lift_arguments(system),
    )
    V = np.empty((C, n, 3))
    cl, dcl, gamma = np.empty((C, n)), np.empty((C, n)), np.empty((C, n))
    res, its, stuck = np.zeros(C), np.zeros(C, dtype=np.int64), np.zeros(C, dtype=bool)
    state = (V, cl, dcl, gamma, res, its, stuck)
    everything = np.ones(C, dtype=bool) if newton_cases is None else np.array(newton_cases, dtype=bool)
    return arguments, everything, state, rest


def _compile_beside(model: Model, compiled: Any, first_pass: tuple, v_fixed: np.ndarray, A_body: np.ndarray) -> None:
    """`kernels.compile_beside` of the first pass's Newton, and after it what a step calls next:
    its loads, the transient where it is the model's branch rule (the spread model's, which its
    first step past the stall calls), the fallbacks' relaxation.  Where a child was started, the
    Newton's change of basis is compiled here meanwhile: the child loads it."""
    from tunnel.aero.loads import panel_loads_arguments
    from tunnel.aero.recovery import branch_rule

    n = model.lattice.n_panels
    also = [(compiled.panel_loads, panel_loads_arguments(model, v_fixed[:, n:], A_body[:, n:]))]
    transient = kernels.transient_kernels() if branch_rule(model.options) == "transient" else None
    if transient is not None:
        also.append((transient.transient_batch, lifting_line.transient_arguments(model.system)))
    relaxation = lifting_line.relaxation_arguments(model.system)
    if relaxation is not None:
        also.append((compiled.relax_batch, relaxation))
    if kernels.compile_beside(compiled.newton_batch_serial, first_pass, also=tuple(also)):
        system = model.table_system
        compiled.compile_basis_change(system.basis, system.basis_inv, system.basis_nonzeros)


def compile_first_pass_beside(model: Model, cases: int) -> None:
    """Ask `kernels.compile_beside` for the fused step's induction and first Newton pass of
    ``cases`` cases before the step's guesses, which compile kernels of their own on a first
    run: a child compiles the induction and another the Newton (the first run's longest
    compile) while this process compiles those.  The arguments are the step's own
    (`_induction_arguments`, `_first_pass`) on arrays of the step's shapes, so the children
    compile the signatures the step calls (only the types count); nothing is solved.  Once
    asked, while another thread runs (`kernels.beside_idle`), and where the fused step will not
    run, it does nothing."""
    compiled = kernels.compiled()
    if compiled is None or kernels.beside_idle(compiled.newton_batch_serial):
        return
    n = model.lattice.n_panels
    P = 2 * n
    v_fixed, A_body = np.zeros((cases, P, 3)), np.zeros((cases, P, n, 3))
    zeros = np.zeros((cases, n))
    arguments, everything, state, rest = _first_pass(
        model, zeros, zeros, np.ones(cases), v_fixed, A_body, None, None, None
    )
    # the induction in a child of its own, first: a kernel this process compiled runs 2.5-2.7x
    # slower than the same kernel loaded from the cache (benchmarks/README.md section 28), so
    # the first run's time loop loads it from the cache as every later run does
    pose = Pose(np.tile(np.eye(3), (cases, 1, 1)), np.zeros((cases, 3)), np.ones((cases, 3)), np.zeros((cases, 3)))
    wake = WakeState(np.zeros((cases, 1, n, 2, 3)), np.zeros((cases, 1, n)), True)
    closure = model.options.far_wake == "closure"
    geometry, outputs = _induction_arguments(model, compiled, pose, wake, 1.0, np.ones(cases), False, closure)
    everyone = np.arange(cases, dtype=np.int64)
    kernels.compile_beside(compiled.step_induction, (*geometry, everyone, 0, P, True, *outputs))
    _compile_beside(model, compiled, (*arguments, everything, *state, *rest), v_fixed, A_body)


def induce(
    model: Model,
    pose: Pose,
    wake: WakeState,
    dt: float,
    alpha_guess: np.ndarray,
    gamma_guess: np.ndarray,
    speed: np.ndarray,
    steady: bool,
    shift: np.ndarray | None = None,
    newton: int | None = None,
    newton_cases: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, tuple | None]:
    """The step's induction by the fastest path there is: kin, shed, A_body, v_fixed (as
    `induce_call_by_call` returns them) and the fused pass's Newton state, or None when
    the call-by-call path ran (then the solve starts from the guesses).  ``shift``: the
    controls' angle offsets of the fused pass's Newton; ``newton``: its budget, and
    ``newton_cases`` the cases it solves (`induce_fused`; 0: the fused induction alone, and the
    Newton state returned is None)."""
    compiled = kernels.compiled()
    if compiled is not None:
        try:
            return induce_fused(
                model, compiled, pose, wake, dt, alpha_guess, gamma_guess, speed, steady, shift, newton, newton_cases
            )
        except np.linalg.LinAlgError:
            pass  # a singular Jacobian: the step again call by call, which handles it
    return (*induce_call_by_call(model, compiled, pose, wake, dt, speed, steady), None)
