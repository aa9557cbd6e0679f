"""Trim: the steady equilibrium of the airplane at a speed and altitude.

Steady solves (`tunnel.rigs.march.steady_solve`: the flat wake, cut to its first row
with the far-wake closure, as the static rig) for alpha and tail incidence, and
either the flight-path angle (``mode="glide"``, power off: |F_aero| = m g and
Cm = 0) or the thrust (``mode="level"``).  `TrimError` says why no equilibrium
exists (CL needed above the maximum of an alpha sweep, or Newton leaving the
unstalled range).  The all-moving tail is the pitch control: a `tunnel.aero.model.Model`
per distinct incidence (`AeroCache`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tunnel.aero.model import Model, build_model
from tunnel.aero.options import SolverOptions
from tunnel.flight.atmosphere import density_at
from tunnel.flight.rigid_body import MassModel
from tunnel.frames import Pose
from tunnel.rigs.march import steady_solve


class TrimError(ValueError):
    """No equilibrium exists (or none was found) at the requested condition."""


class AeroCache:
    """The `Model` per distinct tail incidence (the tail geometry changes with it).

    Parameters
    ----------
    specimen : Specimen
    options : SolverOptions
    velocity, density : float
        Reference speed and density for the vortex core radius.
    control_surface : str
        Name of the all-moving surface (``"tail"``).
    """

    def __init__(
        self, specimen, options: SolverOptions, velocity: float, density: float, control_surface: str = "tail"
    ):
        self.specimen = specimen
        self.options = options
        self.velocity = velocity
        self.density = density
        try:
            self.index = specimen.surface_index(control_surface)
        except KeyError:
            self.index = None
        self._cache: dict[float, Model] = {}

    def get(self, incidence_deg: float | None) -> Model:
        """The aerodynamics with the control surface at ``incidence_deg`` [deg] (None: as in the file)."""
        key = None if incidence_deg is None else round(float(incidence_deg), 12)
        if key not in self._cache:
            spec = self.specimen
            if key is not None:
                if self.index is None:
                    raise ValueError("tail_incidence_deg: the specimen has no surface named 'tail'")
                spec = spec.with_surface(self.index, spec.surfaces[self.index].with_incidence(math.radians(key)))
            self._cache[key] = build_model(spec, self.options, self.velocity, self.density)
        return self._cache[key]

    def file_incidence_deg(self) -> float:
        return math.degrees(self.specimen.surfaces[self.index].incidence) if self.index is not None else 0.0


def steady_loads(model: Model, velocity_body: np.ndarray, rates: np.ndarray, density: float):
    """Steady solves for a batch of body velocities (C, 3) and rates (C, 3): force, moment, result."""
    C = velocity_body.shape[0]
    R = np.broadcast_to(np.eye(3), (C, 3, 3)).copy()
    pose = Pose(R, np.zeros((C, 3)), np.asarray(velocity_body, float), np.asarray(rates, float))
    res = steady_solve(model, pose, density)
    return res.force, res.moment, res


def wing_panels(model: Model) -> np.ndarray:
    """(n,) bool: the panels of the surface named \"wing\" (every mirrored surface if none)."""
    lat = model.lattice
    if "wing" in lat.surface_names:
        return lat.surface == lat.surface_names.index("wing")
    kinds = np.array([lat.surface_kinds[s] for s in lat.surface])
    return kinds == "mirrored"


@dataclass(frozen=True)
class Trim:
    """An equilibrium: speed [velocity], density, alpha, tail incidence, flight-path angle [rad], thrust [force].

    ``gamma`` > 0 climbs; ``theta = alpha + gamma``; ``CL``, ``CD`` the
    aerodynamic coefficients at the trim.
    """

    mode: str
    velocity: float
    density: float
    altitude: float
    alpha: float
    tail_incidence_deg: float
    gamma: float
    thrust: float
    CL: float
    CD: float
    iterations: int

    @property
    def theta(self) -> float:
        return self.alpha + self.gamma


