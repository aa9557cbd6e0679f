"""The lifting-line solve of a step, with recovery when the continued branch has ended.

Above the stall the lifting line has several solutions, and a branch being
followed can end (a fold: Newton stalls on a non-zero minimum of the residual).
`solve_step` then re-solves the failed cases from other starting guesses, each a
function of the current state only, so symmetric states keep symmetric guesses.
What could not be recovered stays flagged (converged, residual, iterations).
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from tunnel.aero import guesses, lifting_line
from tunnel.aero.guesses import circulation_for
from tunnel.aero.options import BRANCH_RULES, SolverOptions, default_branch_rule
from tunnel.aero.stall_model import AT_STALL_MARGIN, past_stall, regimes

if TYPE_CHECKING:  # pragma: no cover
    from tunnel.aero.dynamic_stall import StepMemory
    from tunnel.aero.geometry import Lattice
    from tunnel.aero.lifting_line import LiftingLineSolution
    from tunnel.aero.model import Model


def merge_solution(
    base: LiftingLineSolution, other: LiftingLineSolution, rows: np.ndarray, other_rows: np.ndarray
) -> LiftingLineSolution:
    """``base`` with cases ``rows`` replaced by cases ``other_rows`` of ``other``
    (the iteration counts of both are added)."""
    everything = np.arange(base.converged.shape[0])
    return _assemble(everything.size, [(base, everything, everything), (other, rows, other_rows)])


def _assemble(C, parts):
    """One solution of C cases from parts ``(solution, rows, its_rows)``, in order: the
    solution's cases ``its_rows`` become cases ``rows``; a later part's case replaces an
    earlier one's, and their iteration counts add up."""
    fields = {}
    for name in lifting_line.LiftingLineSolution.__dataclass_fields__:
        first = getattr(parts[0][0], name)
        out = np.zeros((C,) + first.shape[1:], dtype=first.dtype)
        for k, (sol, rows, its_rows) in enumerate(parts):
            value = getattr(sol, name)[its_rows]
            if name == "iterations" and k:
                out[rows] += value
            else:
                out[rows] = value
        fields[name] = out
    return lifting_line.LiftingLineSolution(**fields)


def solver_keywords(options: SolverOptions) -> dict:
    """The keywords of `tunnel.aero.lifting_line.solve` that ``options`` (`tunnel.aero.options.SolverOptions`) set."""
    return dict(tolerance=options.tolerance, max_newton=options.max_newton, max_relaxation=options.max_relaxation)


def table_first(model: Model, alpha_guess: np.ndarray, memory: StepMemory | None = None) -> np.ndarray | None:
    """The cases (C,) bool that `solve_step` solves with the table's lift first: under the
    spread model without separation memory, those whose guess ``alpha_guess`` (C, n) has no panel
    past a stall; None (every case) under every other model.  The fused step's first Newton
    pass, which solves the table's lift, is run on these cases alone
    (`tunnel.aero.influence.induce_fused`): `solve_step` solves the others from their guesses."""
    if model.system.spread is None or memory is not None:
        return None
    return ~np.any(past_stall(model.system, alpha_guess), axis=1)


