"""The regularised stall model: spanwise smoothing of the circulation past the stall.

With ``stall_model = "regularised"`` (docs/theory.md section 2) the lifting line's
F1 (`tunnel.aero.lifting_line`) carries the term, and F2's own induced angle carries it
divided by pi c |V_N| (`tunnel.aero.lifting_line.Evaluator._smoothed`),

    - mu_i (D Gamma)_i,   mu_i = k c_i^2 m_i,   m_i = max(0, -dcl_i/dalpha, -s_i),

s_i the secant slope from the section's stall point past either stall (`stall_slope`),
D the finite-volume second difference over the panel's real spanwise neighbours
(`spanwise_neighbours`: zero flux across a free tip), k = `SMOOTHING_K`.  With
separation memory the coefficient is a state of the step (`memory_coefficient`).
The compiled Newton carries the same formulas (`tunnel.aero.kernels._compiled_newton`).  ``system``
below is a `tunnel.aero.lifting_line.PanelSystem`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from tunnel.aero.dynamic_stall import SeparationLag
    from tunnel.aero.geometry import Lattice
    from tunnel.aero.lifting_line import PanelSystem
    from tunnel.sections.tables import SectionSet

TWO_PI = 2.0 * np.pi

#: The stall models: the paper's lifting line, the one regularised on the chord (a smoothing of
#: the circulation), and the one whose separation spreads along the span over a chord (`spread_lift`).
STALL_MODELS = ("paper", "regularised", "spread")

#: Smoothing coefficient k of the regularised model, mu = k c^2 m (m the post-stall slope, `stall_slope`)
#: (the implicit smoothing of Li, Gaunaa, Pirrung & Lonbaek as implemented in the
#: Vortex Step Method, k = 0.035, with the area taken as the local chord squared;
#: docs/theory.md section 2).
SMOOTHING_K = 0.035

#: The spread model's Gaussian: its standard deviation in local chords (docs/theory.md section 2,
#: "The separation spread over a chord").  The lifting line is a theory of spanwise variations
#: long against the chord; at sigma = c/2 the Gaussian passes a wave of 4 chords at 73 %, cuts one
#: of 2 chords to 29 % and one of a chord to 0.7 %: the separated flow is not resolved below the
#: chord, the scale of the separated region itself.
SPREAD_SIGMA_CHORDS = 0.5


#: A panel within this of its section's stall angle is at the stall: the retries of a step guess
#: it past the stall, the branch search flips it attached (`tunnel.aero.recovery`), and a guess
#: with every panel further inside its stalls is one of attached flow (`clear_of_stall`).
AT_STALL_MARGIN = math.radians(2.0)


def _wrapped(alpha):
    """``alpha`` wrapped to [-pi, pi] as the section lookup wraps it."""
    return alpha - TWO_PI * np.rint(alpha / TWO_PI)


def _beyond(stall, r):
    """Past the positive and past the negative stall angle (``stall``: `stall_points`)."""
    return r > stall[:, 0], r < stall[:, 2]


def stall_points(sections: SectionSet, index: np.ndarray) -> np.ndarray:
    """(n, 4): alpha_stall_pos, cl there, alpha_stall_neg, cl there of each panel's section
    (the extrema of the evaluated curve: the tables' PCHIP has its extrema at knots)."""
    index = np.asarray(index).astype(np.intp)
    a_pos = np.asarray(sections.alpha_stall_pos, dtype=float)[index]
    a_neg = np.asarray(sections.alpha_stall_neg, dtype=float)[index]
    cl_pos = sections.evaluate(index, a_pos)[0]
    cl_neg = sections.evaluate(index, a_neg)[0]
    return np.ascontiguousarray(np.stack([a_pos, cl_pos, a_neg, cl_neg], axis=1))


def stall_slope(
    stall: np.ndarray, alpha: np.ndarray, cl: np.ndarray, dcl: np.ndarray, d2: np.ndarray | float
) -> tuple[np.ndarray, np.ndarray]:
    """The regularised model's post-stall slope m = max(0, -cl', -s) and dm/dalpha.

    s is the slope of the section's secant from its stall point,
    (cl - cl_stall) / (alpha - alpha_stall), beyond the stall on either side
    (0 between the two stalls).  Where the tangent is the steeper (the
    concave drop after cl_max) m is -cl'; past the drop, where the deep-stall
    tangent turns positive again, the secant keeps the term on.  Below the
    stall on both sides and with a positive tangent, m = 0 exactly.
    ``alpha`` is wrapped as the section lookup wraps it.
    """
    r = _wrapped(alpha)
    a_pos, cl_pos, a_neg, cl_neg = (stall[:, k] for k in range(4))
    up, down = _beyond(stall, r)
    ref_a = np.where(up, a_pos, np.where(down, a_neg, 0.0))
    ref_cl = np.where(up, cl_pos, np.where(down, cl_neg, 0.0))
    beyond = up | down
    da = np.where(beyond, r - ref_a, 1.0)
    sec = np.where(beyond, (cl - ref_cl) / da, 0.0)
    dsec = np.where(beyond, (dcl - sec) / da, 0.0)
    tangent = -dcl >= -sec
    m = np.maximum(0.0, np.where(tangent, -dcl, -sec))
    dm = np.where(m > 0.0, np.where(tangent, -d2, -dsec), 0.0)
    return m, dm


def spanwise_neighbours(lattice: Lattice) -> tuple[np.ndarray, np.ndarray]:
    """Each panel's spanwise neighbours and second-difference coefficients.

    Panels are neighbours when they follow each other on the same surface
    (the lattice orders a mirrored surface left tip -> right tip, so the two
    root panels are neighbours across the root; a single surface root -> tip).
    Surfaces are separate.  A tip has no neighbour beyond it: no flux crosses
    a free edge.  The second difference of Gamma at panel i is then the
    finite-volume form sum_s coef[i, s] (Gamma_s - Gamma_i), with
    coef = 1 / (d w_i), d = (w_i + w_s) / 2: for equal widths the usual
    (Gamma_{i+1} - 2 Gamma_i + Gamma_{i-1}) / w^2.  Mirror images have equal
    widths bit for bit, and the two terms are added in either order to the
    same bits, so a mirror-symmetric Gamma gives a mirror-symmetric result.
    """
    n = lattice.n_panels
    w = np.asarray(lattice.width, dtype=float)
    surf = np.asarray(lattice.surface)
    neighbour = np.full((n, 2), -1, dtype=np.int64)
    coef = np.zeros((n, 2))
    for i in range(n):
        for s, j in ((0, i - 1), (1, i + 1)):
            if 0 <= j < n and surf[j] == surf[i]:
                neighbour[i, s] = j
                coef[i, s] = 1.0 / ((0.5 * (w[i] + w[j])) * w[i])
    return neighbour, coef


def smoothing_arguments(system: PanelSystem) -> tuple:
    """The regularised model's constants as the compiled Newton takes them: k, c^2,
    neighbours, coefficients."""
    assert system.chord2 is not None and system.stall is not None  # set with the regularised model
    return (
        float(system.smoothing),
        np.ascontiguousarray(np.concatenate([system.chord2[:, None], system.stall], axis=1), dtype=float),
        np.ascontiguousarray(system.neighbour, dtype=np.int64),
        np.ascontiguousarray(system.neighbour_coef, dtype=float),
    )


def smoothing_coefficient(
    system: PanelSystem, alpha: np.ndarray, cl: np.ndarray, dcl: np.ndarray, derivative: bool = True
) -> tuple[np.ndarray, np.ndarray | None]:
    """mu = k c^2 m and d mu / d alpha, m the post-stall slope (`stall_slope`).
    ``derivative=False`` (the residual's case): mu only, without the section curvature
    lookup that only d mu / d alpha needs (the second value is then None)."""
    assert system.chord2 is not None and system.stall is not None  # set with the regularised model
    d2 = system.sections.curvature(system.section, alpha) if derivative else 0.0
    m, dm = stall_slope(system.stall, alpha, cl, dcl, d2)
    return system.smoothing * system.chord2 * m, (system.smoothing * system.chord2 * dm if derivative else None)


def memory_coefficient(
    system: PanelSystem,
    lag: SeparationLag | None,
    alpha_old: np.ndarray,
    ds: np.ndarray,
    mu_old: np.ndarray | None = None,
) -> np.ndarray | None:
    """With separation memory, the smoothing coefficient of a step (C, n), or None for the
    paper model: a state of the separated flow like f.  It relaxes with the separation
    lag ``lag`` over the step of ``ds`` chords (`SeparationLag.relax`) from ``mu_old``,
    the previous step's, towards `smoothing_coefficient` at the angles before the step,
    ``alpha_old`` (without ``mu_old``: that value itself, a section held at its angle).
    Held attitudes settle on mu = k c^2 m(alpha), the coefficient without memory
    (docs/theory.md section 2)."""
    if system.smoothing <= 0.0:
        return None
    cl_old, dcl_old, _, _ = system.sections.evaluate(system.section, alpha_old)
    target = smoothing_coefficient(system, alpha_old, cl_old, dcl_old, derivative=False)[0]
    if mu_old is None:
        return target
    assert lag is not None  # a previous step's coefficient exists only with memory
    return lag.relax(mu_old, target, ds, system.section)


class SeparationSpread:
    """The spread model's constants: each panel's Gaussian weights over its surface, in an
    order that mirror images share, the same weights as a dense matrix, Kirchhoff's
    separation point of every section and its value at the two stalls.

    order : (n, n) int, row i: the panels in the order of their distance from panel i (3-D,
        between mid-spans), the inboard one first at equal distances, then the other surfaces'
    weight : (n, n) the normalised weights in that order, w_j exp(-d^2 / (2 sigma_i^2)),
        sigma_i = SPREAD_SIGMA_CHORDS c_i, w_j the panel width; 0 on other surfaces
    kernel : (n, n) the same weights by panel (kernel[i, order[i, k]] = weight[i, k])
    kirchhoff : `tunnel.aero.dynamic_stall.KirchhoffSections`
    f_stall : (n, 2) f_st at the positive and the negative stall angle of each panel's section

    Sums over a row are taken in ``order``: mirror images then add the same numbers in the
    same order, so a mirror-symmetric state gives mirror-symmetric sums bit for bit.
    """

    def __init__(
        self, lattice: Lattice, sections: SectionSet, stall: np.ndarray, sigma_chords: float | None = None
    ) -> None:
        from tunnel.aero.dynamic_stall import KirchhoffSections

        sigma_chords = SPREAD_SIGMA_CHORDS if sigma_chords is None else sigma_chords
        mid = np.asarray(lattice.midpoint, dtype=float)
        surf = np.asarray(lattice.surface)
        width = np.asarray(lattice.width, dtype=float)
        chord = np.asarray(lattice.chord, dtype=float)
        n = len(surf)
        order = np.zeros((n, n), dtype=np.int64)
        weight = np.zeros((n, n))
        for i in range(n):
            same = surf == surf[i]
            dist = np.linalg.norm(mid - mid[i], axis=1)
            outboard = np.sign(mid[i, 1]) * (mid[:, 1] - mid[i, 1]) > 0.0
            # this surface nearest first (inboard first at equal distance), then the others
            order[i] = np.lexsort((outboard, dist, ~same))
            d = dist[order[i]]
            g = np.where(same[order[i]], width[order[i]] * np.exp(-0.5 * (d / (sigma_chords * chord[i])) ** 2), 0.0)
            weight[i] = g / np.sum(g)
        kernel = np.zeros((n, n))
        np.put_along_axis(kernel, order, weight, axis=1)
        self.order, self.weight, self.kernel = order, weight, kernel
        self.kirchhoff = KirchhoffSections(sections)
        index = np.asarray(lattice.section)
        self.f_stall = np.stack(
            [self.kirchhoff.static(index, stall[:, 0]).f, self.kirchhoff.static(index, stall[:, 2]).f], axis=1
        )


def past_stall(system: PanelSystem, alpha: np.ndarray) -> np.ndarray:
    """Panels past either stall angle of their section (``alpha`` wrapped as the lookup wraps it):
    those whose side of the stalls (`regimes`) is not 0."""
    return regimes(system, alpha) != 0


def clear_of_stall(system: PanelSystem, alpha: np.ndarray) -> np.ndarray:
    """(C,) bool: the cases whose every panel lies more than AT_STALL_MARGIN inside both of its
    section's stall angles at ``alpha`` (C, n) (wrapped as the lookup wraps it): attached flow,
    away from the stall, where the step's solution is the one attached solution."""
    assert system.stall is not None  # every system's (`PanelSystem.build`)
    r = _wrapped(alpha)
    return np.all((r < system.stall[:, 0] - AT_STALL_MARGIN) & (r > system.stall[:, 2] + AT_STALL_MARGIN), axis=-1)


def regimes(system: PanelSystem, alpha: np.ndarray) -> np.ndarray:
    """Each panel's side of its section's stalls at ``alpha`` (C, n): int8, +1 past the
    positive stall, -1 past the negative one, 0 between (the spread model's deficit is
    0 there and its formula changes at each stall: `spread_lift`)."""
    up, down = _beyond(system.stall, _wrapped(alpha))
    return up.astype(np.int8) - down.astype(np.int8)


def _shared_deficit(system, alpha, regime=None):
    """Kirchhoff's static quantities at ``alpha`` (C, n), the slope of the separation deficit
    d' (0 between the two stalls) and the separation point's departure from the static one,
    d - G d (`spread_lift`; row sums in the mirror-invariant order of `SeparationSpread`).
    ``regime`` (C, n) (`regimes`): each panel's side of its stalls held fixed instead of
    taken from ``alpha`` (the deficit's formula then continues smoothly across the stall)."""
    sp = system.spread
    r = _wrapped(alpha)
    st = sp.kirchhoff.static(system.section, r)
    if regime is None:
        up, down = _beyond(system.stall, r)
    else:
        up, down = regime > 0, regime < 0
    beyond = up | down
    d = np.where(beyond, np.where(up, sp.f_stall[:, 0], sp.f_stall[:, 1]) - st.f, 0.0)
    dd = np.where(beyond, -st.df, 0.0)
    return st, dd, d - np.sum(sp.weight * np.take(d, sp.order, axis=-1), axis=-1)


def spread_separation(system: PanelSystem, alpha: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The spread model's separation point at the angles ``alpha`` (C, n),
    u_i = f_st(alpha_i) + d_i - (G d)_i (`spread_lift`), and its derivatives:
    du_i / dalpha_j = own_i delta_ij - G_ij d'_j with own = f_st' + d' (0 past a stall, where the
    section's own deficit cancels its f_st'; f_st' between the stalls).

    Returns u, own and d' (C, n).  Where no panel is past a stall, u is f_st bit for bit.
    This is the static target of the separation lag with memory (`tunnel.aero.dynamic_stall.SeparationLag`):
    a section held at its angle settles on the spread model's static separation point.
    """
    st, dd, lag = _shared_deficit(system, alpha)
    return st.f + lag, st.df + dd, dd


class SharedSeparation:
    """The spread model's separation point as the separation lag's input
    (`tunnel.aero.dynamic_stall.SeparationLag.step`): called with angles (C, n) it returns
    `spread_separation` of them; ``kernel`` is the Gaussian by panel (`SeparationSpread`)."""

    def __init__(self, system: PanelSystem) -> None:
        self.system = system
        assert system.spread is not None  # the spread model's
        self.kernel = system.spread.kernel

    def __call__(self, alpha):
        return spread_separation(self.system, alpha)


def spread_lift(
    system: PanelSystem, alpha: np.ndarray, matrix: bool = False, regime: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The spread model's section lift at the angles ``alpha`` (C, n) and its derivative.

    The separation deficit past the stall, d_j = f_st(alpha_stall) - f_st(alpha_j) (the
    separation point's fall from its value at the stall, 0 between the two stalls), is
    shared over the span: each section's separation point is f_st(alpha_i) + d_i - (G d)_i,
    G the Gaussian of `SeparationSpread`, and its lift Kirchhoff's at that point,

        cl_i = cl_st(alpha_i) + (d_i - (G d)_i) delta(alpha_i),   delta = cl_inv - cl_fs,

    (`tunnel.aero.dynamic_stall.KirchhoffSections.lift`).  The section's own angle still sets its
    lift at a fixed separation point (a positive slope); only the separation is shared.
    Where no panel is past a stall, d = 0 and cl is the table's bit for bit.

    Returns cl and d cl_i / d alpha_i (C, n); with ``matrix``: cl and d cl_i / d alpha_j (C, n, n).
    ``regime`` (C, n): each panel's side of its stalls held fixed (`regimes`), for the
    solve that steps over the deficit's kink at the stall (`tunnel.aero.recovery.fixed_regimes`);
    None: from ``alpha``.
    """
    sp = system.spread
    assert sp is not None  # the spread model's
    st, dd, lag = _shared_deficit(system, alpha, regime)
    cl = st.cl + lag * st.delta
    own = st.dcl + lag * st.ddelta + dd * st.delta
    if not matrix:
        return cl, own - st.delta * np.diagonal(sp.kernel) * dd
    D = -(st.delta[..., :, None] * sp.kernel * dd[..., None, :])
    idx = np.arange(alpha.shape[-1])
    D[..., idx, idx] += own
    return cl, D
