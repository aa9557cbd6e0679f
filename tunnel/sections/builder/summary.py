"""A table from the summary values of a NACA report (`build_section_table`): a linear lift
curve, a C1 rounding to cl_max, a monotone post-stall drop, then the shared post-stall pieces
(`tunnel.sections.builder.post_stall`).  Angles in deg."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from tunnel.sections.builder.post_stall import (
    cosd,
    reversed_cm,
    reversed_flow,
    reversed_flow_scale,
    sind,
    viterna_cd_max,
    viterna_corrigan,
    viterna_zero_slope_cl,
)
from tunnel.sections.builder.table import SectionTable

__all__ = ["build_section_table"]


@dataclass(frozen=True, slots=True)
class _Side:
    """One side of the lift curve in the coordinate t = sign * alpha [deg], t >= t_l0.

    Lift and moment are ``sign *`` the side's values, so the negative side is
    described by the same formulas as the positive one.
    """

    t_l0: float  # zero-lift angle
    slope: float  # lift-curve slope [1/deg]
    t_le: float  # end of the linear range
    t_max: float  # angle of the extreme lift
    c_max: float  # extreme lift (positive)
    t_de: float  # end of the post-stall drop
    c_de: float  # lift at the end of the drop
    cm_ac: float  # pre-stall moment
    cd_min: float
    cd_stall: float  # drag at t_max
    cd_de: float  # drag at t_de (Viterna's Cd_s)
    cd_max: float  # Viterna's Cd_max

    def check(self, side: str) -> None:
        def bad(msg: str) -> ValueError:
            return ValueError(f"{side} side: {msg}")

        if not self.slope > 0:
            raise bad(f"cl_alpha must be > 0 (got {self.slope})")
        if not self.t_l0 < self.t_le < self.t_max < self.t_de < 90.0:
            raise bad(
                "need zero-lift angle < end of linear range < angle of cl extreme < end of drop "
                f"< 90 deg (got {self.t_l0:g}, {self.t_le:g}, {self.t_max:g}, {self.t_de:g} in "
                "side coordinates)"
            )
        c_le = self.slope * (self.t_le - self.t_l0)
        c_ext = self.slope * (self.t_max - self.t_l0)
        if not c_le < self.c_max < c_ext:
            raise bad(
                f"|cl extreme| {self.c_max:g} must lie between the linear lift at the end of the "
                f"linear range ({c_le:g}) and its extension to the stall angle ({c_ext:g})"
            )
        if not 0.0 < self.c_de < self.c_max:
            raise bad(f"|cl after the drop| {self.c_de:g} must lie between 0 and {self.c_max:g}")
        if not 0.0 < self.cd_min <= self.cd_stall <= self.cd_de < self.cd_max:
            raise bad(
                "need 0 < cd_min <= cd at stall <= cd after the drop < Cd_max "
                f"(got {self.cd_min:g}, {self.cd_stall:g}, {self.cd_de:g}, {self.cd_max:g})"
            )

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
        cd[pre] = self.cd_min + (self.cd_stall - self.cd_min) * ((t[pre] - self.t_l0) / (self.t_max - self.t_l0)) ** 2
        cd[drp] = self.cd_de + (self.cd_stall - self.cd_de) * w
        # Viterna-Corrigan from the end of the drop
        cl[vit], cd[vit] = viterna_corrigan(t[vit], self.t_de, self.c_de, self.cd_de, self.cd_max)
        return cl, cd

    def reversed_scale(self) -> tuple[float, float, float]:
        """(k_cl, offset, k_cd) of the 90..180 deg piece (see `reversed_flow_scale`)."""
        cl_45, cl_90 = self.forward(np.array([45.0, 90.0]))[0]
        return reversed_flow_scale(cl_45, cl_90, self.cd_max)

    def curves(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """cl, cd, cm for t_l0 <= t <= 180 deg (side coordinates)."""
        t = np.asarray(t, dtype=float)
        cl = np.empty_like(t)
        cd = np.empty_like(t)
        fwd = t <= 90.0
        cl[fwd], cd[fwd] = self.forward(t[fwd])
        rev = ~fwd
        cl[rev], cd[rev] = reversed_flow(t[rev], *self.reversed_scale())
        # quarter-chord moment: cm_ac to the stall; then the normal force
        # cn = cl cos a + cd sin a acting at x_cp/c moving linearly from 0.25 at the stall
        # to 0.5 at 90 deg (cm_ac fading out) and to 0.75 at 180 deg
        cn = cl * cosd(t) + cd * sind(t)
        cm = np.full_like(t, self.cm_ac)
        post = (t > self.t_max) & fwd
        s = (t[post] - self.t_max) / (90.0 - self.t_max)
        cm[post] = self.cm_ac * (1.0 - s) - 0.25 * s * cn[post]
        cm[rev] = reversed_cm(t[rev], cn[rev])
        return cl, cd, cm


_METHOD_LINES = (
    "method: tunnel.sections.builder.build_section_table, on a 1-deg grid. Side coordinate t = alpha "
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
                raise ValueError(
                    f"{'positive' if sign > 0 else 'negative'} side: the drop must end "
                    f"below 90 deg (ends at {sign * t_de:g})"
                )
            c_de = viterna_zero_slope_cl(t_de, cd_max)
        cd_de = cd_max * float(sind(t_de)) ** 2 if cd_after_drop is None else float(cd_after_drop)
        p = _Side(
            t_l0=t_l0,
            slope=float(cl_alpha),
            t_le=t_le,
            t_max=t_max,
            c_max=c_max,
            t_de=t_de,
            c_de=float(c_de),
            cm_ac=sign * float(cm_ac),
            cd_min=float(cd_min),
            cd_stall=cd_stall_v,
            cd_de=cd_de,
            cd_max=cd_max,
        )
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
    pos = side(
        float(alpha_l0),
        float(alpha_linear_end),
        float(alpha_cl_max),
        float(cl_max),
        float(stall_drop_deg),
        cl_after_drop,
        +1.0,
    )
    neg = side(0.0 - float(alpha_l0), -a_ls, -a_cmin, -c_min, drop_n, c_de_n, -1.0)

    alpha = np.arange(-180, 181).astype(float)
    on_pos = alpha >= alpha_l0
    cl = np.empty_like(alpha)
    cd = np.empty_like(alpha)
    cm = np.empty_like(alpha)
    cl[on_pos], cd[on_pos], cm[on_pos] = pos.curves(alpha[on_pos])
    cln, cdn, cmn = neg.curves(-alpha[~on_pos])
    cl[~on_pos], cd[~on_pos], cm[~on_pos] = -cln, cdn, -cmn
    cl, cd, cm = cl + 0.0, cd + 0.0, cm + 0.0  # no negative zeros
    for key, v in (("cl", cl), ("cd", cd), ("cm", cm)):
        if v[0] != v[-1]:  # a bug, not an input error
            raise AssertionError(f"{key}: generated table not periodic ({v[0]!r} vs {v[-1]!r})")

    inputs = {
        "alpha_l0": (float(alpha_l0), "deg"),
        "cl_alpha": (float(cl_alpha), "1/deg"),
        "alpha_linear_end": (float(alpha_linear_end), "deg"),
        "alpha_cl_max": (float(alpha_cl_max), "deg"),
        "cl_max": (float(cl_max), ""),
        "cm_ac": (float(cm_ac), ""),
        "cd_min": (float(cd_min), ""),
        "stall_drop_deg": (float(stall_drop_deg), "deg"),
        "cl_after_drop": (pos.c_de, ""),
        "cd_stall": (cd_stall_v, ""),
        "cd_after_drop": (pos.cd_de, ""),
        "alpha_linear_start": (a_ls, "deg"),
        "alpha_cl_min": (a_cmin, "deg"),
        "cl_min": (c_min, ""),
        "stall_drop_deg_neg": (drop_n, "deg"),
        "cl_after_drop_neg": (-neg.c_de, ""),
        "cd_after_drop_neg": (neg.cd_de, ""),
        "aspect_ratio": (float(aspect_ratio), ""),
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
        "cl_after_drop_neg": cl_after_drop_neg is None
        and (
            "default: -cl_after_drop"
            if cl_after_drop is not None
            else "default: zero-slope join with Viterna-Corrigan [D]"
        ),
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
        ss, cs = float(sind(p.t_de)), float(cosd(p.t_de))
        k_l = (p.c_de - cd_max * ss * cs) * ss / cs**2
        k_d = (p.cd_de - cd_max * ss**2) / cs
        header.append(
            f"derived {name} side: Viterna a_s = {sign * p.t_de:.6g} deg, Cl_s = {sign * p.c_de:.6g}, "
            f"Cd_s = {p.cd_de:.6g}, Cd_max = {cd_max:.6g}, K_l = {k_l:.6g}, K_d = {k_d:.6g}; "
            f"90..180 deg: k_cl = {k_cl:.6g}, ramp offset = {offset:.6g}, k_cd = {k_cd:.6g}"
        )
    header.extend(notes)
    ranges = []
    for p, sign in ((pos, 1.0), (neg, -1.0)):
        for lo, hi, what in (
            (p.t_l0, p.t_le, "summary values: linear lift"),
            (p.t_le, p.t_max, "C1 rounding to cl_max"),
            (p.t_max, p.t_de, "post-stall drop"),
            (p.t_de, 90.0, "Viterna-Corrigan"),
            (90.0, 180.0, "Sheldahl-Klimas shape"),
        ):
            ranges.append(tuple(sorted((sign * lo, sign * hi))) + (what,))
    return SectionTable(
        alpha_deg=alpha,
        cl=cl,
        cd=cd,
        cm=cm,
        header_lines=tuple(header),
        inputs={k: v for k, (v, _) in inputs.items()},
        ranges=tuple(ranges),
    )
