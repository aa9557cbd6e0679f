"""Time stepping: the wake fixed in the air, one solver step for every rig.

The wake is a set of quadrilateral vortex rings ("parallelogram elements"),
one per panel per time step, fixed in inertial space once shed.  At step n
with shedding-line positions S(n) (see below):

- the *bound rings* of panel j, circulation Gamma_j(n) (unknown): the chord
  ring, bound vortex a -> b on the quarter-chord line with trailing legs along
  the chord to the trailing edge, in the panel's plane; and the near-wake ring
  from the trailing edge to the shedding line, whose rear edge is the newest
  shed segment along S(n) (the legs turn at the trailing edge: docs/theory.md);
- wake ring k = 0, 1, ...: front edge S(n) (k = 0) or the k-th stored row,
  rear edge the (k+1)-th stored row, circulation Gamma_j(n-1-k) (known);
- far-wake closure (default): the last retained ring continued to infinity
  along the flight path (a ring whose far edge lies 1000 spans away), which
  stands for the trailing vortices of the dropped part of the wake.

Net vorticity: the trailing legs carry differences between neighbouring
panels and the spanwise segments differences in time (Kelvin).

Shedding line: the trailing-edge points moved back by half a step of their
own motion through the air, S = TE - (dt/2) v_TE.  The vorticity shed during
a step then sits at the mid-point of the path the trailing edge covered in
that step, which makes the shed-wake convection second-order in dt; as
dt -> 0 the wake starts at the trailing edge (docs/theory.md).

Everything is batched over a leading case axis; the cases of a rig (mean
angles, branches, frequencies) advance in lockstep.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from tunnel import kernels, lifting_line
from tunnel.geometry import Lattice, _cross
from tunnel.induction import mirror_sum

#: The far edge of the closure ring, in reference spans behind its front edge.
CLOSURE_LENGTH_SPANS = 1000.0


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
    tolerance, max_newton, max_relaxation : solver controls.
    """

    wake_chords: float = 8.0
    far_wake: str = "closure"
    keep_whole_wake: bool = False
    core_radius: float | None = None
    tolerance: float = 1e-10
    max_newton: int = 30
    max_relaxation: int = 400

    def __post_init__(self):
        if self.far_wake not in ("closure", "truncate"):
            raise ValueError(f"far_wake: must be 'closure' or 'truncate' (got {self.far_wake!r})")
        if not self.wake_chords > 0:
            raise ValueError(f"wake_chords: must be > 0 (got {self.wake_chords})")
        if self.core_radius is not None and not (math.isfinite(self.core_radius) and self.core_radius >= 0):
            raise ValueError(f"core_radius: must be 'auto' or a finite number >= 0 (got {self.core_radius})")


def _merge_solution(base, other, rows, other_rows):
    """``base`` with cases ``rows`` replaced by cases ``other_rows`` of ``other``."""
    fields = {}
    for name in base.__dataclass_fields__:
        a = getattr(base, name).copy()
        b = getattr(other, name)
        if name == "iterations":
            a[rows] = a[rows] + b[other_rows]
        else:
            a[rows] = b[other_rows]
        fields[name] = a
    return lifting_line.LiftingLineSolution(**fields)


#: Largest core radius as a fraction of the panel width (`default_core_radius`).
CORE_WIDTH_FRACTION = 0.05


def default_core_radius(chord, width, velocity: float, kinematic_viscosity: float):
    """Vortex core radius of each panel's rings [length]: the trailing-edge
    boundary-layer thickness, capped at `CORE_WIDTH_FRACTION` of the panel width.

    The physical radius is delta = 0.37 Re_c^(-1/5) c (turbulent flat plate,
    Schlichting, *Boundary-Layer Theory*, eq. 21.11): the shed vorticity leaves
    the trailing edge as a shear layer of about that thickness.  At Re 2.6e6
    (AA-1, 103 ft/s, 4 ft chord) it is 0.019 c.

    The cap is the lattice's resolution.  A trailing leg stands for the
    vorticity shed across a whole panel strip, and the lifting line's
    quadrature of the trailing sheet is exact only with the singular kernel at
    the nearest control points, half a panel width away; a Scully core rc
    lowers that induction by the factor 1 / (1 + (2 rc / w)^2).  With rc <=
    0.05 w the error there is at most 1 %, so the core cannot set the answer:
    it follows the physics on a coarse lattice and goes to zero with the panel
    width as the lattice is refined (docs/theory.md section 3).
    """
    chord = np.asarray(chord, dtype=float)
    re = velocity * chord / kinematic_viscosity
    physical = 0.37 * re ** (-0.2) * chord
    return np.minimum(physical, CORE_WIDTH_FRACTION * np.asarray(width, dtype=float))


