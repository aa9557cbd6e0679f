"""A table from a polar over the attached range (`build_from_polar`): the polar kept, then
blended C1 into Viterna & Corrigan's curves and the reversed-flow shape.  Angles in deg."""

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
)
from tunnel.sections.builder.table import SectionTable

__all__ = ["POLAR_BLEND_DEG", "PolarSide", "build_from_polar"]

#: Default width of the C1 blend from a polar's last point into Viterna-Corrigan [deg].
POLAR_BLEND_DEG = 5.0


def _smoothstep(x: np.ndarray) -> np.ndarray:
    """3 x^2 - 2 x^3 on [0, 1] (clipped): 0 -> 1 with zero slope at both ends."""
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


@dataclass(frozen=True, slots=True)
class PolarSide:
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
            raise ValueError(
                f"{side} side: the polar must end between 0 and {90.0 - self.blend:g} deg "
                f"from zero incidence (ends at {self.t_s:g} deg in side coordinates)"
            )
        if not self.cl_s > 0.0:
            raise ValueError(
                f"{side} side: cl at the end of the polar must be of the side's sign "
                f"(got {self.cl_s:g} in side coordinates): the polar must reach past the "
                "zero-lift angle on both sides"
            )
        if not 0.0 < self.cd_s < self.cd_max:
            raise ValueError(
                f"{side} side: cd at the end of the polar must lie between 0 and Cd_max "
                f"{self.cd_max:g} (got {self.cd_s:g})"
            )

    def forward(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """cl, cd, cm for t_s <= t <= 90 deg."""
        t = np.asarray(t, dtype=float)
        dt = t - self.t_s
        w = _smoothstep(dt / self.blend)
        v_cl, v_cd = viterna_corrigan(t, self.t_s, self.cl_s, self.cd_s, self.cd_max)
        cl = (1.0 - w) * (self.cl_s + self.dcl_s * dt) + w * v_cl
        cd = (1.0 - w) * (self.cd_s + self.dcd_s * dt) + w * v_cd
        cn = cl * cosd(t) + cd * sind(t)
        s = dt / (90.0 - self.t_s)
        cm_post = self.cm_s * (1.0 - s) - 0.25 * s * cn
        cm = (1.0 - w) * (self.cm_s + self.dcm_s * dt) + w * cm_post
        return cl, cd, cm

    def reversed_scale(self) -> tuple[float, float, float]:
        cl_45, cl_90 = self.forward(np.array([45.0, 90.0]))[0]
        return reversed_flow_scale(cl_45, cl_90, self.cd_max)

    def curves(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """cl, cd, cm for t_s <= t <= 180 deg."""
        t = np.asarray(t, dtype=float)
        cl, cd, cm = (np.empty_like(t) for _ in range(3))
        fwd = t <= 90.0
        cl[fwd], cd[fwd], cm[fwd] = self.forward(t[fwd])
        rev = ~fwd
        cl[rev], cd[rev] = reversed_flow(t[rev], *self.reversed_scale())
        cm[rev] = reversed_cm(t[rev], cl[rev] * cosd(t[rev]) + cd[rev] * sind(t[rev]))
        return cl, cd, cm


_POLAR_METHOD_LINES = (
    "method: tunnel.sections.builder.build_from_polar, on a 1-deg grid. Inside the polar's range: the "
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
    alpha_deg,
    cl,
    cd,
    cm,
    *,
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
    cols = {"cl": np.asarray(cl, dtype=float), "cd": np.asarray(cd, dtype=float), "cm": np.asarray(cm, dtype=float)}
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

    def end(i: int, sign: float) -> PolarSide:
        x = a[i]
        val = {k: float(f(x)) for k, f in interp.items()}
        der = {k: float(f(x, 1)) for k, f in interp.items()}
        # side coordinates: t = sign alpha, cl_t = sign cl, cm_t = sign cm, cd as is;
        # d/dt = sign d/dalpha, so the slopes of cl and cm keep their sign and cd's flips with it.
        # A polar that ends at its extreme lift ends at the stall: zero lift slope there (the
        # PCHIP's three-point end slope would carry the tangent past the maximum)
        if sign * val["cl"] >= np.max(sign * cols["cl"]):
            der["cl"] = 0.0
        return PolarSide(
            t_s=sign * x,
            cl_s=sign * val["cl"],
            dcl_s=der["cl"],
            cd_s=val["cd"],
            dcd_s=sign * der["cd"],
            cm_s=sign * val["cm"],
            dcm_s=der["cm"],
            blend=float(blend_deg),
            cd_max=cd_max,
        )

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
        if v[0] != v[-1]:  # a bug, not an input error
            raise AssertionError(f"{key}: generated table not periodic ({v[0]!r} vs {v[-1]!r})")

    # the stall: the extremes over the polar and its blends (deep stall may exceed it near 45 deg)
    near = (alpha >= a[0] - blend_deg) & (alpha <= a[-1] + blend_deg)
    i_max = int(np.argmax(np.where(near, tcl, -np.inf)))
    i_min = int(np.argmin(np.where(near, tcl, np.inf)))
    inputs = {
        "polar_alpha_min": (float(a[0]), "deg"),
        "polar_alpha_max": (float(a[-1]), "deg"),
        "polar_points": (float(a.size), ""),
        "aspect_ratio": (float(aspect_ratio), ""),
        "blend_deg": (float(blend_deg), "deg"),
    }
    sources = dict(sources or {})
    unknown = set(sources) - set(inputs)
    if unknown:
        raise ValueError(f"sources: unknown input name(s) {', '.join(sorted(unknown))}")
    defaults = {
        "polar_alpha_min": f"the polar: {polar_source}",
        "polar_alpha_max": f"the polar: {polar_source}",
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
        ss, cs = float(sind(p.t_s)), float(cosd(p.t_s))
        k_l = (p.cl_s - cd_max * ss * cs) * ss / cs**2
        k_d = (p.cd_s - cd_max * ss**2) / cs
        header.append(
            f"derived {name} side: Viterna a_s = {sign * p.t_s:.6g} deg, Cl_s = {sign * p.cl_s:.6g}, "
            f"Cd_s = {p.cd_s:.6g}, Cd_max = {cd_max:.6g}, K_l = {k_l:.6g}, K_d = {k_d:.6g}; "
            f"90..180 deg: k_cl = {k_cl:.6g}, ramp offset = {offset:.6g}, k_cd = {k_cd:.6g}"
        )
    header.append(
        f"derived table: cl_max = {tcl[i_max]:.6g} at {alpha[i_max]:g} deg, "
        f"cl_min = {tcl[i_min]:.6g} at {alpha[i_min]:g} deg (1-deg grid, over the polar and its blends)"
    )
    header.extend(notes)
    res = {k: v for k, (v, _) in inputs.items()}
    res.update(
        cl_max=float(tcl[i_max]),
        alpha_cl_max=float(alpha[i_max]),
        cl_min=float(tcl[i_min]),
        alpha_cl_min=float(alpha[i_min]),
    )
    ranges = [(float(a[0]), float(a[-1]), f"polar: {polar_source}")]
    for p, sign in ((pos, 1.0), (neg, -1.0)):
        for lo, hi, what in (
            (p.t_s, p.t_s + p.blend, "C1 blend"),
            (p.t_s + p.blend, 90.0, "Viterna-Corrigan"),
            (90.0, 180.0, "Sheldahl-Klimas shape"),
        ):
            ranges.append(tuple(sorted((sign * lo, sign * hi))) + (what,))
    return SectionTable(
        alpha_deg=alpha, cl=tcl, cd=tcd, cm=tcm, header_lines=tuple(header), inputs=res, ranges=tuple(ranges)
    )
