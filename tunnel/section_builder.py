"""Building full -180..180 deg section tables.

`build_section_table` builds a table from the summary values of a NACA
report, for sections that have no post-stall data: a linear lift curve, a C1
rounding to cl_max, a monotone post-stall drop, Viterna & Corrigan's
extrapolation to 90 deg (NASA CP-2230, 1981) and the flat-plate-like
reversed-flow shape of Sheldahl & Klimas' NACA 0015 data (SAND80-2114, 1981)
from 90 to 180 deg.  Formulas and numbers are those of
``/work/shared/reference/sections.md``.  The runtime side (reading,
evaluating) is `tunnel.sections`.

Angles are degrees here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from tunnel.sections import _COLUMNS

__all__ = [
    "SHELDAHL_ALPHA_DEG",
    "SHELDAHL_CD",
    "SHELDAHL_CL",
    "SectionTable",
    "build_section_table",
    "viterna_cd_max",
    "viterna_corrigan",
    "viterna_zero_slope_cl",
]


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


def _reversed_scale(cl_45: float, cl_90: float, cd_max: float) -> tuple[float, float, float]:
    """(k_cl, offset, k_cd) of the 90..180 deg piece of a side (see `_reversed_flow`).

    ``cl_45``, ``cl_90``: the side's forward cl at 45 and 90 deg.
    """
    s_cl, _ = _sheldahl_shape(np.array([45.0, 90.0]))
    _, s_cd90 = _sheldahl_shape(np.array([90.0]))
    k_cl = cl_45 / s_cl[0]
    return float(k_cl), float(cl_90 - k_cl * s_cl[1]), float(cd_max / s_cd90[0])


def _reversed_flow(t: np.ndarray, k_cl: float, offset: float, k_cd: float) -> tuple[np.ndarray, np.ndarray]:
    """cl, cd for 90 < t <= 180 deg (side coordinates): Sheldahl & Klimas' shape, cl scaled to
    the side's level at 45 deg and shifted by a ramp that vanishes at 180 deg (continuity at
    90 deg), cd scaled to Cd_max; cl(180) = 0."""
    s_cl, s_cd = _sheldahl_shape(t)
    cl = k_cl * s_cl + offset * (180.0 - t) / 90.0
    cd = k_cd * s_cd
    cl[t == 180.0] = 0.0
    return cl, cd


def _reversed_cm(t: np.ndarray, cn: np.ndarray) -> np.ndarray:
    """Quarter-chord cm for 90 < t <= 180 deg: the normal force ``cn`` at x_cp/c moving
    linearly from 0.5 at 90 deg to 0.75 at 180 deg."""
    return -(0.25 + 0.25 * (t - 90.0) / 90.0) * cn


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
        """(k_cl, offset, k_cd) of the 90..180 deg piece (see `_reversed_scale`)."""
        cl_45, cl_90 = self.forward(np.array([45.0, 90.0]))[0]
        return _reversed_scale(cl_45, cl_90, self.cd_max)

    def curves(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """cl, cd, cm for t_l0 <= t <= 180 deg (side coordinates)."""
        t = np.asarray(t, dtype=float)
        cl = np.empty_like(t)
        cd = np.empty_like(t)
        fwd = t <= 90.0
        cl[fwd], cd[fwd] = self.forward(t[fwd])
        rev = ~fwd
        cl[rev], cd[rev] = _reversed_flow(t[rev], *self.reversed_scale())
        # quarter-chord moment: cm_ac to the stall; then the normal force
        # cn = cl cos a + cd sin a acting at x_cp/c moving linearly from 0.25 at the stall
        # to 0.5 at 90 deg (cm_ac fading out) and to 0.75 at 180 deg
        cn = cl * _cosd(t) + cd * _sind(t)
        cm = np.full_like(t, self.cm_ac)
        post = (t > self.t_max) & fwd
        s = (t[post] - self.t_max) / (90.0 - self.t_max)
        cm[post] = self.cm_ac * (1.0 - s) - 0.25 * s * cn[post]
        cm[rev] = _reversed_cm(t[rev], cn[rev])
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
    ranges : tuple of (float, float, str)
        The table's pieces: (from, to [deg], what and where from), for the figure.
    """

    alpha_deg: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    header_lines: tuple[str, ...]
    inputs: dict
    ranges: tuple = ()

    def __getitem__(self, key: str) -> np.ndarray:
        if key not in _COLUMNS:
            raise KeyError(key)
        return getattr(self, key)

    def to_frame(self):
        """The table as a pandas DataFrame (columns alpha_deg, cl, cd, cm)."""
        import pandas as pd

        return pd.DataFrame({k: getattr(self, k) for k in _COLUMNS})


