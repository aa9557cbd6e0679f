"""Separation with memory: a one-state dynamic-stall model per section.

The state of each section is its trailing-edge separation point f (1: the
flow attached to the trailing edge, 0: fully separated).  Its static value
comes from the section table by Kirchhoff's flat-plate relation,

    cl_st(alpha) = cl_alpha (alpha - alpha_0) ((1 + sqrt f_st) / 2)^2,

inverted for f_st (Hansen, Gaunaa & Madsen, Risoe-R-1354, 2004).  The
dynamic f lags behind it with Goman & Khrabrov's one-state equation
(J. Aircraft 31(5), 1994),

    tau1 df/ds + f = f_st(alpha - tau2 dalpha/ds),

s the distance travelled in chords (s = V t / c).  The section lift at a
separation point f is Hansen, Gaunaa & Madsen's interpolation between the
fully attached (inviscid) and the fully separated lift, written about the
static curve so that f = f_st returns the table bit for bit:

    cl(alpha, f) = cl_st(alpha) + (f - f_st(alpha)) (cl_inv(alpha) - cl_fs(alpha)),

cl_inv = cl_alpha (alpha - alpha_0), cl_fs the fully separated lift (docs/theory.md,
"Separation with memory").  The time constants are the Hansen-Gaunaa-Madsen
values (`published_time_constants`): the separation lag tau1 = T_f and, as
Goman and Khrabrov's rate term, the pressure lag tau2 = T_p (to first order a
lag by T_p is alpha - T_p dalpha/ds).  A specimen section may state its own
(``tau_separation``, ``tau_pressure`` in semichords: `section_time_constants`);
`SeparationLag` then holds one pair per section.

The step is exact for an input that varies linearly over the step
(`lag_step`), so the state at the new time is a function of the new angle
alone once the old state is known: it can be solved together with the new
circulations in the lifting line's Newton iteration, and
`SeparationLag.section_lift` returns the new section cl together with its
total derivative with respect to the new angle (the state's response
included) for the Jacobian.  With tau1 = tau2 = 0 the model is the table.

`SolverOptions.separation = "memory"` puts it in the step (`tunnel.aero.step`,
`StepMemory`): every unsteady step's lifting line takes its section lift
from `SeparationLag.section_lift`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from tunnel.aero import libm
from tunnel.aero.kernels import kirchhoff_static

if TYPE_CHECKING:  # pragma: no cover
    from tunnel.sections.tables import SectionSet

#: Hansen, Gaunaa & Madsen (Risoe-R-1354, 2004): the separation-point lag T_f and the
#: pressure lag T_p in units of the half-chord time c / (2 V) (the flat-plate values
#: collected in the project's reference notes on post-stall models: T_f = 6, T_p = 1.5 to 3; the low
#: end of T_p is taken, the one closest to the model's pressure response being a
#: first-order lag on top of the wake's own lag).
HGM_TF_SEMICHORDS = 6.0
HGM_TP_SEMICHORDS = 1.5

#: `tunnel.aero.options.SolverOptions.separation`: the table's lift ("static") or the lag's ("memory").
SEPARATIONS = ("static", "memory")

#: A section is attached (f_st = 1) where its cl is at least cl_inv less this (round-off
#: of the evaluated table, whose attached range is exactly linear).
ATTACHED_TOL = 1e-12


@dataclass(frozen=True)
class TimeConstants:
    """Goman-Khrabrov time constants in chords travelled (units of c / V).

    tau1 : the separation point's relaxation time
    tau2 : the rate term's delay (the static separation point is taken at alpha - tau2 dalpha/ds)
    """

    tau1: float
    tau2: float

    def __post_init__(self):
        for name in ("tau1", "tau2"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"{name}: must be a finite number >= 0 (got {v!r})")


def published_time_constants() -> TimeConstants:
    """tau1 = T_f = 3 c/V, tau2 = T_p = 0.75 c/V (Hansen, Gaunaa & Madsen 2004, flat plate)."""
    return TimeConstants(0.5 * HGM_TF_SEMICHORDS, 0.5 * HGM_TP_SEMICHORDS)


def section_time_constants(tau_separation: float | None = None, tau_pressure: float | None = None) -> TimeConstants:
    """The time constants of a section that states them in semichords (a specimen's
    ``[sections.NAME]`` keys ``tau_separation`` and ``tau_pressure``, units of c / (2 V)).

    Parameters
    ----------
    tau_separation : float or None
        The separation-point lag T_f [semichords]; None: `published_time_constants`'s
        (`HGM_TF_SEMICHORDS`).
    tau_pressure : float or None
        The pressure lag T_p, taken as Goman and Khrabrov's delay [semichords]; None:
        `published_time_constants`'s (`HGM_TP_SEMICHORDS`).

    Returns
    -------
    TimeConstants
        tau1 = T_f / 2, tau2 = T_p / 2 [chords]; with both None, `published_time_constants`
        bit for bit.
    """
    default = published_time_constants()
    tau1 = default.tau1 if tau_separation is None else 0.5 * float(tau_separation)
    tau2 = default.tau2 if tau_pressure is None else 0.5 * float(tau_pressure)
    return TimeConstants(tau1, tau2)


def lag_step(
    x_old: np.ndarray, u_old: np.ndarray, u_new: np.ndarray, ds: np.ndarray | float, tau: np.ndarray | float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One step of tau dx/ds + x = u(s), exact when u is linear in s over the step.

    Returns (x_new, dx_new/du_old, dx_new/du_new).  tau = 0 gives x_new = u_new
    exactly; for every tau >= 0 and ds > 0 the weights are >= 0 and the step is
    unconditionally stable (|E| < 1).
    """
    x_old, u_old, u_new = (np.asarray(v, dtype=float) for v in (x_old, u_old, u_new))
    ds = np.asarray(ds, dtype=float)
    tau = np.asarray(tau, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        h = ds / tau
        e = libm.exp(-h)
        one_minus_e = -libm.expm1(-h)
        # beta = 1 - (1 - e) / h: the weight of the input's change over the step
        beta = np.where(h > 1e-4, 1.0 - one_minus_e / h, h * (0.5 - h / 6.0))
    e = np.where(tau > 0.0, e, 0.0)
    one_minus_e = np.where(tau > 0.0, one_minus_e, 1.0)
    beta = np.where(tau > 0.0, beta, 1.0)
    w_old = one_minus_e - beta
    x_new = e * x_old + w_old * u_old + beta * u_new
    return x_new, w_old, beta


@dataclass(frozen=True)
class StaticSeparation:
    """The static quantities of the model at given angles (arrays of one shape).

    f, df : static separation point and d f_st / d alpha [1/rad]
    cl, dcl : the table's lift and its slope [1/rad]
    delta, ddelta : cl_inv - cl_fs, the lift a change of f carries, and its slope [1/rad]
    """

    f: np.ndarray
    df: np.ndarray
    cl: np.ndarray
    dcl: np.ndarray
    delta: np.ndarray
    ddelta: np.ndarray


class KirchhoffSections:
    """Kirchhoff's separation point for every section of a `tunnel.sections.tables.SectionSet`.

    alpha_0 is the zero of the evaluated section curve nearest the table's
    zero-lift angle and cl_alpha the curve's slope there.  With r = cl_st / cl_inv:

    - r >= 1 (the table at or above the attached line, to ATTACHED_TOL): f_st = 1,
      cl_fs = cl_inv / 2;
    - 1/4 < r < 1: q = sqrt f_st = 2 sqrt r - 1, cl_fs = cl_inv (1 + 3 q) / (4 (1 + q))
      (Hansen-Gaunaa-Madsen's (cl_st - f cl_inv) / (1 - f), with the common factor
      1 - q cancelled, so it is continuous at f_st = 1);
    - r <= 1/4, or a sign of cl_st opposite to cl_inv: f_st = 0, cl_fs = cl_st.

    The model is one of forward flow: beyond 90 deg from alpha_0 the separation
    point is 0 and a lagging f carries no lift (delta = 0), the lift is the table's.
    """

    def __init__(self, sections: SectionSet) -> None:
        self.sections = sections
        n = len(sections)
        a0 = np.asarray(sections.alpha_zero_lift, dtype=float).copy()
        for i in range(n):
            # the zero of the evaluated curve (the table's is interpolated linearly between knots)
            for _ in range(4):
                cl, dcl, _, _ = sections.evaluate(i, a0[i])
                if dcl > 0.0:
                    a0[i] -= float(cl) / float(dcl)
        self.alpha_0 = a0
        self.cl_alpha = np.array([float(sections.evaluate(i, a0[i])[1]) for i in range(n)])
        if np.any(self.cl_alpha <= 0.0):
            i = int(np.flatnonzero(self.cl_alpha <= 0.0)[0])
            raise ValueError(
                f"section {sections.names[i]!r}: lift slope at zero lift is not positive "
                f"({self.cl_alpha[i]:g} /rad); Kirchhoff's separation point needs an attached range"
            )

    def static(self, index: np.ndarray, alpha: np.ndarray) -> StaticSeparation:
        """f_st, its slope, the table's cl and slope, and delta and its slope at the angles
        ``alpha`` [rad] of the sections ``index`` (broadcast): compiled when available
        (`tunnel.aero.kernels.kirchhoff_static`, the same bits), this numpy code otherwise."""
        out = kirchhoff_static(self.sections, self.alpha_0, self.cl_alpha, ATTACHED_TOL, index, alpha)
        if out is not None:
            return StaticSeparation(*out)
        index = np.asarray(index)
        alpha = np.asarray(alpha, dtype=float)
        alpha, index = np.broadcast_arrays(alpha, index)
        cl, dcl, _, _ = self.sections.evaluate(index, alpha)
        a0 = self.alpha_0[index]
        cla = self.cl_alpha[index]
        x = (alpha - a0 + math.pi) % (2.0 * math.pi) - math.pi  # alpha - alpha_0, wrapped
        forward = np.abs(x) <= 0.5 * math.pi
        cl_inv = cla * x
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(cl_inv != 0.0, cl / cl_inv, 1.0)
            dr = np.where(cl_inv != 0.0, (dcl * cl_inv - cl * cla) / (cl_inv * cl_inv), 0.0)
        # at or above the attached line (to round-off, ATTACHED_TOL in cl, so that the
        # 0/0 of r at alpha_0 does not matter)
        full = forward & ((r >= 1.0) | ((cl - cl_inv) * np.sign(x) >= -ATTACHED_TOL))
        mid = forward & ~full & (r > 0.25) & (r < 1.0)
        sr = np.sqrt(np.where(mid, r, 1.0))
        q = 2.0 * sr - 1.0
        dq = np.where(mid, dr / sr, 0.0)
        f = np.where(full, 1.0, np.where(mid, q * q, 0.0))
        df = np.where(mid, 2.0 * q * dq, 0.0)
        g = (3.0 + q) / (4.0 * (1.0 + q))  # (cl_inv - cl_fs) / cl_inv on the mid range
        dg = -1.0 / (2.0 * (1.0 + q) ** 2)
        delta = np.where(full, 0.5 * cl_inv, np.where(mid, cl_inv * g, cl_inv - cl))
        ddelta = np.where(full, 0.5 * cla, np.where(mid, cla * g + cl_inv * dg * dq, cla - dcl))
        delta = np.where(forward, delta, 0.0)
        ddelta = np.where(forward, ddelta, 0.0)
        return StaticSeparation(f, df, cl, dcl, delta, ddelta)

    def lift(
        self,
        index: np.ndarray,
        alpha: np.ndarray,
        f: np.ndarray,
        df_dalpha: np.ndarray | None = None,
        static: StaticSeparation | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """cl at separation point ``f`` and d cl / d alpha.

        ``df_dalpha``: the derivative of f with respect to alpha (None: f held fixed).
        Written about the static curve, cl_st + (f - f_st) delta and
        cl_st' + (df - f_st') delta + (f - f_st) delta', so that f = f_st with
        df = f_st' returns the table's cl and slope bit for bit.  ``static``: `static` at
        these angles, when the caller has it already.
        """
        st = self.static(index, alpha) if static is None else static
        f = np.asarray(f, dtype=float)
        lag = f - st.f
        df = 0.0 if df_dalpha is None else np.asarray(df_dalpha, dtype=float)
        cl = st.cl + lag * st.delta
        return cl, st.dcl + (df - st.df) * st.delta + lag * st.ddelta


class SeparationLag:
    """The one-state model on a `SectionSet`: advance f with the step, give the section lift.

    Per section (panel) the state is (f, alpha) at the end of the last step.
    ``ds`` is the step's distance travelled in the section's own chords,
    V_N dt / c.

    ``constants``: one `TimeConstants` for every section of the set (None: the published
    ones), or a sequence of one per section.  ``tau1``, ``tau2`` are then arrays with one
    value per section of the set, taken at the ``index`` of every call.
    """

    def __init__(self, sections: SectionSet, constants: TimeConstants | Sequence[TimeConstants] | None = None) -> None:
        self.kirchhoff = KirchhoffSections(sections)
        if constants is None:
            constants = published_time_constants()
        if isinstance(constants, TimeConstants):
            constants = (constants,) * len(sections)
        constants = tuple(constants)
        if len(constants) != len(sections) or not all(isinstance(c, TimeConstants) for c in constants):
            raise ValueError(f"constants: one TimeConstants per section ({len(sections)}), got {len(constants)}")
        self.constants = constants
        self.tau1 = np.array([c.tau1 for c in constants], dtype=float)
        self.tau2 = np.array([c.tau2 for c in constants], dtype=float)

    @property
    def has_memory(self) -> bool:
        """Whether any section lags (tau1 > 0); without, the model is the table's."""
        return bool(np.any(self.tau1 > 0.0))

    def initial_state(self, index: np.ndarray, alpha: np.ndarray) -> np.ndarray:
        """The static separation point: the state of a section held at ``alpha``."""
        return self.kirchhoff.static(index, alpha).f

    def step(
        self,
        index: np.ndarray,
        f_old: np.ndarray,
        alpha_old: np.ndarray,
        alpha_new: np.ndarray,
        ds: np.ndarray,
        spread: Any = None,
        matrix: bool = False,
    ) -> tuple[np.ndarray, np.ndarray]:
        """f at the new step and d f_new / d alpha_new.

        The angle is taken linear over the step (rate (alpha_new - alpha_old) / ds),
        so the input f_st(alpha - tau2 rate) is evaluated at both ends with the
        same rate; `lag_step` is exact for it when it is linear over the step.

        ``spread``: the spread stall model's separation point (`tunnel.aero.stall_model.SharedSeparation`),
        or None.  With it the input is that point at the lagged angles, which depends on every
        panel's angle: the derivative is then d f_new,i / d alpha_new,j (C, n, n) with
        ``matrix``, and its diagonal without.
        """
        tau1, tau2 = self.tau1[index], self.tau2[index]
        alpha_old = np.asarray(alpha_old, dtype=float)
        alpha_new = np.asarray(alpha_new, dtype=float)
        ds = np.asarray(ds, dtype=float)
        if np.any(tau2 > 0.0):  # the input's angles at the step's two ends
            rate = (alpha_new - alpha_old) / ds
            alpha_old, alpha_new = alpha_old - tau2 * rate, alpha_new - tau2 * rate
        c = tau2 / ds
        if spread is not None:
            return self._spread_step(spread, f_old, alpha_old, alpha_new, ds, c, tau1, matrix)
        s_old = self.kirchhoff.static(index, alpha_old)
        s_new = self.kirchhoff.static(index, alpha_new)
        f_new, w_old, w_new = lag_step(f_old, s_old.f, s_new.f, ds, tau1)
        df = w_old * s_old.df * (-c) + w_new * s_new.df * (1.0 - c)
        return f_new, df

    def _spread_step(self, spread, f_old, alpha_old, alpha_new, ds, c, tau1, matrix):
        """`step` with the spread model's separation point as the lag's input: u at the lagged
        angles ``alpha_old``, ``alpha_new`` of the step's two ends, u_i depending on every
        panel's lagged angle through du_i / dalpha_j = own_i delta_ij - G_ij d'_j
        (`tunnel.aero.stall_model.spread_separation`).  The lagged angle alpha_j - tau2 rate_j moves
        with alpha_new,j at -c_j (the step's start) and 1 - c_j (its end), c = tau2 / ds."""
        u_old, own_old, dd_old = spread(alpha_old)
        u_new, own_new, dd_new = spread(alpha_new)
        f_new, w_old, w_new = lag_step(f_old, u_old, u_new, ds, tau1)
        own = w_old * own_old * (-c) + w_new * own_new * (1.0 - c)
        # the shared part: -w_old,i G_ij d'_old,j (-c_j) - w_new,i G_ij d'_new,j (1 - c_j)
        g_old, g_new = dd_old * (-c), dd_new * (1.0 - c)
        kernel = spread.kernel
        if not matrix:
            return f_new, own - np.diagonal(kernel) * (w_old * g_old + w_new * g_new)
        F = -(w_old[..., :, None] * kernel * g_old[..., None, :] + w_new[..., :, None] * kernel * g_new[..., None, :])
        idx = np.arange(F.shape[-1])
        F[..., idx, idx] += own
        return f_new, F

    def relax(
        self, x_old: np.ndarray, target: np.ndarray, ds: np.ndarray, index: np.ndarray | None = None
    ) -> np.ndarray:
        """A quantity of the separated flow advanced over a step of ``ds`` chords with the
        separation lag tau1, towards ``target`` held over the step: the same lag as f's,
        x_new = e x_old + (1 - e) target, e = exp(-ds / tau1) (``target`` itself for tau1 = 0).
        ``index``: each panel's section (None: every section has the same tau1)."""
        if index is None:
            if np.any(self.tau1 != self.tau1[0]):
                raise ValueError("relax: the sections' tau1 differ; give each panel's section index")
            tau1 = self.tau1[0]
        else:
            tau1 = self.tau1[index]
        return lag_step(x_old, target, target, ds, tau1)[0]

    def section_lift(
        self,
        index: np.ndarray,
        f_old: np.ndarray,
        alpha_old: np.ndarray,
        alpha_new: np.ndarray,
        ds: np.ndarray,
        spread: Any = None,
        matrix: bool = False,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(cl, d cl / d alpha_new, f_new) at the new step: the lift of the state advanced
        with the step, and its total derivative (the state's response included).
        ``spread``, ``matrix``: as `step`; with ``matrix`` the derivative is
        d cl_i / d alpha_new,j (C, n, n)."""
        if not matrix:
            f_new, df = self.step(index, f_old, alpha_old, alpha_new, ds, spread)
            cl, dcl = self.kirchhoff.lift(index, alpha_new, f_new, df)
            return cl, dcl, f_new
        f_new, F = self.step(index, f_old, alpha_old, alpha_new, ds, spread, matrix=True)
        idx = np.arange(F.shape[-1])
        st = self.kirchhoff.static(index, alpha_new)
        cl, dcl = self.kirchhoff.lift(index, alpha_new, f_new, F[..., idx, idx], static=st)
        D = st.delta[..., :, None] * F
        D[..., idx, idx] = dcl
        return cl, D, f_new


@dataclass(frozen=True)
class StepMemory:
    """The separation state of a batch of cases before an unsteady step, for its solve.

    lag : the model (`SeparationLag`); index : (n,) each panel's section
    f_old, alpha_old : (C, n) separation point and effective angle [rad] at the end of the
        previous step
    ds : (C, n) the step's distance travelled in each panel's chords, V dt / c
    mu : (C, n) the regularised model's smoothing coefficient of the step, a constant of
        it (`tunnel.aero.stall_model.memory_coefficient`), or None (the paper model)
    spread : the spread stall model's shared separation point, the lag's input
        (`tunnel.aero.stall_model.SharedSeparation`, `SeparationLag.step`), or None

    `section_lift(alpha_new, sel)` is `SeparationLag.section_lift` of cases ``sel``
    (a slice or index array of the batch), so that the lifting line's Newton
    iteration takes cl and its total derivative from the state advanced with the step.
    """

    lag: SeparationLag
    index: np.ndarray
    f_old: np.ndarray
    alpha_old: np.ndarray
    ds: np.ndarray
    mu: np.ndarray | None = None
    spread: object = None

    def section_lift(
        self, alpha_new: np.ndarray, sel: Any = slice(None), matrix: bool = False
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.lag.section_lift(
            self.index, self.f_old[sel], self.alpha_old[sel], alpha_new, self.ds[sel], self.spread, matrix
        )

    def advance(self, alpha_new: np.ndarray) -> np.ndarray:
        """The separation point at the step's end, at the angles ``alpha_new`` of every case."""
        return self.lag.step(self.index, self.f_old, self.alpha_old, alpha_new, self.ds, self.spread)[0]

    def take(self, rows: np.ndarray) -> StepMemory:
        """The state of cases ``rows`` (an index array: repeated rows are repeated)."""
        return StepMemory(
            self.lag,
            self.index,
            self.f_old[rows],
            self.alpha_old[rows],
            self.ds[rows],
            None if self.mu is None else self.mu[rows],
            self.spread,
        )
