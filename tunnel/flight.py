"""Free flight: six-degree-of-freedom rigid body flown by the lifting-line aerodynamics.

Pure kernel (no files, no printing).  The same `Aerodynamics.step` that
serves the rigs gives the loads; the wake keeps following the real flight
path (the true pose is passed every step and the new row is shed with
`Aerodynamics.shed`).

Equations of motion (body axes x fwd, y right, z down; inertial axes x north,
y east, z down, the air at rest in them)::

    m (dv/dt + w x v) = F_aero + T e_x + m R^T g e_z
    I dw/dt + w x (I w) = M_aero                (about the CG = moment centre)
    dX/dt = R v,     dq/dt = 1/2 q (x) (0, w)   (unit quaternion, R body->inertial)

with m = weight / g (`tunnel.conventions.GRAVITY` of the specimen's unit
system) and I = [[Ixx, 0, -Ixz], [0, Iyy, 0], [-Ixz, 0, Izz]] (Etkin's Ixz =
integral of x z dm).  The inverse of I is written out so that a symmetric
motion keeps p = r = 0 exactly.  Euler angles (3-2-1) are reported from the
quaternion.  Thrust acts along body x through the CG: ``"none"``,
``"constant"`` (a given force) or ``"trim"`` (the level-flight trim thrust at
the initial speed and altitude, held).

Density: the ISA density at the current altitude, from `ambiance`
(altitude converted to metres with `tunnel.conventions.METRES_PER_LENGTH`,
density back with kg/m^3 -> slug/ft^3 = 1 / 515.3788), re-evaluated every
step; a maneuver may fix it instead (``density``).

Integrator (chosen by the convergence study in docs/validation.md, section 7):
one aerodynamic solve per step at the state of the beginning of the step
(the paper's sequence), then a classical RK4 step of the rigid body in which
the aerodynamic force and moment are *linearly extrapolated in time* from the
last two solves, F(t) = F_n + (t - t_n) (F_n - F_{n-1}) / dt
(``integrator="extrapolated"``, second order in the coupling; the first step
and the step after a control change hold F_n).  ``integrator="frozen"`` holds
F_n over the step (first order in the coupling) and is kept for comparison.

Events and controls:

- stall penetration: the first step at which any panel of the surface named
  ``"wing"`` (every mirrored surface if there is none) has alpha_eff above
  its section's positive stall angle (``StepResult.stalled`` and
  alpha_eff > 0), i.e. ``alpha_eff > Aerodynamics.stall_pos``; its time is
  ``t_stall``.
- asymmetric seed: ``seed_steps`` steps beginning *at* the stall step use
  ``Aerodynamics.guess(..., asymmetric=True)`` (the stall step is re-solved
  with the seeded guess as soon as it is detected), then the previous
  solution again (the paper's default guess).
- tail incidence (the all-moving tail is the pitch control): an initial value
  and a list of steps triggered at a time or at the stall event; an
  event-triggered step takes effect from the step after the event.  A changed
  incidence changes the tail geometry, so an `Aerodynamics` is built per
  distinct incidence value and cached (0.15 s each for the Yankee); the
  stored wake (inertial, one row per panel) carries over unchanged.

Trim (`trim`): steady solves (``steady=True`` with ``initial_wake``, the wake
cut to its first row with the far-wake closure, as the static rig) for
alpha and tail incidence, and either the flight-path angle (``mode="glide"``,
power off: |F_aero| = m g and Cm = 0) or the thrust (``mode="level"``).
`TrimError` says why no equilibrium exists (CL needed above the maximum of
an alpha sweep, or Newton leaving the unstalled range).

Linear modes (`linear_modes`): quasi-steady aerodynamics (steady solves
with body rates, alpha-dot and wake lag neglected, as AVL), central
differences in u, v, w, p, q, r; the 9-state system
[u, v, w, p, q, r, phi, theta, psi] is linearised numerically about the trim
and split into its longitudinal (u, w, q, theta) and lateral
(v, p, r, phi, psi) blocks; eigenvalues are classified as short period,
phugoid, Dutch roll, roll, spiral (and heading, the zero root).

Maneuver parameters (`Maneuver`; file keys in `tunnel.io.maneuver`): see
the dataclass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from tunnel.conventions import GRAVITY, METRES_PER_LENGTH
from tunnel.rigs import History, HistoryRecorder, euler_angles
from tunnel.stepping import Aerodynamics, Pose, SolverOptions

#: kg/m^3 per slug/ft^3.
KG_M3_PER_SLUG_FT3 = 515.378818


class TrimError(ValueError):
    """No equilibrium exists (or none was found) at the requested condition."""


# ---------------------------------------------------------------------------- atmosphere


def density_at(altitude: float, units: str) -> float:
    """ISA density at a geometric altitude, from `ambiance`.

    Parameters
    ----------
    altitude : float
        Altitude [length of the unit system: ft or m], -5 km .. 80 km.
    units : {"ft-slug-s", "m-kg-s"}

    Returns
    -------
    float
        Density [slug/ft^3 or kg/m^3].
    """
    from ambiance import Atmosphere

    h_m = float(altitude) * METRES_PER_LENGTH[units]
    rho = float(np.asarray(Atmosphere(h_m).density).ravel()[0])
    return rho / KG_M3_PER_SLUG_FT3 if units == "ft-slug-s" else rho


# ---------------------------------------------------------------------------- rigid body


def quaternion_from_euler(phi: float, theta: float, psi: float) -> np.ndarray:
    """Unit quaternion (q0, q1, q2, q3) of the 3-2-1 Euler angles [rad]."""
    cf, sf = math.cos(phi / 2), math.sin(phi / 2)
    ct, st = math.cos(theta / 2), math.sin(theta / 2)
    cp, sp = math.cos(psi / 2), math.sin(psi / 2)
    return np.array([cf * ct * cp + sf * st * sp, sf * ct * cp - cf * st * sp,
                     cf * st * cp + sf * ct * sp, cf * ct * sp - sf * st * cp])


def quaternion_matrix(q: np.ndarray) -> np.ndarray:
    """Body -> inertial direction cosines (3, 3) of a unit quaternion, written out."""
    q0, q1, q2, q3 = q
    return np.array([
        [1 - 2 * (q2 * q2 + q3 * q3), 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)],
        [2 * (q1 * q2 + q0 * q3), 1 - 2 * (q1 * q1 + q3 * q3), 2 * (q2 * q3 - q0 * q1)],
        [2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), 1 - 2 * (q1 * q1 + q2 * q2)]])


def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


@dataclass(frozen=True)
class MassModel:
    """Mass [mass] and inertia [mass length^2] about the CG, body axes; gravity [length/s^2]."""

    mass: float
    Ixx: float
    Iyy: float
    Izz: float
    Ixz: float
    gravity: float

    @classmethod
    def from_specimen(cls, specimen) -> "MassModel":
        if specimen.mass is None:
            raise ValueError("mass: the specimen has no [mass] block (free flight needs weight and inertia)")
        g = GRAVITY[specimen.units]
        m = specimen.mass
        return cls(m.weight / g, m.Ixx, m.Iyy, m.Izz, m.Ixz, g)

    @property
    def weight(self) -> float:
        return self.mass * self.gravity

    def angular_acceleration(self, w: np.ndarray, moment: np.ndarray) -> np.ndarray:
        """dw/dt = I^-1 (M - w x I w), written out (exact zeros for symmetric motion)."""
        p, q, r = w
        Iw = np.array([self.Ixx * p - self.Ixz * r, self.Iyy * q, self.Izz * r - self.Ixz * p])
        L, M, N = moment - _cross(w, Iw)
        D = self.Ixx * self.Izz - self.Ixz * self.Ixz
        return np.array([(self.Izz * L + self.Ixz * N) / D, M / self.Iyy, (self.Ixz * L + self.Ixx * N) / D])


#: Layout of the 13-element rigid-body state vector.
POS, VEL, QUAT, RATES = slice(0, 3), slice(3, 6), slice(6, 10), slice(10, 13)


def derivative(x: np.ndarray, force: np.ndarray, moment: np.ndarray, mass: MassModel) -> np.ndarray:
    """Time derivative of the state [X (inertial), v (body), quaternion, w (body)].

    ``force`` [force] and ``moment`` [force length] are body-axis totals
    other than gravity (aerodynamics plus thrust).
    """
    v, q, w = x[VEL], x[QUAT], x[RATES]
    R = quaternion_matrix(q)
    g_body = mass.gravity * R[2]          # R^T (0, 0, g)
    dX = np.array([R[i, 0] * v[0] + R[i, 1] * v[1] + R[i, 2] * v[2] for i in range(3)])
    dv = force / mass.mass + g_body - _cross(w, v)
    q0, q1, q2, q3 = q
    p, qq, r = w
    dq = 0.5 * np.array([-q1 * p - q2 * qq - q3 * r, q0 * p + q2 * r - q3 * qq,
                         q0 * qq + q3 * p - q1 * r, q0 * r + q1 * qq - q2 * p])
    dw = mass.angular_acceleration(w, moment)
    return np.concatenate([dX, dv, dq, dw])


def rk4(x: np.ndarray, dt: float, loads, mass: MassModel) -> np.ndarray:
    """One classical RK4 step; ``loads(s)`` gives (force, moment) at s in [0, 1] of the step.

    The quaternion is renormalised at the end of the step.
    """
    f0, m0 = loads(0.0)
    k1 = derivative(x, f0, m0, mass)
    fh, mh = loads(0.5)
    k2 = derivative(x + 0.5 * dt * k1, fh, mh, mass)
    k3 = derivative(x + 0.5 * dt * k2, fh, mh, mass)
    f1, m1 = loads(1.0)
    k4 = derivative(x + dt * k3, f1, m1, mass)
    out = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    out[QUAT] = out[QUAT] / math.sqrt(float(np.sum(out[QUAT] ** 2)))
    return out


def pose_of(x: np.ndarray) -> Pose:
    """A one-case `Pose` of the state vector."""
    return Pose(quaternion_matrix(x[QUAT])[None], x[POS][None].copy(), x[VEL][None].copy(), x[RATES][None].copy())


def initial_state(velocity: float, alpha: float, beta: float, theta: float, phi: float = 0.0,
                  psi: float = 0.0, altitude: float = 0.0, rates=(0.0, 0.0, 0.0)) -> np.ndarray:
    """State vector of a speed [velocity], air angles, attitude [rad], altitude [length], rates [rad/s]."""
    v = np.array([velocity * math.cos(alpha) * math.cos(beta), velocity * math.sin(beta),
                  velocity * math.sin(alpha) * math.cos(beta)])
    if beta == 0.0:
        v[1] = 0.0
    return np.concatenate([[0.0, 0.0, -altitude], v, quaternion_from_euler(phi, theta, psi), np.asarray(rates, float)])


def mechanical_energy(x: np.ndarray, mass: MassModel) -> float:
    """Kinetic (translation and rotation) plus potential energy [force length]."""
    v, w = x[VEL], x[RATES]
    Iw = np.array([mass.Ixx * w[0] - mass.Ixz * w[2], mass.Iyy * w[1], mass.Izz * w[2] - mass.Ixz * w[0]])
    return 0.5 * mass.mass * float(v @ v) + 0.5 * float(w @ Iw) + mass.weight * (-x[2])


# ---------------------------------------------------------------------------- aerodynamics per incidence


class AeroCache:
    """`Aerodynamics` per distinct tail incidence (the tail geometry changes with it).

    Parameters
    ----------
    specimen : Specimen
    options : SolverOptions
    velocity, density : float
        Reference speed and density for the vortex core radius.
    control_surface : str
        Name of the all-moving surface (``"tail"``).
    """

    def __init__(self, specimen, options: SolverOptions, velocity: float, density: float,
                 control_surface: str = "tail"):
        self.specimen = specimen
        self.options = options
        self.velocity = velocity
        self.density = density
        try:
            self.index = specimen.surface_index(control_surface)
        except KeyError:
            self.index = None
        self._cache: dict[float, Aerodynamics] = {}

    def get(self, incidence_deg: float | None) -> Aerodynamics:
        """The aerodynamics with the control surface at ``incidence_deg`` [deg] (None: as in the file)."""
        key = None if incidence_deg is None else round(float(incidence_deg), 12)
        if key not in self._cache:
            spec = self.specimen
            if key is not None:
                if self.index is None:
                    raise ValueError("tail_incidence_deg: the specimen has no surface named 'tail'")
                spec = spec.with_surface(self.index, spec.surfaces[self.index].with_incidence(math.radians(key)))
            self._cache[key] = Aerodynamics.build(spec, self.options, self.velocity, self.density)
        return self._cache[key]

    def file_incidence_deg(self) -> float:
        return math.degrees(self.specimen.surfaces[self.index].incidence) if self.index is not None else 0.0


def _steady_loads(aero: Aerodynamics, velocity_body: np.ndarray, rates: np.ndarray, density: float):
    """Steady solves for a batch of body velocities (C, 3) and rates (C, 3): force, moment, result."""
    C = velocity_body.shape[0]
    R = np.broadcast_to(np.eye(3), (C, 3, 3)).copy()
    pose = Pose(R, np.zeros((C, 3)), np.asarray(velocity_body, float), np.asarray(rates, float))
    speed = np.sqrt(np.sum(pose.velocity ** 2, axis=1))
    dt = aero.reference_chord / (4 * float(np.max(speed)))
    wake = aero.steady_wake(pose, dt)
    ag, gg = aero.guess(None, aero.kinematic_alpha(pose), speed)
    res = aero.step(pose, wake, dt, ag, gg, steady=True, density=density)
    return res.force, res.moment, res


def _wing_panels(aero: Aerodynamics) -> np.ndarray:
    lat = aero.lattice
    if "wing" in lat.surface_names:
        return lat.surface == lat.surface_names.index("wing")
    kinds = np.array([lat.surface_kinds[s] for s in lat.surface])
    return kinds == "mirrored"


# ---------------------------------------------------------------------------- trim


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


def trim(specimen, velocity: float, altitude: float, *, mode: str = "level", density: float | None = None,
         options: SolverOptions | None = None, cache: AeroCache | None = None, tolerance: float = 1e-7,
         max_iterations: int = 25) -> Trim:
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
    qS = 0.5 * rho * velocity ** 2 * S
    W = mass.weight
    # maximum lift of a steady sweep, tail at 0 deg
    aero0 = cache.get(0.0)
    sweep = np.radians(np.arange(0.0, 24.01, 1.0))
    vb = np.stack([velocity * np.cos(sweep), np.zeros_like(sweep), velocity * np.sin(sweep)], axis=1)
    _, _, res = _steady_loads(aero0, vb, np.zeros_like(vb), rho)
    CL = res.coefficients["CL"]
    wing = _wing_panels(aero0)
    CLmax = float(np.max(CL))
    CLreq = W / qS
    if CLreq > CLmax:
        raise TrimError(f"no equilibrium at {velocity:g} {'ft/s' if specimen.units == 'ft-slug-s' else 'm/s'}: "
                        f"CL needed {CLreq:.3f} exceeds the maximum {CLmax:.3f} (steady sweep, tail at 0 deg, "
                        f"at alpha {math.degrees(sweep[int(np.argmax(CL))]):.0f} deg)")
    unstalled = ~np.any(res.stalled[:, wing], axis=1)
    k_ok = np.nonzero(unstalled)[0]
    a_hi = sweep[k_ok[-1]] if k_ok.size else sweep[0]
    alpha = float(np.interp(CLreq, CL[k_ok], sweep[k_ok])) if k_ok.size > 1 else math.radians(5.0)
    it_deg = 0.0

    def residual(a, it):
        aero = cache.get(it)
        v = np.array([[velocity * math.cos(a), 0.0, velocity * math.sin(a)]])
        F, M, r = _steady_loads(aero, v, np.zeros((1, 3)), rho)
        Fx, Fz, My = F[0, 0], F[0, 2], M[0, 1]
        if mode == "level":
            r1 = (Fz + W * math.cos(a)) / W
        else:
            r1 = (math.hypot(Fx, Fz) - W) / W
        stalled = bool(np.any(r.stalled[0, _wing_panels(aero)]))
        return np.array([r1, My / (W * c)]), (Fx, Fz, My, r, stalled)

    da, di = 1e-5, 1e-4
    for n in range(1, max_iterations + 1):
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
            raise TrimError(f"no equilibrium at {velocity:g}: Newton left the unstalled range "
                            f"(alpha {math.degrees(alpha):.1f} deg, tail {it_deg:.1f} deg)")
    else:
        raise TrimError(f"no equilibrium found at {velocity:g}: trim Newton did not converge "
                        f"(residual {np.max(np.abs(f)):.1e})")
    Fx, Fz, My, r, stalled = info
    if stalled:
        raise TrimError(f"no unstalled equilibrium at {velocity:g}: the trim at alpha "
                        f"{math.degrees(alpha):.1f} deg has stalled wing panels")
    if mode == "level":
        gamma, thrust = 0.0, W * math.sin(alpha) - Fx
    else:
        theta = math.atan2(Fx, -Fz)
        gamma, thrust = theta - alpha, 0.0
    return Trim(mode, velocity, rho, altitude, alpha, it_deg, gamma, thrust, float(r.coefficients["CL"][0]),
                float(r.coefficients["CD"][0]), n)


# ---------------------------------------------------------------------------- linear modes


LONGITUDINAL = (0, 2, 4, 7)   # u, w, q, theta in [u, v, w, p, q, r, phi, theta, psi]
LATERAL = (1, 3, 5, 6, 8)     # v, p, r, phi, psi
STATE_NAMES = ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi")


@dataclass(frozen=True)
class Mode:
    """One eigenvalue (of a pair, the one with Im >= 0): lambda [1/s] and its figures."""

    name: str
    eigenvalue: complex
    period: float          # [s], inf for a real root
    damping_ratio: float   # -Re / |lambda| (1 or -1 for a real root)
    natural_frequency: float   # |lambda| [rad/s]
    time_to_half: float    # [s], inf if not convergent
    time_to_double: float  # [s], inf if not divergent


def _mode(name: str, lam: complex) -> Mode:
    re, im = float(np.real(lam)), abs(float(np.imag(lam)))
    wn = abs(lam)
    return Mode(name, complex(re, im), 2 * math.pi / im if im > 0 else math.inf,
                -re / wn if wn > 0 else 0.0, wn, math.log(2) / -re if re < 0 else math.inf,
                math.log(2) / re if re > 0 else math.inf)


@dataclass(frozen=True)
class Modes:
    """Linear modes about a trim: the 9x9 system matrix and the classified modes."""

    trim: Trim
    A: np.ndarray
    eigenvalues: np.ndarray
    modes: list


def linear_modes(specimen, trim_point: Trim, *, options: SolverOptions | None = None,
                 cache: AeroCache | None = None, step: float = 1e-3, alpha_dot: bool = True) -> Modes:
    """Eigenvalues of the 9-state rigid body linearised about a trim.

    Stability derivatives from the same model: central differences of steady
    solves in the body velocities u, v, w (step ``step`` x V) and rates p, q,
    r (step ``step`` x 2V/b), all 13 solves as one batch.  With
    ``alpha_dot`` (the default) the w-dot derivatives are added the way a
    tunnel measures them: a forced pitch oscillation of the same model about
    the trim, at the quasi-steady short-period frequency, gives the
    out-of-phase loads (X, Z, M)_q + (X, Z, M)_alphadot; the quasi-steady q
    derivatives are subtracted (`alpha_dot_derivatives`).  This carries the
    lag of the shed wake and of the wing's wake at the tail, which the
    quasi-steady derivatives miss.  The rigid-body equations (with
    Euler-angle kinematics) are then differentiated numerically.

    Returns
    -------
    Modes
        ``modes``: short period, phugoid (or two real longitudinal roots),
        Dutch roll, roll, spiral, heading.
    """
    options = options or SolverOptions()
    mass = MassModel.from_specimen(specimen)
    tp = trim_point
    cache = cache or AeroCache(specimen, options, tp.velocity, tp.density)
    aero = cache.get(tp.tail_incidence_deg)
    V = tp.velocity
    x0 = np.array([V * math.cos(tp.alpha), 0.0, V * math.sin(tp.alpha), 0.0, 0.0, 0.0])
    h = np.array([step * V] * 3 + [step * 2 * V / specimen.reference_span] * 3)
    X = np.tile(x0, (13, 1))
    for k in range(6):
        X[1 + 2 * k, k] += h[k]
        X[2 + 2 * k, k] -= h[k]
    F, M, _ = _steady_loads(aero, X[:, :3], X[:, 3:], tp.density)
    L = np.concatenate([F, M], axis=1)     # (13, 6)
    L0 = L[0]
    J = np.column_stack([(L[1 + 2 * k] - L[2 + 2 * k]) / (2 * h[k]) for k in range(6)])   # d loads / d x
    thrust = np.array([tp.thrust, 0.0, 0.0])

    def f(s):
        u, v, w, p, q, r, phi, theta, psi = s
        loads = L0 + J @ (s[:6] - x0)
        vel, om = s[:3], s[3:6]
        g = mass.gravity
        gb = g * np.array([-math.sin(theta), math.cos(theta) * math.sin(phi), math.cos(theta) * math.cos(phi)])
        dv = (loads[:3] + thrust) / mass.mass + gb - _cross(om, vel)
        dw = mass.angular_acceleration(om, loads[3:])
        dphi = p + (q * math.sin(phi) + r * math.cos(phi)) * math.tan(theta)
        dth = q * math.cos(phi) - r * math.sin(phi)
        dpsi = (q * math.sin(phi) + r * math.cos(phi)) / math.cos(theta)
        return np.concatenate([dv, dw, [dphi, dth, dpsi]])

    s0 = np.concatenate([x0, [0.0, tp.theta, 0.0]])
    A = np.zeros((9, 9))
    for k in range(9):
        e = 1e-6 * max(1.0, abs(s0[k]))
        sp, sm = s0.copy(), s0.copy()
        sp[k] += e
        sm[k] -= e
        A[:, k] = (f(sp) - f(sm)) / (2 * e)
    if alpha_dot:
        lon0 = np.linalg.eigvals(A[np.ix_(LONGITUDINAL, LONGITUDINAL)])
        fast = max((z for z in lon0 if z.imag > 0), key=abs, default=None)
        if fast is not None:
            loads_wdot = alpha_dot_derivatives(aero, tp, J[:, 4], omega=abs(fast.imag), density=tp.density)
            A = _with_wdot(A, loads_wdot, mass)
    lon = np.linalg.eigvals(A[np.ix_(LONGITUDINAL, LONGITUDINAL)])
    lat = np.linalg.eigvals(A[np.ix_(LATERAL, LATERAL)])
    modes = []
    pairs = sorted([z for z in lon if z.imag > 0], key=lambda z: -abs(z))
    reals = sorted([z.real for z in lon if abs(z.imag) == 0], key=lambda z: -abs(z))
    if len(pairs) == 2:
        modes += [_mode("short period", pairs[0]), _mode("phugoid", pairs[1])]
    elif len(pairs) == 1:
        modes.append(_mode("short period" if abs(pairs[0]) > 1.0 else "phugoid", pairs[0]))
        modes += [_mode(f"longitudinal real {i + 1}", z) for i, z in enumerate(reals)]
    else:
        modes += [_mode(f"longitudinal real {i + 1}", z) for i, z in enumerate(reals)]
    lpairs = [z for z in lat if z.imag > 0]
    lreals = sorted([z.real for z in lat if abs(z.imag) == 0], key=lambda z: z)
    for z in lpairs:
        modes.append(_mode("Dutch roll", z))
    names = []
    if len(lreals) == 3:
        # the heading root is the one closest to zero; of the rest, the fastest is roll
        k_head = int(np.argmin(np.abs(lreals)))
        head = lreals.pop(k_head)
        lreals.sort()
        names = [("roll", lreals[0]), ("spiral", lreals[1]), ("heading", head)]
    else:
        names = [(f"lateral real {i + 1}", z) for i, z in enumerate(lreals)]
    modes += [_mode(n, z) for n, z in names]
    return Modes(tp, A, np.concatenate([lon, lat]), modes)


def alpha_dot_derivatives(aero: Aerodynamics, tp: Trim, loads_q: np.ndarray, *, omega: float, density: float,
                          amplitude_deg: float = 0.5, chord_fraction: float = 0.25, cycles: int = 3) -> np.ndarray:
    """d(loads)/d(w-dot) at a trim from a forced pitch oscillation of the same model.

    The airplane is pitched about the moment reference point (the CG),
    theta = alpha0 + A sin(omega t), on a level path at the trim speed, so
    alpha-dot = q; the out-of-phase part of the body-axis loads over the last
    cycle is A omega ((loads)_q + (loads)_alphadot).  Subtracting the
    quasi-steady q derivatives ``loads_q`` leaves (loads)_alphadot, and
    w-dot = V cos(alpha0) alpha-dot.

    The time step moves the airplane ``chord_fraction`` of the reference
    chord per step, as the flight does (0.33 chord at 130 ft/s and
    dt 0.01 s): the tail sits a few wake rows behind the wing, and the lag
    these derivatives carry is resolved only when the rows are short.  A
    fixed 48 steps per cycle (1.3 chords per step at the short-period
    frequency) gave out-of-phase pitching moments that jumped by 12 % between
    3.1 and 3.3 rad/s; a quarter chord per step agrees with an eighth within
    1 % and is the same at both frequencies.

    Returns
    -------
    ndarray, shape (6,)
        d(Fx, Fy, Fz, Mx, My, Mz)/d(w-dot), body axes [force s^2/length, force s^2].
    """
    from tunnel.reduction import harmonic_components
    from tunnel.rigs import PitchOscillation, march

    amp = math.radians(amplitude_deg)
    rig = PitchOscillation(np.array([tp.alpha]), amp, omega, tp.velocity)
    steps_per_cycle = math.ceil(2 * math.pi / omega / (chord_fraction * aero.reference_chord / tp.velocity))
    dt = 2 * math.pi / omega / steps_per_cycle
    hist = march(aero, rig, dt, cycles * steps_per_cycle, density)
    h = harmonic_components(hist.time, hist.loads[:, 0, :].T, omega, cycles - 1)
    combined = np.asarray(h["out_of_phase"]) / (amp * omega)          # (loads)_q + (loads)_alphadot
    return (combined - loads_q) / (tp.velocity * math.cos(tp.alpha))


def _with_wdot(A: np.ndarray, loads_wdot: np.ndarray, mass: "MassModel") -> np.ndarray:
    """The system matrix with loads depending on w-dot (Etkin's implicit w-dot terms).

    With state derivatives x' = A0 x + B L_wdot w', the w row solves
    w' (1 - (B L_wdot)_w) = A0_w x, and every other row gains
    (B L_wdot) w'.  B maps loads to state derivatives: 1/m for forces, the
    inverse inertia (with Ixz) for moments.
    """
    Binv = np.zeros(6)
    Binv[:3] = loads_wdot[:3] / mass.mass
    Iinv = np.column_stack([mass.angular_acceleration(np.zeros(3), e) for e in np.eye(3)])
    Binv[3:] = Iinv @ loads_wdot[3:]
    A = A.copy()
    w_row = A[2] / (1.0 - Binv[2])
    A[2] = w_row
    for k in (0, 1, 3, 4, 5):
        A[k] = A[k] + Binv[k] * w_row
    return A


# ---------------------------------------------------------------------------- the maneuver


@dataclass(frozen=True)
class ControlStep:
    """A step of the tail incidence [deg] at a time [s] or on an event ("stall")."""

    tail_incidence_deg: float
    time: float | None = None
    event: str | None = None


@dataclass(frozen=True)
class Maneuver:
    """Free-flight scenario (file keys: `tunnel.io.maneuver`).

    velocity : float            initial true airspeed [velocity]
    altitude : float            initial altitude [length]
    density : float or None     fixed density [mass/length^3]; None: ISA at the current altitude
    alpha_deg, beta_deg : float initial air angles [deg]
    gamma_deg : float           initial flight-path angle [deg]; theta = alpha + gamma
    phi_deg, psi_deg : float    initial bank and heading [deg]
    rates_deg_s : tuple         initial body rates p, q, r [deg/s]
    trim : str or None          "level" | "glide": start from the trim at velocity/altitude
                                (alpha, gamma, tail incidence and thrust from `trim`;
                                alpha_deg/gamma_deg then are offsets added to it)
    tail_incidence_deg : float or None   initial tail incidence [deg] (None: the trim's, or the file's)
    schedule : tuple of ControlStep      later steps of the tail incidence
    thrust : str                "none" | "constant" | "trim"
    thrust_force : float        [force], for thrust = "constant"
    seed_steps : int            asymmetric seed window length from stall penetration [steps]
    duration, dt : float        [s]
    integrator : str            "extrapolated" | "frozen"
    """

    velocity: float = 103.0
    altitude: float = 3000.0
    density: float | None = None
    alpha_deg: float = 10.0
    beta_deg: float = 0.0
    gamma_deg: float = 0.0
    phi_deg: float = 0.0
    psi_deg: float = 0.0
    rates_deg_s: tuple = (0.0, 0.0, 0.0)
    trim: str | None = None
    tail_incidence_deg: float | None = None
    schedule: tuple = ()
    thrust: str = "none"
    thrust_force: float = 0.0
    seed_steps: int = 0
    duration: float = 5.0
    dt: float = 0.01
    integrator: str = "extrapolated"
    aerodynamics: bool = True
    name: str = ""


@dataclass
class FlightResult:
    """Time histories of one flight (a `History` with C = 1) plus its controls and events."""

    history: History
    states: np.ndarray           # (n_t, 13)
    tail_incidence_deg: np.ndarray
    thrust: np.ndarray
    density: np.ndarray
    t_stall: float
    stall_step: int
    trim: Trim | None
    mass: MassModel


def _stall_step(aero: Aerodynamics, res) -> bool:
    wing = _wing_panels(aero)
    sol = res.solution
    return bool(np.any(res.stalled[0, wing] & (sol.alpha_eff[0, wing] > 0)))


def fly(specimen, man: Maneuver, options: SolverOptions | None = None, *, progress=None,
        cache: AeroCache | None = None) -> FlightResult:
    """Integrate a free flight.

    Step k (t = k dt): the pose of state x_k is given to `Aerodynamics.step`
    with the wake so far (step 0: the steady flat-wake solution, paper
    Fig. 2); the row is shed; the rigid body advances to x_{k+1} by RK4 with
    the loads extrapolated (or frozen) over the step.  ``man.aerodynamics =
    False`` flies the bare rigid body (ballistic, for tests).

    Returns
    -------
    FlightResult
    """
    options = options or SolverOptions()
    mass = MassModel.from_specimen(specimen)
    rho0 = density_at(man.altitude, specimen.units) if man.density is None else float(man.density)
    cache = cache or AeroCache(specimen, options, man.velocity, rho0)
    tr = None
    alpha, gamma = math.radians(man.alpha_deg), math.radians(man.gamma_deg)
    incidence = man.tail_incidence_deg
    thrust = 0.0
    if man.trim is not None or man.thrust == "trim":
        tr = trim(specimen, man.velocity, man.altitude, mode=man.trim or "level", density=man.density,
                  options=options, cache=cache)
    if man.trim is not None:
        alpha, gamma = tr.alpha + alpha, tr.gamma + gamma
        if incidence is None:
            incidence = tr.tail_incidence_deg
    if man.thrust == "trim":
        thrust = tr.thrust
    elif man.thrust == "constant":
        thrust = float(man.thrust_force)
    if incidence is None:
        incidence = cache.file_incidence_deg()
    rates = np.radians(np.asarray(man.rates_deg_s, float))
    x = initial_state(man.velocity, alpha, math.radians(man.beta_deg), alpha + gamma, math.radians(man.phi_deg),
                      math.radians(man.psi_deg), man.altitude, rates)
    n_steps = int(round(man.duration / man.dt))
    dt = man.dt
    times = np.arange(n_steps + 1) * dt
    timed = sorted([s for s in man.schedule if s.time is not None], key=lambda s: s.time)
    on_stall = [s for s in man.schedule if s.event == "stall"]
    aero = cache.get(incidence) if man.aerodynamics else None
    wake = None
    prev = None
    last_loads = None
    recorder = HistoryRecorder()
    rec = {k: [] for k in ("tail", "T", "rho", "x")}
    stall_k, t_stall = -1, math.nan
    pending_stall = False
    T = np.array([thrust, 0.0, 0.0])
    zero3 = np.zeros(3)
    for k, t in enumerate(times):
        changed = False
        new_inc = incidence
        for s in timed:
            if s.time <= t + 1e-9 * dt:
                new_inc = s.tail_incidence_deg
        if pending_stall:
            for s in on_stall:
                new_inc = s.tail_incidence_deg
        if new_inc != incidence:
            incidence, changed = new_inc, True
            if man.aerodynamics:
                aero = cache.get(incidence)
        rho = rho0 if man.density is not None else density_at(-x[2], specimen.units)
        pose = pose_of(x)
        if man.aerodynamics:
            speed = np.sqrt(np.sum(pose.velocity ** 2, axis=1))
            if wake is None:
                wake = aero.initial_wake(pose, dt, True)
                max_rows = aero.wake_rows(float(speed[0]), dt)
            first = k == 0
            seeded = stall_k >= 0 and man.seed_steps > 0 and k < stall_k + man.seed_steps
            ag, gg = aero.guess(prev, aero.kinematic_alpha(pose), speed, asymmetric=seeded)
            res = aero.step(pose, wake, dt, ag, gg, steady=first, density=rho)
            if stall_k < 0 and _stall_step(aero, res):
                stall_k, t_stall, pending_stall = k, float(t), bool(on_stall)
                if man.seed_steps > 0:       # the seed window begins at the stall step itself
                    ag, gg = aero.guess(prev, aero.kinematic_alpha(pose), speed, asymmetric=True)
                    res = aero.step(pose, wake, dt, ag, gg, steady=first, density=rho)
            else:
                pending_stall = False
            wake = aero.shed(wake, res, max_rows, steady=first)
            prev = res
            F, M = res.force[0], res.moment[0]
        else:
            res = None
            F, M = zero3, zero3
        recorder.append(pose, res)
        rec["tail"].append(incidence)
        rec["T"].append(thrust)
        rec["rho"].append(rho)
        rec["x"].append(x.copy())
        if progress is not None:
            progress(k + 1, n_steps + 1)
        if k == n_steps:
            break
        if man.integrator == "extrapolated" and last_loads is not None and not changed:
            dF, dM = F - last_loads[0], M - last_loads[1]
        else:
            dF, dM = zero3, zero3
        last_loads = (F, M)
        x = rk4(x, dt, lambda s: (F + s * dF + T, M + s * dM), mass)
    if man.aerodynamics:
        hist = recorder.finish(times)
    else:
        n_t = len(times)
        z = np.zeros((n_t, 1, 0))
        hist = History(times, recorder.poses, {c: np.zeros((n_t, 1)) for c in ("CL", "CD", "CY", "Cl", "Cm", "Cn")},
                       z, z, z, z.astype(bool), np.ones((n_t, 1), bool), np.zeros((n_t, 1)),
                       np.zeros((n_t, 1), int))
    return FlightResult(hist, np.array(rec["x"]), np.array(rec["tail"], float), np.array(rec["T"], float),
                        np.array(rec["rho"], float), t_stall, stall_k, tr, mass)


def flight_state(result: FlightResult) -> dict:
    """State histories (formats.md names) of a flight: degrees, rad/s, velocity, length."""
    xs = result.states
    R = np.array([quaternion_matrix(q) for q in xs[:, QUAT]])
    phi, theta, psi = euler_angles(R)
    v = xs[:, VEL]
    V = np.sqrt(np.sum(v ** 2, axis=1))
    return {"phi_deg": np.degrees(phi), "theta_deg": np.degrees(theta), "psi_deg": np.degrees(psi),
            "alpha_deg": np.degrees(np.arctan2(v[:, 2], v[:, 0])), "beta_deg": np.degrees(np.arcsin(v[:, 1] / V)),
            "p": xs[:, 10], "q": xs[:, 11], "r": xs[:, 12], "V": V, "x": xs[:, 0], "y": xs[:, 1],
            "altitude": -xs[:, 2]}


def flight_figures(result: FlightResult) -> dict:
    """Case attributes: t_stall, phi_max_deg, t_roll_90 [s] (NaN if |phi| never exceeds 90 deg)."""
    st = flight_state(result)
    t = result.history.time
    phi = np.abs(st["phi_deg"])
    over = np.nonzero(phi > 90.0)[0]
    return {"t_stall": result.t_stall, "phi_max_deg": float(np.max(phi)),
            "t_roll_90": float(t[over[0]]) if over.size else math.nan}


def run_flight(specimen, man: Maneuver, options: SolverOptions | None = None, *, command: str = "",
               maneuver_dict: dict | None = None, progress=None):
    """A free flight as a `RunRecord` (rig_kind "free-flight", one case)."""
    from tunnel.records import CaseRecord, RunRecord
    from tunnel.runs import COEFFICIENTS, _options_dict, _panel_geometry, _units, specimen_section_tables

    options = options or SolverOptions()
    res = fly(specimen, man, options, progress=progress)
    hist = res.history
    st = flight_state(res)
    figs = flight_figures(res)
    conv = hist.converged[:, 0]
    attrs = {"alpha_deg": float(st["alpha_deg"][0]), "beta_deg": float(st["beta_deg"][0]),
             "converged": bool(np.all(conv)), "max_residual": float(np.max(hist.residual[:, 0])),
             "iterations_max": int(np.max(hist.iterations[:, 0])), "unconverged_steps": int(np.sum(~conv)),
             "stall_step": int(res.stall_step), **figs}
    if res.trim is not None:
        attrs.update(trim_alpha_deg=math.degrees(res.trim.alpha), trim_tail_incidence_deg=res.trim.tail_incidence_deg,
                     trim_gamma_deg=math.degrees(res.trim.gamma), trim_thrust=res.trim.thrust)
    case = CaseRecord(
        attrs=attrs, time=hist.time.copy(), state=st,
        controls={"tail_incidence_deg": res.tail_incidence_deg, "thrust": res.thrust},
        coefficients={k: hist.coefficients[k][:, 0].copy() for k in COEFFICIENTS},
        solver={"converged": conv.copy(), "residual": hist.residual[:, 0].copy(),
                "iterations": hist.iterations[:, 0].astype(np.int64)},
        panels={"gamma": hist.circulation[:, 0].copy(), "alpha_eff_deg": np.degrees(hist.alpha_eff[:, 0]),
                "cl": hist.cl[:, 0].copy(), "stalled": hist.stalled[:, 0].copy()},
    )
    rig = {"kind": "free-flight", **{k: v for k, v in (maneuver_dict or {}).items() if v is not None}}
    rig.update(velocity=man.velocity, altitude=man.altitude, dt=man.dt, duration=man.duration,
               seed_steps=man.seed_steps, thrust=man.thrust, integrator=man.integrator,
               reference_chord=specimen.reference_chord, density=float(res.density[0]))
    rig.pop("schedule", None)
    cache = AeroCache(specimen, options, man.velocity, float(res.density[0]))
    aero = cache.get(None)
    rig.update(_options_dict(options, aero))
    units = _units(specimen.units)
    from tunnel.conventions import UNIT_LABELS

    units["thrust"] = UNIT_LABELS[specimen.units]["force"]
    return RunRecord(command, "free-flight", specimen.name, specimen.source_text, rig, [case], {}, units,
                     _panel_geometry(aero), specimen.units, specimen_section_tables(specimen))
