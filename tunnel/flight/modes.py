"""Linear modes about a trim: quasi-steady derivatives of the same model, w-dot from forced pitch.

Quasi-steady aerodynamics (steady solves with body rates, alpha-dot and wake lag
neglected, as AVL), central differences in u, v, w, p, q, r; the 9-state system
[u, v, w, p, q, r, phi, theta, psi] is linearised numerically about the trim and
split into its longitudinal (u, w, q, theta) and lateral (v, p, r, phi, psi)
blocks; eigenvalues are classified as short period, phugoid, Dutch roll, roll,
spiral (and heading, the zero root).  The w-dot derivatives come from a forced
pitch oscillation of the same model (`alpha_dot_derivatives`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tunnel.aero.model import Model
from tunnel.aero.options import SolverOptions
from tunnel.flight.rigid_body import MassModel
from tunnel.flight.trim import AeroCache, Trim, steady_loads
from tunnel.frames import cross
from tunnel.rigs.march import march

LONGITUDINAL = (0, 2, 4, 7)  # u, w, q, theta in [u, v, w, p, q, r, phi, theta, psi]
LATERAL = (1, 3, 5, 6, 8)  # v, p, r, phi, psi
STATE_NAMES = ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi")


@dataclass(frozen=True)
class Mode:
    """One eigenvalue (of a pair, the one with Im >= 0): lambda [1/s] and its figures."""

    name: str
    eigenvalue: complex
    period: float  # [s], inf for a real root
    damping_ratio: float  # -Re / |lambda| (1 or -1 for a real root)
    natural_frequency: float  # |lambda| [rad/s]
    time_to_half: float  # [s], inf if not convergent
    time_to_double: float  # [s], inf if not divergent


def _mode(name: str, lam: complex) -> Mode:
    re, im = float(np.real(lam)), abs(float(np.imag(lam)))
    wn = abs(lam)
    return Mode(
        name,
        complex(re, im),
        2 * math.pi / im if im > 0 else math.inf,
        -re / wn if wn > 0 else 0.0,
        wn,
        math.log(2) / -re if re < 0 else math.inf,
        math.log(2) / re if re > 0 else math.inf,
    )


@dataclass(frozen=True)
class Modes:
    """Linear modes about a trim: the 9x9 system matrix and the classified modes."""

    trim: Trim
    A: np.ndarray
    eigenvalues: np.ndarray
    modes: list


def linear_modes(
    specimen,
    trim_point: Trim,
    *,
    options: SolverOptions | None = None,
    cache: AeroCache | None = None,
    step: float = 1e-3,
    alpha_dot: bool = True,
) -> Modes:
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
    model = cache.get(tp.tail_incidence_deg)
    V = tp.velocity
    x0 = np.array([V * math.cos(tp.alpha), 0.0, V * math.sin(tp.alpha), 0.0, 0.0, 0.0])
    h = np.array([step * V] * 3 + [step * 2 * V / specimen.reference_span] * 3)
    X = np.tile(x0, (13, 1))
    for k in range(6):
        X[1 + 2 * k, k] += h[k]
        X[2 + 2 * k, k] -= h[k]
    F, M, _ = steady_loads(model, X[:, :3], X[:, 3:], tp.density)
    L = np.concatenate([F, M], axis=1)  # (13, 6)
    L0 = L[0]
    J = np.column_stack([(L[1 + 2 * k] - L[2 + 2 * k]) / (2 * h[k]) for k in range(6)])  # d loads / d x
    thrust = np.array([tp.thrust, 0.0, 0.0])

    def f(s):
        u, v, w, p, q, r, phi, theta, psi = s
        loads = L0 + J @ (s[:6] - x0)
        vel, om = s[:3], s[3:6]
        g = mass.gravity
        gb = g * np.array([-math.sin(theta), math.cos(theta) * math.sin(phi), math.cos(theta) * math.cos(phi)])
        dv = (loads[:3] + thrust) / mass.mass + gb - cross(om, vel)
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
            loads_wdot = alpha_dot_derivatives(model, tp, J[:, 4], omega=abs(fast.imag), density=tp.density)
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


def alpha_dot_derivatives(
    model: Model,
    tp: Trim,
    loads_q: np.ndarray,
    *,
    omega: float,
    density: float,
    amplitude_deg: float = 0.5,
    chord_fraction: float = 0.25,
    cycles: int = 3,
) -> np.ndarray:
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
    from tunnel.results.reduction import harmonic_components
    from tunnel.rigs.march import Prescribed
    from tunnel.rigs.motions import PitchOscillation

    amp = math.radians(amplitude_deg)
    rig = PitchOscillation(np.array([tp.alpha]), amp, omega, tp.velocity)
    steps_per_cycle = math.ceil(2 * math.pi / omega / (chord_fraction * model.reference_chord / tp.velocity))
    dt = 2 * math.pi / omega / steps_per_cycle
    hist = march(Prescribed(model, rig, dt, density), np.arange(cycles * steps_per_cycle + 1) * dt)
    h = harmonic_components(hist.time, hist.loads[:, 0, :].T, omega, cycles - 1)
    combined = np.asarray(h["out_of_phase"]) / (amp * omega)  # (loads)_q + (loads)_alphadot
    return (combined - loads_q) / (tp.velocity * math.cos(tp.alpha))


def _with_wdot(A: np.ndarray, loads_wdot: np.ndarray, mass: MassModel) -> np.ndarray:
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
