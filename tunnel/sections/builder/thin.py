"""A section table from thin-airfoil theory (`build_thin_airfoil`), for a camber line alone.

Thin-airfoil theory (Glauert; Abbott & von Doenhoff, *Theory of Wing Sections*, 1959, section
4.3) gives a section's attached-flow lift from its camber line z(x) on the unit chord, with
x = (1 - cos theta)/2:

    cl = 2 pi (alpha - alpha_L0),   alpha_L0 = -(1/pi) int_0^pi dz/dx (cos theta - 1) dtheta,
    cm_c/4 = (pi/4) (A2 - A1),      A_n = (2/pi) int_0^pi dz/dx cos(n theta) dtheta.

This is the section AVL's vortex lattice has (AVL's camber-line boundary condition, with its
CLAF factor on the slope), so a specimen built on it compares with AVL on equal terms.  A
camber line has no stall; the table takes the measured stall of a thin-ish symmetric section,
Sheldahl & Klimas' NACA 0015 at Re 1.6e5 (SAND80-2114, 1981; sections.md): linear lift to
5 deg above zero lift, cl_max 0.8322 at 10 deg, the drop to 0.2371 at 14 deg, its cl scaled by
the ratio of the lift slope to the data's 0.11 /deg, and `build_section_table`'s
Viterna-Corrigan and Sheldahl-Klimas pieces beyond.  That stall is an assumption for any
other section (stated in the table's header): the table is for attached flow and for a
section whose own polar cannot be had.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from tunnel.sections.builder.summary import build_section_table
from tunnel.sections.builder.table import SectionTable

__all__ = [
    "THIN_STALL",
    "build_thin_airfoil",
    "camber_from_coordinates",
    "naca4_camber_slope",
    "thin_airfoil_coefficients",
]

#: The stall of Sheldahl & Klimas' NACA 0015 at Re 1.6e5 (SAND80-2114, 1981, via sections.md):
#: degrees above zero lift and cl at the end of the linear range, at cl_max and at the end of the
#: drop; their lift slope [1/deg] and minimum drag.
THIN_STALL = {
    "linear_end_deg": 5.0,
    "cl_max_deg": 10.0,
    "cl_max": 0.8322,
    "drop_end_deg": 14.0,
    "cl_after_drop": 0.2371,
    "slope_per_deg": 0.11,
    "cd_min": 0.0115,
}

_N_THETA = 2001


def naca4_camber_slope(designation: str, x: np.ndarray) -> np.ndarray:
    """dz/dx of a NACA 4-digit camber line (Abbott & von Doenhoff, section 6.4) at ``x``."""
    d = designation.strip()
    if not (len(d) == 4 and d.isdigit()):
        raise ValueError(f"NACA {designation!r}: not a 4-digit designation")
    m, p = int(d[0]) / 100.0, int(d[1]) / 10.0
    x = np.asarray(x, dtype=float)
    if m == 0.0 or p == 0.0 or p >= 1.0:
        # no camber, or no position of maximum camber: AVL's decoding of such a code gives a
        # flat line too (its formulas divide by p)
        return np.zeros_like(x)
    return np.where(x < p, 2.0 * m / p**2 * (p - x), 2.0 * m / (1.0 - p) ** 2 * (p - x))


def camber_from_coordinates(coordinates: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The camber line of an airfoil given by its contour, on the unit chord.

    The chord line joins the leading edge (the contour point farthest from the trailing edge,
    the mid-point of the first and last points) to the trailing edge; both surfaces are
    interpolated at common stations and the camber line is their mean.  Returns x (0..1) and
    z/c.
    """
    c = np.asarray(coordinates, dtype=float)
    if c.ndim != 2 or c.shape[1] != 2 or len(c) < 3:
        raise ValueError("coordinates: need at least 3 points x z")
    te = 0.5 * (c[0] + c[-1])
    i_le = int(np.argmax(np.hypot(c[:, 0] - te[0], c[:, 1] - te[1])))
    le = c[i_le]
    chord = te - le
    length = float(np.hypot(*chord))
    if not length > 0:
        raise ValueError("coordinates: no chord (leading and trailing edge coincide)")
    ex = chord / length
    ez = np.array([-ex[1], ex[0]])
    local = np.column_stack([(c - le) @ ex, (c - le) @ ez]) / length
    one, two = local[: i_le + 1][::-1], local[i_le:]
    x = 0.5 * (1.0 - np.cos(np.linspace(0.0, math.pi, 201)))

    def surface(part: np.ndarray) -> np.ndarray:
        order = np.argsort(part[:, 0], kind="stable")
        xs, zs = part[order, 0], part[order, 1]
        keep = np.concatenate([[True], np.diff(xs) > 0])
        return np.interp(x, xs[keep], zs[keep])

    if len(one) < 2 or len(two) < 2:
        raise ValueError("coordinates: the contour does not run trailing edge - leading edge - trailing edge")
    return x, 0.5 * (surface(one) + surface(two))