def solve_step(
    model: Model,
    v_fixed: np.ndarray,
    A: np.ndarray,
    speed: np.ndarray,
    alpha_guess: np.ndarray,
    gamma_guess: np.ndarray,
    alpha_kin: Callable[[], np.ndarray],
    first: tuple | None = None,
    memory: StepMemory | None = None,
    shift: np.ndarray | None = None,
) -> LiftingLineSolution:
    """Solve, and re-solve unconverged cases from other starting guesses (`solve_system`).

    Under the spread stall model a case whose guess has no panel past a stall is solved
    with the table's lift first, exactly as under the paper model (the fused pass
    ``first`` included), and that solution is kept if it converged with no panel past a
    stall: there the two models' equations are the same bit for bit
    (`tunnel.aero.stall_model.spread_lift`).  Every other case, and every case whose guess is
    past the stall, is solved with the spread lift from the step's guesses; a case solved both
    ways reports the iterations of both.  With separation memory (``memory``) every case is
    solved with the lagged spread lift (the fused pass ``first`` with it).
    ``shift``: the control surfaces' angle offsets (C, n) of every solve (`tunnel.aero.lifting_line.solve`).
    """
    on_table = table_first(model, alpha_guess, memory)
    if on_table is None:
        return solve_system(
            model, model.system, v_fixed, A, speed, alpha_guess, gamma_guess, alpha_kin, first, memory, shift
        )
    C = alpha_guess.shape[0]
    rows = np.nonzero(on_table)[0]
    parts, own = [], np.ones(C, dtype=bool)
    if rows.size:
        sub = None if first is None else tuple(x[rows] for x in first)
        table = solve_system(
            model,
            model.table_system,
            v_fixed[rows],
            A[rows],
            speed[rows],
            alpha_guess[rows],
            gamma_guess[rows],
            lambda: alpha_kin()[rows],
            sub,
            shift=_rows(shift, rows),
        )
        redo = ~table.converged | np.any(past_stall(model.system, table.alpha_eff), axis=1)
        if rows.size == C and not redo.any():
            return table
        parts.append((table, rows, slice(None)))
        own[rows] = redo
    rows = np.nonzero(own)[0]
    parts.append(
        (
            solve_system(
                model,
                model.system,
                v_fixed[rows],
                A[rows],
                speed[rows],
                alpha_guess[rows],
                gamma_guess[rows],
                lambda: alpha_kin()[rows],
                shift=_rows(shift, rows),
            ),
            rows,
            slice(None),
        )
    )
    return _assemble(C, parts)


def _take(kw: dict, rows: np.ndarray) -> dict:
    """The solve keywords ``kw`` for the cases ``rows``: the per-case ``shift`` taken at them."""
    if kw.get("shift") is None:
        return kw
    return dict(kw, shift=kw["shift"][rows])


def _rows(x: np.ndarray | None, rows: np.ndarray) -> np.ndarray | None:
    """``x[rows]``, or None for None (the optional per-case arrays of a solve)."""
    return None if x is None else x[rows]


def solve_system(
    model: Model,
    system: lifting_line.PanelSystem,
    v_fixed: np.ndarray,
    A: np.ndarray,
    speed: np.ndarray,
    alpha_guess: np.ndarray,
    gamma_guess: np.ndarray,
    alpha_kin: Callable[[], np.ndarray],
    first: tuple | None = None,
    memory: StepMemory | None = None,
    shift: np.ndarray | None = None,
    paper_guess: bool = True,
) -> LiftingLineSolution:
    """Solve the lifting line ``system`` (the model's, or its table's: `solve_step`), and
    re-solve unconverged cases from other starting guesses.

    First with every panel within 2 deg of its stall angle guessed past the stall
    (the paper's rule for stalled panels, extended to panels at the stall), then
    from the kinematic angles, then `nearest_branch`.  Under the spread model without
    memory, whose step guess is the previous solution (`tunnel.aero.guesses.moves_stalled`),
    a case none of these converged is then solved again, the same way, from the guess the
    paper's rule makes of it (``paper_guess``: the stalled panels at the deep stall, the
    table's circulation at the angles), and takes that solve's result if it converged or
    ended on a lower residual.  ``alpha_kin`` is a callable
    giving the kinematic angles (C, n), evaluated only for the second retry.
    ``first``: the state the fused step's first Newton pass left (then the solve
    resumes from it).  ``memory``: the separation state before the step
    (`tunnel.aero.dynamic_stall.StepMemory`), for every solve of the step, retries included.
    ``shift``: the control surfaces' angle offsets (C, n), for every solve too.
    """
    kw = solver_keywords(model.options)
    if shift is not None:
        kw["shift"] = shift
    rule = branch_rule(model.options)
    fallback = rule == "search"
    if first is None:
        sol = lifting_line.solve(
            system, v_fixed, A, speed, alpha_guess, gamma_guess, memory=memory, fallback=fallback, **kw
        )
    else:
        sol = lifting_line.resume(
            system,
            v_fixed,
            A,
            speed,
            *first,
            memory=memory,
            guess=(alpha_guess, gamma_guess),
            fallback=fallback,
            **kw,
        )
    if not fallback:
        sol = _transient_first(system, sol, v_fixed, A, speed, alpha_guess, gamma_guess, kw, memory)
    margin = AT_STALL_MARGIN
    for attempt in range(2):
        bad = np.nonzero(~sol.converged)[0]
        if bad.size == 0:
            break
        if attempt == 0:
            a_new, g_new = _past_stall_guess(model, sol, bad, alpha_guess[bad], margin)
        else:
            a_new = alpha_kin()[bad]
            g_new = circulation_for(model, a_new, np.sqrt(np.sum(sol.velocity[bad] ** 2, axis=-1)))
        retry = lifting_line.solve(
            system,
            v_fixed[bad],
            A[bad],
            speed[bad],
            a_new,
            g_new,
            memory=None if memory is None else memory.take(bad),
            **_take(kw, bad),
        )
        better = retry.converged | (retry.residual < sol.residual[bad])
        if np.any(better):
            sol = merge_solution(sol, retry, bad[better], np.nonzero(better)[0])
    bad = np.nonzero(~sol.converged)[0]
    if bad.size and system.spread is not None and memory is None:
        sol = fixed_regimes(system, sol, bad, v_fixed, A, speed, alpha_guess, gamma_guess, kw)
        bad = np.nonzero(~sol.converged)[0]
    if bad.size:
        sol = nearest_branch(model, sol, bad, v_fixed, A, speed, alpha_guess, gamma_guess, kw, memory, system)
    bad = np.nonzero(~sol.converged)[0]
    if bad.size and paper_guess and memory is None and not guesses.moves_stalled(model):
        sol = _from_paper_guess(model, system, sol, bad, v_fixed, A, speed, alpha_guess, alpha_kin, shift)
    return sol


