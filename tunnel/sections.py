"""Two-dimensional section characteristics over the full circle of incidence.

A `Section` is a tabulated, 2 pi-periodic curve of lift, drag and
quarter-chord pitching moment coefficients against the section angle of
attack; a `SectionSet` evaluates many sections in one vectorised call for the
nonlinear lifting-line solver, which needs ``cl`` and its exact derivative
``dcl/dalpha`` (Newton) at any real angle.

The module also builds full -180..180 deg tables from the summary values of a
NACA report (`build_section_table`), for sections that have no post-stall
data: a linear lift curve, a C1 rounding to cl_max, a monotone post-stall
drop, Viterna & Corrigan's extrapolation to 90 deg (NASA CP-2230, 1981) and
the flat-plate-like reversed-flow shape of Sheldahl & Klimas' NACA 0015 data
(SAND80-2114, 1981) from 90 to 180 deg.  Formulas and numbers are those of
``/work/shared/reference/sections.md``.

Angles are radians in `Section` and `SectionSet`, degrees (``*_deg``) in the
table builder and in CSV files.  Importing this module loads numpy only;
scipy is imported when a `SectionSet` is built or a table is generated.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

__all__ = [
    "GRID_STEP_DEG",
    "Section",
    "SectionSet",
    "SectionTable",
    "build_section_table",
    "read_section_csv",
    "section_from_table",
    "viterna_cd_max",
    "viterna_corrigan",
    "viterna_zero_slope_cl",
    "write_section_csv",
]

#: Step of the common uniform grid every section is resampled onto [deg].
GRID_STEP_DEG = 0.25
_N_HALF = 720                       # grid intervals on 0..pi (180 / 0.25)
_H = math.pi / _N_HALF              # grid step [rad]
_TWO_PI = 2.0 * math.pi
_PAD = 4                            # table points padded beyond +-pi for the periodic PCHIP
_CSV_DECIMALS = 6                   # decimals written to (and assumed of) section CSV files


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
    prev = np.concatenate((cl[n - 2:n - 1], cl[:-1]))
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
            raise ValueError(f"alpha: table covers {math.degrees(alpha[0]):g}..{math.degrees(alpha[-1]):g} deg, "
                             "needs exactly -180..180")
        for key in ("cl", "cd", "cm"):
            v = getattr(self, key)
            if v[0] != v[-1]:
                raise ValueError(f"{key}: rows at -180 and 180 deg differ ({v[0]:g} vs {v[-1]:g}); "
                                 "the table is periodic")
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
    xa = np.concatenate((alpha[n - 1 - p:n - 1] - _TWO_PI, alpha, alpha[1:p + 1] + _TWO_PI))
    ya = np.concatenate((y[n - 1 - p:n - 1], y, y[1:p + 1]))
    return xa, ya


def _pchip(x: np.ndarray, y: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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
    slope = ((6 * s**2 - 6 * s) * y0 + (3 * s**2 - 4 * s + 1) * hk * d0 + (-6 * s**2 + 6 * s) * y1
             + (3 * s**2 - 2 * s) * hk * d1) / hk
    return value, slope


def _half_coefficients(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Cubic Hermite coefficients on the grid ``0, h, .., pi`` of the PCHIP through (x, y).

    Returns shape (``_N_HALF``, 4): on interval j with local s in [0, 1],
    ``value = c0 + s (c1 + s (c2 + s c3))``.
    """
    nodes = np.arange(_N_HALF + 1) * _H
    f, m = _pchip(x, y, nodes)
    m = m * _H
    d = f[1:] - f[:-1]
    c = np.empty((_N_HALF, 4))
    c[:, 0] = f[:-1]
    c[:, 1] = m[:-1]
    c[:, 2] = 3.0 * d - (2.0 * m[:-1] + m[1:])
    c[:, 3] = -2.0 * d + (m[:-1] + m[1:])
    return c