def thin_airfoil_coefficients(x: np.ndarray, z: np.ndarray | None = None, *, slope=None) -> tuple[float, float]:
    """alpha_L0 [deg] and cm about the quarter chord of a camber line by thin-airfoil theory.

    Give the camber line as ``x`` (0..1) and ``z``, or its slope as a function ``slope(x)``.
    """
    theta = np.linspace(0.0, math.pi, _N_THETA)
    xt = 0.5 * (1.0 - np.cos(theta))
    if slope is not None:
        dzdx = np.asarray(slope(xt), dtype=float)
    else:
        zt = np.interp(xt, np.asarray(x, dtype=float), np.asarray(z, dtype=float))
        # dz/dx = (dz/dtheta) / (dx/dtheta); the integrands below carry the same dtheta
        dz_dtheta = np.gradient(zt, theta)
        dx_dtheta = 0.5 * np.sin(theta)
        with np.errstate(divide="ignore", invalid="ignore"):
            dzdx = np.where(dx_dtheta > 1e-12, dz_dtheta / dx_dtheta, 0.0)
    integrate = getattr(np, "trapezoid", None) or np.trapz
    alpha_l0 = -integrate(dzdx * (np.cos(theta) - 1.0), theta) / math.pi
    a1 = 2.0 / math.pi * integrate(dzdx * np.cos(theta), theta)
    a2 = 2.0 / math.pi * integrate(dzdx * np.cos(2.0 * theta), theta)
    return math.degrees(float(alpha_l0)), float(math.pi / 4.0 * (a2 - a1))


def build_thin_airfoil(
    alpha_l0: float,
    cm_ac: float,
    *,
    claf: float = 1.0,
    title: str = "thin-airfoil section table",
    sources: Mapping[str, str] | None = None,
    notes: Sequence[str] = (),
) -> SectionTable:
    """A -180..180 deg table: thin-airfoil lift 2 pi ``claf`` per radian from ``alpha_l0`` [deg],
    moment ``cm_ac`` about the quarter chord, and the stall of `THIN_STALL` (module notes).

    Parameters
    ----------
    alpha_l0 : float
        Zero-lift angle [deg] (`thin_airfoil_coefficients`).
    cm_ac : float
        Pre-stall moment about the quarter chord.
    claf : float
        Factor on the 2 pi lift slope (AVL's CLAF), in (0, 2).
    title, sources, notes
        Header lines, as `build_section_table` takes them (``sources`` for ``alpha_l0`` and
        ``cm_ac``).
    """
    if not 0.0 < claf < 2.0:
        raise ValueError(f"claf: must be in (0, 2) (got {claf})")
    slope = 2.0 * math.pi * claf * math.pi / 180.0
    k = slope / THIN_STALL["slope_per_deg"]
    s = THIN_STALL
    stall_note = (
        "assumed [A]: the stall of Sheldahl & Klimas' NACA 0015 at Re 1.6e5 (SAND80-2114, 1981): "
        f"{s['cl_max_deg']:g} deg above zero lift, cl scaled by the slope ratio {k:.5g}"
    )
    src = {
        "cl_alpha": f"thin-airfoil theory, 2 pi x CLAF {claf:g} per rad [T]",
        "alpha_linear_end": stall_note,
        "alpha_cl_max": stall_note,
        "cl_max": stall_note,
        "stall_drop_deg": stall_note,
        "cl_after_drop": stall_note,
        "cd_min": "Sheldahl & Klimas NACA 0015 at Re 1.6e5, zero lift [A]",
    }
    src.update(sources or {})
    return build_section_table(
        alpha_l0=alpha_l0,
        cl_alpha=slope,
        alpha_linear_end=alpha_l0 + s["linear_end_deg"],
        alpha_cl_max=alpha_l0 + s["cl_max_deg"],
        cl_max=s["cl_max"] * k,
        cm_ac=cm_ac,
        cd_min=s["cd_min"],
        stall_drop_deg=s["drop_end_deg"] - s["cl_max_deg"],
        cl_after_drop=s["cl_after_drop"] * k,
        title=title,
        sources=src,
        notes=notes,
    )