def _past_stall_guess(model, sol, bad, a0, margin):
    """A retry's guess of the cases ``bad`` from their guessed angles ``a0``: the panels within
    ``margin`` of a stall (0: past it) at the deep-stall angle beyond it, and the circulation
    that goes with the angles under the table's lift at the speeds ``sol`` reached."""
    a_new = np.where(a0 > model.stall_pos - margin, model.deep_pos, a0)
    a_new = np.where(a0 < model.stall_neg + margin, model.deep_neg, a_new)
    return a_new, circulation_for(model, a_new, np.sqrt(np.sum(sol.velocity[bad] ** 2, axis=-1)))


def _from_paper_guess(model, system, sol, bad, v_fixed, A, speed, alpha_guess, alpha_kin, shift):
    """`solve_system`'s last resort: the cases ``bad`` solved again from the paper's guess of
    them (`guesses.guess`'s rule on the step's guess: the panels past a stall moved to the deep
    stall, the table's circulation at the angles); a case takes that solve's result if it
    converged or ended on a lower residual, and every solve's iterations are counted."""
    a_new, g_new = _past_stall_guess(model, sol, bad, alpha_guess[bad], 0.0)
    again = solve_system(
        model,
        system,
        v_fixed[bad],
        A[bad],
        speed[bad],
        a_new,
        g_new,
        lambda: alpha_kin()[bad],
        shift=_rows(shift, bad),
        paper_guess=False,
    )
    better = again.converged | (again.residual < sol.residual[bad])
    its = sol.iterations.copy()
    its[bad[~better]] += again.iterations[~better]  # the solves not taken are counted too
    sol = replace(sol, iterations=its)
    if np.any(better):
        sol = merge_solution(sol, again, bad[better], np.nonzero(better)[0])
    return sol


def branch_rule(options: SolverOptions | None = None) -> str:
    """The rule in force: ``TUNNEL_BRANCH_RULE`` (one of `BRANCH_RULES`) where it is set, else
    ``options.branch_rule``, else the stall model's own (`default_branch_rule`; "search"
    without ``options``).

    An unknown value is bad input from the environment: one line on stderr naming the
    variable, exit code 2 (raised at the first solve, before any result is written).

    Returns
    -------
    str
        "search" or "transient" (docs/theory.md section 2, "When the continued branch ends").
    """
    rule = os.environ.get("TUNNEL_BRANCH_RULE")
    if rule is None:
        if options is None:
            return "search"
        return options.branch_rule or default_branch_rule(options.stall_model)
    if rule not in BRANCH_RULES:
        print(f"TUNNEL_BRANCH_RULE: must be one of {', '.join(BRANCH_RULES)} (got {rule!r})", file=sys.stderr)
        raise SystemExit(2)
    return rule


