"""The nonlinear lifting-line system of one time step, and its solver.

Unknowns per panel i (theory.md section 2): the circulation Gamma_i and the
effective angle of attack alpha_i.  With V_i the relative air velocity at the
control point (75 % chord), which is the kinematic part plus the velocity
induced by the whole vortex system *including the bound vortices*
(Piszkin & Levinsky 1976),

    F1_i = Gamma_i - 1/2 c_i |V_N,i| cl_i(alpha_i)                    (eq. 4)
    F2_i = alpha_i - cl_i(alpha_i) / (2 pi) - atan2(V_i.n_i, -V_i.c_i)

where the second term of F2 adds back the panel's own two-dimensional
self-induced angle Gamma/(pi c V_N) = cl/(2 pi), so that the section curve
(which already contains it) is not counted twice.  The velocity is linear in
the current circulations, V_i = V_fixed,i + sum_j A_ij Gamma_j, with A_ij
the influence of panel j's bound ring (bound vortex, trailing legs to the
shedding line and the newest shed segment) at control point i.

With the regularised stall model (`PanelSystem.build(..., stall_model=
"regularised")`, docs/theory.md section 2) F1 carries a spanwise smoothing
term that acts only past the stall,

    F1_i -= mu_i (D Gamma)_i / (1/2 c_i v_ref),

its coefficient mu and the second difference D defined in `tunnel.aero.stall_model`; F2's
own induced angle then carries the term too, mu_i (D Gamma)_i / (pi c_i |V_N,i|)
(`Evaluator._smoothed`), so that it stays Gamma_i / (pi c_i |V_N,i|).

With separation memory (``memory``: a `tunnel.aero.dynamic_stall.StepMemory`) the
section lift cl_i and its slope are those of the separation point advanced with
the step (`tunnel.aero.dynamic_stall.SeparationLag.section_lift`: the new cl and its
total derivative d cl / d alpha_i), in F1, F2, the Jacobian and the relaxation
alike; the smoothing coefficient keeps the table's slope and is a state of the
step, relaxed with the separation lag from the angles before it
(`tunnel.aero.stall_model.memory_coefficient`, `Evaluator.step_coefficient`).  Under the spread
stall model the lag's input is the shared separation point, so the lagged lift too depends on
every panel's angle (the Jacobian takes d cl_i / d alpha_j).  The compiled Newton carries
every stall model and the lag (`lift_arguments`, `tunnel.aero.kernels._compiled_lift`); this
module's numpy code is the reference it is tested against.

Newton's method with the analytic Jacobian and a backtracking line search
solves the 2N equations; a case that does not converge falls back to an
under-relaxed fixed-point iteration (the classical lifting-line iteration)
and is then polished by Newton again.  Every case returns whether it
converged, its residual (max-norm over F1 / (c V_ref / 2) in lift-coefficient
units and F2 in radians) and the iterations used.

The linear solve is done in a mirror-adapted basis (sums and differences of
mirror-image panels), in which a mirror-symmetric state has an exactly
block-diagonal Jacobian and an exactly zero antisymmetric residual; the
Newton step then keeps the symmetry bit for bit.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np

from tunnel.aero import libm
from tunnel.aero.blas import one_blas_thread
from tunnel.aero.induction import mirror_sum
from tunnel.aero.kernels import (
    NEWTON_PARALLEL_WORK,
    await_compiled,
    compiled,
    in_threads,
    parallel_worth,
    section_evaluate,
    shares,
    threads,
    transient_kernels,
)
from tunnel.aero.kernels import ready as kernels_ready
from tunnel.aero.stall_model import (
    SMOOTHING_K,
    STALL_MODELS,
    SeparationSpread,
    clear_of_stall,
    past_stall,
    smoothing_arguments,
    smoothing_coefficient,
    spanwise_neighbours,
    spread_lift,
    stall_points,
)

if TYPE_CHECKING:  # pragma: no cover
    from tunnel.aero.dynamic_stall import StepMemory
    from tunnel.aero.geometry import Lattice
    from tunnel.sections.tables import SectionSet

TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class LiftingLineSolution:
    """Solution of one step for every case.

    circulation : (n_cases, n) [length^2/time]
    alpha_eff : (n_cases, n) [rad]
    lift_coefficient, lift_slope : (n_cases, n) section cl and dcl/dalpha [1/rad]
    velocity : (n_cases, n, 3) relative air velocity at the control points, body axes
    converged : (n_cases,) bool
    residual : (n_cases,) max-norm of the scaled residual
    iterations : (n_cases,) int, Newton plus relaxation iterations
    """

    circulation: np.ndarray
    alpha_eff: np.ndarray
    lift_coefficient: np.ndarray
    lift_slope: np.ndarray
    velocity: np.ndarray
    converged: np.ndarray
    residual: np.ndarray
    iterations: np.ndarray


@dataclass(frozen=True)
class PanelSystem:
    """The per-geometry constants of the lifting-line system (body axes).

    chord_dir, normal : (n, 3); chord : (n,); section : (n,) int
    sections : a `tunnel.sections.tables.SectionSet`
    pairs, singles : mirror pairs (n_pairs, 2) and the other panels
    basis, basis_inv : (2n, 2n) mirror-adapted basis of the unknowns
    smoothing : k of the regularised stall model (0.0: the paper's model)
    chord2 : (n,) chord squared
    neighbour : (n, 2) int, the panel's spanwise neighbours on its surface (-1: none)
    neighbour_coef : (n, 2) 1 / (d w_i), d the distance between the panels' mid-spans
        (the mean of their widths), w_i the panel's width (0 where there is no neighbour)
    stall : (n, 4) each panel's section stall points: alpha_stall_pos, cl there,
        alpha_stall_neg, cl there [rad, -] (the regularised model's secant slope)
    spread : the spread model's `tunnel.aero.stall_model.SeparationSpread`, or None
    """

    chord_dir: np.ndarray
    normal: np.ndarray
    chord: np.ndarray
    section: np.ndarray
    sections: SectionSet
    pairs: np.ndarray
    singles: np.ndarray
    basis: np.ndarray
    basis_inv: np.ndarray
    smoothing: float = 0.0
    chord2: np.ndarray | None = None
    neighbour: np.ndarray | None = None
    neighbour_coef: np.ndarray | None = None
    stall: np.ndarray | None = None
    spread: SeparationSpread | None = None

    @cached_property
    def basis_nonzeros(self) -> tuple:
        """The mirror-adapted basis for the compiled kernels' products ``B @ J @ Binv`` (the
        Newton's and the transient's, `tunnel.aero.kernels._compiled_linalg.in_basis`): whether
        it qualifies (one or two nonzeros in each row of ``basis`` and each column of
        ``basis_inv``, each +-1 or +-1/2, as `build` makes them), and their indices (-1: none)
        and values, rows of B then columns of Binv; computed once per system."""
        out: list = []
        ok = True
        for M in (self.basis, self.basis_inv.T):
            nonzero = M != 0.0
            counts = nonzero.sum(axis=1)
            ok &= bool(counts.min() >= 1 and counts.max() <= 2 and np.all(np.isin(np.abs(M[nonzero]), (0.5, 1.0))))
            first = np.argsort(~nonzero, axis=1, kind="stable")[:, :2]  # the nonzero columns first, in order
            idx = np.where(np.arange(2)[None, :] < counts[:, None], first, -1).astype(np.int64)
            out += [
                np.ascontiguousarray(idx),
                np.ascontiguousarray(np.where(idx >= 0, np.take_along_axis(M, first, 1), 0.0)),
            ]
        return (ok, *out)

    @classmethod
    def build(cls, lattice: Lattice, sections: SectionSet, stall_model: str = "paper") -> PanelSystem:
        if stall_model not in STALL_MODELS:
            raise ValueError(f"stall_model: must be one of {', '.join(STALL_MODELS)} (got {stall_model!r})")
        n = lattice.n_panels
        rows = []
        for left, right in lattice.pairs:
            s = np.zeros(n)
            s[left] = 1.0
            s[right] = 1.0
            d = np.zeros(n)
            d[left] = 1.0
            d[right] = -1.0
            rows += [s, d]
        for i in np.concatenate([lattice.in_plane, lattice.lone]).astype(int):
            e = np.zeros(n)
            e[i] = 1.0
            rows.append(e)
        t = np.array(rows)
        basis = np.zeros((2 * n, 2 * n))
        basis[:n, :n] = t
        basis[n:, n:] = t
        singles = np.concatenate([lattice.in_plane, lattice.lone]).astype(int)
        neighbour, coef = spanwise_neighbours(lattice)
        k = SMOOTHING_K if stall_model == "regularised" else 0.0
        stall = stall_points(sections, lattice.section)
        spread = SeparationSpread(lattice, sections, stall) if stall_model == "spread" else None
        return cls(
            lattice.chord_dir,
            lattice.normal,
            lattice.chord,
            lattice.section,
            sections,
            lattice.pairs,
            singles,
            basis,
            np.linalg.inv(basis),
            k,
            np.ascontiguousarray(lattice.chord * lattice.chord),
            neighbour,
            coef,
            stall,
            spread,
        )


def _dot3(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 0] + u[..., 1] * v[..., 1] + u[..., 2] * v[..., 2]


def _wrap(angle: np.ndarray) -> np.ndarray:
    """The angle residual into [-pi, pi], odd in floating point: a mirrored case's residual is
    exactly minus its twin's.  (|a| + pi) mod 2 pi - pi with the sign of a, which is the rounding
    of (a + pi) mod 2 pi - pi (bit for bit wherever |a| < 4 - pi), made odd for larger |a|."""
    r = (np.abs(angle) + np.pi) % TWO_PI - np.pi
    return np.where(angle < 0.0, -r, r)


class Evaluator:
    """Residual and Jacobian of the system for a batch of cases."""

    def __init__(
        self,
        system: PanelSystem,
        v_fixed: np.ndarray,
        influence: np.ndarray,
        v_ref: np.ndarray,
        memory: StepMemory | None = None,
        regime: np.ndarray | None = None,
        shift: np.ndarray | None = None,
    ) -> None:
        self.s = system
        self.v_fixed = v_fixed  # (C, n, 3)
        self.A = influence  # (C, n, n, 3)
        self.scale = 0.5 * system.chord[None, :] * v_ref[:, None]  # Gamma = scale * g
        self.v_ref = v_ref
        self.memory = memory  # tunnel.aero.dynamic_stall.StepMemory, or None: the table
        if regime is not None and (system.spread is None or memory is not None):
            raise ValueError("regime: only for the spread stall model without memory")
        self.regime = regime  # (C, n) the spread model's stall sides held fixed, or None
        self.shift = shift  # (C, n) the controls' angle offsets (tunnel.aero.controls), or None: none

    def lift(self, alpha: np.ndarray, sel: Any = slice(None)) -> tuple[np.ndarray, np.ndarray]:
        """The section cl (C, n) and d cl / d alpha of cases ``sel`` at angles ``alpha``: the
        table's, or with memory the lift of the separation point advanced with the step
        and its total derivative."""
        if self.memory is None:
            if self.s.spread is not None:
                return spread_lift(self.s, alpha, regime=self._held(sel))
            cl, dcl, _, _ = section_evaluate(self.s.sections, self.s.section, alpha)  # compiled: the same bits
            return cl, dcl
        cl, dcl, _ = self.memory.section_lift(alpha, sel)
        return cl, dcl

    def _held(self, sel):
        """The held stall sides of cases ``sel`` (`tunnel.aero.stall_model.regimes`), or None."""
        return None if self.regime is None else self.regime[sel]

    def velocity(self, gamma: np.ndarray, sel: Any = slice(None)) -> np.ndarray:
        A = self.A[sel]
        return self.v_fixed[sel] + mirror_sum(A * gamma[:, None, :, None], 2, self.s.pairs, self.s.singles)

    def residual(
        self, g: np.ndarray, alpha: np.ndarray, sel: Any = slice(None)
    ) -> tuple[np.ndarray, np.ndarray, tuple]:
        s = self.s
        gamma = g * self.scale[sel]
        V = self.velocity(gamma, sel)
        uc = -_dot3(V, s.chord_dir)
        un = _dot3(V, s.normal)
        vn = np.sqrt(uc * uc + un * un)
        cl, dcl = self.lift(alpha, sel)
        f1 = g - vn * cl / self.v_ref[sel, None]
        own = cl / TWO_PI
        if s.smoothing > 0.0:
            f1, own = self._smoothed(f1, own, alpha, cl, dcl, gamma, vn, sel)
        if self.shift is None:
            f2 = _wrap(alpha - own - libm.atan2(un, uc))
        else:  # the section angle is the flow's plus the flaps' equivalent angle
            f2 = _wrap(alpha - own - libm.atan2(un, uc) - self.shift[sel])
        return f1, f2, (V, uc, un, vn, cl, dcl, gamma)

    def second_difference(self, gamma: np.ndarray) -> np.ndarray:
        s = self.s
        nb, cf = s.neighbour, s.neighbour_coef
        assert nb is not None and cf is not None  # the regularised model's neighbours
        left = np.where(nb[:, 0] >= 0, gamma[:, np.maximum(nb[:, 0], 0)] - gamma, 0.0)
        right = np.where(nb[:, 1] >= 0, gamma[:, np.maximum(nb[:, 1], 0)] - gamma, 0.0)
        return cf[:, 0] * left + cf[:, 1] * right

    def smoothing_coefficient(
        self, alpha: np.ndarray, cl: np.ndarray, dcl: np.ndarray, derivative: bool = True
    ) -> tuple[np.ndarray, np.ndarray | None]:
        return smoothing_coefficient(self.s, alpha, cl, dcl, derivative)

    def step_coefficient(
        self, alpha: np.ndarray, cl: np.ndarray, dcl: np.ndarray, sel: Any, derivative: bool = True
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """The smoothing coefficient of the step and its derivative: `smoothing_coefficient`
        at the step's angles without memory; with memory the step's own, ``memory.mu``
        (`memory_coefficient`), a constant of the step like the separation state itself
        (derivative 0)."""
        if self.memory is None:
            return self.smoothing_coefficient(alpha, cl, dcl, derivative)
        assert self.memory.mu is not None  # the regularised model's step coefficient
        mu = self.memory.mu[sel]
        return mu, (np.zeros_like(mu) if derivative else None)

    def _smoothed(self, f1, own, alpha, cl, dcl, gamma, vn, sel):
        """F1 minus the regularised model's smoothing term t, and the panel's own induced
        angle in F2 with it, only past the stall (elsewhere both are returned bit for bit).

        F2 adds back the angle the panel's own bound vortex induces at its control point,
        Gamma / (pi c |V_N|).  Without the term F1 makes that cl / 2 pi; with it Gamma is
        1/2 c |V_N| cl + mu D Gamma, so the angle is cl / 2 pi + t v_ref / (2 pi |V_N|)
        (docs/theory.md section 2)."""
        mu, _ = self.step_coefficient(alpha, cl, dcl, sel, derivative=False)
        on = mu > 0.0
        if not on.any():
            return f1, own
        term = mu * self.second_difference(gamma) / self.scale[sel]
        return (np.where(on, f1 - term, f1), np.where(on, own + term * self.v_ref[sel, None] / (TWO_PI * vn), own))

    def jacobian(self, aux: tuple, sel: Any = slice(None), alpha: Any = None) -> np.ndarray:
        s = self.s
        V, uc, un, vn, cl, dcl, gamma = aux
        A = self.A[sel]
        ac = -_dot3(A, s.chord_dir[None, :, None, :])  # d uc_i / d Gamma_j
        an = _dot3(A, s.normal[None, :, None, :])  # d un_i / d Gamma_j
        sc = self.scale[sel][:, None, :]
        dvn = (uc[..., None] * ac + un[..., None] * an) / vn[..., None] * sc
        datan = (uc[..., None] * an - un[..., None] * ac) / (vn * vn)[..., None] * sc
        n = uc.shape[1]
        eye = np.eye(n)
        vref = self.v_ref[sel][:, None]
        J = np.empty((uc.shape[0], 2 * n, 2 * n))
        J[:, :n, :n] = eye - (cl / vref)[..., None] * dvn
        J[:, :n, n:] = eye * (-vn * dcl / vref)[..., None]
        J[:, n:, :n] = -datan
        J[:, n:, n:] = eye * (1.0 - dcl / TWO_PI)[..., None]
        if s.smoothing > 0.0:
            self._smoothing_jacobian(J, cl, dcl, gamma, vn, dvn, alpha, sel)
        if s.spread is not None:  # the section lift depends on every panel's angle
            D = (
                spread_lift(s, alpha, matrix=True, regime=self._held(sel))
                if self.memory is None
                else self.memory.section_lift(alpha, sel, matrix=True)
            )[1]
            J[:, :n, n:] = (-vn)[..., None] * D / vref[..., None]  # the paper's order on the diagonal
            J[:, n:, n:] = eye - D / TWO_PI
        return J

    def _direction(self, alpha: np.ndarray, cl: np.ndarray, sel: Any) -> np.ndarray:
        """theta = alpha - cl / (2 pi) - shift: the flow's direction at a solution of F2."""
        th = alpha - cl / TWO_PI
        return th if self.shift is None else th - self.shift[sel]

    def components(
        self, g: np.ndarray, alpha: np.ndarray, sel: Any = slice(None)
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, tuple]:
        """The velocity-component form of the residual at (g, alpha): with theta = alpha -
        cl / (2 pi) (less the controls' offset ``shift``), the direction the panel's flow
        takes at a solution (F2 = 0),

            F1c = g - (uc cos theta + un sin theta) cl / v_ref,   F2c = (uc sin theta - un cos theta) / v_ref

        (docs/theory.md section 2, "Narrow panels"): linear in the circulation.  Returns f1c,
        f2c and `residual`'s f1, f2, aux at the same point.  Without the regularised model's
        smoothing, which is zero in attached flow, where this form is solved (`_attached`)."""
        f1, f2, aux = self.residual(g, alpha, sel)
        V, uc, un, vn, cl, dcl, gamma = aux
        th = self._direction(alpha, cl, sel)
        cs, sn = np.cos(th), np.sin(th)
        vref = self.v_ref[sel, None]
        return g - (uc * cs + un * sn) * cl / vref, (uc * sn - un * cs) / vref, f1, f2, aux

    def component_jacobian(self, aux: tuple, alpha: np.ndarray, sel: Any = slice(None)) -> np.ndarray:
        """The Jacobian of `components` (C, 2n, 2n), columns as `jacobian`'s."""
        s = self.s
        V, uc, un, vn, cl, dcl, gamma = aux
        A = self.A[sel]
        sc = self.scale[sel][:, None, :]
        ac = -_dot3(A, s.chord_dir[None, :, None, :]) * sc  # d uc_i / d g_j
        an = _dot3(A, s.normal[None, :, None, :]) * sc
        th = self._direction(alpha, cl, sel)
        cs, sn = np.cos(th), np.sin(th)
        p = uc * cs + un * sn  # the velocity along theta, |V_N| at a solution
        q = un * cs - uc * sn  # its derivative in theta
        vref = self.v_ref[sel][:, None]
        n = uc.shape[1]
        eye = np.eye(n)
        if s.spread is not None:
            D = (
                spread_lift(s, alpha, matrix=True, regime=self._held(sel))
                if self.memory is None
                else self.memory.section_lift(alpha, sel, matrix=True)
            )[1]
        else:
            D = eye * dcl[..., None]
        dth = eye - D / TWO_PI  # d theta_i / d alpha_j
        J = np.empty((uc.shape[0], 2 * n, 2 * n))
        J[:, :n, :n] = eye - (cl / vref)[..., None] * (cs[..., None] * ac + sn[..., None] * an)
        J[:, n:, :n] = (sn[..., None] * ac - cs[..., None] * an) / vref[..., None]
        J[:, :n, n:] = -((q * cl)[..., None] * dth + p[..., None] * D) / vref[..., None]
        J[:, n:, n:] = p[..., None] * dth / vref[..., None]
        return J

    def _smoothing_jacobian(self, J, cl, dcl, gamma, vn, dvn, alpha, sel):
        """Add the smoothing term's derivatives to J (in place): in F1 and, through the own
        induced angle t v_ref / (2 pi |V_N|), in F2; d/dg through the second difference
        (frozen mu) and |V_N|, and d/dalpha_i through mu_i = k c_i^2 m(alpha_i)."""
        s = self.s
        mu, dmu = self.step_coefficient(alpha, cl, dcl, sel)  # (C, n)
        assert dmu is not None  # asked for
        rows_c, rows_i = np.nonzero(mu > 0.0)
        if rows_c.size == 0:
            return
        n = dcl.shape[1]
        scale = self.scale[sel]
        vref = self.v_ref[sel]
        D = self.second_difference(gamma)
        cf = s.neighbour_coef
        assert cf is not None and s.neighbour is not None  # the regularised model's neighbours
        for c, i in zip(rows_c, rows_i):
            m = mu[c, i]
            q = vref[c] / (TWO_PI * vn[c, i])  # d(own angle) / dt
            t = m * D[c, i] / scale[c, i]
            J[c, n + i, :n] += (t * q / vn[c, i]) * dvn[c, i]
            for side in range(2):
                j = s.neighbour[i, side]
                if j >= 0:
                    J[c, i, j] -= m * cf[i, side] * scale[c, j] / scale[c, i]
                    J[c, n + i, j] -= q * m * cf[i, side] * scale[c, j] / scale[c, i]
            J[c, i, i] += m * (cf[i, 0] + cf[i, 1])  # the sides' sum: the same bits either way round
            J[c, n + i, i] += q * m * (cf[i, 0] + cf[i, 1])
            J[c, i, n + i] -= dmu[c, i] * D[c, i] / scale[c, i]
            J[c, n + i, n + i] -= q * dmu[c, i] * D[c, i] / scale[c, i]


def shift_argument(shift: np.ndarray | None, shape: tuple[int, ...]) -> np.ndarray:
    """The compiled Newton's ``shift`` input: the controls' angle offsets (C, n), zeros
    without them (subtracting +0.0 leaves every residual's bits as they are)."""
    if shift is None:
        return np.zeros(shape)
    return np.ascontiguousarray(shift, dtype=float)


def smoothing_kernel_arguments(smoothing: tuple) -> tuple:
    """The regularised model's constants (`tunnel.aero.stall_model.smoothing_arguments`: k, c^2
    and the stall points, neighbours, coefficients) as the compiled Newton takes them: as they
    are where k > 0, else k and None for the arrays, so that the kernels compile no smoothing
    code for the other models (`tunnel.aero.kernels._compiled_newton.smoothed_residual`)."""
    k = smoothing[0]
    return tuple(smoothing) if k > 0.0 else (k, None, None, None)


def _norm(f1, f2):
    return np.maximum(np.max(np.abs(f1), axis=1), np.max(np.abs(f2), axis=1))


_NONE = np.zeros((0, 0))


def lift_arguments(
    system: PanelSystem, memory: StepMemory | None = None, regime: np.ndarray | None = None
) -> tuple | None:
    """The section lift of a solve as the compiled kernels take it (``lift`` of
    `tunnel.aero.kernels._compiled_lift`): None for the table's lift (no spread model, no
    memory: the held stall sides ``regime`` only matter to the spread model), else the
    tuple of the spread model's (``system.spread``, with the stall sides ``regime`` held,
    (C, n) int8, or None) and with ``memory`` (`tunnel.aero.dynamic_stall.StepMemory`, C
    rows) the separation lag's.  The kernels compile once for the table's lift and once
    for the tuple, whose types are the same for every model (arrays a model does not use
    have no elements)."""
    from tunnel.aero.dynamic_stall import ATTACHED_TOL

    sp = system.spread
    if sp is None and memory is None:
        return None
    lag = None if memory is None else memory.lag
    kirchhoff = sp.kirchhoff if sp is not None else (None if lag is None else lag.kirchhoff)
    f64 = lambda a: np.ascontiguousarray(a, dtype=np.float64)
    if kirchhoff is None:
        kirch = np.zeros((2, 0))
    else:
        kirch = f64(np.stack([kirchhoff.alpha_0, kirchhoff.cl_alpha]))
    if sp is None:
        stall = f_stall = weight = kernel = _NONE
        order = np.zeros((0, 0), dtype=np.int64)
    else:
        stall, f_stall, weight, kernel = f64(system.stall), f64(sp.f_stall), f64(sp.weight), f64(sp.kernel)
        order = np.ascontiguousarray(sp.order, dtype=np.int64)
    held = regime is not None
    regime = np.ascontiguousarray(regime, dtype=np.int8) if held else np.zeros((0, 0), dtype=np.int8)
    if memory is None:
        tau1 = tau2 = np.zeros(0)
        f_old = alpha_old = ds = mu = _NONE
    else:
        assert lag is not None  # a memory's lag
        tau1, tau2 = f64(lag.tau1[memory.index]), f64(lag.tau2[memory.index])  # each panel's section's
        f_old, alpha_old = f64(memory.f_old), f64(memory.alpha_old)
        # a writable copy: a read-only array (``broadcast_to``'s view) is another numba type, and
        # the tuple's types are then the spread model's without memory (one compiled signature)
        ds = np.array(np.broadcast_to(memory.ds, memory.f_old.shape), dtype=np.float64)
        mu = _NONE if memory.mu is None else f64(memory.mu)
    return (
        sp is not None,
        memory is not None,
        held,
        memory is not None and memory.mu is not None,
        tau1,
        tau2,
        float(ATTACHED_TOL),
        kirch,
        stall,
        f_stall,
        order,
        weight,
        kernel,
        regime,
        f_old,
        alpha_old,
        ds,
        mu,
    )


def solve(
    system: PanelSystem,
    v_fixed: np.ndarray,
    influence: np.ndarray,
    v_ref: np.ndarray,
    alpha_guess: np.ndarray,
    gamma_guess: np.ndarray,
    *,
    tolerance: float = 1e-10,
    max_newton: int = 30,
    max_relaxation: int = 400,
    relaxation: float = 0.15,
    memory: StepMemory | None = None,
    regime: np.ndarray | None = None,
    shift: np.ndarray | None = None,
    fallback: bool = True,
) -> LiftingLineSolution:
    """Solve the nonlinear lifting-line system of one step for a batch of cases.

    Parameters
    ----------
    system : PanelSystem
    v_fixed : ndarray, shape (n_cases, n, 3)
        Relative air velocity at the control points from the motion and the
        already-shed wake, body axes [length/time].
    influence : ndarray, shape (n_cases, n, n, 3)
        Velocity at control point i per unit circulation of panel j's bound
        ring, body axes [1/length].
    v_ref : ndarray, shape (n_cases,)
        Reference speed scaling the circulation residual [length/time].
    alpha_guess, gamma_guess : ndarray, shape (n_cases, n)
        Starting guess [rad], [length^2/time].
    tolerance : float
        Convergence bound on the residual max-norm.
    memory : tunnel.aero.dynamic_stall.StepMemory or None
        The separation state before the step (n_cases rows): the section lift with
        memory.  None: the table.
    regime : ndarray, shape (n_cases, n), int8, or None
        The spread model's side of the stalls of each panel, held fixed
        (`tunnel.aero.stall_model.regimes`; `tunnel.aero.recovery.fixed_regimes`).  None: from the angles.
    shift : ndarray, shape (n_cases, n), or None
        The control surfaces' angle offsets [rad] (`tunnel.aero.controls.Increments.alpha`), added
        to the flow angle in F2: the section's angle alpha_i is the flow's plus its flaps'
        equivalent angle.  None: no deflection.
    fallback : bool
        After the first Newton pass (and the component form, `_attached`), the relaxation
        fallback and Newton again (three rounds).  False: the first pass only, the cases it
        leaves reported unconverged (`tunnel.aero.recovery.solve_system` under the transient
        rule, docs/theory.md section 2, "When the continued branch ends").
    """
    with one_blas_thread():
        return _solve(
            system,
            v_fixed,
            influence,
            v_ref,
            alpha_guess,
            gamma_guess,
            tolerance,
            max_newton,
            max_relaxation,
            relaxation,
            memory,
            regime,
            shift,
            fallback,
        )


def _solve(
    system,
    v_fixed,
    influence,
    v_ref,
    alpha_guess,
    gamma_guess,
    tolerance,
    max_newton,
    max_relaxation,
    relaxation,
    memory,
    regime,
    shift: np.ndarray | None = None,
    fallback: bool = True,
) -> LiftingLineSolution:
    ev = Evaluator(system, v_fixed, influence, np.asarray(v_ref, dtype=float), memory, regime, shift)
    g = gamma_guess / ev.scale
    alpha = np.array(alpha_guess, dtype=float)
    n_cases, n = alpha.shape
    iterations = np.zeros(n_cases, dtype=int)
    if compiled() is not None:  # the compiled Newton evaluates it
        f1, f2 = np.zeros((n_cases, n)), np.zeros((n_cases, n))
        aux = (np.zeros((n_cases, n, 3)),) + tuple(np.zeros((n_cases, n)) for _ in range(6))
        res = np.full(n_cases, np.inf)
    else:
        f1, f2, aux = ev.residual(g, alpha)
        res = _norm(f1, f2)
    state = [g, alpha, f1, f2, aux, res]
    guess = (g.copy(), alpha.copy())
    return _attempts(
        ev, system, state, iterations, tolerance, max_newton, max_relaxation, relaxation, None, guess, fallback
    )


def resume(
    system: PanelSystem,
    v_fixed: np.ndarray,
    influence: np.ndarray,
    v_ref: np.ndarray,
    g: np.ndarray,
    alpha: np.ndarray,
    V: np.ndarray,
    cl: np.ndarray,
    dcl: np.ndarray,
    gamma: np.ndarray,
    res: np.ndarray,
    iterations: np.ndarray,
    *,
    tolerance: float = 1e-10,
    max_newton: int = 30,
    max_relaxation: int = 400,
    relaxation: float = 0.15,
    memory: StepMemory | None = None,
    guess: tuple[np.ndarray, np.ndarray] | None = None,
    shift: np.ndarray | None = None,
    fallback: bool = True,
) -> LiftingLineSolution:
    """`solve` after its first compiled Newton pass, run elsewhere (the fused step,
    `tunnel.aero.influence.induce_fused`), left the state ``g`` (the
    circulation over 1/2 c v_ref), ``alpha``, ``V``, ``cl``, ``dcl``, ``gamma``,
    ``res`` and ``iterations``: the same solution `solve` gives from the same guess
    ``guess`` (alpha, circulation; ``memory``: the separation state that pass solved with,
    and ``shift``, as `solve` takes them; ``fallback`` too).
    """
    if np.all(res <= tolerance):
        return LiftingLineSolution(gamma, alpha, cl, dcl, V, res <= tolerance, res, iterations)
    ev = Evaluator(system, v_fixed, influence, np.asarray(v_ref, dtype=float), memory, shift=shift)
    n_cases, n = alpha.shape
    f1, f2 = np.zeros((n_cases, n)), np.zeros((n_cases, n))
    aux = (V,) + tuple(np.zeros((n_cases, n)) for _ in range(3)) + (cl, dcl, gamma)
    state = [g, alpha, f1, f2, aux, res]
    failed = np.nonzero(~(res <= tolerance))[0]
    start = None if guess is None else (np.asarray(guess[1], dtype=float) / ev.scale, np.array(guess[0], dtype=float))
    with one_blas_thread():
        return _attempts(
            ev, system, state, iterations, tolerance, max_newton, max_relaxation, relaxation, failed, start, fallback
        )


def _attempts(
    ev, system, state, iterations, tolerance, max_newton, max_relaxation, relaxation, failed, guess, fallback=True
):
    """Newton, and on failure relaxation and Newton again (three times); ``failed``: the
    cases the first Newton pass left, when it has already run.  A case the first pass leaves
    whose guess ``guess`` (g, alpha) is clear of the stall is solved in the velocity-component
    form from that guess first (`_attached`).  ``fallback`` False: the first pass (and
    `_attached`) only."""
    # a case thrown far off (a flip of the branch search that diverges) overflows in its own
    # rows; the iteration judges those by their residual (non-finite: not converged), so the
    # floating-point warnings would only be noise on the user's terminal
    with np.errstate(over="ignore", invalid="ignore"):
        for attempt in range(3):
            if attempt or failed is None:
                failed = _newton(ev, system, state, iterations, tolerance, max_newton)
            if attempt == 0 and failed.size:
                failed = _attached(ev, system, state, iterations, tolerance, max_newton, failed, guess)
            if failed.size == 0 or not fallback:
                break
            _relax(ev, system, state, iterations, failed, max_relaxation, relaxation / (1 + attempt))
    g, alpha, f1, f2, aux, res = state
    V, uc, un, vn, cl, dcl, gamma = aux
    return LiftingLineSolution(gamma, alpha, cl, dcl, V, res <= tolerance, res, iterations)


def _attached(ev, system, state, iterations, tolerance, budget, failed, guess) -> np.ndarray:
    """The cases ``failed`` whose guess is clear of the stall (every panel more than 2 deg inside
    its stalls, `tunnel.aero.stall_model.clear_of_stall`), solved again from that guess in the
    velocity-component form (`Evaluator.components`); returns the cases still failed.

    The paper's form's Newton converges within about a panel's width over its chord of the
    solution in circulation: the velocity its trailing legs induce at a control point is the
    circulation's jump over pi w, and F2's atan2 and F1's |V_N| turn that nonlinear.  The
    component form is linear in the circulation, so its Newton converges from the guess in
    a count of iterations that does not depend on the panel widths (docs/theory.md section 2,
    "Narrow panels").  In attached flow the step has one solution; only a solution with no
    panel past a stall is taken (past the stall the branch a step takes stays the one the
    paper's form and its fallbacks reach), and the residual judged is the paper's form's.
    The iterations are counted whether or not the case converges; a case that does not keeps
    the state the first pass left it."""
    if guess is None:
        return failed
    g0, a0 = guess
    rows = failed[clear_of_stall(system, a0[failed])]
    if rows.size == 0:
        return failed
    mod = compiled()
    if mod is not None:
        trial = _components_compiled(mod, ev, system, rows, g0[rows], a0[rows], tolerance, budget)
    else:
        trial = _components_numpy(ev, system, rows, g0[rows], a0[rows], tolerance, budget)
    gn, an, f1, f2, aux, res, its = trial
    iterations[rows] += its
    ok = (res <= tolerance) & ~np.any(past_stall(system, an), axis=1)
    _accept(state, rows, ok, gn, an, f1, f2, aux, res)
    return np.nonzero(~(state[5] <= tolerance))[0]


def _components_numpy(ev, system, rows, g, alpha, tolerance, budget):
    """Damped Newton on the velocity-component form for cases ``rows`` from (g, alpha): each
    step solved in the mirror-adapted basis, a backtracking line search (12 halvings) on the
    form's own max-norm, convergence on the paper's form's residual (`residual`).  A case stops
    when its line search finds no decrease, or where the form is solved and the paper's form is
    not (its spurious root, the flow reversed at a panel: uc sin - un cos = 0 with the velocity
    against theta).  Returns g, alpha, f1, f2, aux, the residual and the iterations of each case."""
    g, alpha = g.copy(), alpha.copy()
    n = alpha.shape[1]
    B, Binv = system.basis, system.basis_inv
    c1, c2, f1, f2, aux = ev.components(g, alpha, rows)
    res, rc = _norm(f1, f2), _norm(c1, c2)
    state = [g, alpha, f1, f2, aux, res]
    its = np.zeros(rows.size, dtype=int)
    live = np.ones(rows.size, dtype=bool)
    for _ in range(budget):
        live &= ~(res <= tolerance) & ~(rc <= tolerance)
        act = np.nonzero(live)[0]
        if act.size == 0:
            break
        sel = rows[act]
        J = ev.component_jacobian(tuple(x[act] for x in aux), alpha[act], sel)
        rhs = -_rowwise(np.concatenate([c1[act], c2[act]], axis=1), B.T)
        step = _rowwise(np.linalg.solve(B @ J @ Binv, rhs[..., None])[..., 0], Binv.T)
        lam = np.ones(act.size)
        pending = np.ones(act.size, dtype=bool)
        for _ls in range(12):
            idx = np.nonzero(pending)[0]
            gt = g[act[idx]] + lam[idx, None] * step[idx, :n]
            at = alpha[act[idx]] + lam[idx, None] * step[idx, n:]
            t1, t2, n1, n2, naux = ev.components(gt, at, sel[idx])
            nrc, nres = _norm(t1, t2), _norm(n1, n2)
            ok = (nrc < rc[act[idx]]) | (nres <= tolerance)
            _accept(state, act[idx], ok, gt, at, n1, n2, naux, nres)
            rc[act[idx[ok]]] = nrc[ok]
            c1[act[idx[ok]]], c2[act[idx[ok]]] = t1[ok], t2[ok]
            pending[idx[ok]] = False
            if not pending.any():
                break
            lam[idx[~ok]] *= 0.5
        its[act] += 1
        live[act[pending]] = False
    return g, alpha, f1, f2, aux, res, its


def _components_compiled(compiled, ev, system, rows, g, alpha, tolerance, budget):
    """`_components_numpy`, compiled case by case (`tunnel.aero.kernels._compiled_newton.newton_components_case`)."""
    from tunnel.sections import tables as sec

    C, n = alpha.shape
    g, alpha = np.ascontiguousarray(g), np.ascontiguousarray(alpha)
    V, cl, dcl, gamma = np.zeros((C, n, 3)), np.zeros((C, n)), np.zeros((C, n)), np.zeros((C, n))
    res, its = np.zeros(C), np.zeros(C, dtype=np.int64)
    memory = None if ev.memory is None else ev.memory.take(rows)
    regime = None if ev.regime is None else ev.regime[rows]
    compiled.newton_components_batch(
        g,
        alpha,
        np.ascontiguousarray(ev.v_fixed[rows]),
        np.ascontiguousarray(ev.A[rows]),
        system.chord_dir,
        system.normal,
        system.section.astype(np.int64),
        system.sections.rows,
        sec.TABLE_POINTS,
        sec.TABLE_STEP,
        np.ascontiguousarray(ev.scale[rows]),
        np.ascontiguousarray(ev.v_ref[rows]),
        system.pairs.astype(np.int64),
        system.singles.astype(np.int64),
        system.basis,
        system.basis_inv,
        system.basis_nonzeros,
        float(tolerance),
        int(budget),
        V,
        cl,
        dcl,
        gamma,
        res,
        its,
        *smoothing_kernel_arguments(smoothing_arguments(system)),
        shift_argument(None if ev.shift is None else ev.shift[rows], (C, n)),
        lift_arguments(system, memory, regime),
    )
    zeros = np.zeros((C, n))  # the compiled path's state keeps g, alpha, V, cl, dcl, gamma and res
    return g, alpha, zeros, zeros, (V, zeros, zeros, zeros, cl, dcl, gamma), res, its


def _newton(ev, system, state, iterations, tolerance, budget) -> np.ndarray:
    mod = compiled()
    if mod is not None:
        try:
            return _newton_compiled(mod, ev, system, state, iterations, tolerance, budget)
        except np.linalg.LinAlgError:
            # a singular Jacobian: the numpy path (least squares) continues from the current state
            state[2], state[3], state[4] = ev.residual(state[0], state[1])
            state[5][:] = _norm(state[2], state[3])
    return _newton_numpy(ev, system, state, iterations, tolerance, budget)


def _case_arguments(system, g, alpha, v_fixed, A, scale, v_ref) -> tuple:
    """The leading arguments every compiled solve of ``system`` takes (the Newton's, the
    relaxation's, the transient's): the unknowns ``g``, ``alpha`` (C, n) as given (the Newton
    updates them in place), the step's known velocity and bound-ring field, the panels'
    directions and sections, the section table, the unknowns' scale and the reference speeds."""
    from tunnel.sections import tables as sec

    return (
        g,
        alpha,
        np.ascontiguousarray(v_fixed),
        np.ascontiguousarray(A),
        system.chord_dir,
        system.normal,
        system.section.astype(np.int64),
        system.sections.rows,
        sec.TABLE_POINTS,
        sec.TABLE_STEP,
        np.ascontiguousarray(scale),
        np.ascontiguousarray(v_ref),
        system.pairs.astype(np.int64),
        system.singles.astype(np.int64),
    )


def _newton_compiled(compiled, ev, system, state, iterations, tolerance, budget) -> np.ndarray:
    """`_newton_numpy`, compiled case by case (same iteration, same results to round-off)."""
    g, alpha, f1, f2, aux, res = state
    V, uc, un, vn, cl, dcl, gamma = aux
    active = ~(res <= tolerance)
    if not active.any():
        return np.zeros(0, dtype=int)
    stuck = np.zeros(len(res), dtype=bool)
    its = iterations.astype(np.int64)
    n = alpha.shape[1]
    arguments = (
        *_case_arguments(system, g, alpha, ev.v_fixed, ev.A, ev.scale, ev.v_ref),
        system.basis,
        system.basis_inv,
        system.basis_nonzeros,
        float(tolerance),
        int(budget),
    )
    outputs = (V, cl, dcl, gamma, res, its, stuck)
    rest = (
        *smoothing_kernel_arguments(smoothing_arguments(system)),
        shift_argument(ev.shift, alpha.shape),
        lift_arguments(system, ev.memory, ev.regime),
    )
    parts = threads() if parallel_worth(len(res) * (2 * n) ** 3, NEWTON_PARALLEL_WORK) else 1
    newton_passes(compiled, arguments, active, outputs, rest, parts)
    iterations[:] = its
    return np.nonzero(~(res <= tolerance))[0]


def newton_passes(compiled: Any, arguments: tuple, active: np.ndarray, outputs: tuple, rest: tuple, parts: int) -> None:
    """The compiled Newton (`newton_batch_serial`) of the cases ``active`` (bool, one per case),
    dealt to ``parts`` threads in turn (`tunnel.aero.kernels.shares`, `in_threads`): each case
    writes only its own rows of ``outputs``, so the results are those of one call.  The one
    Newton entry of the fused step's first pass (`tunnel.aero.influence.induce_fused`) and of
    the fallbacks (`_newton_compiled`)."""
    if not active.any():
        return
    if parts == 1:
        masks = [active]
    else:
        live = np.nonzero(active)[0]
        masks = []
        for share in shares(live.size, parts):
            mask = np.zeros(active.size, dtype=bool)
            mask[live[share]] = True
            masks.append(mask)

    def pass_of(mask: np.ndarray) -> Callable[[], Any]:
        return lambda: compiled.newton_batch_serial(*arguments, mask, *outputs, *rest)

    await_compiled(compiled.newton_batch_serial)  # a first run's child compiling it (`compile_beside`)
    in_threads([pass_of(mask) for mask in masks])


def _newton_numpy(ev, system, state, iterations, tolerance, budget) -> np.ndarray:
    """Damped Newton on the cases not yet converged; returns those it could not finish.

    A case whose line search finds no decrease of the residual along the
    Newton direction (12 halvings) is left for the relaxation fallback.
    """
    g, alpha, f1, f2, aux, res = state
    n = alpha.shape[1]
    B, Binv = system.basis, system.basis_inv
    stuck = np.zeros(len(res), dtype=bool)
    for _ in range(budget):
        active = np.nonzero(~(res <= tolerance) & ~stuck)[0]
        if active.size == 0:
            break
        sub_aux = tuple(x[active] for x in aux)
        J = ev.jacobian(sub_aux, active, alpha[active])
        F = np.concatenate([f1[active], f2[active]], axis=1)
        Jb = B @ J @ Binv
        rhs = -_rowwise(F, B.T)
        try:
            step_b = np.linalg.solve(Jb, rhs[..., None])[..., 0]
        except np.linalg.LinAlgError:
            step_b = np.stack([np.linalg.lstsq(j, f, rcond=None)[0] for j, f in zip(Jb, rhs)])
        step = _rowwise(step_b, Binv.T)
        dg, da = step[:, :n], step[:, n:]
        lam = np.ones(active.size)
        pending = np.ones(active.size, dtype=bool)
        old = res[active]
        for _ls in range(12):
            idx = np.nonzero(pending)[0]
            rows = active[idx]
            gn = g[rows] + lam[idx, None] * dg[idx]
            an = alpha[rows] + lam[idx, None] * da[idx]
            nf1, nf2, naux = ev.residual(gn, an, rows)
            nres = _norm(nf1, nf2)
            ok = (nres < old[idx]) | (nres <= tolerance)
            _accept(state, rows, ok, gn, an, nf1, nf2, naux, nres)
            pending[idx[ok]] = False
            if not pending.any():
                break
            lam[idx[~ok]] *= 0.5
        if pending.any():
            # no decrease along the Newton direction (near a fold of the solution
            # branches): Levenberg-Marquardt steps, from Newton-like to gradient-like
            idx = np.nonzero(pending)[0]
            rows = active[idx]
            Jp, Fp = Jb[idx], rhs[idx]
            JtJ = np.swapaxes(Jp, 1, 2) @ Jp
            Jtf = (np.swapaxes(Jp, 1, 2) @ Fp[..., None])[..., 0]
            scale = np.einsum("cii->c", JtJ) / JtJ.shape[1]
            eye = np.eye(JtJ.shape[1])
            for mu in (1e-6, 1e-4, 1e-2, 1e-1, 1.0, 10.0, 100.0):
                if idx.size == 0:
                    break
                sb = np.linalg.solve(JtJ + (mu * scale)[:, None, None] * eye, Jtf[..., None])[..., 0]
                st = _rowwise(sb, Binv.T)
                gn, an = g[rows] + st[:, :n], alpha[rows] + st[:, n:]
                nf1, nf2, naux = ev.residual(gn, an, rows)
                nres = _norm(nf1, nf2)
                ok = nres < res[rows]
                _accept(state, rows, ok, gn, an, nf1, nf2, naux, nres)
                pending[idx[ok]] = False
                keep = ~ok
                idx, rows, JtJ, Jtf, scale = idx[keep], rows[keep], JtJ[keep], Jtf[keep], scale[keep]
        stuck[active[pending]] = True
        iterations[active] += 1
    return np.nonzero(~(res <= tolerance))[0]


def _rowwise(X, M):
    """Each row of ``X`` (C, k) times ``M`` (k, m), one product per case: a (C, k) @ (k, m)
    product's rows depend at round-off on C (BLAS takes other kernels for other shapes),
    and a case's solution must not depend on the cases solved beside it."""
    return (X[:, None, :] @ M)[:, 0, :]


def _accept(state, rows, ok, g_new, alpha_new, f1_new, f2_new, aux_new, res_new) -> None:
    """Write the trial point of cases ``rows[ok]`` into ``state`` (in place)."""
    g, alpha, f1, f2, aux, res = state
    acc = rows[ok]
    g[acc], alpha[acc], f1[acc], f2[acc], res[acc] = g_new[ok], alpha_new[ok], f1_new[ok], f2_new[ok], res_new[ok]
    for x, y in zip(aux, aux_new):
        x[acc] = y[ok]


def _relax(ev, system, state, iterations, which, n_iter, omega):
    """Under-relaxed fixed-point iteration on the circulation (the classical scheme).

    Gamma -> alpha_eff = atan2(V.n, -V.c) + Gamma / (pi c |V_N|) -> Gamma_new =
    1/2 c |V_N| cl(alpha_eff); Gamma += omega (Gamma_new - Gamma), each case
    until the sweep that starts within 1e-3 of it, or ``n_iter`` sweeps.  Each
    case stops on its own, so its result does not depend on the cases relaxed
    beside it.  Updates ``state`` in place, for Newton to polish (or to report
    unconverged).
    """
    mod = compiled()
    # compiled, the same bits (on a first run the numpy sweep until the child has compiled it)
    if mod is not None and system.smoothing <= 0.0 and kernels_ready(mod.relax_batch):
        _relax_compiled(mod, ev, system, state, iterations, which, n_iter, omega)
        return
    g, alpha, f1, f2, aux, res = state
    sel = which
    gs, als = g[sel].copy(), alpha[sel].copy()
    live = np.arange(len(sel))
    with np.errstate(over="ignore", invalid="ignore"):
        for _ in range(n_iter):
            rows = sel[live]
            nf1, nf2, naux = ev.residual(gs[live], als[live], rows)
            V, uc, un, vn, cl, dcl, gamma = naux
            a_new = libm.atan2(un, uc) + gamma / (np.pi * system.chord * vn)
            if ev.shift is not None:
                a_new = a_new + ev.shift[rows]
            clx, _ = ev.lift(np.where(np.isfinite(a_new), a_new, 0.0), rows)
            gs[live] = gs[live] + omega * (vn * clx / ev.v_ref[rows, None] - gs[live])
            als[live] = a_new
            iterations[rows] += 1
            live = live[~(_norm(nf1, nf2) <= 1e-3)]
            if live.size == 0:
                break
        nf1, nf2, naux = ev.residual(gs, als, sel)
    nres = _norm(nf1, nf2)
    # a case the iteration has thrown out of range (not finite) stays where Newton left it
    _accept(state, sel, np.isfinite(nres), gs, als, nf1, nf2, naux, nres)


def _relax_compiled(mod, ev, system, state, iterations, which, n_iter, omega) -> None:
    """`_relax` in one compiled call (`tunnel.aero.kernels._compiled_relax.relax_batch`: every
    operation of the numpy sweep and residual in the same order, the same bits), for the
    models without the regularised smoothing."""
    sel = np.asarray(which, dtype=np.int64)
    if sel.size == 0:
        return
    K, n = sel.size, state[1].shape[1]
    its = iterations.astype(np.int64)
    gs, als, flow, V, nres = np.empty((K, n)), np.empty((K, n)), np.empty((K, 8, n)), np.empty((K, n, 3)), np.empty(K)
    inputs = _relax_inputs(
        system, state[0], state[1], ev.v_fixed, ev.A, ev.scale, ev.v_ref, ev.shift,
        lift_arguments(system, ev.memory, ev.regime), sel, n_iter, omega,
    )  # fmt: skip
    mod.relax_batch(*inputs, its, gs, als, flow, V, nres)
    iterations[:] = its
    f1, f2, uc, un, vn, cl, dcl, gamma = (flow[:, i] for i in range(8))
    _accept(state, sel, np.isfinite(nres), gs, als, f1, f2, (V, uc, un, vn, cl, dcl, gamma), nres)


def _relax_inputs(system, g, alpha, v_fixed, A, scale, v_ref, shift, lift, sel, n_iter, omega) -> tuple:
    """`relax_batch`'s arguments before its iteration counts and outputs."""
    f64 = np.ascontiguousarray
    return (
        *_case_arguments(system, f64(g, dtype=float), f64(alpha, dtype=float), v_fixed, A, scale, v_ref),
        f64(system.chord, dtype=float),
        shift_argument(shift, alpha.shape),
        shift is not None,
        lift,
        sel,
        int(n_iter),
        float(omega),
    )


def relaxation_arguments(system: PanelSystem) -> tuple | None:
    """Arguments of the relaxation kernel of the types a relaxation of ``system``'s lift
    (without memory) has, on one zero case: what a first run's compiling child compiles it for
    (`tunnel.aero.kernels.compile_beside`, from `tunnel.aero.influence.induce_fused`); None for
    the regularised model (its relaxation is numpy's)."""
    if system.smoothing > 0.0:
        return None
    n = system.chord.shape[0]
    z = np.zeros((1, n))
    one = np.zeros(1, dtype=np.int64)
    inputs = _relax_inputs(
        system, z, z, np.zeros((1, n, 3)), np.zeros((1, n, n, 3)), np.ones((1, n)), np.ones(1), None,
        lift_arguments(system), one, 1, 0.1,
    )  # fmt: skip
    return (*inputs, one.copy(), z.copy(), z.copy(), np.empty((1, 8, n)), np.empty((1, n, 3)), np.empty(1))


#: `transient`: the pseudo-time step of the time-accurate phase, in units of the circulation's
#: relaxation time (the classical relaxation's omega = 0.15 is that flow's explicit step).
#: Convergence study (docs/notes/solver.md section 6): on the 36-panel tip mesh's three steps
#: whose transient the SER phase cannot settle, 0.075, 0.05, 0.0375 and 0.01875 reach the same
#: solution within 1e-10 of the largest circulation; 0.15 does not (another solution, or a
#: cycle of the iteration).  0.05: a factor 1.5 inside the coarsest step that agrees.
TRANSIENT_STEP = 0.05
#: `transient`: the steady residual below which the transient is near its steady state and
#: the step grows by the residual's ratio (SER); 1e-3 reaches the same solutions (the study above).
TRANSIENT_SWITCH = 1e-2
#: `transient`: the longest transient followed, in relaxation times (pseudo-time).
TRANSIENT_BUDGET = 30.0
#: `transient`: a case whose steady residual has set no new least value for this long (in
#: relaxation times) is abandoned: it is not approaching a steady state.  A transient that
#: passes near a saddle first falls towards it, then rises along its unstable direction, then
#: settles: on the yankee's forced roll at 14 and 18 deg (tests/aero/test_compiled.py's rig)
#: such passages took up to 10 relaxation times from their least residual to convergence
#: (5 abandoned 6 of 8 of them); 15 is that with a half's margin.
TRANSIENT_PATIENCE = 15.0
#: `transient`: the largest pseudo-time step (then the iteration is Newton's on the system).
TRANSIENT_STEP_MAX = 1e12
#: `transient`: in the SER phase, a step that raises the residual by more than this factor is refused.
TRANSIENT_REFUSE = 10.0


def _transient_rows(ev, J, aux, g, rows):
    """The rows of F2' (`transient`) in the Jacobian ``J`` (in place), and F2' itself needs
    ``aux``'s flow; ``g`` the scaled circulation of cases ``rows``."""
    s = ev.s
    V, uc, un, vn, cl, dcl, gamma = aux
    A = ev.A[rows]
    n = uc.shape[1]
    ac = -_dot3(A, s.chord_dir[None, :, None, :])
    an = _dot3(A, s.normal[None, :, None, :])
    sc = ev.scale[rows][:, None, :]
    dvn = (uc[..., None] * ac + un[..., None] * an) / vn[..., None] * sc
    datan = (uc[..., None] * an - un[..., None] * ac) / (vn * vn)[..., None] * sc
    k = ev.v_ref[rows][:, None] / (TWO_PI * vn)  # d (own angle) / d g_i
    J[:, n:, :n] = (g * k / vn)[..., None] * dvn - datan
    J[:, n:, :n][:, np.arange(n), np.arange(n)] -= k
    J[:, n:, n:] = np.eye(n)


def _transient_angle(ev, g, alpha, aux, rows):
    """F2' = alpha - Gamma / (pi c |V_N|) - atan2(V.n, -V.c) - shift: the section angle the
    flow of the present circulation sets (the panel's own bound vortex's angle counted
    from Gamma, as the classical relaxation counts it, `_relax`)."""
    V, uc, un, vn, cl, dcl, gamma = aux
    own = g * ev.v_ref[rows][:, None] / (TWO_PI * vn)
    th = libm.atan2(un, uc)
    if ev.shift is not None:
        th = th + ev.shift[rows]
    return _wrap(alpha - own - th)


def transient(
    system: PanelSystem,
    v_fixed: np.ndarray,
    influence: np.ndarray,
    v_ref: np.ndarray,
    alpha_start: np.ndarray,
    gamma_start: np.ndarray,
    *,
    tolerance: float = 1e-10,
    memory: StepMemory | None = None,
    shift: np.ndarray | None = None,
    step: float = TRANSIENT_STEP,
    switch: float = TRANSIENT_SWITCH,
    budget: float = TRANSIENT_BUDGET,
    patience: float = TRANSIENT_PATIENCE,
) -> LiftingLineSolution:
    """The steady state the circulation's own transient reaches from (``alpha_start``,
    ``gamma_start``): pseudo-transient continuation of the lifting line (docs/theory.md
    section 2, "When the continued branch ends").

    Each panel's circulation relaxes towards the section's value at its effective angle, on
    a time scale proportional to its chord, while the angle follows the flow the present
    circulation induces:

        (c_i / c_mean) dg_i / dtau = -F1_i(g, alpha),   0 = F2'_i(g, alpha),

    with g = Gamma / (1/2 c v_ref) and F2' (`_transient_angle`) the angle equation with the
    panel's own bound-vortex angle counted from Gamma (F2' = F2 where F1 = 0).  The classical
    relaxation (`_relax`) is this flow's explicit Euler integration, which diverges on the
    stiff modes of narrow panels; here every pseudo-step is backward Euler, solved by one
    Newton step of the system plus (c_i / c_mean) / dtau on the circulation rows (linearly
    implicit).  While the steady residual (F1, F2') is above ``switch`` the step is ``step``,
    fixed, and every finite step is taken: the trajectory is the flow's, so the basin it ends
    in is the flow's.  Below it dtau grows by the ratio of the residuals (switched evolution
    relaxation: Mulder & van Leer 1985, AIAA paper 85-1489; Kelley & Keyes 1998, SIAM J.
    Numer. Anal. 35(2)), so the iteration becomes Newton's on the model's equations; there a
    step that makes the residual non-finite or raises it by more than `TRANSIENT_REFUSE` is
    refused and dtau quartered.  Every case stops on its own: converged (the model's own
    residual, F1 and F2, at most ``tolerance``), or abandoned when its residual has set no new
    least value for ``patience`` relaxation times, or after ``budget`` relaxation times (both
    counted as steps of ``step``, whatever the SER phase's dtau); its iterations are the
    steps taken.  Each case's arithmetic is its own (row-wise products, one solve per case), so
    its result does not depend on the cases solved beside it.

    With numba the iteration is compiled case by case (`tunnel.aero.kernels._compiled_transient`,
    loaded only here), for every stall model and separation option; the numpy iteration
    (`_transient_numpy`) is its reference: the same bits on a wing, within a few units of
    1e-16 where panels lie in the mirror plane (their velocity sums in another order;
    docs/notes/solver.md section 7).

    Parameters
    ----------
    system, v_fixed, influence, v_ref : as `solve` takes them.
    alpha_start, gamma_start : ndarray, shape (n_cases, n)
        The state the transient starts from [rad], [length^2/time]: the step's guess.
    tolerance : float
        Convergence bound on the model's own residual max-norm (F1, F2).
    memory, shift : as `solve` takes them.
    step : float
        The time-accurate phase's pseudo-time step, in relaxation times (`TRANSIENT_STEP`).
    switch : float
        The residual (F1, F2') below which the step grows (`TRANSIENT_SWITCH`).
    budget, patience : float
        The longest transient, and the longest without a new least residual, in relaxation
        times counted at ``step`` (`TRANSIENT_BUDGET`, `TRANSIENT_PATIENCE`).

    Returns
    -------
    LiftingLineSolution
        Each case's last accepted state; ``converged`` where it reached a steady state,
        ``iterations`` the pseudo-steps taken.
    """
    with one_blas_thread(), np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        ev = Evaluator(system, v_fixed, influence, np.asarray(v_ref, dtype=float), memory, shift=shift)
        g = gamma_start / ev.scale
        alpha = np.array(alpha_start, dtype=float)
        knobs = (float(step), float(switch), float(budget), float(patience))
        mod = transient_kernels()
        if mod is not None:
            return _transient_compiled(mod, ev, system, g, alpha, tolerance, *knobs)
        return _transient_numpy(ev, system, g, alpha, tolerance, *knobs)


def _transient_numpy(ev, system, g, alpha, tolerance, step, switch, budget, patience) -> LiftingLineSolution:
    """`transient`'s iteration in numpy, vectorised over the cases (the reference of the
    compiled one, `_transient_compiled`); ``g`` the scaled circulation, ``alpha`` the angles
    (both updated in place)."""
    C, n = alpha.shape
    B, Binv = system.basis, system.basis_inv
    mass = system.chord / np.mean(system.chord)
    f1, f2, aux = ev.residual(g, alpha)
    aux = tuple(np.array(x) for x in aux)
    res = _norm(f1, f2)
    fa = _transient_angle(ev, g, alpha, aux, np.arange(C))
    r = _norm(f1, fa)
    dtau = np.full(C, float(step))
    least = res.copy()
    since = np.zeros(C)  # pseudo-time since the least residual
    its = np.zeros(C, dtype=int)
    live = ~(res <= tolerance)
    tau = np.zeros(C)
    while True:
        live &= tau < budget
        act = np.nonzero(live)[0]
        if act.size == 0:
            break
        sub = tuple(x[act] for x in aux)
        J = ev.jacobian(sub, act, alpha[act])
        _transient_rows(ev, J, sub, g[act], act)
        J[:, np.arange(n), np.arange(n)] += mass[None, :] / dtau[act, None]
        F = np.concatenate([f1[act], fa[act]], axis=1)
        rhs = -_rowwise(F, B.T)
        try:
            sb = np.linalg.solve(B @ J @ Binv, rhs[..., None])[..., 0]
        except np.linalg.LinAlgError:
            sb = np.stack([np.linalg.lstsq(j, f, rcond=None)[0] for j, f in zip(B @ J @ Binv, rhs)])
        st = _rowwise(sb, Binv.T)
        gt, at = g[act] + st[:, :n], alpha[act] + st[:, n:]
        t1, t2, taux = ev.residual(gt, at, act)
        tres = _norm(t1, t2)
        tfa = _transient_angle(ev, gt, at, taux, act)
        tr = _norm(t1, tfa)
        its[act] += 1
        tau[act] += step  # the budgets count steps at the time-accurate step
        since[act] += step
        accurate = r[act] > switch  # time-accurate: every finite step taken, dtau fixed
        ok = np.isfinite(tr) & ((tr < TRANSIENT_REFUSE * r[act]) | accurate)
        acc = act[ok]
        growth = np.where(ok, r[act] / np.where(ok, tr, 1.0), 0.25)
        g[acc], alpha[acc], f1[acc], f2[acc], fa[acc] = gt[ok], at[ok], t1[ok], t2[ok], tfa[ok]
        for x, y in zip(aux, taux):
            x[acc] = y[ok]
        res[acc], r[acc] = tres[ok], tr[ok]
        dtau[act] = np.where(accurate & ok, step, np.clip(dtau[act] * growth, 1e-3 * step, TRANSIENT_STEP_MAX))
        better = ok & (tres < least[act])
        least[act[better]] = tres[better]
        since[act[better]] = 0.0
        live[act] = ~(res[act] <= tolerance) & (since[act] < patience)
    V, uc, un, vn, cl, dcl, gamma = aux
    return LiftingLineSolution(gamma, alpha, cl, dcl, V, res <= tolerance, res, its)


def _transient_inputs(system, g, alpha, v_fixed, A, scale, v_ref, tolerance, knobs, shift=None, memory=None) -> tuple:
    """`transient_batch`'s arguments before its case mask, and those after its outputs: the
    transient of ``system`` from ``g``, ``alpha`` (C, n), with the controls' offsets ``shift``
    and the separation ``memory`` (None: neither)."""
    step, switch, budget, patience = knobs
    arguments = (
        *_case_arguments(system, g, alpha, v_fixed, A, scale, v_ref),
        system.basis,
        system.basis_inv,
        system.basis_nonzeros,
        float(tolerance),
        np.ascontiguousarray(system.chord / np.mean(system.chord)),
        step,
        switch,
        budget,
        patience,
        float(TRANSIENT_STEP_MAX),
        float(TRANSIENT_REFUSE),
    )
    rest = (
        *smoothing_kernel_arguments(smoothing_arguments(system)),
        shift_argument(shift, alpha.shape),
        lift_arguments(system, memory),
    )
    return arguments, rest


def transient_arguments(system: PanelSystem) -> tuple:
    """Arguments of `transient_batch` of the types a transient of ``system``'s lift has, on one
    zero case: what a first run's compiling child compiles it for (`tunnel.aero.kernels.
    compile_beside`, from `tunnel.aero.influence.induce_fused`).  With separation memory the
    lift's tuple has the same types (`lift_arguments`), so one signature serves both."""
    n = system.chord.shape[0]
    z = np.zeros((1, n))
    knobs = (TRANSIENT_STEP, TRANSIENT_SWITCH, TRANSIENT_BUDGET, TRANSIENT_PATIENCE)
    v_fixed, A, scale = np.zeros((1, n, 3)), np.zeros((1, n, n, 3)), np.ones((1, n))
    arguments, rest = _transient_inputs(system, z.copy(), z.copy(), v_fixed, A, scale, np.ones(1), 1e-10, knobs)
    outputs = (np.zeros((1, n, 3)), z.copy(), z.copy(), z.copy(), np.zeros(1), np.zeros(1, dtype=np.int64))
    singular = np.zeros(1, dtype=bool)
    return (*arguments, np.ones(1, dtype=bool), *outputs, singular, *rest)


def _transient_compiled(
    kernels, ev, system, g, alpha, tolerance, step, switch, budget, patience
) -> LiftingLineSolution:
    """`_transient_numpy`, compiled case by case (`tunnel.aero.kernels._compiled_transient.
    transient_batch`: the same iteration; agreement to round-off, docs/notes/solver.md section
    7), shared among threads by cases above the Newton's work threshold.  A case whose
    pseudo-step matrix LAPACK finds singular is solved again by the numpy reference from its
    start (which takes a least-squares step there)."""
    C, n = alpha.shape
    g0, a0 = g.copy(), alpha.copy()
    g, alpha = np.ascontiguousarray(g), np.ascontiguousarray(alpha)
    V, cl, dcl, gamma = np.zeros((C, n, 3)), np.zeros((C, n)), np.zeros((C, n)), np.zeros((C, n))
    res, its, singular = np.zeros(C), np.zeros(C, dtype=np.int64), np.zeros(C, dtype=bool)
    knobs = (step, switch, budget, patience)
    arguments, rest = _transient_inputs(
        system, g, alpha, ev.v_fixed, ev.A, ev.scale, ev.v_ref, tolerance, knobs, ev.shift, ev.memory
    )
    outputs = (V, cl, dcl, gamma, res, its, singular)
    await_compiled(kernels.transient_batch)  # a first run's child compiling it (`compile_beside`)
    parts = threads() if parallel_worth(C * (2 * n) ** 3, NEWTON_PARALLEL_WORK) else 1

    def part(mask: np.ndarray) -> Callable[[], Any]:
        return lambda: kernels.transient_batch(*arguments, mask, *outputs, *rest)

    masks = []
    for share in shares(C, parts):
        mask = np.zeros(C, dtype=bool)
        mask[share] = True
        masks.append(mask)
    in_threads([part(mask) for mask in masks])
    its = its.astype(int)
    if singular.any():  # the numpy reference from the start; the steps of both are counted
        rows = np.nonzero(singular)[0]
        sub = Evaluator(
            system,
            ev.v_fixed[rows],
            ev.A[rows],
            ev.v_ref[rows],
            None if ev.memory is None else ev.memory.take(rows),
            shift=None if ev.shift is None else ev.shift[rows],
        )
        again = _transient_numpy(sub, system, g0[rows], a0[rows], tolerance, step, switch, budget, patience)
        gamma[rows], alpha[rows], V[rows] = again.circulation, again.alpha_eff, again.velocity
        cl[rows], dcl[rows], res[rows] = again.lift_coefficient, again.lift_slope, again.residual
        its[rows] += again.iterations
    return LiftingLineSolution(gamma, alpha, cl, dcl, V, res <= tolerance, res, its)