def trim(
    specimen,
    velocity: float,
    altitude: float,
    *,
    mode: str = "level",
    density: float | None = None,
    options: SolverOptions | None = None,
    cache: AeroCache | None = None,
    tolerance: float = 1e-7,
    max_iterations: int = 25,
) -> Trim:
    """Wings-level equilibrium at a speed and altitude by Newton on steady solves.

    Parameters
    ----------
    specimen : Specimen
        Needs ``mass`` and a surface ``"tail"`` (all-moving, the pitch control).
    velocity : float
        True airspeed [velocity].
    altitude : float
        [length]; sets the ISA density unless ``density`` is given.
    mode : {"level", "glide"}
        ``level``: gamma = 0, solve for the thrust (along body x);
        ``glide``: power off, solve for the flight-path angle.
    options : SolverOptions, optional
    cache : AeroCache, optional
        Reused aerodynamics per incidence.
    tolerance : float
        On the residuals scaled by the weight (force) and weight x chord (moment).

    Returns
    -------
    Trim

    Raises
    ------
    TrimError
        No equilibrium: the lift coefficient needed exceeds the maximum of a
        steady alpha sweep (tail at 0 deg), Newton leaves the unstalled range
        or does not converge.
    """
    if mode not in ("level", "glide"):
        raise ValueError(f"mode: must be 'level' or 'glide' (got {mode!r})")
    mass = MassModel.from_specimen(specimen)
    rho = density_at(altitude, specimen.units) if density is None else float(density)
    options = options or SolverOptions()
    cache = cache or AeroCache(specimen, options, velocity, rho)
    S, c = specimen.reference_area, specimen.reference_chord
    qS = 0.5 * rho * velocity**2 * S
    W = mass.weight
    # maximum lift of a steady sweep, tail at 0 deg
    model0 = cache.get(0.0)
    sweep = np.radians(np.arange(0.0, 24.01, 1.0))
    vb = np.stack([velocity * np.cos(sweep), np.zeros_like(sweep), velocity * np.sin(sweep)], axis=1)
    _, _, res = steady_loads(model0, vb, np.zeros_like(vb), rho)
    CL = res.coefficients["CL"]
    wing = wing_panels(model0)
    CLmax = float(np.max(CL))
    CLreq = W / qS
    if CLreq > CLmax:
        raise TrimError(
            f"no equilibrium at {velocity:g} {'ft/s' if specimen.units == 'ft-slug-s' else 'm/s'}: "
            f"CL needed {CLreq:.3f} exceeds the maximum {CLmax:.3f} (steady sweep, tail at 0 deg, "
            f"at alpha {math.degrees(sweep[int(np.argmax(CL))]):.0f} deg)"
        )
    unstalled = ~np.any(res.stalled[:, wing], axis=1)
    k_ok = np.nonzero(unstalled)[0]
    a_hi = sweep[k_ok[-1]] if k_ok.size else sweep[0]
    alpha = float(np.interp(CLreq, CL[k_ok], sweep[k_ok])) if k_ok.size > 1 else math.radians(5.0)
    it_deg = 0.0

    def residual(a, it):
        model = cache.get(it)
        v = np.array([[velocity * math.cos(a), 0.0, velocity * math.sin(a)]])
        F, M, r = steady_loads(model, v, np.zeros((1, 3)), rho)
        Fx, Fz, My = F[0, 0], F[0, 2], M[0, 1]
        if mode == "level":
            r1 = (Fz + W * math.cos(a)) / W
        else:
            r1 = (math.hypot(Fx, Fz) - W) / W
        stalled = bool(np.any(r.stalled[0, wing_panels(model)]))
        return np.array([r1, My / (W * c)]), (Fx, Fz, My, r, stalled)

    da, di = 1e-5, 1e-4
    for n in range(1, max_iterations + 1):  # noqa: B007 - n is reported after the loop
        f, info = residual(alpha, it_deg)
        if np.max(np.abs(f)) < tolerance:
            break
        fa, _ = residual(alpha + da, it_deg)
        fi, _ = residual(alpha, it_deg + di)
        J = np.column_stack([(fa - f) / da, (fi - f) / di])
        try:
            step = np.linalg.solve(J, -f)
        except np.linalg.LinAlgError:
            raise TrimError("no equilibrium found: singular trim Jacobian") from None
        step[0] = float(np.clip(step[0], -math.radians(3.0), math.radians(3.0)))
        step[1] = float(np.clip(step[1], -5.0, 5.0))
        alpha += step[0]
        it_deg += step[1]
        if alpha > a_hi + math.radians(2.0) or abs(it_deg) > 30.0:
            raise TrimError(
                f"no equilibrium at {velocity:g}: Newton left the unstalled range "
                f"(alpha {math.degrees(alpha):.1f} deg, tail {it_deg:.1f} deg)"
            )
    else:
        raise TrimError(
            f"no equilibrium found at {velocity:g}: trim Newton did not converge (residual {np.max(np.abs(f)):.1e})"
        )
    Fx, Fz, My, r, stalled = info
    if stalled:
        raise TrimError(
            f"no unstalled equilibrium at {velocity:g}: the trim at alpha "
            f"{math.degrees(alpha):.1f} deg has stalled wing panels"
        )
    if mode == "level":
        gamma, thrust = 0.0, W * math.sin(alpha) - Fx
    else:
        theta = math.atan2(Fx, -Fz)
        gamma, thrust = theta - alpha, 0.0
    return Trim(
        mode,
        velocity,
        rho,
        altitude,
        alpha,
        it_deg,
        gamma,
        thrust,
        float(r.coefficients["CL"][0]),
        float(r.coefficients["CD"][0]),
        n,
    )