def _transient_first(system, sol, v_fixed, A, speed, alpha_guess, gamma_guess, kw, memory):
    """The transient rule: the cases the first Newton pass left, solved by the circulation's
    transient from the step's guess (`lifting_line.transient`); a case whose transient reaches
    no steady state is solved again from its guess with the whole fallback chain, as under the
    "search" rule.  Every solve's iterations are counted."""
    bad = np.nonzero(~sol.converged)[0]
    if bad.size == 0:
        return sol
    tr = lifting_line.transient(
        system,
        v_fixed[bad],
        A[bad],
        speed[bad],
        alpha_guess[bad],
        gamma_guess[bad],
        tolerance=kw["tolerance"],
        memory=None if memory is None else memory.take(bad),
        shift=_rows(kw.get("shift"), bad),
    )
    parts = [(sol, np.arange(sol.converged.size), slice(None)), (tr, bad, slice(None))]
    left = ~tr.converged
    if left.any():
        rows = bad[left]
        chain = _solve_rows(None, system, rows, v_fixed, A, speed, alpha_guess[rows], gamma_guess[rows], memory, kw)
        parts.append((chain, rows, slice(None)))
    return _assemble(sol.converged.size, parts)


#: `fixed_regimes`: the most rounds of solves with the stall sides held fixed.
REGIME_ROUNDS = 6


def fixed_regimes(
    system: lifting_line.PanelSystem,
    sol: LiftingLineSolution,
    bad: np.ndarray,
    v_fixed: np.ndarray,
    A: np.ndarray,
    speed: np.ndarray,
    alpha_guess: np.ndarray,
    gamma_guess: np.ndarray,
    kw: dict,
    rounds: int = REGIME_ROUNDS,
) -> LiftingLineSolution:
    """The continued branch across the spread model's kink at the stall (`tunnel.aero.stall_model.spread_lift`).

    The spread lift's separation deficit is 0 on one side of a section's stall angle and
    f_s - f_st(alpha) on the other, so its derivative jumps there, and Newton can cycle
    across the kink without converging while a solution lies next to it.  Held on one
    side (`tunnel.aero.stall_model.regimes`) each panel's equations are smooth, and Newton
    solves them.  From the step's guess: solve with each panel's side of its stalls held
    as at the guess, then solve the model's own equations from that solution; if they do
    not converge, hold the sides of that solution and repeat, at most ``rounds`` times.
    Only a solution of the model's own equations is taken (the held solve is a starting
    point), so a case this recovers is an exact solution of the step, the one reached
    from its guess; the iterations of every solve are counted.
    """
    a, g = alpha_guess[bad].copy(), gamma_guess[bad].copy()
    spent = np.zeros(bad.size, dtype=int)
    live = np.arange(bad.size)
    for _ in range(rounds):
        rows = bad[live]
        regime = regimes(system, a[live])
        held = lifting_line.solve(
            system, v_fixed[rows], A[rows], speed[rows], a[live], g[live], regime=regime, **_take(kw, rows)
        )
        spent[live] += held.iterations
        ok = held.converged
        if not ok.any():
            break
        own = lifting_line.solve(
            system,
            v_fixed[rows[ok]],
            A[rows[ok]],
            speed[rows[ok]],
            held.alpha_eff[ok],
            held.circulation[ok],
            **_take(kw, rows[ok]),
        )
        spent[live[ok]] += own.iterations
        done = own.converged
        if done.any():
            own.iterations[:] = spent[live[ok]]
            sol = merge_solution(sol, own, rows[ok][done], np.nonzero(done)[0])
        # the held solve moved some panels across their stalls: hold the new sides
        again = np.nonzero(ok)[0][~done]
        again = again[np.any(regimes(system, held.alpha_eff[again]) != regime[again], axis=1)]
        a[live[again]], g[live[again]] = held.alpha_eff[again], held.circulation[again]
        live = live[again]
        if live.size == 0:
            break
    return sol