@dataclass(frozen=True)
class Pose:
    """Rigid-body state of every case at one instant.

    rotation : (C, 3, 3) body -> inertial direction cosines
    position : (C, 3) inertial position of the moment reference point [length]
    velocity : (C, 3) its velocity through the air, body axes [length/time]
    rates : (C, 3) body angular rates p, q, r [rad/time]
    """

    rotation: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    rates: np.ndarray


def rotate(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    """R v for R (C, 3, 3) and v (C, ..., 3), written out (no BLAS, mirror-exact)."""
    shape = (R.shape[0],) + (1,) * (v.ndim - 2)
    r = R.reshape(shape + (3, 3))
    parts = [r[..., i, 0] * v[..., 0] + r[..., i, 1] * v[..., 1] + r[..., i, 2] * v[..., 2] for i in range(3)]
    out = np.empty(parts[0].shape + (3,), dtype=np.result_type(*parts))   # np.stack's result, assembled directly
    for i in range(3):
        out[..., i] = parts[i]
    return out


def rotate_back(R: np.ndarray, v: np.ndarray) -> np.ndarray:
    """R^T v, as `rotate`."""
    return rotate(np.swapaxes(R, -1, -2), v)


@dataclass(frozen=True)
class WakeState:
    """The shed wake of every case, inertial axes.

    nodes : (C, R, n, 2, 3)   stored shedding-line rows, newest first
                              ([..., 0, :] behind head a, [..., 1, :] behind tail b)
    strength : (C, R, n)      circulation of the ring whose rear edge is that row
    closed : bool             the wake stands for an infinite one (closure applies)
    """

    nodes: np.ndarray
    strength: np.ndarray
    closed: bool


@dataclass(frozen=True)
class StepResult:
    """What one step produced (per case)."""

    solution: lifting_line.LiftingLineSolution
    force: np.ndarray          # (C, 3) body axes [force]
    moment: np.ndarray         # (C, 3) body axes, about the moment reference point
    coefficients: dict         # CL, CD, CY, Cl, Cm, Cn: (C,)
    stalled: np.ndarray        # (C, n) bool
    shedding: np.ndarray       # (C, n, 2, 3) shedding line S(n), inertial


@dataclass
class Aerodynamics:
    """Everything about a specimen that does not change during a run."""

    lattice: Lattice
    sections: object
    system: lifting_line.PanelSystem
    reference_area: float
    reference_span: float
    reference_chord: float
    moment_center: np.ndarray
    core: np.ndarray                      # (n,) core radius per panel's rings
    options: SolverOptions
    section_moment: bool = True           # include the sections' cm in the loads
    stall_pos: np.ndarray = field(init=False)
    stall_neg: np.ndarray = field(init=False)
    deep_pos: np.ndarray = field(init=False)
    deep_neg: np.ndarray = field(init=False)

    def __post_init__(self):
        secs = [self.sections.sections[i] for i in self.lattice.section]
        self.stall_pos = np.array([s.alpha_stall_pos for s in secs])
        self.stall_neg = np.array([s.alpha_stall_neg for s in secs])
        self.deep_pos = np.array([s.alpha_deep_pos for s in secs])
        self.deep_neg = np.array([s.alpha_deep_neg for s in secs])
        # the fused step's constant arguments, in the types its compiled code takes
        from tunnel.sections import _H, _N_HALF

        self._core = np.ascontiguousarray(self.core, dtype=float)
        self._pairs = np.ascontiguousarray(np.asarray(self.lattice.pairs).reshape(-1, 2), dtype=np.int64)
        self._singles = np.ascontiguousarray(self.system.singles, dtype=np.int64)
        self._section = np.ascontiguousarray(self.lattice.section, dtype=np.int64)
        self._chord = np.ascontiguousarray(self.lattice.chord, dtype=float)
        self._cdir = np.ascontiguousarray(self.system.chord_dir, dtype=float)
        self._normal = np.ascontiguousarray(self.system.normal, dtype=float)
        self._n_half, self._h = int(_N_HALF), float(_H)
        # body-axis points relative to the moment reference point
        mc = self.moment_center
        lat = self.lattice
        self._points = np.concatenate([lat.control, lat.midpoint]) - mc
        self._te = np.stack([lat.trailing_a, lat.trailing_b], axis=1) - mc
        self._a = lat.a - mc
        self._b = lat.b - mc
        # mirror groups of panels (a pair, or a panel alone) in panel order, for `_nearest_branch`
        groups = [np.sort(p) for p in lat.pairs] + [np.array([i]) for i in (*lat.in_plane, *lat.lone)]
        self._flip_groups = sorted(groups, key=lambda g: int(g[0]))

    @classmethod
    def build(cls, specimen, options: SolverOptions, velocity: float, density: float,
              lattice: Lattice | None = None) -> "Aerodynamics":
        from tunnel.conventions import DYNAMIC_VISCOSITY_SEA_LEVEL
        from tunnel.geometry import discretize
        from tunnel.sections import SectionSet

        lattice = lattice or discretize(specimen)
        sections = SectionSet([specimen.sections[name] for name in lattice.section_names])
        system = lifting_line.PanelSystem.build(lattice, sections)
        if options.core_radius is None:
            nu = DYNAMIC_VISCOSITY_SEA_LEVEL[specimen.units] / density
            core = default_core_radius(lattice.chord, lattice.width, velocity, nu)
        else:
            core = np.full(lattice.n_panels, float(options.core_radius) * specimen.reference_chord)
        return cls(lattice, sections, system, specimen.reference_area, specimen.reference_span,
                   specimen.reference_chord, np.asarray(specimen.moment_center, float), core, options,
                   specimen.section_moment)

    # ------------------------------------------------------------------ geometry
    def wake_rows(self, speed: float, dt: float) -> int:
        """Number of stored wake rows for the retained length at this speed and step."""
        if self.options.keep_whole_wake:
            return 10**9
        return max(1, math.ceil(self.options.wake_chords * self.reference_chord / (speed * dt) - 1e-9))

    def _inertial(self, pose: Pose, p_body: np.ndarray) -> np.ndarray:
        n_cases = pose.rotation.shape[0]
        pts = np.broadcast_to(p_body, (n_cases,) + p_body.shape)
        extra = (1,) * (p_body.ndim - 1)
        return pose.position.reshape((n_cases,) + extra + (3,)) + rotate(pose.rotation, pts)

    def _point_velocity(self, pose: Pose, p_body: np.ndarray) -> np.ndarray:
        """Velocity of body points through the air, body axes."""
        n_cases = pose.rotation.shape[0]
        extra = (1,) * (p_body.ndim - 1)
        w = pose.rates.reshape((n_cases,) + extra + (3,))
        v = pose.velocity.reshape((n_cases,) + extra + (3,))
        return v + _cross(np.broadcast_to(w, (n_cases,) + p_body.shape), np.broadcast_to(p_body, (n_cases,) + p_body.shape))

    def shedding_line(self, pose: Pose, dt: float) -> np.ndarray:
        """S(n) = TE - (dt/2) v_TE, inertial, shape (C, n, 2, 3)."""
        te_in = self._inertial(pose, self._te)
        v_te = rotate(pose.rotation, self._point_velocity(pose, self._te))
        return te_in - 0.5 * dt * v_te

    def bound_rings(self, pose: Pose, shed: np.ndarray) -> np.ndarray:
        """The two rings of each panel's unknown circulation, inertial, (C, 2, n, 4, 3): the
        chord ring a -> b -> TE_b -> TE_a over the panel, in its plane, and the near-wake
        ring TE_a -> TE_b -> S_b -> S_a from the trailing edge to the shedding line (their
        trailing-edge segments cancel: the trailing legs turn at the trailing edge)."""
        a = self._inertial(pose, self._a)
        b = self._inertial(pose, self._b)
        te = self._inertial(pose, self._te)
        chord = np.stack([a, b, te[:, :, 1], te[:, :, 0]], axis=2)
        near = np.stack([te[:, :, 0], te[:, :, 1], shed[:, :, 1], shed[:, :, 0]], axis=2)
        return np.stack([chord, near], axis=1)

    def bound_field(self, points, bound, field=None) -> np.ndarray:
        """Unit-strength velocity (C, P, n, 3) of each panel's bound rings at points (C, P, 3):
        the chord ring's plus the near-wake ring's (``field``: a ring-field function of
        (points, corners (C, R, 4, 3), core (R,)), default `kernels.ring_field`)."""
        v = self._ring_field(points, bound, field)
        return v[:, :, 0] + v[:, :, 1]

    def wake_rings(self, wake: WakeState, shed: np.ndarray, flight_dir: np.ndarray):
        """Corners (C, R(+1), n, 4, 3) and strengths of the shed rings (and the closure)."""
        nodes = wake.nodes
        n_rows = nodes.shape[1]
        corners, strength = [], []
        if n_rows:
            front = np.concatenate([shed[:, None], nodes[:, :-1]], axis=1)
            corners.append(np.stack([front[..., 0, :], front[..., 1, :], nodes[..., 1, :], nodes[..., 0, :]], axis=3))
            strength.append(wake.strength)
        if wake.closed and self.options.far_wake == "closure":
            last = nodes[:, -1] if n_rows else shed
            far = CLOSURE_LENGTH_SPANS * self.reference_span * flight_dir[:, None, None, :]
            corners.append(np.stack([last[..., 0, :], last[..., 1, :], last[..., 1, :] + far[:, :, 0],
                                     last[..., 0, :] + far[:, :, 0]], axis=2)[:, None])
            strength.append((wake.strength[:, -1] if n_rows else np.zeros(shed.shape[:2]))[:, None])
        if not corners:
            n_cases, n = shed.shape[:2]
            return np.zeros((n_cases, 0, n, 4, 3)), np.zeros((n_cases, 0, n))
        return np.concatenate(corners, axis=1), np.concatenate(strength, axis=1)

    # ------------------------------------------------------------------ induction
    def _ring_field(self, points, corners, field=None):
        """Unit-strength velocities (C, P, R, n, 3) of rings (C, R, n, 4, 3) at points (C, P, 3)."""
        C, R, n = corners.shape[:3]
        flat = np.ascontiguousarray(corners.reshape(C, R * n, 4, 3))
        core = np.ascontiguousarray(np.broadcast_to(self.core, (R, n)).reshape(R * n))
        v = (field or kernels.ring_field)(points, flat, core)
        return v.reshape(C, points.shape[1], R, n, 3)

    def wake_velocity(self, points, corners, strength):
        """Velocity induced at points (C, P, 3) by rings with known strengths, inertial axes.

        Mirror pairs summed first, then rows in order (`tunnel.kernels.wake_velocity_sum`,
        compiled or numpy)."""
        return kernels.wake_velocity_sum(points, corners, strength, self.core, self.lattice.pairs,
                                         self.system.singles)

    # ------------------------------------------------------------------ the step
    def step(self, pose: Pose, wake: WakeState, dt: float, alpha_guess, gamma_guess, *,
             steady: bool = False, density: float = 1.0) -> StepResult:
        """One solver step: induce -> solve the lifting line -> loads.

        ``steady``: every ring of the wake carries the current circulation (the
        flat-wake steady solution, used for static rigs and initial conditions).
        """
        n = self.lattice.n_panels
        speed = np.sqrt(np.sum(pose.velocity**2, axis=1))
        compiled = kernels.compiled()
        fused = None
        if compiled is not None:
            try:
                fused = self._fused_step(compiled, pose, wake, dt, alpha_guess, gamma_guess, speed, steady)
            except np.linalg.LinAlgError:
                fused = None     # a singular Jacobian: the step again call by call, which handles it
        if fused is not None:
            kin, shed, A_body, v_fixed, first = fused
        else:
            kin, shed, A_body, v_fixed = self._induce(compiled, pose, wake, dt, speed, steady)
            first = None
        sol = self._solve(v_fixed[:, :n], A_body[:, :n], speed, alpha_guess, gamma_guess,
                          lambda: self._flow_angle(kin[:, :n]), first)
        force, moment, coeffs = self.loads(pose, sol, v_fixed[:, n:], A_body[:, n:], density, speed)
        stalled = (sol.alpha_eff > self.stall_pos) | (sol.alpha_eff < self.stall_neg)
        return StepResult(sol, force, moment, coeffs, stalled, shed)

    def _induce(self, compiled, pose, wake, dt, speed, steady):
        """The step's geometry and induction call by call (compiled kernels or numpy):
        kin, shed, A_body, v_fixed as `_fused_step` returns them."""
        C = pose.rotation.shape[0]
        n = self.lattice.n_panels
        flight_dir = -rotate(pose.rotation, pose.velocity[:, None, :])[:, 0] / speed[:, None]
        if compiled is not None:       # the same operations as below, in one compiled call
            points_in, kin, shed, bound = compiled.step_geometry(
                pose.rotation, pose.position, pose.velocity, pose.rates, self._points, self._te, self._a,
                self._b, float(dt))
        else:
            shed = self.shedding_line(pose, dt)
            points_in = self._inertial(pose, self._points)             # (C, 2n, 3)
            bound = self.bound_rings(pose, shed)
            kin = -self._point_velocity(pose, self._points)
        corners, strength = self.wake_rings(wake, shed, flight_dir)
        A = self.bound_field(points_in, bound)                      # (C, 2n, n, 3)
        if steady:
            if corners.shape[1]:
                unit = self._ring_field(points_in, corners)         # (C, 2n, R, n, 3)
                acc = A
                for r in range(unit.shape[2]):
                    acc = acc + unit[:, :, r]
                A = acc
            w_known = np.zeros((C, 2 * n, 3))
        else:
            w_known = self.wake_velocity(points_in, corners, strength)
        back = compiled.rotate_back if compiled is not None else rotate_back
        A_body = back(pose.rotation, np.ascontiguousarray(A.reshape(C, 2 * n * n, 3))).reshape(C, 2 * n, n, 3)
        w_body = back(pose.rotation, np.ascontiguousarray(w_known))
        return kin, shed, A_body, kin + w_body

    def _fused_step(self, compiled, pose, wake, dt, alpha_guess, gamma_guess, speed, steady):
        """Geometry, induction and the first Newton pass of every case in one compiled
        call (`tunnel._compiled.fused_step_serial`): the values of the call-by-call
        path below.  Returns kin, shed, A_body, v_fixed (all points, body axes) and the
        Newton state for `lifting_line.resume`."""
        lat = self.lattice
        system = self.system
        C, n = alpha_guess.shape
        P = 2 * n
        nodes = wake.nodes
        closure = bool(wake.closed and self.options.far_wake == "closure")
        ring_rows = 2 + nodes.shape[1] + closure       # chord and near-wake rings, rows, closure
        parallel = kernels.parallel_worth(C * P * ring_rows * n, kernels.STEP_PARALLEL_WORK
                                          if C >= kernels.STEP_PARALLEL_CASES else kernels.STEP_PARALLEL_WORK_FEW)
        fn = compiled.fused_step_parallel if parallel else compiled.fused_step_serial
        f64 = np.ascontiguousarray
        o = self.options
        out = fn(f64(pose.rotation, dtype=float), f64(pose.position, dtype=float), f64(pose.velocity, dtype=float),
                 f64(pose.rates, dtype=float), speed, self._points, self._te, self._a, self._b, float(dt),
                 f64(nodes, dtype=float), f64(wake.strength, dtype=float), closure,
                 CLOSURE_LENGTH_SPANS * self.reference_span, self._core, self._pairs, self._singles, bool(steady),
                 f64(alpha_guess, dtype=float), f64(gamma_guess, dtype=float), self._chord, self._cdir,
                 self._normal, self._section, self.sections._rows, self._n_half, self._h, system.basis,
                 system.basis_inv, float(o.tolerance), int(o.max_newton))
        kin, shed, A_body, v_fixed, g, alpha, V, cl, dcl, gamma, _scale, res, its, _stuck = out
        return kin, shed, A_body, v_fixed, (g, alpha, V, cl, dcl, gamma, res, its)

    def _solve(self, v_fixed, A, speed, alpha_guess, gamma_guess, alpha_kin, first=None):
        """Solve, and re-solve unconverged cases from other starting guesses.

        When the branch being continued has ended (a fold: Newton stalls on a
        non-zero minimum of the residual), the cases that failed are solved
        again, first with every panel within 2 deg of its stall angle guessed
        past the stall (the paper's rule for stalled panels, extended to
        panels at the stall), then from the kinematic angles.  The retry
        guesses are functions of the current state only, so symmetric states
        keep symmetric guesses.  ``alpha_kin`` is a callable giving the
        kinematic angles (C, n), evaluated only for that last retry.  ``first``: the
        state the fused step's first Newton pass left (then the solve resumes from it).
        """
        o = self.options
        kw = dict(tolerance=o.tolerance, max_newton=o.max_newton, max_relaxation=o.max_relaxation)
        if first is None:
            sol = lifting_line.solve(self.system, v_fixed, A, speed, alpha_guess, gamma_guess, **kw)
        else:
            sol = lifting_line.resume(self.system, v_fixed, A, speed, *first, **kw)
        margin = math.radians(2.0)
        for attempt in range(2):
            bad = np.nonzero(~sol.converged)[0]
            if bad.size == 0:
                break
            a0 = alpha_guess[bad]
            if attempt == 0:
                a_new = np.where(a0 > self.stall_pos - margin, self.deep_pos, a0)
                a_new = np.where(a0 < self.stall_neg + margin, self.deep_neg, a_new)
            else:
                a_new = alpha_kin()[bad]
            g_new = self.circulation_for(a_new, np.sqrt(np.sum(sol.velocity[bad] ** 2, axis=-1)))
            retry = lifting_line.solve(self.system, v_fixed[bad], A[bad], speed[bad], a_new, g_new, **kw)
            better = retry.converged | (retry.residual < sol.residual[bad])
            if np.any(better):
                sol = _merge_solution(sol, retry, bad[better], np.nonzero(better)[0])
        bad = np.nonzero(~sol.converged)[0]
        if bad.size:
            sol = self._nearest_branch(sol, bad, v_fixed, A, speed, alpha_guess, gamma_guess, kw)
        return sol

    def _nearest_branch(self, sol, bad, v_fixed, A, speed, alpha_guess, gamma_guess, kw):
        """Last resort when the continued branch has ended: jump to the nearest solution.

        For each mirror group of panels (a panel and its mirror image, or a
        panel alone), the stall state of the guess is flipped: a panel at or
        past the stall (within 2 deg of it) is guessed attached, 3 deg inside
        its stall angle, and any other panel past the stall.  All groups of
        all failed cases are solved as one batch; of the converged solutions
        the one whose circulation is nearest the step's guess (RMS over the
        panels) is taken: the smallest change of stall pattern that the
        equations allow, as a flow jumps when a branch ends.  Flipping whole
        mirror groups keeps a symmetric state's guesses symmetric.
        """
        groups = self._flip_groups
        G, nb = len(groups), bad.size
        a0 = alpha_guess[bad]
        at_stall = (a0 > self.stall_pos - math.radians(2.0)) | (a0 < self.stall_neg + math.radians(2.0))
        attached = np.where(a0 >= 0.0, self.stall_pos - math.radians(3.0), self.stall_neg + math.radians(3.0))
        deep = np.where(a0 >= 0.0, self.deep_pos, self.deep_neg)
        flipped = np.where(at_stall, attached, deep)                       # (nb, n)
        a_new = np.repeat(a0[:, None, :], G, axis=1)                         # (nb, G, n)
        for k, grp in enumerate(groups):
            a_new[:, k, grp] = flipped[:, grp]
        a_new = a_new.reshape(nb * G, -1)
        rows = np.repeat(bad, G)
        g_new = self.circulation_for(a_new, np.sqrt(np.sum(sol.velocity[rows] ** 2, axis=-1)))
        cand = lifting_line.solve(self.system, v_fixed[rows], A[rows], speed[rows], a_new, g_new, **kw)
        dist = np.sqrt(np.mean((cand.circulation - gamma_guess[rows]) ** 2, axis=-1)).reshape(nb, G)
        dist = np.where(cand.converged.reshape(nb, G), dist, np.inf)
        pick = np.argmin(dist, axis=1)
        ok = np.isfinite(dist[np.arange(nb), pick])
        if np.any(ok):
            sol = _merge_solution(sol, cand, bad[ok], (np.arange(nb) * G + pick)[ok])
        return sol

    def loads(self, pose, sol, v_fixed_mid, A_mid, density, speed):
        """Vector Kutta-Joukowski at the bound-vortex midpoints plus section drag and moment."""
        lat = self.lattice
        n = lat.n_panels
        gamma = sol.circulation
        singles = self.system.singles
        # velocity at the midpoints; a segment induces nothing on its own line
        V = v_fixed_mid + mirror_sum(A_mid * gamma[:, None, :, None], 2, lat.pairs, singles)
        seg = self._b - self._a                                     # (n, 3)
        f_kj = density * gamma[..., None] * _cross(V, np.broadcast_to(seg, V.shape))
        Vc = sol.velocity
        uc = -(Vc[..., 0] * lat.chord_dir[:, 0] + Vc[..., 1] * lat.chord_dir[:, 1] + Vc[..., 2] * lat.chord_dir[:, 2])
        un = Vc[..., 0] * lat.normal[:, 0] + Vc[..., 1] * lat.normal[:, 1] + Vc[..., 2] * lat.normal[:, 2]
        vn2 = uc * uc + un * un
        _, _, cd, cm = kernels.section_evaluate(self.sections, lat.section, sol.alpha_eff)
        qa = 0.5 * density * vn2 * lat.chord * lat.width
        vn = np.sqrt(vn2)[..., None]
        drag_dir = (-uc[..., None] * lat.chord_dir + un[..., None] * lat.normal) / vn   # along the local flow
        f_drag = (qa * cd)[..., None] * drag_dir
        f = f_kj + f_drag
        r = np.broadcast_to(lat.midpoint - self.moment_center, f.shape)
        m = _cross(r, f)
        if self.section_moment:
            pitch_axis = _cross(lat.chord_dir, lat.normal)
            m = m + (qa * lat.chord * cm)[..., None] * pitch_axis
        force = mirror_sum(f, 1, lat.pairs, singles)
        moment = mirror_sum(m, 1, lat.pairs, singles)
        v = pose.velocity
        alpha = np.arctan2(v[:, 2], v[:, 0])
        qs = 0.5 * density * speed**2 * self.reference_area
        vhat = v / speed[:, None]
        coeffs = {
            "CL": (force[:, 0] * np.sin(alpha) - force[:, 2] * np.cos(alpha)) / qs,
            "CD": -(force[:, 0] * vhat[:, 0] + force[:, 1] * vhat[:, 1] + force[:, 2] * vhat[:, 2]) / qs,
            "CY": force[:, 1] / qs,
            "Cl": moment[:, 0] / (qs * self.reference_span),
            "Cm": moment[:, 1] / (qs * self.reference_chord),
            "Cn": moment[:, 2] / (qs * self.reference_span),
        }
        return force, moment, coeffs

    # ------------------------------------------------------------------ wake bookkeeping
    def initial_wake(self, pose: Pose, dt: float, steady: bool) -> WakeState:
        """Flat wake along the flight path behind every panel (steady), or none (impulsive)."""
        C = pose.rotation.shape[0]
        n = self.lattice.n_panels
        if not steady:
            return WakeState(np.zeros((C, 0, n, 2, 3)), np.zeros((C, 0, n)), False)
        speed = np.sqrt(np.sum(pose.velocity**2, axis=1))
        n_rows = self.wake_rows(float(np.max(speed)), dt)
        if self.options.keep_whole_wake:
            n_rows = max(1, math.ceil(self.options.wake_chords * self.reference_chord / (float(np.max(speed)) * dt)))
        shed = self.shedding_line(pose, dt)
        flight_dir = -rotate(pose.rotation, pose.velocity[:, None, :])[:, 0] / speed[:, None]
        k = np.arange(1, n_rows + 1, dtype=float)
        offs = (k[None, :] * (speed * dt)[:, None])[:, :, None, None, None] * flight_dir[:, None, None, None, :]
        nodes = shed[:, None] + offs
        return WakeState(nodes, np.zeros((C, n_rows, n)), True)

    def steady_wake(self, pose: Pose, dt: float) -> WakeState:
        """The flat wake of a steady solve (static rigs, trim, derivatives).

        With the far-wake closure one row stands for all of them (in a steady
        wake every ring has the same circulation, so their shared edges cancel);
        truncated, the wake spans the retained length.
        """
        wake = self.initial_wake(pose, dt, True)
        if self.options.far_wake == "closure":
            wake = WakeState(wake.nodes[:, :1], wake.strength[:, :1], True)
        return wake

    def shed(self, wake: WakeState, result: StepResult, max_rows: int, steady: bool) -> WakeState:
        """Add the newest row and drop the oldest beyond the retained length."""
        gamma = result.solution.circulation
        if steady:
            strength = np.broadcast_to(gamma[:, None], wake.strength.shape).copy()
            wake = replace(wake, strength=strength)
        nodes = np.concatenate([result.shedding[:, None], wake.nodes], axis=1)
        strength = np.concatenate([gamma[:, None], wake.strength], axis=1)
        closed = wake.closed
        if nodes.shape[1] > max_rows:
            nodes, strength, closed = nodes[:, :max_rows], strength[:, :max_rows], True
        return WakeState(nodes, strength, closed)

    # ------------------------------------------------------------------ guesses
    def guess(self, previous: StepResult | None, alpha_kin, speed: np.ndarray, asymmetric: bool = False):
        """Starting guess: the paper's default (previous solution for unstalled
        panels, an angle well past stall for stalled ones), optionally with the
        asymmetric seed (right half of every mirrored surface guessed stalled).

        ``alpha_kin``: the kinematic angles (C, n) [rad], or the Pose to take
        them from, needed only when there is no previous solution.
        """
        if previous is None:
            if isinstance(alpha_kin, Pose):
                alpha_kin = self.kinematic_alpha(alpha_kin)
            alpha = self.first_guess(alpha_kin)
            vn = np.broadcast_to(speed[:, None], alpha.shape)
        else:
            sol = previous.solution
            alpha = sol.alpha_eff.copy()
            alpha = np.where(previous.stalled & (sol.alpha_eff > 0), self.deep_pos, alpha)
            alpha = np.where(previous.stalled & (sol.alpha_eff < 0), self.deep_neg, alpha)
            V = sol.velocity
            vn = np.sqrt(np.sum(V**2, axis=-1))
        if asymmetric:
            alpha = self.seeded(alpha)
        return alpha, self.circulation_for(alpha, vn)

    def seeded(self, alpha: np.ndarray) -> np.ndarray:
        """The asymmetric seed: panels of the right half of every mirrored surface
        guessed at least at their section's deep-stall angle."""
        return np.where(self.seed_panels(), np.maximum(alpha, self.deep_pos), alpha)

    def circulation_for(self, alpha: np.ndarray, normal_speed) -> np.ndarray:
        """Gamma = 1/2 c V_N cl(alpha) (eq. 4): the circulation that goes with guessed angles."""
        cl, _, _, _ = kernels.section_evaluate(self.sections, self.lattice.section, alpha)
        return 0.5 * self.lattice.chord * normal_speed * cl

    def first_guess(self, alpha_kin: np.ndarray) -> np.ndarray:
        """Effective angles with no previous solution: Prandtl's uniform downwash.

        alpha = alpha_kin - cl(alpha) / (pi AR), AR = b^2 / S, by five
        fixed-point sweeps (a contraction for attached flow, since
        dcl/dalpha / (pi AR) < 1).  Starting Newton from the kinematic angles
        instead ignores the induced angle, which at high lift puts the guess
        past the stall and lets Newton wander between post-stall branches.
        """
        k = 1.0 / (np.pi * self.reference_span**2 / self.reference_area)
        alpha = np.array(alpha_kin, dtype=float)
        for _ in range(5):
            cl, _, _, _ = kernels.section_evaluate(self.sections, self.lattice.section, alpha)
            alpha = alpha_kin - k * cl
        return alpha

    def seed_panels(self) -> np.ndarray:
        lat = self.lattice
        kinds = np.array([lat.surface_kinds[s] for s in lat.surface])
        return (kinds == "mirrored") & (lat.midpoint[:, 1] > 0)

    def kinematic_alpha(self, pose: Pose) -> np.ndarray:
        """Geometric angle of attack at each control point from the motion alone."""
        n = self.lattice.n_panels
        return self._flow_angle(-self._point_velocity(pose, self._points[:n]))

    def _flow_angle(self, velocity: np.ndarray) -> np.ndarray:
        """atan2(V.n, -V.c) of air velocities (C, n, 3) at the control points, body axes."""
        uc = -np.sum(velocity * self.lattice.chord_dir, axis=-1)
        un = np.sum(velocity * self.lattice.normal, axis=-1)
        return np.arctan2(un, uc)