_METHOD_LINES = (
    "method: tunnel.section_builder.build_section_table, on a 1-deg grid. Side coordinate t = alpha "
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
    ranges = []
    for p, sign in ((pos, 1.0), (neg, -1.0)):
        for lo, hi, what in ((p.t_l0, p.t_le, "summary values: linear lift"),
                             (p.t_le, p.t_max, "C1 rounding to cl_max"), (p.t_max, p.t_de, "post-stall drop"),
                             (p.t_de, 90.0, "Viterna-Corrigan"), (90.0, 180.0, "Sheldahl-Klimas shape")):
            ranges.append(tuple(sorted((sign * lo, sign * hi))) + (what,))
    return SectionTable(alpha_deg=alpha, cl=cl, cd=cd, cm=cm, header_lines=tuple(header),
                        inputs={k: v for k, (v, _) in inputs.items()}, ranges=tuple(ranges))


# --------------------------------------------------------------------------------------------
# From a polar over the attached range
# --------------------------------------------------------------------------------------------

#: Default width of the C1 blend from a polar's last point into Viterna-Corrigan [deg].
POLAR_BLEND_DEG = 5.0


def _smoothstep(x: np.ndarray) -> np.ndarray:
    """3 x^2 - 2 x^3 on [0, 1] (clipped): 0 -> 1 with zero slope at both ends."""
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


@dataclass(frozen=True, slots=True)
class _PolarSide:
    """The extension of a polar beyond one of its ends, in side coordinates t = sign * alpha.

    From the end ``t_s`` (Viterna's a_s, with the polar's cl, cd, cm and their slopes there)
    the polar's tangent line fades into Viterna & Corrigan's curves over ``blend`` degrees
    through a smoothstep weight, so cl, cd and cm are C1 at both ends of the blend; cm fades
    from its value at t_s into the normal force at x_cp/c 0.25 -> 0.5 at 90 deg as in
    `build_section_table`; 90..180 deg as there.
    """

    t_s: float
    cl_s: float
    dcl_s: float
    cd_s: float
    dcd_s: float
    cm_s: float
    dcm_s: float
    blend: float
    cd_max: float

    def check(self, side: str) -> None:
        if not 0.0 < self.t_s < 90.0 - self.blend:
            raise ValueError(f"{side} side: the polar must end between 0 and {90.0 - self.blend:g} deg "
                             f"from zero incidence (ends at {self.t_s:g} deg in side coordinates)")
        if not self.cl_s > 0.0:
            raise ValueError(f"{side} side: cl at the end of the polar must be of the side's sign "
                             f"(got {self.cl_s:g} in side coordinates): the polar must reach past the "
                             "zero-lift angle on both sides")
        if not 0.0 < self.cd_s < self.cd_max:
            raise ValueError(f"{side} side: cd at the end of the polar must lie between 0 and Cd_max "
                             f"{self.cd_max:g} (got {self.cd_s:g})")

    def forward(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """cl, cd, cm for t_s <= t <= 90 deg."""
        t = np.asarray(t, dtype=float)
        dt = t - self.t_s
        w = _smoothstep(dt / self.blend)
        v_cl, v_cd = viterna_corrigan(t, self.t_s, self.cl_s, self.cd_s, self.cd_max)
        cl = (1.0 - w) * (self.cl_s + self.dcl_s * dt) + w * v_cl
        cd = (1.0 - w) * (self.cd_s + self.dcd_s * dt) + w * v_cd
        cn = cl * _cosd(t) + cd * _sind(t)
        s = dt / (90.0 - self.t_s)
        cm_post = self.cm_s * (1.0 - s) - 0.25 * s * cn
        cm = (1.0 - w) * (self.cm_s + self.dcm_s * dt) + w * cm_post
        return cl, cd, cm

    def reversed_scale(self) -> tuple[float, float, float]:
        cl_45, cl_90 = self.forward(np.array([45.0, 90.0]))[0]
        return _reversed_scale(cl_45, cl_90, self.cd_max)

    def curves(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """cl, cd, cm for t_s <= t <= 180 deg."""
        t = np.asarray(t, dtype=float)
        cl, cd, cm = (np.empty_like(t) for _ in range(3))
        fwd = t <= 90.0
        cl[fwd], cd[fwd], cm[fwd] = self.forward(t[fwd])
        rev = ~fwd
        cl[rev], cd[rev] = _reversed_flow(t[rev], *self.reversed_scale())
        cm[rev] = _reversed_cm(t[rev], cl[rev] * _cosd(t[rev]) + cd[rev] * _sind(t[rev]))
        return cl, cd, cm


_POLAR_METHOD_LINES = (
    "method: tunnel.section_builder.build_from_polar, on a 1-deg grid. Inside the polar's range: the "
    "shape-preserving PCHIP through its points (cl, cd, cm). Side coordinate t = alpha beyond its last "
    "point, t = -alpha (cl and cm negated) beyond its first:",
    "method:   from the polar's end a_s: Viterna & Corrigan (NASA CP-2230, 1981), Cl = Cd_max/2 sin 2a + "
    "K_l cos^2 a / sin a, Cd = Cd_max sin^2 a + K_d cos a, started at (a_s, Cl_s, Cd_s) of the polar;",
    "method:   C1 blend: f = (1 - w) (f_s + f'_s (t - a_s)) + w f_VC, w = 3 x^2 - 2 x^3, x = (t - a_s)/blend "
    "clipped to [0, 1], for cl, cd and cm (f'_s the PCHIP's one-sided slope at the polar's end);",
    "method:   cm beyond the polar: f_VC = cm_s (1 - s) - 0.25 s cn, cn = cl cos a + cd sin a, "
    "s = (t - a_s)/(90 - a_s) (x_cp/c from 0.25 to 0.5 at 90 deg);",
    "method:   90..180 deg: the shape of Sheldahl & Klimas (SAND80-2114, 1981) NACA 0015 30..180 deg "
    "data (PCHIP): cl = k_cl S_cl(t) + (cl(90) - k_cl S_cl(90)) (180 - t)/90 with k_cl = cl(45)/S_cl(45), "
    "cd = (Cd_max / S_cd(90)) S_cd(t); cl(+-180) = 0; cm = -cn (0.5 + 0.25 (t - 90)/90).",
)


def build_from_polar(
    alpha_deg, cl, cd, cm, *,
    aspect_ratio: float = math.inf,
    blend_deg: float = POLAR_BLEND_DEG,
    title: str = "section table built from a polar",
    polar_source: str = "(source not stated)",
    sources: Mapping[str, str] | None = None,
    notes: Sequence[str] = (),
    method_lines: Sequence[str] = (),
) -> SectionTable:
    """Build a full -180..180 deg table from a polar over the attached range.

    Parameters
    ----------
    alpha_deg, cl, cd, cm : array_like, shape (n,)
        The polar [deg, -]: alpha strictly increasing, from below the
        negative stall (or at least below the zero-lift angle) to past the
        positive stall; cm about the quarter chord.  Points need not lie on
        whole degrees.
    aspect_ratio : float
        For Viterna's ``Cd_max`` (`viterna_cd_max`); default the 2-D 2.01.
    blend_deg : float
        Width of the C1 blend from the polar's tangent at each end into the
        Viterna-Corrigan curves [deg] (numerical, not a physical parameter).
    title, polar_source : str
        First header line and where the polar comes from.
    sources : mapping, optional
        ``aspect_ratio`` / ``blend_deg`` -> source text.
    notes, method_lines : sequence of str
        Further header lines (``method_lines`` right after the method,
        e.g. how the polar itself was made).

    Returns
    -------
    SectionTable
        ``inputs`` holds the polar's range, its end values, ``aspect_ratio``,
        ``blend_deg``, and the table's cl_max and its angle.

    Raises
    ------
    ValueError
        A polar that is too short, not increasing, not finite, that does not
        reach past the zero-lift angle on both sides, or ends beyond
        ``90 - blend_deg`` deg.
    """
    from scipy.interpolate import PchipInterpolator

    a = np.asarray(alpha_deg, dtype=float)
    cols = {"cl": np.asarray(cl, dtype=float), "cd": np.asarray(cd, dtype=float),
            "cm": np.asarray(cm, dtype=float)}
    if a.ndim != 1 or a.size < 4:
        raise ValueError(f"polar: need at least 4 points (got {a.size})")
    for k, v in {"alpha_deg": a, **cols}.items():
        if v.shape != a.shape:
            raise ValueError(f"polar: column {k!r} has {v.size} values for {a.size} angles")
        if not np.all(np.isfinite(v)):
            raise ValueError(f"polar: column {k!r}: non-finite value")
    if np.any(np.diff(a) <= 0.0):
        raise ValueError("polar: alpha_deg must increase strictly")
    if not blend_deg > 0:
        raise ValueError(f"blend_deg: must be > 0 (got {blend_deg})")
    cd_max = viterna_cd_max(aspect_ratio)
    interp = {k: PchipInterpolator(a, v) for k, v in cols.items()}

    def end(i: int, sign: float) -> _PolarSide:
        x = a[i]
        val = {k: float(f(x)) for k, f in interp.items()}
        der = {k: float(f(x, 1)) for k, f in interp.items()}
        # side coordinates: t = sign alpha, cl_t = sign cl, cm_t = sign cm, cd as is;
        # d/dt = sign d/dalpha, so the slopes of cl and cm keep their sign and cd's flips with it.
        # A polar that ends at its extreme lift ends at the stall: zero lift slope there (the
        # PCHIP's three-point end slope would carry the tangent past the maximum)
        if sign * val["cl"] >= np.max(sign * cols["cl"]):
            der["cl"] = 0.0
        return _PolarSide(t_s=sign * x, cl_s=sign * val["cl"], dcl_s=der["cl"], cd_s=val["cd"],
                          dcd_s=sign * der["cd"], cm_s=sign * val["cm"], dcm_s=der["cm"],
                          blend=float(blend_deg), cd_max=cd_max)

    pos, neg = end(-1, 1.0), end(0, -1.0)
    pos.check("positive")
    neg.check("negative")

    alpha = np.arange(-180, 181).astype(float)
    out = {k: np.empty_like(alpha) for k in cols}
    inside = (alpha >= a[0]) & (alpha <= a[-1])
    for k, f in interp.items():
        out[k][inside] = f(alpha[inside])
    up = alpha > a[-1]
    out["cl"][up], out["cd"][up], out["cm"][up] = pos.curves(alpha[up])
    dn = alpha < a[0]
    cln, cdn, cmn = neg.curves(-alpha[dn])
    out["cl"][dn], out["cd"][dn], out["cm"][dn] = -cln, cdn, -cmn
    tcl, tcd, tcm = (out[k] + 0.0 for k in ("cl", "cd", "cm"))
    for key, v in (("cl", tcl), ("cd", tcd), ("cm", tcm)):
        if v[0] != v[-1]:                               # a bug, not an input error
            raise AssertionError(f"{key}: generated table not periodic ({v[0]!r} vs {v[-1]!r})")

    # the stall: the extremes over the polar and its blends (deep stall may exceed it near 45 deg)
    near = (alpha >= a[0] - blend_deg) & (alpha <= a[-1] + blend_deg)
    i_max = int(np.argmax(np.where(near, tcl, -np.inf)))
    i_min = int(np.argmin(np.where(near, tcl, np.inf)))
    inputs = {
        "polar_alpha_min": (float(a[0]), "deg"), "polar_alpha_max": (float(a[-1]), "deg"),
        "polar_points": (float(a.size), ""),
        "aspect_ratio": (float(aspect_ratio), ""), "blend_deg": (float(blend_deg), "deg"),
    }
    sources = dict(sources or {})
    unknown = set(sources) - set(inputs)
    if unknown:
        raise ValueError(f"sources: unknown input name(s) {', '.join(sorted(unknown))}")
    defaults = {
        "polar_alpha_min": f"the polar: {polar_source}", "polar_alpha_max": f"the polar: {polar_source}",
        "polar_points": f"the polar: {polar_source}",
        "aspect_ratio": math.isinf(aspect_ratio) and "default: 2-D section (AR > 50 -> Cd_max 2.01)",
        "blend_deg": blend_deg == POLAR_BLEND_DEG and "default: numerical C1 join width [D]",
    }
    header = [f"source: {title}", *_POLAR_METHOD_LINES, *method_lines]
    for key, (value, unit) in inputs.items():
        where = sources.get(key) or defaults.get(key) or "(source not stated)"
        header.append(f"input {key} = {value:.6g}{' ' + unit if unit else ''}  [{where}]")
    for name, p, sign in (("positive", pos, 1.0), ("negative", neg, -1.0)):
        k_cl, offset, k_cd = p.reversed_scale()
        ss, cs = float(_sind(p.t_s)), float(_cosd(p.t_s))
        k_l = (p.cl_s - cd_max * ss * cs) * ss / cs**2
        k_d = (p.cd_s - cd_max * ss**2) / cs
        header.append(f"derived {name} side: Viterna a_s = {sign * p.t_s:.6g} deg, Cl_s = {sign * p.cl_s:.6g}, "
                      f"Cd_s = {p.cd_s:.6g}, Cd_max = {cd_max:.6g}, K_l = {k_l:.6g}, K_d = {k_d:.6g}; "
                      f"90..180 deg: k_cl = {k_cl:.6g}, ramp offset = {offset:.6g}, k_cd = {k_cd:.6g}")
    header.append(f"derived table: cl_max = {tcl[i_max]:.6g} at {alpha[i_max]:g} deg, "
                  f"cl_min = {tcl[i_min]:.6g} at {alpha[i_min]:g} deg (1-deg grid, over the polar and its blends)")
    header.extend(notes)
    res = {k: v for k, (v, _) in inputs.items()}
    res.update(cl_max=float(tcl[i_max]), alpha_cl_max=float(alpha[i_max]),
               cl_min=float(tcl[i_min]), alpha_cl_min=float(alpha[i_min]))
    ranges = [(float(a[0]), float(a[-1]), f"polar: {polar_source}")]
    for p, sign in ((pos, 1.0), (neg, -1.0)):
        for lo, hi, what in ((p.t_s, p.t_s + p.blend, "C1 blend"), (p.t_s + p.blend, 90.0, "Viterna-Corrigan"),
                             (90.0, 180.0, "Sheldahl-Klimas shape")):
            ranges.append(tuple(sorted((sign * lo, sign * hi))) + (what,))
    return SectionTable(alpha_deg=alpha, cl=tcl, cd=tcd, cm=tcm, header_lines=tuple(header), inputs=res,
                        ranges=tuple(ranges))


# --------------------------------------------------------------------------------------------
# From an airfoil and a Reynolds number through NeuralFoil, with a measured stall
# --------------------------------------------------------------------------------------------

#: NeuralFoil's evaluation grid [deg] and the confidence below which its points are not used.
AIRFOIL_ALPHA_DEG = np.arange(-25.0, 25.01, 0.5)
AIRFOIL_MIN_CONFIDENCE = 0.9
#: Degrees of NeuralFoil's own post-stall kept beyond each cl extreme; 0: Viterna-Corrigan starts at
#: the stall, as Viterna & Corrigan intended (a_s the stall angle), with the polar's zero slope there.
AIRFOIL_POST_STALL_DEG = 0.0


def airfoil_coordinates(airfoil: str) -> tuple[np.ndarray, str]:
    """Coordinates of a named airfoil, or of a coordinate file, and where they come from.

    ``airfoil``: a NACA designation (``"64(2)-415"``, ``"naca642415"``, ``"2412"``), any name
    of the airfoil database shipped with AeroSandbox (UIUC coordinates), or the path of a
    Selig/Lednicer ``.dat`` file.  Returns the (n, 2) coordinates and a one-line source.
    """
    import warnings
    from pathlib import Path

    import aerosandbox as asb

    path = Path(airfoil)
    if path.suffix.lower() == ".dat" or path.is_file():
        if not path.is_file():
            raise ValueError(f"airfoil: no coordinate file {airfoil!r}")
        af = asb.Airfoil(name=path.stem, coordinates=str(path))
        if af.coordinates is None or len(af.coordinates) < 10:
            raise ValueError(f"airfoil: cannot read coordinates from {airfoil!r}")
        return np.asarray(af.coordinates, dtype=float), f"coordinate file {airfoil}"
    import re

    key = "".join(ch for ch in airfoil.lower() if ch.isalnum())
    digits = key[4:] if key.startswith("naca") else key
    # database files of 6-series sections may drop the subscript: 64(2)-015 is "n64015.dat",
    # accepted only when the file's title line carries the whole designation
    short = "".join(ch for ch in re.sub(r"\(\d\)", "", airfoil.lower()) if ch.isalnum())
    short = short[4:] if short.startswith("naca") else short
    names = ["naca" + digits if digits.isdigit() else key, "n" + digits, key, "n" + short, "naca" + short]
    tried = []
    for i, name in enumerate(dict.fromkeys(names)):
        tried.append(name)
        db = Path(asb.__file__).parent / "geometry" / "airfoil" / "airfoil_database" / f"{name}.dat"
        title = db.read_text(errors="replace").splitlines()[0].strip() if db.is_file() else ""
        if name.endswith(short) and short != digits and digits not in "".join(ch for ch in title if ch.isdigit()):
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            af = asb.Airfoil(name)
        if af.coordinates is not None and len(af.coordinates) >= 10:
            if db.is_file():
                where = f"AeroSandbox {asb.__version__} airfoil database file {name}.dat ({title!r})"
            else:
                where = f"AeroSandbox {asb.__version__} generated NACA coordinates for {name!r}"
            return np.asarray(af.coordinates, dtype=float), where
    raise ValueError(f"airfoil: {airfoil!r} not found (tried {', '.join(tried)} in AeroSandbox's "
                     "database and NACA generator); give a .dat coordinate file instead")


def neuralfoil_polar(coordinates: np.ndarray, reynolds: float, *, n_crit: float = 9.0,
                     xtr_upper: float = 1.0, xtr_lower: float = 1.0, model_size: str = "xlarge",
                     alpha_deg: np.ndarray = AIRFOIL_ALPHA_DEG) -> dict:
    """NeuralFoil's cl, cd, cm (c/4) and analysis confidence at ``alpha_deg`` [deg]."""
    import neuralfoil as nf

    if not reynolds > 0:
        raise ValueError(f"reynolds: must be > 0 (got {reynolds})")
    r = nf.get_aero_from_coordinates(np.asarray(coordinates, dtype=float), alpha=np.asarray(alpha_deg, float),
                                     Re=float(reynolds), n_crit=float(n_crit), xtr_upper=float(xtr_upper),
                                     xtr_lower=float(xtr_lower), model_size=model_size)
    return {"alpha_deg": np.asarray(alpha_deg, float), "cl": np.asarray(r["CL"], float),
            "cd": np.asarray(r["CD"], float), "cm": np.asarray(r["CM"], float),
            "confidence": np.asarray(r["analysis_confidence"], float), "version": nf.__version__}


def attached_range(polar: Mapping[str, np.ndarray], post_stall_deg: float = AIRFOIL_POST_STALL_DEG,
                   min_confidence: float = AIRFOIL_MIN_CONFIDENCE) -> np.ndarray:
    """Boolean mask of the polar points kept: the contiguous run around zero incidence where the
    confidence is at least ``min_confidence``, cut ``post_stall_deg`` beyond each cl extreme."""
    a, cl, conf = (np.asarray(polar[k], float) for k in ("alpha_deg", "cl", "confidence"))
    i0 = int(np.argmin(np.abs(a)))
    if conf[i0] < min_confidence:
        raise ValueError(f"polar: confidence {conf[i0]:.2f} at zero incidence is below {min_confidence}")
    lo = i0
    while lo > 0 and conf[lo - 1] >= min_confidence:
        lo -= 1
    hi = i0
    while hi < a.size - 1 and conf[hi + 1] >= min_confidence:
        hi += 1
    keep = np.zeros(a.size, bool)
    keep[lo:hi + 1] = True
    i_max = lo + int(np.argmax(cl[lo:hi + 1]))
    i_min = lo + int(np.argmin(cl[lo:hi + 1]))
    keep &= (a <= a[i_max] + post_stall_deg) & (a >= a[i_min] - post_stall_deg)
    return keep


def cap_stall(alpha_deg, cl, *, cl_max: float | None = None, alpha_cl_max: float | None = None,
              side: float = 1.0) -> tuple[np.ndarray, np.ndarray, dict]:
    """Move one side's stall of a polar to measured values, C1 and monotone.

    ``cl_max`` (a cap, or a raise): cl values c above ``c_b = c_p - 3 |c_p - cl_max|`` on the
    side (c_p the polar's extreme) are remapped by ``c_b + (cl_max - c_b) phi(x)``,
    ``x = (c - c_b)/(c_p - c_b)``, ``phi = a x + (1 - a) x^2``, ``a = (c_p - c_b)/(cl_max - c_b)``
    (1.5 for a cap, 0.75 for a raise): slope 1 at c_b (C1), increasing (a <= 2), so the stall
    stays at its angle and no new extremum appears.  ``alpha_cl_max``: angles above
    ``a_b = (alpha_l0 + a_p)/2`` are remapped by the cubic Hermite with unit slopes from
    (a_b, a_b) to (a_p, alpha_cl_max), shifted by ``alpha_cl_max - a_p`` beyond (C1, monotone
    while the Fritsch-Carlson condition holds).  ``side`` -1 acts on the negative stall (cl_min,
    alpha_cl_min).  Returns the new alpha, cl and a dict of what was done.
    """
    a = side * np.asarray(alpha_deg, float)
    c = side * np.asarray(cl, float)
    order = np.argsort(a)
    a, c = a[order], c[order]
    up = np.flatnonzero((c[:-1] < 0.0) & (c[1:] >= 0.0))
    if not up.size:
        raise ValueError("polar: no zero-lift angle")
    k = up[np.argmin(np.abs(a[up]))]
    a_l0 = a[k] - c[k] * (a[k + 1] - a[k]) / (c[k + 1] - c[k])
    on = a > a_l0
    i_p = int(np.flatnonzero(on)[np.argmax(c[on])])
    c_p, a_p = float(c[i_p]), float(a[i_p])
    done = {"polar_cl_extreme": side * c_p, "polar_alpha_extreme": side * a_p}
    if cl_max is not None:
        t = side * float(cl_max)
        d = c_p - t
        if not t > 0:
            raise ValueError(f"cl_max: must be of the side's sign (got {cl_max})")
        if d != 0.0:
            c_b = c_p - 3.0 * abs(d)
            if not c_b > 0:
                raise ValueError(f"cl_max: {cl_max:g} too far from the polar's {side * c_p:g} for a "
                                 "monotone remap (needs |change| < a third of it)")
            aa = (c_p - c_b) / (t - c_b)
            sel = on & (c > c_b)
            x = (c[sel] - c_b) / (c_p - c_b)
            c = c.copy()
            c[sel] = c_b + (t - c_b) * (aa * x + (1.0 - aa) * x * x)
            done.update(cl_remap_from=side * c_b, cl_extreme=side * t)
    if alpha_cl_max is not None:
        t_a = side * float(alpha_cl_max)
        a_b = 0.5 * (a_l0 + a_p)
        h = a_p - a_b
        m = (t_a - a_b) / h
        if not (m > 0 and 1.0 / m <= 3.0 and m <= 3.0):
            raise ValueError(f"alpha_cl_max: {alpha_cl_max:g} deg too far from the polar's "
                             f"{side * a_p:g} deg for a monotone remap")
        mid = (a > a_b) & (a <= a_p)
        beyond = a > a_p
        a = a.copy()
        s = (a[mid] - a_b) / h
        a[mid] = ((2 * s**3 - 3 * s**2 + 1) * a_b + (s**3 - 2 * s**2 + s) * h
                  + (-2 * s**3 + 3 * s**2) * t_a + (s**3 - s**2) * h)
        a[beyond] += t_a - a_p
        done.update(alpha_remap_from=side * a_b, alpha_extreme=side * t_a)
    back = np.empty_like(order)
    back[order] = np.arange(order.size)
    return side * a[back], side * c[back], done


def build_from_airfoil(
    airfoil: str, reynolds: float, *,
    n_crit: float = 9.0, xtr_upper: float = 1.0, xtr_lower: float = 1.0, model_size: str = "xlarge",
    cl_max: float | None = None, alpha_cl_max: float | None = None,
    cl_min: float | None = None, alpha_cl_min: float | None = None,
    reference_cl_max: float | None = None,
    post_stall_deg: float = AIRFOIL_POST_STALL_DEG,
    aspect_ratio: float = math.inf, blend_deg: float = POLAR_BLEND_DEG,
    title: str | None = None, sources: Mapping[str, str] | None = None, notes: Sequence[str] = (),
) -> SectionTable:
    """Build a full table from an airfoil at a Reynolds number through NeuralFoil.

    NeuralFoil (trained on XFOIL) gives cl, cd, cm over -25..25 deg (0.5-deg steps); the points
    kept are those of `attached_range`.  Optionally the stall is moved to measured values
    (`cap_stall`: ``cl_max``/``alpha_cl_max`` on the positive side, ``cl_min``/``alpha_cl_min``
    on the negative), then the polar is extended by `build_from_polar`.

    Parameters
    ----------
    airfoil : str
        See `airfoil_coordinates`.
    reynolds : float
        Chord Reynolds number.
    n_crit, xtr_upper, xtr_lower, model_size
        NeuralFoil's (XFOIL's) e^n amplification ratio (9: a clean tunnel), forced transition
        locations (1: free transition), network size.
    cl_max, alpha_cl_max, cl_min, alpha_cl_min : float, optional
        Measured stall values to impose [-, deg]; their sources go in ``sources``.
    reference_cl_max : float, optional
        A measured cl_max the table is compared with (header only: the distance is recorded).
    sources : mapping, optional
        Input name -> source, for ``reynolds``, ``n_crit``, ``cl_max``, ``alpha_cl_max``,
        ``cl_min``, ``alpha_cl_min``, ``reference_cl_max``, ``airfoil``, ``aspect_ratio``,
        ``blend_deg``.
    """
    coords, where = airfoil_coordinates(airfoil)
    polar = neuralfoil_polar(coords, reynolds, n_crit=n_crit, xtr_upper=xtr_upper, xtr_lower=xtr_lower,
                             model_size=model_size)
    keep = attached_range(polar, post_stall_deg)
    a, cl, cd, cm = (polar[k][keep] for k in ("alpha_deg", "cl", "cd", "cm"))
    raw_max = float(cl.max()), float(a[np.argmax(cl)])
    raw_min = float(cl.min()), float(a[np.argmin(cl)])
    done_pos = done_neg = {}
    if cl_max is not None or alpha_cl_max is not None:
        a, cl, done_pos = cap_stall(a, cl, cl_max=cl_max, alpha_cl_max=alpha_cl_max, side=1.0)
    if cl_min is not None or alpha_cl_min is not None:
        a, cl, done_neg = cap_stall(a, cl, cl_max=cl_min, alpha_cl_max=alpha_cl_min, side=-1.0)
    sources = dict(sources or {})
    given = {"reynolds": reynolds, "n_crit": n_crit, "xtr_upper": xtr_upper, "xtr_lower": xtr_lower,
             "cl_max": cl_max, "alpha_cl_max": alpha_cl_max, "cl_min": cl_min, "alpha_cl_min": alpha_cl_min,
             "reference_cl_max": reference_cl_max, "post_stall_deg": post_stall_deg}
    unknown = set(sources) - set(given) - {"airfoil", "aspect_ratio", "blend_deg"}
    if unknown:
        raise ValueError(f"sources: unknown input name(s) {', '.join(sorted(unknown))}")
    method = [
        f"method: polar from NeuralFoil {polar['version']} (model {model_size!r}, trained on XFOIL) for airfoil "
        f"{airfoil!r} [{sources.get('airfoil') or where}], at -25..25 deg step 0.5; kept: the contiguous "
        f"points around 0 deg with analysis confidence >= {AIRFOIL_MIN_CONFIDENCE:g}, up to "
        f"{post_stall_deg:g} deg past each cl extreme;",
        f"method:   NeuralFoil's polar: cl_max {raw_max[0]:.4g} at {raw_max[1]:g} deg, cl_min {raw_min[0]:.4g} at "
        f"{raw_min[1]:g} deg, kept {a.size} points from {a.min():g} to {a.max():g} deg;",
    ]
    for name, done in (("positive", done_pos), ("negative", done_neg)):
        if "cl_extreme" in done:
            method.append(f"method:   {name} stall CAPPED/SHIFTED from measured data (tunnel.section_builder.cap_stall): "
                          f"cl extreme {done['polar_cl_extreme']:.4g} -> {done['cl_extreme']:.4g}, remapped C1 "
                          f"and monotone above cl {done['cl_remap_from']:.4g};")
        if "alpha_extreme" in done:
            method.append(f"method:   {name} stall angle SHIFTED from measured data: {done['polar_alpha_extreme']:g} -> "
                          f"{done['alpha_extreme']:g} deg (cubic Hermite remap of alpha above "
                          f"{done['alpha_remap_from']:.4g} deg, unit end slopes);")
    inputs_lines = []
    for key, v in given.items():
        if v is None:
            continue
        default = {"n_crit": "default: e^9, a clean wind tunnel (XFOIL's standard)",
                   "xtr_upper": "default: free transition", "xtr_lower": "default: free transition",
                   "post_stall_deg": "default [D]: Viterna-Corrigan from the stall (NASA CP-2230); XFOIL-trained post-stall not used"}.get(key)
        inputs_lines.append(f"input {key} = {float(v):.6g}  [{sources.get(key) or default or '(source not stated)'}]")
    t = build_from_polar(
        a, cl, cd, cm, aspect_ratio=aspect_ratio, blend_deg=blend_deg,
        title=title or f"NACA/airfoil {airfoil} at Re {reynolds:.3g}: -180..180 deg table built by tunnel sections "
                       "build from NeuralFoil",
        polar_source=f"NeuralFoil {polar['version']} at Re {reynolds:.4g}",
        sources={k: v for k, v in sources.items() if k in ("aspect_ratio", "blend_deg")},
        method_lines=(*method, *inputs_lines), notes=notes)
    extra = []
    if reference_cl_max is not None:
        extra.append(f"derived: table cl_max {t.inputs['cl_max']:.4g} stands {t.inputs['cl_max'] - reference_cl_max:+.4g} "
                     f"from the reference cl_max {reference_cl_max:.4g} "
                     f"[{sources.get('reference_cl_max') or '(source not stated)'}]")
    inputs = dict(t.inputs)
    inputs.update({k: v for k, v in given.items() if v is not None})
    inputs.update(neuralfoil_cl_max=raw_max[0], neuralfoil_alpha_cl_max=raw_max[1],
                  neuralfoil_cl_min=raw_min[0], neuralfoil_alpha_cl_min=raw_min[1])
    return SectionTable(alpha_deg=t.alpha_deg, cl=t.cl, cd=t.cd, cm=t.cm,
                        header_lines=t.header_lines[:len(t.header_lines) - len(notes)] + tuple(extra) + tuple(notes),
                        inputs=inputs, ranges=t.ranges)


# --------------------------------------------------------------------------------------------
# Recipe files (``tunnel sections build RECIPE.toml``)
# --------------------------------------------------------------------------------------------

_SUMMARY_KEYS = ("alpha_l0", "cl_alpha", "alpha_linear_end", "alpha_cl_max", "cl_max", "cm_ac", "cd_min",
                 "stall_drop_deg", "cl_after_drop", "cd_stall", "cd_after_drop", "alpha_linear_start",
                 "alpha_cl_min", "cl_min", "stall_drop_deg_neg", "cl_after_drop_neg")
_SUMMARY_REQUIRED = _SUMMARY_KEYS[:8]
_AIRFOIL_KEYS = ("airfoil", "reynolds", "n_crit", "xtr_upper", "xtr_lower", "model_size", "cl_max", "alpha_cl_max",
                 "cl_min", "alpha_cl_min", "reference_cl_max", "post_stall_deg")
_TOP_KEYS = ("title", "method", "output", "aspect_ratio", "blend_deg", "notes", "inputs", "sources")


def read_polar_csv(path) -> dict:
    """A polar CSV: ``#`` comment lines, a header naming ``alpha_deg, cl, cd, cm`` (cm optional,
    zero), one row per angle.  Returns the columns and the comment lines."""
    from pathlib import Path

    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"cannot read polar: {getattr(exc, 'strerror', None) or type(exc).__name__}") from None
    comments, header, rows = [], None, []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            comments.append(line[1:].strip())
            continue
        cells = [c.strip() for c in line.split(",")]
        if header is None:
            header = cells
            for col in ("alpha_deg", "cl", "cd"):
                if col not in header:
                    raise ValueError(f"polar: missing column {col!r} (header line {lineno}: {line!r})")
            unknown = set(header) - {"alpha_deg", "cl", "cd", "cm"}
            if unknown:
                raise ValueError(f"polar: line {lineno}: unknown column(s) {', '.join(sorted(unknown))}")
            continue
        if len(cells) != len(header):
            raise ValueError(f"polar: line {lineno}: {len(cells)} values for {len(header)} columns")
        try:
            rows.append([float(c) for c in cells])
        except ValueError:
            raise ValueError(f"polar: line {lineno}: a value is not a number ({line!r})") from None
    if header is None or not rows:
        raise ValueError("polar: no header line or no data rows")
    data = np.array(rows)
    out = {col: data[:, i] for i, col in enumerate(header)}
    out.setdefault("cm", np.zeros(len(rows)))
    out["comments"] = comments
    return out


def build_from_recipe(path) -> tuple[SectionTable, "object"]:
    """Read a recipe TOML and build its table; returns (table, output CSV path).

    The recipe: ``method`` = ``"summary"`` | ``"polar"`` | ``"airfoil"``; ``[inputs]`` the
    method's inputs (`build_section_table`'s keywords; ``file`` of a polar CSV; `build_from_airfoil`'s
    ``airfoil``, ``reynolds`` and options); ``[sources]`` input name -> where it comes from (for a
    polar: ``file``); optional ``title``, ``output`` (CSV path relative to the recipe; default the
    recipe's name with ``.csv``), ``aspect_ratio``, ``blend_deg``, ``notes`` (list of lines).

    Raises
    ------
    tunnel.io.toml.InputError
        One line naming the file and the key.
    """
    import tomllib
    from pathlib import Path

    from tunnel.io.toml import InputError

    file = str(path)
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(file, "", f"cannot read: {exc.strerror or type(exc).__name__}") from None
    except UnicodeDecodeError:
        raise InputError(file, "", "not a UTF-8 text file") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(file, "", f"TOML syntax error: {exc}") from None
    for k in data:
        if k not in _TOP_KEYS:
            raise InputError(file, k, f"unknown key (known: {', '.join(_TOP_KEYS)})")
    method = data.get("method")
    if method not in ("summary", "polar", "airfoil"):
        raise InputError(file, "method", f"expected 'summary', 'polar' or 'airfoil' (got {method!r})")
    inputs = data.get("inputs", {})
    sources = data.get("sources", {})
    for key, v in (("inputs", inputs), ("sources", sources)):
        if not isinstance(v, dict):
            raise InputError(file, key, "expected a table")
    for k, v in sources.items():
        if not isinstance(v, str):
            raise InputError(file, f"sources.{k}", f"expected a string (got {type(v).__name__})")
    notes = data.get("notes", [])
    if not (isinstance(notes, list) and all(isinstance(n, str) for n in notes)):
        raise InputError(file, "notes", "expected an array of strings")
    notes = [n if n.startswith("note:") else f"note: {n}" for n in notes]
    common = {}
    for k in ("aspect_ratio", "blend_deg"):
        if k in data:
            if isinstance(data[k], bool) or not isinstance(data[k], (int, float)):
                raise InputError(file, k, f"expected a number (got {data[k]!r})")
            common[k] = float(data[k])
    title = data.get("title")
    if title is not None and not isinstance(title, str):
        raise InputError(file, "title", "expected a string")
    out = p.parent / data["output"] if "output" in data else p.with_suffix(".csv")

    def number(k):
        v = inputs[k]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise InputError(file, f"inputs.{k}", f"expected a number (got {v!r})")
        return float(v)

    try:
        if method == "summary":
            for k in inputs:
                if k not in _SUMMARY_KEYS:
                    raise InputError(file, f"inputs.{k}", f"unknown input (known: {', '.join(_SUMMARY_KEYS)})")
            for k in _SUMMARY_REQUIRED:
                if k not in inputs:
                    raise InputError(file, f"inputs.{k}", "missing key")
            kw = {k: number(k) for k in inputs}
            if "blend_deg" in common:
                raise InputError(file, "blend_deg", "only for the 'polar' and 'airfoil' methods")
            table = build_section_table(**kw, **common, sources=sources, notes=notes,
                                        **({"title": title} if title else {}))
        elif method == "polar":
            if set(inputs) != {"file"} or not isinstance(inputs.get("file"), str):
                raise InputError(file, "inputs.file", "expected one key 'file', the polar CSV's path")
            src = sources.pop("file", None)
            if not src:
                raise InputError(file, "sources.file", "missing: say where the polar comes from")
            try:
                polar = read_polar_csv(p.parent / inputs["file"])
            except ValueError as exc:
                raise InputError(file, "inputs.file", f"{inputs['file']}: {exc}") from None
            table = build_from_polar(polar["alpha_deg"], polar["cl"], polar["cd"], polar["cm"], **common,
                                     title=title or f"section table built from the polar {inputs['file']}",
                                     polar_source=f"{inputs['file']}: {src}", sources=sources,
                                     notes=[*(f"polar file comment: {c}" for c in polar["comments"]), *notes])
        else:
            for k in inputs:
                if k not in _AIRFOIL_KEYS:
                    raise InputError(file, f"inputs.{k}", f"unknown input (known: {', '.join(_AIRFOIL_KEYS)})")
            for k in ("airfoil", "reynolds"):
                if k not in inputs:
                    raise InputError(file, f"inputs.{k}", "missing key")
            kw = {k: (inputs[k] if k in ("airfoil", "model_size") else number(k)) for k in inputs}
            for k in ("airfoil", "model_size"):
                if k in kw and not isinstance(kw[k], str):
                    raise InputError(file, f"inputs.{k}", "expected a string")
            airfoil = kw.pop("airfoil")
            reynolds = kw.pop("reynolds")
            table = build_from_airfoil(airfoil, reynolds, **kw, **common, title=title, sources=sources,
                                       notes=notes)
    except InputError:
        raise
    except ValueError as exc:
        msg = str(exc)
        key = msg.split(":", 1)[0] if ":" in msg else ""
        where = f"inputs.{key}" if key in inputs else (key if key in ("sources", "aspect_ratio", "blend_deg")
                                                       else "inputs")
        raise InputError(file, where, msg) from None
    return table, out
