"""Every static branch: the distinct steady solutions at each angle, and their stability.

Above the stall the steady lifting line has several solutions at one angle
(stall patterns).  `map_branches` looks for them from a family of starting
guesses at every angle of a sweep:

- the attached guess (Prandtl's uniform downwash, `tunnel.aero.guesses.first_guess`);
- every panel past the stall; the left half, the right half of each mirrored
  surface past the stall;
- single-cell seeds: a one-chord-wide group of panels past the stall, centred at
  ``cells`` stations evenly across each surface;
- continuation up and down: every branch found at the neighbouring angles.

Each guess is solved as a steady case (the flat wake of the static rig, the
solver's own retries included; `tunnel.rigs.march.steady_solve`), the converged solutions are
kept, and duplicates removed: two solutions are one branch when their
circulations differ by at most ``same`` times the largest |Gamma| (the solver's
tolerance, 1e-10 in the residual, puts one branch's repeats within 1e-8).

Stability indicator: the wake of the branch (every ring at its circulation) is
perturbed by ``epsilon`` times its largest |Gamma| in a pattern with both a
symmetric and an antisymmetric part (and, separately, by its mirror image), then
the unsteady model is marched
``march_chords`` reference chords at the fixed attitude (steps of c/4V, the
static rig's), each step guessed from the last as the oscillation rigs are.  The
branch is stable when the distance to it at the end (max |Gamma - Gamma_branch|)
is smaller than after the first step, for both patterns: the perturbation has
died away with the wake instead of growing or moving the wing onto another
branch.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from tunnel.aero import guesses as guessing
from tunnel.aero.loads import COEFFICIENT_NAMES as COEFFICIENTS
from tunnel.aero.model import Model, build_model
from tunnel.aero.options import SolverOptions
from tunnel.aero.step import AeroState
from tunnel.aero.wake import WakeState, initial_wake, wake_rows
from tunnel.config.rigs import BRANCH_MARCH_CHORDS, BRANCH_SEED_CELLS, BRANCH_STEPS_PER_CHORD, branch_march_steps
from tunnel.results.records import CaseRecord, RunRecord
from tunnel.rigs.march import HistoryRecorder, Prescribed, march, steady_solve
from tunnel.rigs.motions import FixedAttitude


def _seeds(model: Model, alpha_att: np.ndarray, cells: int) -> list[np.ndarray]:
    """The angle guesses (n,) of the seed family at one angle (``alpha_att``: attached)."""
    lat = model.lattice
    deep = model.deep_pos
    seeds = [alpha_att, np.maximum(alpha_att, deep)]
    station = lat.span_station()
    mirrored = np.zeros(lat.n_panels, dtype=bool)
    mirrored[np.asarray(lat.pairs).reshape(-1)] = True
    left = mirrored & (station < 0)
    right = mirrored & (station > 0)
    seeds += [
        np.where(left, np.maximum(alpha_att, deep), alpha_att),
        np.where(right, np.maximum(alpha_att, deep), alpha_att),
    ]
    for k in np.unique(lat.surface):
        sel = np.flatnonzero(lat.surface == k)
        y = station[sel]
        lo, hi = float(np.min(y)), float(np.max(y))
        for yc in np.linspace(lo, hi, cells):
            near = np.abs(y - yc) <= 0.5 * lat.chord[sel]
            near[np.argmin(np.abs(y - yc))] = True
            a = alpha_att.copy()
            a[sel[near]] = np.maximum(a[sel[near]], deep[sel[near]])
            seeds.append(a)
    return seeds


def _distinct(gammas: list[np.ndarray], same: float) -> list[int]:
    """Indices of the first of each group of equal circulations (within ``same``)."""
    keep: list[int] = []
    for i, g in enumerate(gammas):
        scale = max(float(np.max(np.abs(g))), 1e-300)
        if all(np.max(np.abs(g - gammas[j])) > same * scale for j in keep):
            keep.append(i)
    return keep


def _solve(model, alpha_rad, beta, V, dt, density, guesses_a, guesses_g):
    C = len(guesses_a)
    rig = FixedAttitude(np.full(C, alpha_rad), np.full(C, beta), np.zeros((C, 3)), V)
    pose = rig.pose(0.0)
    res = steady_solve(model, pose, density, dt=dt, guess=(np.array(guesses_a), np.array(guesses_g)))
    return pose, res


def _perturbation(model: Model) -> np.ndarray:
    """A fixed pattern over the panels with a symmetric and an antisymmetric part, max 1."""
    lat = model.lattice
    y = lat.span_station()
    half = max(float(np.max(np.abs(y))), 1e-300)
    p = 0.5 * np.cos(0.5 * math.pi * y / half) + 0.5 * np.sin(math.pi * y / half)
    return p / np.max(np.abs(p))


class _Held(Prescribed):
    """The stability test's motion: the branch's fixed attitude flown along the path at the
    rig's speed, the first step guessed at the branch, the others by the paper's rule."""

    def __init__(self, model, rig, dt, density, first_guess):
        super().__init__(model, rig, dt, density)
        self.first = first_guess

    def guess(self, model, state, pose):
        return self.first if state.previous is None else None


def stability(
    model: Model,
    alpha_rad: float,
    beta: float,
    V: float,
    density: float,
    gamma: np.ndarray,
    alpha_eff: np.ndarray,
    *,
    epsilon: float = 1e-3,
    march_chords: float = BRANCH_MARCH_CHORDS,
):
    """March perturbed branches (rows of ``gamma``/``alpha_eff``) and return
    (stable (B,), growth (B,) = distance at the end / after the first step, end distance (B,))."""
    B0 = gamma.shape[0]
    # each branch twice: the pattern and its mirror image (mirror-image branches get
    # mirror-image tests, so they come out alike)
    gamma = np.concatenate([gamma, gamma])
    alpha_eff = np.concatenate([alpha_eff, alpha_eff])
    B = 2 * B0
    dt = model.reference_chord / (BRANCH_STEPS_PER_CHORD * V)
    rig = FixedAttitude(np.full(B, alpha_rad), np.full(B, beta), np.zeros((B, 3)), V)
    pose = rig.pose(0.0)
    wake = initial_wake(model, pose, dt, True)
    scale = np.max(np.abs(gamma), axis=1, keepdims=True)
    p = _perturbation(model)
    mirrored = p.copy()
    pairs = np.asarray(model.lattice.pairs).reshape(-1, 2)
    mirrored[pairs[:, 0]], mirrored[pairs[:, 1]] = p[pairs[:, 1]], p[pairs[:, 0]]
    pert = epsilon * scale * np.concatenate([np.tile(p, (B0, 1)), np.tile(mirrored, (B0, 1))])
    wake = WakeState(wake.nodes, np.broadcast_to((gamma + pert)[:, None, :], wake.strength.shape).copy(), wake.closed)
    n_steps = branch_march_steps(march_chords)
    motion = _Held(model, rig, dt, density, (alpha_eff.copy(), gamma.copy()))
    hist = march(motion, np.arange(n_steps) * dt, state=AeroState(wake, None, wake_rows(model, V, dt)))
    dist = np.max(np.abs(hist.circulation - gamma[None]), axis=2)  # (n_steps, B)
    first = np.maximum(dist[0], 1e-300)
    d = dist[-1]
    growth = d / first
    ok = (d < first) & hist.converged[-1]
    worst = np.maximum(growth[:B0], growth[B0:])
    return ok[:B0] & ok[B0:], worst, np.maximum(d[:B0], d[B0:])


def map_branches(
    specimen,
    alpha_deg,
    options: SolverOptions | None = None,
    *,
    velocity: float,
    density: float,
    beta_deg: float = 0.0,
    cells: int = BRANCH_SEED_CELLS,
    same: float = 1e-6,
    epsilon: float = 1e-3,
    march_chords: float = BRANCH_MARCH_CHORDS,
    command: str = "",
    progress=None,
) -> RunRecord:
    """The distinct converged static solutions at every angle, with a stability indicator.

    Returns a static `RunRecord`: one case per (angle, branch), attrs ``alpha_deg``,
    ``branch`` (0, 1, ... at each angle, in order of CL, highest first), ``direction``
    = "branches", ``stable``, ``growth`` (perturbation at the end of the march over
    after its first step) and the solver's ``converged`` / ``max_residual``; the
    reduction has the coefficients and ``stable``, ``growth``, ``residual``,
    ``stalled_panels`` per case.
    """
    options = options or SolverOptions()
    if options.branch_rule is None:
        # the map wants every solution, unstable ones too: a seed is solved by the search,
        # whose chain reaches solutions the flow's transient (the spread model's rule) would
        # leave for an attracting one (docs/notes/solver.md section 6.4)
        options = replace(options, branch_rule="search")
    model = build_model(specimen, options, velocity, density)
    alpha_deg = np.sort(np.asarray(alpha_deg, dtype=float))
    beta = math.radians(beta_deg)
    V = velocity
    dt = specimen.reference_chord / (BRANCH_STEPS_PER_CHORD * V)
    n_alpha = len(alpha_deg)
    found: list[list[tuple]] = [[] for _ in range(n_alpha)]  # (alpha_eff, gamma) per branch

    def add(k, pose, res, rows):
        sol = res.solution
        cand = [(sol.alpha_eff[r], sol.circulation[r], r) for r in rows if sol.converged[r]]
        pool = found[k] + [(a, g) for a, g, _ in cand]
        keep = _distinct([g for _, g in pool], same)
        found[k] = [pool[i] for i in keep]

    total = 2 * n_alpha
    done = 0
    # up: the seed family plus the branches of the angle below
    for k, a in enumerate(alpha_deg):
        ar = math.radians(a)
        rig = FixedAttitude(np.array([ar]), np.array([beta]), np.zeros((1, 3)), V)
        p1 = rig.pose(0.0)
        att = guessing.first_guess(model, guessing.kinematic_alpha(model, p1))[0]
        guesses = _seeds(model, att, cells) + ([b[0] for b in found[k - 1]] if k else [])
        ga = np.array(guesses)
        gg = guessing.circulation_for(model, ga, V)
        pose, res = _solve(model, ar, beta, V, dt, density, ga, gg)
        add(k, pose, res, range(len(guesses)))
        done += 1
        if progress is not None:
            progress(done, total)
    # down: the branches of the angle above
    for k in range(n_alpha - 2, -1, -1):
        up = found[k + 1]
        if up:
            ga = np.array([b[0] for b in up])
            gg = np.array([b[1] for b in up])
            pose, res = _solve(model, math.radians(alpha_deg[k]), beta, V, dt, density, ga, gg)
            add(k, pose, res, range(len(up)))
        done += 1
        if progress is not None:
            progress(done, total)
    # final solve of each angle's branches (coefficients, residual), stability, records
    from tunnel.rigs.runs import case_record, options_dict, panel_geometry, unit_labels

    cases: list[CaseRecord] = []
    for k, a in enumerate(alpha_deg):
        br = found[k]
        if not br:
            continue
        ar = math.radians(a)
        ga = np.array([b[0] for b in br])
        gg = np.array([b[1] for b in br])
        pose, res = _solve(model, ar, beta, V, dt, density, ga, gg)
        stable, growth, _ = stability(
            model,
            ar,
            beta,
            V,
            density,
            res.solution.circulation,
            res.solution.alpha_eff,
            epsilon=epsilon,
            march_chords=march_chords,
        )
        rec = HistoryRecorder()
        rec.append(pose, res)
        hist = rec.finish(np.zeros(1))
        order = np.argsort(-res.coefficients["CL"], kind="stable")
        for b, c in enumerate(order):
            cr = case_record(
                hist,
                int(c),
                {
                    "alpha_deg": float(a),
                    "beta_deg": beta_deg,
                    "direction": "branches",
                    "branch": b,
                    "stable": bool(stable[c]),
                    "growth": float(growth[c]),
                },
            )
            cases.append(cr)
    red = {"alpha_deg": np.array([c.attrs["alpha_deg"] for c in cases])}
    for name in COEFFICIENTS:
        red[name] = np.array([c.coefficients[name][-1] for c in cases])
    red["direction"] = np.array([c.attrs["direction"] for c in cases])
    red["branch"] = np.array([c.attrs["branch"] for c in cases], dtype=np.int64)
    red["stable"] = np.array([c.attrs["stable"] for c in cases], dtype=bool)
    red["growth"] = np.array([c.attrs["growth"] for c in cases])
    red["residual"] = np.array([c.attrs["max_residual"] for c in cases])
    red["stalled_panels"] = np.array([int(np.sum(c.panels["stalled"][-1])) for c in cases], dtype=np.int64)
    rig_dict = {
        "kind": "static",
        "alpha_deg": alpha_deg,
        "beta_deg": beta_deg,
        "direction": "branches",
        "velocity": V,
        "density": density,
        "branch_seed_cells": cells,
        "branch_same": same,
        "branch_epsilon": epsilon,
        "branch_march_chords": march_chords,
        **options_dict(options, model),
    }
    return RunRecord(
        command,
        "static",
        specimen.name,
        specimen.source_text,
        rig_dict,
        cases,
        red,
        unit_labels(specimen.units),
        panel_geometry(model),
        specimen.units,
    )


def branch_links(run: RunRecord) -> list[tuple[int, int]]:
    """Pairs (i, j) of cases that continue one branch of a `map_branches` run from one angle
    to the next: each solution is joined to the solution at the next angle with the same
    stall pattern (the same panels past cl_max) whose circulation is nearest (RMS).  The
    branch diagram (`tunnel.plots.static.plot_branches`) draws them."""
    a = run.reduction["alpha_deg"]
    gam = [c.panels["gamma"][-1] for c in run.cases]
    pattern = [c.panels["stalled"][-1] for c in run.cases]
    angles = np.unique(a)
    links = []
    for k0, k1 in zip(angles[:-1], angles[1:]):
        i0, i1 = np.flatnonzero(a == k0), np.flatnonzero(a == k1)
        for i in i0:
            same = [j for j in i1 if np.array_equal(pattern[i], pattern[j])]
            if same:
                d = [np.sqrt(np.mean((gam[i] - gam[j]) ** 2)) for j in same]
                links.append((i, same[int(np.argmin(d))]))
    return links


def nearest_branches(branch_map: RunRecord, case: CaseRecord) -> dict[str, np.ndarray]:
    """Step by step, the static branch of ``branch_map`` (a `map_branches` run) that a
    case of an oscillation or a flight is nearest.

    At each step the map's angle nearest the step's angle of attack is taken; of its
    branches, the one whose stall pattern (the panels past the stall) differs from the
    step's in the fewest panels, ties broken by the RMS difference of circulation.  A
    step more than half a map interval outside the mapped angles has none (-1).  A
    change of ``branch`` between two steps at one map angle is a jump of the stall
    pattern; ``mismatch`` > 0 says the step's pattern is none of the static ones (a
    dynamic state, or a sideslip the map, at beta = 0, does not have).

    Returns (n_t,) arrays: ``map_alpha_deg`` [deg] (NaN where none), ``branch`` (the
    map's branch number at that angle, highest CL first; -1 where none), ``stable``,
    ``mismatch`` (panels whose stall state differs), and the branch's ``CL``, ``Cl``.
    """
    a_map = np.asarray(branch_map.reduction["alpha_deg"], dtype=float)
    angles = np.unique(a_map)
    half = 0.5 * (float(np.min(np.diff(angles))) if angles.size > 1 else 1.0)
    by_angle = [np.flatnonzero(a_map == a) for a in angles]
    pattern = [np.asarray(c.panels["stalled"][-1], dtype=bool) for c in branch_map.cases]
    gamma = [np.asarray(c.panels["gamma"][-1], dtype=float) for c in branch_map.cases]
    alpha = np.asarray(case.state["alpha_deg"], dtype=float)
    stalled = np.asarray(case.panels["stalled"], dtype=bool)
    gam = np.asarray(case.panels["gamma"], dtype=float)
    n_t = alpha.size
    out = {
        "map_alpha_deg": np.full(n_t, np.nan),
        "branch": np.full(n_t, -1, dtype=np.int64),
        "stable": np.zeros(n_t, dtype=bool),
        "mismatch": np.full(n_t, -1, dtype=np.int64),
        "CL": np.full(n_t, np.nan),
        "Cl": np.full(n_t, np.nan),
    }
    for t in range(n_t):
        k = int(np.argmin(np.abs(angles - alpha[t])))
        if not abs(angles[k] - alpha[t]) <= half + 1e-9:
            continue
        rows = by_angle[k]
        miss = np.array([np.count_nonzero(pattern[i] != stalled[t]) for i in rows])
        rms = np.array([np.sqrt(np.mean((gamma[i] - gam[t]) ** 2)) for i in rows])
        best = np.lexsort((rms, miss))[0]
        j = rows[best]
        out["map_alpha_deg"][t] = angles[k]
        out["branch"][t] = int(branch_map.cases[j].attrs["branch"])
        out["stable"][t] = bool(branch_map.cases[j].attrs["stable"])
        out["mismatch"][t] = int(miss[best])
        out["CL"][t] = float(branch_map.cases[j].coefficients["CL"][-1])
        out["Cl"][t] = float(branch_map.cases[j].coefficients["Cl"][-1])
    return out


def map_angles(run: RunRecord) -> np.ndarray:
    """The whole degrees spanning every step's angle of attack in ``run`` [deg]."""
    alpha = np.concatenate([np.asarray(c.state["alpha_deg"], dtype=float) for c in run.cases])
    return np.arange(math.floor(np.min(alpha)), math.ceil(np.max(alpha)) + 1.0, 1.0)


def record_nearest_branches(run: RunRecord, branch_map: RunRecord) -> RunRecord:
    """``run`` with every case's `nearest_branches` and the map's branches (one row each:
    alpha_deg, branch, CL, Cl, stable, stalled_panels) as ``run.branch_map``."""
    for case in run.cases:
        case.branch = nearest_branches(branch_map, case)
    red = branch_map.reduction
    run.branch_map = {
        name: np.asarray(red[name]) for name in ("alpha_deg", "branch", "CL", "Cl", "stable", "stalled_panels")
    }
    return run