def _section_coefficients(s: Section) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Coefficients (2 * ``_N_HALF``, 4) of cl, cd, cm for one section.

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
    alpha_zero_lift, alpha_stall_pos, alpha_stall_neg, alpha_deep_pos, alpha_deep_neg : ndarray, shape (n_sections,)
        The sections' derived angles [rad] (see `Section`).
    """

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
        self._rows = np.ascontiguousarray(np.concatenate(
            (cl, cl[:, 1:] * np.array([1.0, 2.0, 3.0]) / _H,
             self.coef_cd.reshape(-1, 4), self.coef_cm.reshape(-1, 4)), axis=1))
        for key in ("alpha_zero_lift", "alpha_stall_pos", "alpha_stall_neg", "alpha_deep_pos",
                    "alpha_deep_neg"):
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
        u = x / _H
        j = np.minimum(np.floor(u), _N_HALF - 1)
        s = u - j
        neg = r < 0.0
        row = index.astype(np.intp) * (2 * _N_HALF) + neg * _N_HALF + j.astype(np.intp)

        c = self._rows[row]                       # (..., 15)
        cl_t = c[..., 0] + s * (c[..., 1] + s * (c[..., 2] + s * c[..., 3]))
        dcl = c[..., 4] + s * (c[..., 5] + s * c[..., 6])
        cd = c[..., 7] + s * (c[..., 8] + s * (c[..., 9] + s * c[..., 10]))
        cm_t = c[..., 11] + s * (c[..., 12] + s * (c[..., 13] + s * c[..., 14]))
        cl = np.where(neg, -cl_t, cl_t)
        cm = np.where(neg, -cm_t, cm_t)
        if not np.all(finite):
            cl, dcl, cd, cm = (np.where(finite, v, np.nan) for v in (cl, dcl, cd, cm))
        return np.asarray(cl), np.asarray(dcl), np.asarray(cd), np.asarray(cm)


# --------------------------------------------------------------------------------------------
# CSV files
# --------------------------------------------------------------------------------------------

_COLUMNS = ("alpha_deg", "cl", "cd", "cm")


def _make_section(name: str, alpha_deg: np.ndarray, cl, cd, cm, source: str) -> Section:
    """A Section from a degree table; the end knots are set to exactly -pi and pi."""
    alpha = np.radians(np.asarray(alpha_deg, dtype=float))
    alpha[0], alpha[-1] = -math.pi, math.pi
    return Section(name=name, alpha=alpha, cl=cl, cd=cd, cm=cm, source=source)


def read_section_csv(path: str | os.PathLike, name: str) -> Section:
    """Read a section table (formats.md, "Specimen file").

    The file has comment lines starting with ``#`` (at least one of them
    containing the word "source" and saying where the numbers come from), a
    header line naming the columns ``alpha_deg,cl`` and optionally ``cd``,
    ``cm`` (missing ones are zeros), and one row per angle, ``alpha_deg``
    strictly increasing from exactly -180 to exactly 180 deg, the rows at
    -180 and 180 equal (the section is periodic).

    Parameters
    ----------
    path : str or path-like
    name : str
        The section's name.

    Returns
    -------
    Section
        ``source`` holds the comment lines without their leading ``"# "``.

    Raises
    ------
    ValueError
        One line, without the path (the caller prefixes the file and key):
        unreadable or malformed file, missing or unknown columns, a value
        that is not a number or not finite, non-increasing alpha, a table not
        covering -180..180 deg (naming the range it covers), rows at -180 and
        180 that differ, or no source comment.
    """
    try:
        with open(path, encoding="utf-8-sig") as f:
            text = f.read()
    except UnicodeDecodeError:
        raise ValueError("cannot read table: not a UTF-8 text file") from None
    except OSError as exc:
        raise ValueError(f"cannot read table: {exc.strerror or type(exc).__name__}") from None

    comments: list[str] = []
    header: list[str] | None = None
    rows: list[list[float]] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            c = raw.lstrip()[1:]
            comments.append(c[1:] if c.startswith(" ") else c)
            continue
        cells = [v.strip() for v in line.split(",")]
        if header is None:
            header = cells
            for col in header:
                if col not in _COLUMNS:
                    raise ValueError(f"line {lineno}: unknown column {col!r} "
                                     f"(expected alpha_deg, cl and optionally cd, cm)")
            if len(set(header)) != len(header):
                raise ValueError(f"line {lineno}: a column is named twice")
            for col in ("alpha_deg", "cl"):
                if col not in header:
                    raise ValueError(f"missing column {col!r} (header line {lineno}: {line!r})")
            continue
        if len(cells) != len(header):
            raise ValueError(f"line {lineno}: {len(cells)} values for {len(header)} columns")
        row = []
        for col, v in zip(header, cells):
            try:
                x = float(v)
            except ValueError:
                raise ValueError(f"line {lineno}: column {col!r}: cannot read {v!r} as a number") from None
            if not math.isfinite(x):
                raise ValueError(f"line {lineno}: column {col!r}: non-finite value {v!r}")
            row.append(x)
        if rows and row[header.index("alpha_deg")] <= rows[-1][header.index("alpha_deg")]:
            raise ValueError(f"line {lineno}: alpha_deg must increase strictly "
                             f"({row[header.index('alpha_deg')]:g} after {rows[-1][header.index('alpha_deg')]:g})")
        rows.append(row)
    if header is None:
        raise ValueError("no header line (expected alpha_deg,cl[,cd][,cm])")
    if len(rows) < 3:
        raise ValueError(f"only {len(rows)} data rows")
    data = np.array(rows)
    cols = {col: data[:, i] for i, col in enumerate(header)}
    alpha_deg = cols["alpha_deg"]
    if alpha_deg[0] != -180.0 or alpha_deg[-1] != 180.0:
        raise ValueError(f"table covers {alpha_deg[0]:g}..{alpha_deg[-1]:g} deg, needs -180..180")
    zeros = np.zeros_like(alpha_deg)
    cl, cd, cm = cols["cl"], cols.get("cd", zeros), cols.get("cm", zeros)
    for col, v in (("cl", cl), ("cd", cd), ("cm", cm)):
        if v[0] != v[-1]:
            raise ValueError(f"column {col!r}: rows at -180 and 180 deg differ ({v[0]:g} vs {v[-1]:g}); "
                             "the table is periodic")
    if not any("source" in c.lower() and c.lower().replace("source", "").strip(" :-") for c in comments):
        raise ValueError("no comment saying where the numbers come from "
                         "(expected a line like '# source: NACA Report 824, ...')")
    return _make_section(name, alpha_deg, cl, cd, cm, "\n".join(comments))


def _rounded(v: np.ndarray) -> np.ndarray:
    """Values as written to and read back from a CSV (``_CSV_DECIMALS`` decimals, no -0)."""
    return np.round(np.asarray(v, dtype=float), _CSV_DECIMALS) + 0.0


def write_section_csv(path: str | os.PathLike, table, header_lines: Sequence[str]) -> None:
    """Write a section table that `read_section_csv` reads back.

    Parameters
    ----------
    path : str or path-like
    table : SectionTable or mapping
        Arrays ``alpha_deg`` [deg], ``cl``, ``cd``, ``cm`` (a `SectionTable`,
        a dict or a pandas DataFrame).
    header_lines : sequence of str
        Comment lines, written as ``# line``; one must contain "source".

    Notes
    -----
    Coefficients are written with 6 decimals (``%.6f`` after rounding, so
    that x and -x are written as exact negatives and no ``-0.000000``
    appears); alpha with up to 10 significant digits.  Lines end with
    ``\\n``.
    """
    cols = [np.asarray(table[k], dtype=float) for k in _COLUMNS]
    lines = [f"# {h}".rstrip() for h in header_lines]
    lines.append(",".join(_COLUMNS))
    a = cols[0] + 0.0
    vals = [_rounded(c) for c in cols[1:]]
    for i in range(a.size):
        lines.append(f"{a[i]:.10g}," + ",".join(f"{v[i]:.{_CSV_DECIMALS}f}" for v in vals))
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write("\n".join(lines) + "\n")


def section_from_table(table, header_lines: Sequence[str], name: str) -> Section:
    """The Section that writing ``table`` with `write_section_csv` and reading it back gives.

    Coefficients are rounded exactly as in the file, so an in-memory table
    (e.g. a perturbed assumption in a test) and its CSV give identical results.
    """
    return _make_section(name, np.asarray(table["alpha_deg"], dtype=float),
                         *(_rounded(table[k]) for k in ("cl", "cd", "cm")), "\n".join(header_lines))


# --------------------------------------------------------------------------------------------
# Table builder: Viterna-Corrigan and Sheldahl-Klimas
# --------------------------------------------------------------------------------------------

def _sind(a) -> np.ndarray:
    """sin of degrees, exactly 0 and +-1 at multiples of 90 deg."""
    a = np.asarray(a, dtype=float)
    q, r = np.divmod(a, 90.0)
    exact = np.array([0.0, 1.0, 0.0, -1.0])[q.astype(int) % 4]
    return np.where(r == 0.0, exact, np.sin(np.radians(a)))


def _cosd(a) -> np.ndarray:
    """cos of degrees, exactly 0 and +-1 at multiples of 90 deg."""
    a = np.asarray(a, dtype=float)
    q, r = np.divmod(a, 90.0)
    exact = np.array([1.0, 0.0, -1.0, 0.0])[q.astype(int) % 4]
    return np.where(r == 0.0, exact, np.cos(np.radians(a)))


def viterna_cd_max(aspect_ratio: float = math.inf) -> float:
    """Viterna & Corrigan's maximum drag coefficient (NASA CP-2230, 1981).

    ``Cd_max = 1.11 + 0.018 AR`` for ``0 < AR <= 50``, else 2.01 (the 2-D value).
    """
    if not aspect_ratio > 0:
        raise ValueError(f"aspect_ratio: must be > 0 (got {aspect_ratio})")
    return 1.11 + 0.018 * aspect_ratio if aspect_ratio <= 50.0 else 2.01


def viterna_corrigan(alpha_deg, alpha_s_deg: float, cl_s: float, cd_s: float,
                     cd_max: float) -> tuple[np.ndarray, np.ndarray]:
    """Viterna & Corrigan's post-stall extrapolation (NASA CP-2230, 1981).

    Parameters
    ----------
    alpha_deg : float or array
        Angles [deg], between ``alpha_s_deg`` and 90 deg.
    alpha_s_deg : float
        Where the extrapolation starts [deg] (``a_s``).
    cl_s, cd_s : float
        Coefficients at ``a_s``.
    cd_max : float
        See `viterna_cd_max`.

    Returns
    -------
    cl, cd : ndarray
        ``Cl = Cd_max/2 sin 2a + K_l cos^2 a / sin a`` and
        ``Cd = Cd_max sin^2 a + K_d cos a``, with
        ``K_l = (Cl_s - Cd_max sin a_s cos a_s) sin a_s / cos^2 a_s`` and
        ``K_d = (Cd_s - Cd_max sin^2 a_s) / cos a_s``.
    """
    ss, cs = _sind(alpha_s_deg), _cosd(alpha_s_deg)
    k_l = (cl_s - cd_max * ss * cs) * ss / cs**2
    k_d = (cd_s - cd_max * ss**2) / cs
    s, c = _sind(alpha_deg), _cosd(alpha_deg)
    return cd_max * s * c + k_l * c**2 / s, cd_max * s**2 + k_d * c


def viterna_zero_slope_cl(alpha_s_deg: float, cd_max: float) -> float:
    """The ``Cl_s`` for which the Viterna–Corrigan cl leaves ``a_s`` with zero slope.

    From ``dCl/da = Cd_max cos 2a - K_l cos a (1 + sin^2 a) / sin^2 a = 0``
    at ``a_s``: ``K_l = Cd_max cos 2a_s sin^2 a_s / (cos a_s (1 + sin^2 a_s))``
    and ``Cl_s = Cd_max sin a_s cos a_s + K_l cos^2 a_s / sin a_s``.  A stall
    drop ending at this value joins the post-stall curve smoothly (C1) at its
    local minimum.
    """
    s, c = float(_sind(alpha_s_deg)), float(_cosd(alpha_s_deg))
    k_l = cd_max * (c * c - s * s) * s * s / (c * (1.0 + s * s))
    return cd_max * s * c + k_l * c * c / s


#: Sheldahl & Klimas, SAND80-2114 (1981), NACA 0015 at Re 1.6e5, alpha 30..180 deg step 5
#: (sections.md, T2): the flat-plate-like shape used from 90 to 180 deg.
SHELDAHL_ALPHA_DEG = np.arange(30.0, 181.0, 5.0)
SHELDAHL_CL = np.array([
    .8550, .9800, 1.0350, 1.0500, 1.0200, .9550, .8750, .7600, .6300, .5000, .3650, .2300, .0900,
    -.0500, -.1850, -.3200, -.4500, -.5750, -.6700, -.7600, -.8500, -.9300, -.9800, -.9000, -.7700,
    -.6700, -.6350, -.6800, -.8500, -.6600, -.0000]) + 0.0
SHELDAHL_CD = np.array([
    .5700, .7450, .9200, 1.0750, 1.2150, 1.3450, 1.4700, 1.5750, 1.6650, 1.7350, 1.7800, 1.8000,
    1.8000, 1.7800, 1.7500, 1.7000, 1.6350, 1.5550, 1.4650, 1.3509, 1.2250, 1.0850, .9250, .7550,
    .5750, .4200, .3200, .2300, .1400, .0550, .0250])


def _sheldahl_shape(alpha_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """PCHIP through Sheldahl & Klimas' 30..180 deg data, continued past 180 deg
    with cl odd and cd even about 180 deg (the section is symmetric and periodic)."""
    from scipy.interpolate import PchipInterpolator

    a = np.concatenate((SHELDAHL_ALPHA_DEG, 360.0 - SHELDAHL_ALPHA_DEG[-2::-1]))
    cl = np.concatenate((SHELDAHL_CL, -SHELDAHL_CL[-2::-1]))
    cd = np.concatenate((SHELDAHL_CD, SHELDAHL_CD[-2::-1]))
    return PchipInterpolator(a, cl)(alpha_deg), PchipInterpolator(a, cd)(alpha_deg)


@dataclass(frozen=True, slots=True)
class _Side:
    """One side of the lift curve in the coordinate t = sign * alpha [deg], t >= t_l0.

    Lift and moment are ``sign *`` the side's values, so the negative side is
    described by the same formulas as the positive one.
    """

    t_l0: float       # zero-lift angle
    slope: float      # lift-curve slope [1/deg]
    t_le: float       # end of the linear range
    t_max: float      # angle of the extreme lift
    c_max: float      # extreme lift (positive)
    t_de: float       # end of the post-stall drop
    c_de: float       # lift at the end of the drop
    cm_ac: float      # pre-stall moment
    cd_min: float
    cd_stall: float   # drag at t_max
    cd_de: float      # drag at t_de (Viterna's Cd_s)
    cd_max: float     # Viterna's Cd_max

    def check(self, side: str) -> None:
        def bad(msg: str) -> ValueError:
            return ValueError(f"{side} side: {msg}")
        if not self.slope > 0:
            raise bad(f"cl_alpha must be > 0 (got {self.slope})")
        if not self.t_l0 < self.t_le < self.t_max < self.t_de < 90.0:
            raise bad("need zero-lift angle < end of linear range < angle of cl extreme < end of drop "
                      f"< 90 deg (got {self.t_l0:g}, {self.t_le:g}, {self.t_max:g}, {self.t_de:g} in "
                      "side coordinates)")
        c_le = self.slope * (self.t_le - self.t_l0)
        c_ext = self.slope * (self.t_max - self.t_l0)
        if not c_le < self.c_max < c_ext:
            raise bad(f"|cl extreme| {self.c_max:g} must lie between the linear lift at the end of the "
                      f"linear range ({c_le:g}) and its extension to the stall angle ({c_ext:g})")
        if not 0.0 < self.c_de < self.c_max:
            raise bad(f"|cl after the drop| {self.c_de:g} must lie between 0 and {self.c_max:g}")
        if not 0.0 < self.cd_min <= self.cd_stall <= self.cd_de < self.cd_max:
            raise bad("need 0 < cd_min <= cd at stall <= cd after the drop < Cd_max "
                      f"(got {self.cd_min:g}, {self.cd_stall:g}, {self.cd_de:g}, {self.cd_max:g})")

    def forward(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """cl, cd for t_l0 <= t <= 90 deg."""
        t = np.asarray(t, dtype=float)
        cl = np.empty_like(t)
        cd = np.empty_like(t)
        lin = t <= self.t_le
        rnd = (t > self.t_le) & (t <= self.t_max)
        drp = (t > self.t_max) & (t <= self.t_de)
        vit = t > self.t_de
        # linear lift curve
        cl[lin] = self.slope * (t[lin] - self.t_l0)
        # C1 rounding: quadratic Bezier from (t_le, c_le) with the linear slope to
        # (t_max, c_max) with zero slope; control point where the two tangents meet
        x0, y0 = self.t_le, self.slope * (self.t_le - self.t_l0)
        x1, x2 = x0 + (self.c_max - y0) / self.slope, self.t_max
        b = 2.0 * (x1 - x0)
        a = x0 - 2.0 * x1 + x2
        q = t[rnd] - x0
        tb = 2.0 * q / (b + np.sqrt(b * b + 4.0 * a * q))
        cl[rnd] = self.c_max - (1.0 - tb) ** 2 * (self.c_max - y0)
        # monotone cosine drop, zero slope at both ends
        w = 0.5 * (1.0 + np.cos(np.pi * (t[drp] - self.t_max) / (self.t_de - self.t_max)))
        cl[drp] = self.c_de + (self.c_max - self.c_de) * w
        # drag: quadratic bucket to the stall, cosine rise through the drop
        pre = t <= self.t_max
        cd[pre] = self.cd_min + (self.cd_stall - self.cd_min) * (
            (t[pre] - self.t_l0) / (self.t_max - self.t_l0)) ** 2
        cd[drp] = self.cd_de + (self.cd_stall - self.cd_de) * w
        # Viterna-Corrigan from the end of the drop
        cl[vit], cd[vit] = viterna_corrigan(t[vit], self.t_de, self.c_de, self.cd_de, self.cd_max)
        return cl, cd

    def reversed_scale(self) -> tuple[float, float, float]:
        """(k_cl, offset, k_cd) of the 90..180 deg piece (see `curves`)."""
        cl_45, cl_90 = self.forward(np.array([45.0, 90.0]))[0]
        s_cl, _ = _sheldahl_shape(np.array([45.0, 90.0]))
        _, s_cd90 = _sheldahl_shape(np.array([90.0]))
        k_cl = cl_45 / s_cl[0]
        return float(k_cl), float(cl_90 - k_cl * s_cl[1]), float(self.cd_max / s_cd90[0])

    def curves(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """cl, cd, cm for t_l0 <= t <= 180 deg (side coordinates)."""
        t = np.asarray(t, dtype=float)
        cl = np.empty_like(t)
        cd = np.empty_like(t)
        fwd = t <= 90.0
        cl[fwd], cd[fwd] = self.forward(t[fwd])
        # 90..180: Sheldahl's shape, cl scaled to this section's level at 45 deg and
        # shifted by a ramp that vanishes at 180 deg (continuity at 90 deg), cd scaled to Cd_max
        rev = ~fwd
        k_cl, offset, k_cd = self.reversed_scale()
        s_cl, s_cd = _sheldahl_shape(t[rev])
        cl[rev] = k_cl * s_cl + offset * (180.0 - t[rev]) / 90.0
        cd[rev] = k_cd * s_cd
        cl[t == 180.0] = 0.0
        # quarter-chord moment: cm_ac to the stall; then the normal force
        # cn = cl cos a + cd sin a acting at x_cp/c moving linearly from 0.25 at the stall
        # to 0.5 at 90 deg (cm_ac fading out) and to 0.75 at 180 deg
        cn = cl * _cosd(t) + cd * _sind(t)
        cm = np.full_like(t, self.cm_ac)
        post = (t > self.t_max) & fwd
        s = (t[post] - self.t_max) / (90.0 - self.t_max)
        cm[post] = self.cm_ac * (1.0 - s) - 0.25 * s * cn[post]
        cm[rev] = -(0.25 + 0.25 * (t[rev] - 90.0) / 90.0) * cn[rev]
        return cl, cd, cm


@dataclass(frozen=True, slots=True)
class SectionTable:
    """A generated section table on the 1-deg grid -180..180.

    Attributes
    ----------
    alpha_deg, cl, cd, cm : ndarray, shape (361,)
        Angle [deg] and coefficients (cm about the quarter chord, nose up +).
    header_lines : tuple of str
        The CSV comment lines: source, method, every input value with its
        source, derived values.
    inputs : dict
        Every input value after defaults were resolved (degrees for angles).
    """

    alpha_deg: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    header_lines: tuple[str, ...]
    inputs: dict

    def __getitem__(self, key: str) -> np.ndarray:
        if key not in _COLUMNS:
            raise KeyError(key)
        return getattr(self, key)

    def to_frame(self):
        """The table as a pandas DataFrame (columns alpha_deg, cl, cd, cm)."""
        import pandas as pd

        return pd.DataFrame({k: getattr(self, k) for k in _COLUMNS})


_METHOD_LINES = (
    "method: tunnel.sections.build_section_table, on a 1-deg grid. Side coordinate t = alpha "
    "(positive side) or -alpha (negative side, cl and cm negated):",
    "method:   linear lift cl = cl_alpha (t - t_l0) to the end of the linear range;",
    "method:   C1 rounding to cl_max: quadratic Bezier tangent to the lift line and to cl = cl_max "
    "(zero slope at the stall angle);",
    "method:   post-stall drop: cl_max -> cl_after_drop over stall_drop_deg as a half cosine "
    "(monotone, zero slope at both ends);",
    "method:   from the end of the drop to 90 deg: Viterna & Corrigan (NASA CP-2230, 1981), "
    "Cl = Cd_max/2 sin 2a + K_l cos^2 a / sin a, Cd = Cd_max sin^2 a + K_d cos a, started at the end "
    "of the drop (a_s, Cl_s, Cd_s);",
    "method:   90..180 deg: the shape of Sheldahl & Klimas (SAND80-2114, 1981) NACA 0015 30..180 deg "
    "data (PCHIP): cl = k_cl S_cl(t) + (cl(90) - k_cl S_cl(90)) (180 - t)/90 with k_cl = cl(45)/S_cl(45), "
    "cd = (Cd_max / S_cd(90)) S_cd(t); cl(+-180) = 0;",
    "method:   cd: quadratic bucket cd_min + (cd_stall - cd_min) ((t - t_l0)/(t_stall - t_l0))^2 up to "
    "the stall, half-cosine rise to Cd_s through the drop;",
    "method:   cm about c/4: cm_ac up to the stall (the a.c. offset from c/4 neglected); beyond it "
    "cm = cm_ac (1 - s) - cn (x_cp - 0.25) with cn = cl cos a + cd sin a, x_cp/c = 0.25 + 0.25 s, "
    "s = (t - t_stall)/(90 - t_stall), and x_cp/c = 0.5 + 0.25 (t - 90)/90 from 90 to 180 deg.",
)


def build_section_table(
    *,
    alpha_l0: float,
    cl_alpha: float,
    alpha_linear_end: float,
    alpha_cl_max: float,
    cl_max: float,
    cm_ac: float,
    cd_min: float,
    stall_drop_deg: float,
    cl_after_drop: float | None = None,
    cd_stall: float | None = None,
    cd_after_drop: float | None = None,
    alpha_linear_start: float | None = None,
    alpha_cl_min: float | None = None,
    cl_min: float | None = None,
    stall_drop_deg_neg: float | None = None,
    cl_after_drop_neg: float | None = None,
    aspect_ratio: float = math.inf,
    title: str = "section table built from summary values",
    sources: Mapping[str, str] | None = None,
    notes: Sequence[str] = (),
) -> SectionTable:
    """Build a full -180..180 deg section table from NACA-report summary values.

    Parameters
    ----------
    alpha_l0 : float
        Zero-lift angle [deg].
    cl_alpha : float
        Lift-curve slope [1/deg].
    alpha_linear_end : float
        End of the linear range, positive side [deg].
    alpha_cl_max, cl_max : float
        Angle [deg] and value of the maximum lift coefficient.
    cm_ac : float
        Pre-stall pitching moment, applied about the quarter chord [-].
    cd_min : float
        Minimum drag coefficient, at the zero-lift angle [-].
    stall_drop_deg : float
        Width of the negative-slope region after cl_max [deg].
    cl_after_drop : float, optional
        cl at the end of the drop.  Default: the value at which the
        Viterna–Corrigan curve started there has zero slope
        (`viterna_zero_slope_cl`), so the drop joins the deep-stall level
        smoothly at its local minimum.
    cd_stall : float, optional
        cd at cl_max.  Default ``2 cd_min`` (the ratio 0.0233/0.0115 of
        Sheldahl & Klimas' NACA 0015 data between cl_max and zero lift).
    cd_after_drop : float, optional
        cd at the end of the drop (Viterna's Cd_s).  Default the flat-plate
        value ``Cd_max sin^2 a_s`` (K_d = 0).
    alpha_linear_start, alpha_cl_min, cl_min, stall_drop_deg_neg, cl_after_drop_neg : float, optional
        The negative side [deg, -]: start of the linear range, angle and
        value of the minimum lift, drop width and cl at its end.  Defaults:
        the point reflection of the positive side about (alpha_l0, 0):
        ``alpha_linear_start = 2 alpha_l0 - alpha_linear_end``,
        ``alpha_cl_min = 2 alpha_l0 - alpha_cl_max``, ``cl_min = -cl_max``
        (equal to the linear lift there scaled as on the positive side),
        the same drop width, and ``cl_after_drop_neg`` by the zero-slope rule
        (or ``-cl_after_drop`` if that was given).
    aspect_ratio : float
        For Viterna's ``Cd_max`` (`viterna_cd_max`); default infinity, i.e.
        the 2-D value 2.01.
    title : str
        First header line (``source: <title>``).
    sources : mapping, optional
        Input name -> where the value comes from (with trust tag); written
        beside each input in the header.
    notes : sequence of str
        Further header lines.

    Returns
    -------
    SectionTable
        alpha_deg -180..180 step 1 and cl, cd, cm; ``header_lines`` lists
        the method, every input value and its source, and the derived values
        (Cd_max, K_l, K_d, the 90..180 deg scale factors).

    Raises
    ------
    ValueError
        Inputs out of order or a rounding that cannot be monotone (cl_max
        not between the linear lift at the end of the linear range and its
        extension to the stall angle), naming the side.

    Notes
    -----
    The table is continuous everywhere (C1 up to the end of the drop and at
    the join with Viterna–Corrigan when ``cl_after_drop`` is the default),
    periodic, and cl(+-180) = 0.  When the negative side is the default
    mirror and ``alpha_l0 == 0`` and ``cm_ac == 0``, both sides are computed
    from identical side parameters, so cl and cm are exactly odd and cd
    exactly even.
    """
    cd_max = viterna_cd_max(aspect_ratio)
    if not stall_drop_deg > 0:
        raise ValueError(f"stall_drop_deg: must be > 0 (got {stall_drop_deg})")
    if not cd_min > 0:
        raise ValueError(f"cd_min: must be > 0 (got {cd_min})")
    cd_stall_v = 2.0 * cd_min if cd_stall is None else float(cd_stall)

    def side(t_l0, t_le, t_max, c_max, drop, c_de, sign):
        t_de = t_max + drop
        if c_de is None:
            if not t_de < 90.0:
                raise ValueError(f"{'positive' if sign > 0 else 'negative'} side: the drop must end "
                                 f"below 90 deg (ends at {sign * t_de:g})")
            c_de = viterna_zero_slope_cl(t_de, cd_max)
        cd_de = cd_max * float(_sind(t_de)) ** 2 if cd_after_drop is None else float(cd_after_drop)
        p = _Side(t_l0=t_l0, slope=float(cl_alpha), t_le=t_le, t_max=t_max, c_max=c_max, t_de=t_de,
                  c_de=float(c_de), cm_ac=sign * float(cm_ac), cd_min=float(cd_min),
                  cd_stall=cd_stall_v, cd_de=cd_de, cd_max=cd_max)
        p.check("positive" if sign > 0 else "negative")
        return p

    a_ls = 2.0 * alpha_l0 - alpha_linear_end if alpha_linear_start is None else float(alpha_linear_start)
    a_cmin = 2.0 * alpha_l0 - alpha_cl_max if alpha_cl_min is None else float(alpha_cl_min)
    c_min = -cl_max if cl_min is None else float(cl_min)
    drop_n = stall_drop_deg if stall_drop_deg_neg is None else float(stall_drop_deg_neg)
    if cl_after_drop_neg is not None:
        c_de_n = -float(cl_after_drop_neg)
    else:
        c_de_n = None if cl_after_drop is None else float(cl_after_drop)
    pos = side(float(alpha_l0), float(alpha_linear_end), float(alpha_cl_max), float(cl_max),
               float(stall_drop_deg), cl_after_drop, +1.0)
    neg = side(0.0 - float(alpha_l0), -a_ls, -a_cmin, -c_min, drop_n, c_de_n, -1.0)

    alpha = np.arange(-180, 181).astype(float)
    on_pos = alpha >= alpha_l0
    cl = np.empty_like(alpha)
    cd = np.empty_like(alpha)
    cm = np.empty_like(alpha)
    cl[on_pos], cd[on_pos], cm[on_pos] = pos.curves(alpha[on_pos])
    cln, cdn, cmn = neg.curves(-alpha[~on_pos])
    cl[~on_pos], cd[~on_pos], cm[~on_pos] = -cln, cdn, -cmn
    cl, cd, cm = cl + 0.0, cd + 0.0, cm + 0.0          # no negative zeros
    for key, v in (("cl", cl), ("cd", cd), ("cm", cm)):
        if v[0] != v[-1]:                               # a bug, not an input error
            raise AssertionError(f"{key}: generated table not periodic ({v[0]!r} vs {v[-1]!r})")

    inputs = {
        "alpha_l0": (float(alpha_l0), "deg"), "cl_alpha": (float(cl_alpha), "1/deg"),
        "alpha_linear_end": (float(alpha_linear_end), "deg"), "alpha_cl_max": (float(alpha_cl_max), "deg"),
        "cl_max": (float(cl_max), ""), "cm_ac": (float(cm_ac), ""), "cd_min": (float(cd_min), ""),
        "stall_drop_deg": (float(stall_drop_deg), "deg"), "cl_after_drop": (pos.c_de, ""),
        "cd_stall": (cd_stall_v, ""), "cd_after_drop": (pos.cd_de, ""),
        "alpha_linear_start": (a_ls, "deg"), "alpha_cl_min": (a_cmin, "deg"), "cl_min": (c_min, ""),
        "stall_drop_deg_neg": (drop_n, "deg"), "cl_after_drop_neg": (-neg.c_de, ""),
        "cd_after_drop_neg": (neg.cd_de, ""), "aspect_ratio": (float(aspect_ratio), ""),
    }
    defaults = {
        "cl_after_drop": cl_after_drop is None and "default: zero-slope join with Viterna-Corrigan [D]",
        "cd_stall": cd_stall is None and "default: 2 cd_min (Sheldahl & Klimas NACA 0015 ratio) [D]",
        "cd_after_drop": cd_after_drop is None and "default: flat plate Cd_max sin^2 a_s (K_d = 0) [D]",
        "cd_after_drop_neg": cd_after_drop is None and "default: flat plate Cd_max sin^2 a_s (K_d = 0) [D]",
        "alpha_linear_start": alpha_linear_start is None and "default: mirror about alpha_l0 [D]",
        "alpha_cl_min": alpha_cl_min is None and "default: mirror about alpha_l0 [D]",
        "cl_min": cl_min is None and "default: -cl_max (point mirror about alpha_l0) [D]",
        "stall_drop_deg_neg": stall_drop_deg_neg is None and "default: as the positive side [D]",
        "cl_after_drop_neg": cl_after_drop_neg is None and (
            "default: -cl_after_drop" if cl_after_drop is not None
            else "default: zero-slope join with Viterna-Corrigan [D]"),
        "aspect_ratio": math.isinf(aspect_ratio) and "default: 2-D section (AR > 50 -> Cd_max 2.01)",
    }
    sources = dict(sources or {})
    unknown = set(sources) - set(inputs)
    if unknown:
        raise ValueError(f"sources: unknown input name(s) {', '.join(sorted(unknown))}")
    header = [f"source: {title}", *_METHOD_LINES]
    for key, (value, unit) in inputs.items():
        where = sources.get(key) or defaults.get(key) or "(source not stated)"
        header.append(f"input {key} = {value:.6g}{' ' + unit if unit else ''}  [{where}]")
    for name, p, sign in (("positive", pos, 1.0), ("negative", neg, -1.0)):
        k_cl, offset, k_cd = p.reversed_scale()
        ss, cs = float(_sind(p.t_de)), float(_cosd(p.t_de))
        k_l = (p.c_de - cd_max * ss * cs) * ss / cs**2
        k_d = (p.cd_de - cd_max * ss**2) / cs
        header.append(f"derived {name} side: Viterna a_s = {sign * p.t_de:.6g} deg, Cl_s = {sign * p.c_de:.6g}, "
                      f"Cd_s = {p.cd_de:.6g}, Cd_max = {cd_max:.6g}, K_l = {k_l:.6g}, K_d = {k_d:.6g}; "
                      f"90..180 deg: k_cl = {k_cl:.6g}, ramp offset = {offset:.6g}, k_cd = {k_cd:.6g}")
    header.extend(notes)
    return SectionTable(alpha_deg=alpha, cl=cl, cd=cd, cm=cm, header_lines=tuple(header),
                        inputs={k: v for k, (v, _) in inputs.items()})
