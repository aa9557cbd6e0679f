"""Slender bodies of revolution (a fuselage): slender-body potential loads plus viscous crossflow.

A `Body` is given by stations along its axis and the radius at each.  At every station the
air's velocity relative to the body, ``W = -(v + omega x p)`` (body axes, rates included), is
split into its axial part, of magnitude ``u`` along the axis from nose to tail, and its
crossflow ``W_c`` (perpendicular to the axis, magnitude ``w_c``).  The force per unit length
along the axis is

    f(s) = rho u d(A W_c)/ds  +  rho eta cd_c r w_c W_c

the first term Munk's slender-body (apparent-mass) load, with s the distance from the nose
aft and A = pi r^2, the second Allen & Perkins' viscous crossflow (NACA TR 1048, 1951): the
drag of the local crossflow on the body's local width 2r, ``1/2 rho w_c^2 2 r eta cd_c``, along
the crossflow.  For a uniform flow at incidence alpha these are ``q sin 2 alpha dA/ds`` and
``q sin^2 alpha 2 r eta cd_c``: Munk's moment ``2 q V_body sin alpha cos alpha`` (Cm_alpha
``2 V_body / (S c)`` at small alpha) and, at 90 deg, the crossflow drag ``q cd_c eta`` times the
planform area.  With rates, the crossflow varies along the body and ``d(A W_c)/ds`` carries
the apparent-mass rate terms; the load is quasi-steady (no ``d/dt`` of the apparent mass).

Limits, stated: the body induces no velocity at the lifting surfaces and the surfaces none on
the body (no circulation on the surfaces from the body, no carry-over, no wing-body
interference); no axial (friction, base) force; the body's axis is parallel to body x.
Discretised on the given stations: ``d(A W_c)/ds`` by differences between stations, the
crossflow load at element midpoints (trapezoidal in effect, second-order accurate).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tunnel.frames import cross
from tunnel.specimen import FieldError

__all__ = ["Body", "body_loads", "ALLEN_PERKINS_CD_C"]

#: Crossflow drag coefficient of a circular cylinder, subcritical (poststall.md: about 1.2).
ALLEN_PERKINS_CD_C = 1.2


@dataclass(frozen=True)
class Body:
    """A body of revolution with its axis parallel to body x.

    Parameters
    ----------
    name : str
    x : ndarray, shape (m,)
        Body-axis x of the stations [length], strictly decreasing from the nose (front) to the
        tail.
    radius : ndarray, shape (m,)
        Radius at each station [length], >= 0.
    y, z : float
        Position of the axis [length], body axes.
    cd_c : float
        Two-dimensional crossflow drag coefficient.
    eta : float
        Allen & Perkins' finite-length factor (<= 1).
    """

    name: str
    x: np.ndarray
    radius: np.ndarray
    y: float = 0.0
    z: float = 0.0
    cd_c: float = ALLEN_PERKINS_CD_C
    eta: float = 1.0

    def __post_init__(self):
        x = np.asarray(self.x, dtype=float)
        r = np.asarray(self.radius, dtype=float)
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "radius", r)
        if x.ndim != 1 or x.size < 2:
            raise FieldError("stations", "need at least 2")
        if r.shape != x.shape:
            raise FieldError("radii", f"{x.size} stations need {x.size} radii (got {r.size})")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(r))):
            raise FieldError("stations", "must be finite")
        if np.any(np.diff(x) >= 0):
            raise FieldError("stations", "body-axis x must decrease strictly from the nose to the tail")
        if np.any(r < 0):
            raise FieldError("radii", "must be >= 0")
        if not self.cd_c >= 0:
            raise FieldError("cd_c", f"must be >= 0 (got {self.cd_c})")
        if not 0 < self.eta <= 1:
            raise FieldError("eta", f"must be in (0, 1] (got {self.eta})")

    @property
    def area(self) -> np.ndarray:
        return np.pi * self.radius**2

    @property
    def volume(self) -> float:
        """Volume of the discretised body (trapezoidal in A, as the loads integrate it)."""
        return float(np.sum(0.5 * (self.area[1:] + self.area[:-1]) * -np.diff(self.x)))

    @property
    def planform_area(self) -> float:
        """Projected side (plan) area, trapezoidal in 2r."""
        d = 2.0 * self.radius
        return float(np.sum(0.5 * (d[1:] + d[:-1]) * -np.diff(self.x)))


def body_loads(
    bodies: Sequence[Body],
    velocity: np.ndarray,
    rates: np.ndarray,
    density: float | np.ndarray,
    moment_center: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Force and moment (body axes, about ``moment_center``) of the bodies, shape (C, 3) each.

    ``velocity``, ``rates``: (C, 3) the body's velocity through the air and angular rates,
    body axes; ``density``: scalar or (C,).
    """
    C = velocity.shape[0]
    force = np.zeros((C, 3))
    moment = np.zeros((C, 3))
    rho = np.broadcast_to(np.asarray(density, dtype=float), (C,))[:, None]
    for b in bodies:
        pts = np.stack([b.x, np.full_like(b.x, b.y), np.full_like(b.x, b.z)], axis=1)  # (m, 3)
        w = -(
            velocity[:, None, :]
            + cross(np.broadcast_to(rates[:, None, :], (C,) + pts.shape), np.broadcast_to(pts, (C,) + pts.shape))
        )  # (C, m, 3)
        u = -w[..., 0]  # axial flow, nose -> tail positive
        wc = w.copy()
        wc[..., 0] = 0.0  # crossflow
        wc_mag = np.sqrt(wc[..., 1] ** 2 + wc[..., 2] ** 2)
        A = b.area
        ds = -np.diff(b.x)  # element lengths (> 0)
        mid = 0.5 * (pts[1:] + pts[:-1])  # element midpoints
        # slender body: rho u d(A W_c)/ds integrated over each element -> rho u_mid [A W_c]
        AW = A[None, :, None] * wc
        u_mid = 0.5 * (u[:, 1:] + u[:, :-1])
        f_pot = rho[..., None] * u_mid[..., None] * (AW[:, 1:] - AW[:, :-1])  # (C, m-1, 3)
        # viscous crossflow on each element, trapezoidal in r w_c W_c
        g = (b.radius[None, :] * wc_mag)[..., None] * wc
        f_visc = rho[..., None] * b.eta * b.cd_c * 0.5 * (g[:, 1:] + g[:, :-1]) * ds[None, :, None]
        f = f_pot + f_visc
        r = np.broadcast_to(mid - moment_center, f.shape)
        force += f.sum(axis=1)
        moment += cross(r, f).sum(axis=1)
    return force, moment
