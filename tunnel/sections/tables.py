"""Two-dimensional section characteristics over the full circle of incidence.

A `Section` is a tabulated, 2 pi-periodic curve of lift, drag and
quarter-chord pitching moment coefficients against the section angle of
attack; a `SectionSet` evaluates many sections in one vectorised call for the
nonlinear lifting-line solver, which needs ``cl`` and its exact derivative
``dcl/dalpha`` (Newton) at any real angle.  Section tables are read from and
written to CSV files by `tunnel.sections.files`; they are *built* (from summary
values, a polar or an airfoil) by `tunnel.sections.builder`; several tables of one
section at different Reynolds numbers are a `tunnel.sections.reynolds.ReynoldsSection`.

Angles are radians in `Section` and `SectionSet`, degrees (``*_deg``) in CSV
files.  Importing this module loads numpy only; scipy is imported when a
`SectionSet` is built.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "GRID_STEP_DEG",
    "pchip",
    "Section",
    "SectionSet",
]

#: Step of the common uniform grid every section is resampled onto [deg].
GRID_STEP_DEG = 0.25
#: Grid intervals on 0..pi (180 / 0.25), and the grid step [rad], of every resampled table.
TABLE_POINTS = 720
TABLE_STEP = math.pi / TABLE_POINTS
_TWO_PI = 2.0 * math.pi
_PAD = 4  # table points padded beyond +-pi for the periodic PCHIP


# --------------------------------------------------------------------------------------------
# Section
# --------------------------------------------------------------------------------------------


def _forward_stall(alpha: np.ndarray, cl: np.ndarray) -> tuple[float, float, float]:
    """Zero-lift, stall and deep-stall angles in the direction of increasing alpha [rad].

    ``alpha``, ``cl`` are a periodic table (first and last rows equal).  Knot
    values only: the PCHIP through the knots has its local extrema exactly at
    knots, so knot extrema are the interpolant's extrema.
    """
    n = alpha.size
    up = np.flatnonzero((cl[:-1] < 0.0) & (cl[1:] >= 0.0))
    if up.size:
        a0 = alpha[up + 1] - cl[up + 1] * (alpha[up + 1] - alpha[up]) / (cl[up + 1] - cl[up])
        a0 = a0[np.abs(a0) < 0.5 * math.pi]
    if not up.size or not a0.size:
        raise ValueError("cl: no zero-lift angle (cl crossing zero upward between -90 and 90 deg)")
    alpha_l0 = float(a0[np.argmin(np.abs(a0))])

    # periodic neighbours: the row at +180 is the row at -180
    prev = np.concatenate((cl[n - 2 : n - 1], cl[:-1]))
    nxt = np.concatenate((cl[1:], cl[1:2]))
    is_max = (cl >= prev) & (cl > nxt)
    is_min = (cl < prev) & (cl <= nxt)

    k = np.flatnonzero(is_max & (alpha > alpha_l0))
    if not k.size:
        raise ValueError("cl: no local maximum (stall) between the zero-lift angle and 180 deg")
    stall = float(alpha[k[0]])
    k = np.flatnonzero(is_min & (alpha > stall) & (alpha <= stall + math.radians(40.0)))
    deep = float(alpha[k[0]]) if k.size else stall + math.radians(10.0)
    return alpha_l0, stall, deep


@dataclass(frozen=True, slots=True, eq=False)
class Section:
    """A two-dimensional section: cl, cd, cm against alpha over the full circle.

    Parameters
    ----------
    name : str
        Label (the specimen's section name).
    alpha : ndarray, shape (n,)
        Knots [rad], strictly increasing from exactly -pi to exactly pi.
    cl, cd, cm : ndarray, shape (n,)
        Lift, drag and quarter-chord pitching-moment coefficients at the knots
        [-]; cm positive nose up.  The table is periodic with period 2 pi:
        the row at +pi must equal the row at -pi.
    source : str
        Where the numbers come from (the CSV header comment lines).

    Attributes
    ----------
    alpha_zero_lift : float
        Zero-lift angle [rad]: the upward zero crossing of cl nearest to 0
        (linear interpolation between knots).
    alpha_stall_pos : float
        Positive stall [rad]: the angle of the first local maximum of cl
        above the zero-lift angle (cl_max).
    alpha_stall_neg : float
        Negative stall [rad]: the angle of the first local minimum of cl
        below the zero-lift angle (cl_min).
    alpha_deep_pos : float
        An angle well past the positive stall [rad], the nonlinear solver's
        starting guess for a stalled panel: the first local minimum of cl
        after ``alpha_stall_pos`` (the end of the negative-slope post-stall
        region), or ``alpha_stall_pos + 10 deg`` if there is none within
        40 deg of the stall.
    alpha_deep_neg : float
        The same below the negative stall [rad]: the first local maximum of
        cl before ``alpha_stall_neg`` within 40 deg, else
        ``alpha_stall_neg - 10 deg``.

    Notes
    -----
    The derived angles are computed from the knots in ``__post_init__``.
    Extrema of a plateau are taken where the slope changes sign (the stall at
    the last knot of a flat top, the deep angle at the first knot of a flat
    bottom).  Sections compare by identity (their fields are arrays).
    """

    name: str
    alpha: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    source: str
    alpha_zero_lift: float = field(init=False)
    alpha_stall_pos: float = field(init=False)
    alpha_stall_neg: float = field(init=False)
    alpha_deep_pos: float = field(init=False)
    alpha_deep_neg: float = field(init=False)
    _evaluator: object = field(init=False, default=None, repr=False)

    def __post_init__(self) -> None:
        n = None
        for key in ("alpha", "cl", "cd", "cm"):
            a = np.array(getattr(self, key), dtype=float)
            if a.ndim != 1:
                raise ValueError(f"{key}: must be one-dimensional (got shape {a.shape})")
            if n is None:
                n = a.size
                if n < 3:
                    raise ValueError(f"alpha: need at least 3 knots (got {n})")
            elif a.size != n:
                raise ValueError(f"{key}: {n} knots need {n} values (got {a.size})")
            if not np.all(np.isfinite(a)):
                raise ValueError(f"{key}: non-finite value at knot {int(np.flatnonzero(~np.isfinite(a))[0])}")
            a.flags.writeable = False
            object.__setattr__(self, key, a)
        alpha = self.alpha
        if np.any(np.diff(alpha) <= 0.0):
            raise ValueError("alpha: knots must increase strictly")
        if alpha[0] != -math.pi or alpha[-1] != math.pi:
            raise ValueError(
                f"alpha: table covers {math.degrees(alpha[0]):g}..{math.degrees(alpha[-1]):g} deg, "
                "needs exactly -180..180"
            )
        for key in ("cl", "cd", "cm"):
            v = getattr(self, key)
            if v[0] != v[-1]:
                raise ValueError(
                    f"{key}: rows at -180 and 180 deg differ ({v[0]:g} vs {v[-1]:g}); the table is periodic"
                )
        alpha_l0, stall_pos, deep_pos = _forward_stall(alpha, self.cl)
        _, stall_neg, deep_neg = _forward_stall(-alpha[::-1], -self.cl[::-1])
        object.__setattr__(self, "alpha_zero_lift", alpha_l0)
        object.__setattr__(self, "alpha_stall_pos", stall_pos)
        object.__setattr__(self, "alpha_deep_pos", deep_pos)
        object.__setattr__(self, "alpha_stall_neg", -stall_neg)
        object.__setattr__(self, "alpha_deep_neg", -deep_neg)

    def __reduce__(self):
        # rebuild from the table (derived angles recomputed, evaluation cache not pickled)
        return (Section, (self.name, self.alpha, self.cl, self.cd, self.cm, self.source))

    def evaluate(self, alpha) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """cl, dcl/dalpha [1/rad], cd, cm at ``alpha`` [rad] (any shape, any real value).

        Identical, bit for bit, to ``SectionSet([self]).evaluate(0, alpha)``
        and to this section's entries in any other `SectionSet`.
        """
        ev = self._evaluator
        if ev is None:
            ev = SectionSet([self])
            object.__setattr__(self, "_evaluator", ev)
        return ev.evaluate(0, alpha)


# --------------------------------------------------------------------------------------------
# SectionSet: vectorised evaluation
# --------------------------------------------------------------------------------------------


def _periodic_pad(alpha: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Extend a periodic table by ``_PAD`` knots beyond each end."""
    n = alpha.size
    p = min(_PAD, n - 2)
    xa = np.concatenate((alpha[n - 1 - p : n - 1] - _TWO_PI, alpha, alpha[1 : p + 1] + _TWO_PI))
    ya = np.concatenate((y[n - 1 - p : n - 1], y, y[1 : p + 1]))
    return xa, ya


def pchip(x: np.ndarray, y: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Value and slope at ``t`` of the shape-preserving piecewise cubic through (x, y).

    Fritsch & Butland (1984) slopes, the weighted harmonic mean of the adjacent
    secants (zero where they differ in sign), with the one-sided three-point
    end slopes of Fritsch & Carlson: the interpolant of
    `scipy.interpolate.PchipInterpolator` (a test checks it), written out so
    that building a section does not import scipy (start-up time).
    """
    h = np.diff(x)
    delta = np.diff(y) / h
    d = np.zeros_like(y)
    w1 = 2 * h[1:] + h[:-1]
    w2 = h[1:] + 2 * h[:-1]
    same = (np.sign(delta[:-1]) * np.sign(delta[1:])) > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        mean = (w1 + w2) / (w1 / delta[:-1] + w2 / delta[1:])
    d[1:-1] = np.where(same, mean, 0.0)
    for end, (h0, h1, m0, m1) in ((0, (h[0], h[1], delta[0], delta[1])), (-1, (h[-1], h[-2], delta[-1], delta[-2]))):
        e = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
        if np.sign(e) != np.sign(m0):
            e = 0.0
        elif np.sign(m0) != np.sign(m1) and abs(e) > abs(3 * m0):
            e = 3 * m0
        d[end] = e
    k = np.clip(np.searchsorted(x, t, side="right") - 1, 0, len(x) - 2)
    hk = h[k]
    s = (t - x[k]) / hk
    y0, y1, d0, d1 = y[k], y[k + 1], d[k], d[k + 1]
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    value = h00 * y0 + h10 * hk * d0 + h01 * y1 + h11 * hk * d1
    slope = (
        (6 * s**2 - 6 * s) * y0
        + (3 * s**2 - 4 * s + 1) * hk * d0
        + (-6 * s**2 + 6 * s) * y1
        + (3 * s**2 - 2 * s) * hk * d1
    ) / hk
    return value, slope


def _half_coefficients(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Cubic Hermite coefficients on the grid ``0, h, .., pi`` of the PCHIP through (x, y).

    Returns shape (``TABLE_POINTS``, 4): on interval j with local s in [0, 1],
    ``value = c0 + s (c1 + s (c2 + s c3))``.
    """
    nodes = np.arange(TABLE_POINTS + 1) * TABLE_STEP
    f, m = pchip(x, y, nodes)
    m = m * TABLE_STEP
    d = f[1:] - f[:-1]
    c = np.empty((TABLE_POINTS, 4))
    c[:, 0] = f[:-1]
    c[:, 1] = m[:-1]
    c[:, 2] = 3.0 * d - (2.0 * m[:-1] + m[1:])
    c[:, 3] = -2.0 * d + (m[:-1] + m[1:])
    return c


def _section_coefficients(s: Section) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Coefficients (2 * ``TABLE_POINTS``, 4) of cl, cd, cm for one section.

    Rows ``0 .. N-1`` hold alpha in [0, pi]; rows ``N .. 2N-1`` hold the
    mirrored half in t = -alpha in [0, pi] with cl and cm negated (cd as is),
    so that evaluation is ``f(alpha) = sign * f_t(|alpha|)``.  For an exactly
    odd table the two halves are bit-identical, which makes the evaluated cl
    and cm exactly odd and cd exactly even.
    """
    out = []
    for y, odd in ((s.cl, True), (s.cd, False), (s.cm, True)):
        xa, ya = _periodic_pad(s.alpha, y)
        pos = _half_coefficients(xa, ya)
        neg = _half_coefficients(-xa[::-1], -ya[::-1] if odd else ya[::-1])
        out.append(np.concatenate((pos, neg)))
    return tuple(out)


class SectionSet:
    """Several sections evaluated together, element by element.

    Every section is resampled once onto one common uniform grid of
    ``GRID_STEP_DEG`` as a cubic Hermite spline carrying the values and
    slopes of the shape-preserving PCHIP (`scipy.interpolate.PchipInterpolator`)
    through its table, built periodic by padding the table beyond +-pi.
    Where the table knots lie on the grid (the product's 1-deg tables) the
    Hermite spline reproduces the PCHIP exactly.  Evaluation is index
    arithmetic on the coefficient arrays: no search, no loop over sections.

    Parameters
    ----------
    sections : sequence of Section
        Indexed 0 .. n-1 in this order.

    Attributes
    ----------
    sections : tuple of Section
    names : tuple of str
    coef_cl, coef_cd, coef_cm : ndarray, shape (n_sections, 2 * 720, 4)
        Hermite coefficients in the local coordinate s in [0, 1] of each
        0.25-deg interval: rows 0..719 for alpha in [0, pi], rows
        720..1439 for -alpha in [0, pi] with cl and cm negated.
    rows : ndarray, shape (n_sections * 2 * 720, 15)
        One row per interval, for the compiled lookups: cl c0..c3, dcl/dalpha
        d0..d2 [1/rad], cd c0..c3, cm c0..c3.
    alpha_zero_lift, alpha_stall_pos, alpha_stall_neg, alpha_deep_pos, alpha_deep_neg : ndarray, shape (n_sections,)
        The sections' derived angles [rad] (see `Section`).
    """

    # the derived angles, set in __init__ by name (declared here for the type check)
    alpha_zero_lift: np.ndarray
    alpha_stall_pos: np.ndarray
    alpha_stall_neg: np.ndarray
    alpha_deep_pos: np.ndarray
    alpha_deep_neg: np.ndarray

    def __init__(self, sections: Sequence[Section]):
        self.sections = tuple(sections)
        if not self.sections:
            raise ValueError("sections: a SectionSet needs at least one section")
        for i, s in enumerate(self.sections):
            if not isinstance(s, Section):
                raise TypeError(f"sections[{i}]: expected a Section (got {type(s).__name__})")
        self.names = tuple(s.name for s in self.sections)
        coefs = [_section_coefficients(s) for s in self.sections]
        self.coef_cl = np.stack([c[0] for c in coefs])
        self.coef_cd = np.stack([c[1] for c in coefs])
        self.coef_cm = np.stack([c[2] for c in coefs])
        for a in (self.coef_cl, self.coef_cd, self.coef_cm):
            a.flags.writeable = False
        # one gather-friendly row per interval: cl c0..c3, dcl/dalpha d0..d2 [1/rad],
        # cd c0..c3, cm c0..c3, shape (n_sections * 2N, 15)
        cl = self.coef_cl.reshape(-1, 4)
        self.rows = np.ascontiguousarray(
            np.concatenate(
                (
                    cl,
                    cl[:, 1:] * np.array([1.0, 2.0, 3.0]) / TABLE_STEP,
                    self.coef_cd.reshape(-1, 4),
                    self.coef_cm.reshape(-1, 4),
                ),
                axis=1,
            )
        )
        for key in ("alpha_zero_lift", "alpha_stall_pos", "alpha_stall_neg", "alpha_deep_pos", "alpha_deep_neg"):
            setattr(self, key, np.array([getattr(s, key) for s in self.sections]))

    def __len__(self) -> int:
        return len(self.sections)

    def index_of(self, name: str) -> int:
        """Index of the first section called ``name``."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(name) from None

    def evaluate(self, index, alpha) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Section coefficients at any angles.

        Parameters
        ----------
        index : int or int array
            Which section, broadcastable with ``alpha``.
        alpha : float or array
            Angle of attack [rad], any real value (wrapped periodically);
            non-finite input gives NaN.

        Returns
        -------
        cl, dcl_dalpha, cd, cm : ndarray, the broadcast shape
            ``dcl_dalpha`` [1/rad] is the exact derivative of the evaluated
            (piecewise cubic, C1) cl.

        Notes
        -----
        Only +, -, *, /, floor, rint and abs act on the input, elementwise, so
        the same value gives bit-identical output wherever it sits in the
        array.  The wrap ``r = alpha - 2 pi rint(alpha / 2 pi)`` and the
        evaluation on ``|r|`` are exactly symmetric under alpha -> -alpha.
        """
        c, s, neg, finite = self._locate(index, alpha)
        cl_t = c[..., 0] + s * (c[..., 1] + s * (c[..., 2] + s * c[..., 3]))
        dcl = c[..., 4] + s * (c[..., 5] + s * c[..., 6])
        cd = c[..., 7] + s * (c[..., 8] + s * (c[..., 9] + s * c[..., 10]))
        cm_t = c[..., 11] + s * (c[..., 12] + s * (c[..., 13] + s * c[..., 14]))
        cl = np.where(neg, -cl_t, cl_t)
        cm = np.where(neg, -cm_t, cm_t)
        if not np.all(finite):
            cl, dcl, cd, cm = (np.where(finite, v, np.nan) for v in (cl, dcl, cd, cm))
        return np.asarray(cl), np.asarray(dcl), np.asarray(cd), np.asarray(cm)

    def curvature(self, index, alpha) -> np.ndarray:
        """d2 cl / d alpha2 [1/rad^2] of the evaluated curves: the exact derivative of
        `evaluate`'s dcl/dalpha on the same interval (one-sided at a knot, where the C1
        spline's curvature jumps); non-finite input gives NaN."""
        c, s, neg, finite = self._locate(index, alpha)
        d2 = (c[..., 5] + 2.0 * s * c[..., 6]) / TABLE_STEP
        d2 = np.where(neg, -d2, d2)
        return np.asarray(d2 if np.all(finite) else np.where(finite, d2, np.nan))

    def _locate(self, index, alpha):
        """The table row of each (index, alpha), the position s in its interval, the sign
        (alpha < 0 evaluates the mirrored curve) and whether alpha is finite."""
        alpha = np.asarray(alpha, dtype=float)
        index = np.asarray(index)
        if index.dtype.kind not in "iu":
            raise TypeError(f"index: expected integers (got dtype {index.dtype})")
        alpha, index = np.broadcast_arrays(alpha, index)
        if index.size and (index.min() < 0 or index.max() >= len(self.sections)):
            raise IndexError(f"index: out of range 0..{len(self.sections) - 1}")
        with np.errstate(invalid="ignore"):
            r = alpha - _TWO_PI * np.rint(alpha / _TWO_PI)
        finite = np.isfinite(r)
        x = np.where(finite, np.abs(r), 0.0)
        u = x / TABLE_STEP
        j = np.minimum(np.floor(u), TABLE_POINTS - 1)
        s = u - j
        neg = r < 0.0
        row = index.astype(np.intp) * (2 * TABLE_POINTS) + neg * TABLE_POINTS + j.astype(np.intp)
        return self.rows[row], s, neg, finite  # rows: (..., 15)