def nearest_branch(
    model: Model,
    sol: LiftingLineSolution,
    bad: np.ndarray,
    v_fixed: np.ndarray,
    A: np.ndarray,
    speed: np.ndarray,
    alpha_guess: np.ndarray,
    gamma_guess: np.ndarray,
    kw: dict,
    memory: StepMemory | None = None,
    system: lifting_line.PanelSystem | None = None,
    from_end: bool = True,
) -> LiftingLineSolution:
    """Last resort when the continued branch has ended: jump to the nearest solution.

    For each mirror group of panels (a panel and its mirror image, or a
    panel alone), the stall state of the guess is flipped: a panel at or
    past the stall (within 2 deg of it) is guessed attached, 3 deg inside
    its stall angle, and any other panel past the stall.  All groups of
    all failed cases are solved as one batch; of the converged solutions
    the one whose circulation is nearest the step's guess (RMS over the
    panels) is taken: the smallest change of stall pattern that the
    equations allow, as a flow jumps when a branch ends.  A case none of
    whose candidates converges gets the same flips of the end of its branch
    (`branch_end`: where Newton from the guess stalls, the residual's least
    value along the branch), and the nearest of those converged is taken the
    same way (``from_end=False``: the flips of the guess only).
    Flipping whole
    mirror groups keeps a symmetric state's guesses symmetric, except for a
    panel in the mirror plane (a fin), which a symmetric state holds at zero:
    flipping it seeds an asymmetric solution, so in a case that is its own
    mirror image (`mirror_symmetric`) those candidates are solved but never
    taken, and the case keeps a symmetric solution bit for bit.
    """
    odd = model.flip_in_plane
    sym = (
        mirror_symmetric(
            model.lattice, v_fixed[bad], A[bad], alpha_guess[bad], gamma_guess[bad], _take(kw, bad).get("shift")
        )
        if odd.any()
        else np.zeros(bad.size, dtype=bool)
    )
    sol, ok = _jump(model, sol, bad, alpha_guess[bad], sym, v_fixed, A, speed, gamma_guess, kw, memory, system)
    if from_end and not ok.all():
        left = bad[~ok]
        end = branch_end(model, left, v_fixed, A, speed, alpha_guess, gamma_guess, kw, memory, system)
        its = sol.iterations.copy()
        its[left] += end.iterations  # every solve's iterations are counted
        sol = replace(sol, iterations=its)  # (a new solution: the caller's is left as it was)
        sol, _ = _jump(
            model, sol, left, end.alpha_eff, sym[~ok], v_fixed, A, speed, gamma_guess, kw, memory, system, end.velocity
        )
    return sol


def branch_end(
    model: Model,
    rows: np.ndarray,
    v_fixed: np.ndarray,
    A: np.ndarray,
    speed: np.ndarray,
    alpha_guess: np.ndarray,
    gamma_guess: np.ndarray,
    kw: dict,
    memory: StepMemory | None = None,
    system: lifting_line.PanelSystem | None = None,
) -> LiftingLineSolution:
    """Where the continued branch of cases ``rows`` ends: Newton from the step's guess, without
    the relaxation, until it stalls (a fold: the least residual along the branch).  The
    failed solve's own final state is not that point when its relaxation threw the case
    off the branch (at a fold of spread + memory, to a residual of 2.7e6 from 2.2e-3)."""
    return _solve_rows(
        model, system, rows, v_fixed, A, speed, alpha_guess[rows], gamma_guess[rows], memory, dict(kw, max_relaxation=0)
    )


def _solve_rows(model, system, rows, v_fixed, A, speed, alpha, gamma, memory, kw):
    """`lifting_line.solve` of the cases ``rows`` (repeats allowed) from ``alpha``, ``gamma``
    (one row each), on ``system`` (None: the model's), with their separation state."""
    return lifting_line.solve(
        model.system if system is None else system,
        v_fixed[rows],
        A[rows],
        speed[rows],
        alpha,
        gamma,
        memory=None if memory is None else memory.take(rows),
        **_take(kw, rows),
    )


def _jump(model, sol, bad, a0, sym, v_fixed, A, speed, gamma_guess, kw, memory, system, velocity=None):
    """`nearest_branch`'s flips of the angles ``a0`` (one row per case of ``bad``), solved as
    one batch; ``sym``: the cases that are their own mirror image; ``velocity`` (one row per
    case) the flow the flips' circulations are guessed from (None: ``sol``'s).  Returns the
    solution with each case's nearest converged candidate merged in, and which cases got one."""
    groups = model.flip_groups
    G, nb = len(groups), bad.size
    at_stall = (a0 > model.stall_pos - AT_STALL_MARGIN) | (a0 < model.stall_neg + AT_STALL_MARGIN)
    attached = np.where(a0 >= 0.0, model.stall_pos - math.radians(3.0), model.stall_neg + math.radians(3.0))
    deep = np.where(a0 >= 0.0, model.deep_pos, model.deep_neg)
    flipped = np.where(at_stall, attached, deep)  # (nb, n)
    a_new = np.repeat(a0[:, None, :], G, axis=1)  # (nb, G, n)
    for k, grp in enumerate(groups):
        a_new[:, k, grp] = flipped[:, grp]
    a_new = a_new.reshape(nb * G, -1)
    rows = np.repeat(bad, G)
    v = sol.velocity[rows] if velocity is None else np.repeat(velocity, G, axis=0)
    g_new = circulation_for(model, a_new, np.sqrt(np.sum(v**2, axis=-1)))
    cand = _solve_rows(model, system, rows, v_fixed, A, speed, a_new, g_new, memory, kw)
    dist = np.sqrt(np.mean((cand.circulation - gamma_guess[rows]) ** 2, axis=-1)).reshape(nb, G)
    dist = np.where(cand.converged.reshape(nb, G), dist, np.inf)
    dist = np.where(sym[:, None] & model.flip_in_plane[None, :], np.inf, dist)
    pick = np.argmin(dist, axis=1)
    ok = np.isfinite(dist[np.arange(nb), pick])
    if np.any(ok):
        sol = merge_solution(sol, cand, bad[ok], (np.arange(nb) * G + pick)[ok])
    return sol, ok


def mirror_symmetric(
    lattice: Lattice,
    v_fixed: np.ndarray,
    A: np.ndarray,
    alpha: np.ndarray,
    gamma: np.ndarray,
    shift: np.ndarray | None = None,
) -> np.ndarray:
    """(C,) bool: the cases whose system and guess are their own mirror image bit for bit.

    ``v_fixed`` (C, n, 3) and the influence ``A`` (C, n, n, 3) in body axes, ``alpha`` and
    ``gamma`` (C, n).  Reflected (y -> -y), the velocity at panel i is that at its mirror
    image m(i); the influence of ring j at i is that of ring m(j) at m(i), reversed for a
    ring in the mirror plane (its own image with the opposite circulation); the angle and
    circulation of i are those of m(i), and zero in the mirror plane.  A lattice with
    panels that have no mirror image has no symmetric case.  ``shift`` (C, n): the controls'
    angle offsets, mirrored as the angles are (None: none).
    """
    C = alpha.shape[0]
    if len(lattice.lone):
        return np.zeros(C, dtype=bool)
    m = np.asarray(lattice.mirror)
    odd = np.where(m == np.arange(m.size), -1.0, 1.0)
    refl = np.array([1.0, -1.0, 1.0])
    same = np.ones(C, dtype=bool) if shift is None else np.all(shift[:, m] * odd == shift, axis=1)
    return (
        same
        & np.all(alpha[:, m] * odd == alpha, axis=1)
        & np.all(gamma[:, m] * odd == gamma, axis=1)
        & np.all(v_fixed[:, m] * refl == v_fixed, axis=(1, 2))
        & np.all(A[:, m][:, :, m] * refl * odd[:, None] == A, axis=(1, 2, 3))
    )
