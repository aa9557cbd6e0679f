"""Steady spins from rotary-balance data: the classic rotary-balance spin analysis.

In a steady, developed spin the airplane turns at the rate Omega about a vertical axis and
descends along it; with a small helix angle the spin axis is the velocity vector, which is
exactly the rotary balance's coning (`tunnel.rigs.motions.Coning`): body rates
(p, q, r) = Omega v_hat, v_hat = (cos a cos b, sin b, sin a cos b).  The rotation is steady,
so Euler's equations say what aerodynamic moment each axis needs (Etkin's Ixz convention):

    L = (Iz - Iy) q r - Ixz p q,   M = (Ix - Iz) p r + Ixz (p^2 - r^2),   N = (Iy - Ix) p q + Ixz q r.

Divided by q S b (S c for pitch) with Omega = 2 V W / b, W = Omega b / 2V, the speed drops out:
the inertial coefficients are 8 W^2 / (rho S b^2 l) times the inertia terms of v_hat (l = b or
c).  With Ixz = 0 and beta = 0 the pitch balance is Cm(alpha, W) = -K_m W^2 sin a cos a,
K_m = 8 (Iz - Ix) / (rho S b^2 c), and the aerodynamic Cl and Cn must vanish; through a small
sideslip they balance K_l W^2 sin a sin b cos b and K_n W^2 cos a sin b cos b
(K_l = 8 (Iz - Iy) / (rho S b^3), K_n = 8 (Iy - Ix) / (rho S b^3)).

The procedure (in the spirit of Bihrle and Barnhart, "Spin Prediction Techniques", J. Aircraft
20(2), 1983):

1. on a fine alpha grid, the rates W of each sign that balance the pitching moment at beta = 0
   (`pitch_balance`);
2. along each such branch, the sideslip that balances the rolling moment and the yawing moment
   left over there (`yaw_residual`): a spin mode is where it vanishes, i.e. where pitch, roll
   and yaw balance together (found as the sign changes of the pole-free determinant of the roll
   and yaw balances);
3. from each sign change, Newton on the three balances in (alpha, beta, W) (`spin_modes`);
4. the speed from the vertical force balance, drag against weight: V = sqrt(2 m g / (rho S CD))
   (the descent rate), Omega = 2 V W / b, the spin radius from the horizontal one,
   R = g CL' / (CD Omega^2) (CL' the aerodynamic force normal to the velocity);
5. the stability of the mode in the two one-degree-of-freedom senses the rotary data can judge:
   in rate, dC_s/dW < 0 with C_s = Cl v1 + (c/b) Cm v2 + Cn v3 the aerodynamic moment about the
   spin axis (the rotational energy of a turn about the fixed axis v_hat changes at the rate
   Omega M.v_hat, since w . (w x I w) = 0, so a faster spin must meet an anti-spin moment;
   at high alpha C_s is mostly Cn, the pro-spin or damping yawing moment of the rotary data), and
   in pitch, d(Cm - Cm_inertial)/d alpha < 0 at the spin rate.  Rotary data hold no alpha-dot,
   beta-dot or oscillatory-rate terms, so this is not the stability of the six-degree-of-freedom
   motion: `check_in_flight` flies the equilibrium for that.

The data are interpolated by bicubic splines in (alpha, W) on each sideslip of the rotary grid
and linearly between sideslips.  A mode outside the grid's alpha or W range is not found (the
grid is never extrapolated).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tunnel.conventions import GRAVITY
from tunnel.results.rotary import RotaryGrid

__all__ = [
    "SpinCoefficients",
    "SpinMode",
    "inertia_factors",
    "inertial_coefficients",
    "pitch_balance",
    "yaw_residual",
    "spin_modes",
    "spin_curves",
    "spin_start",
    "spin_maneuver",
    "check_in_flight",
    "FlightCheck",
]

#: Sideslip step of the numerical derivative in beta [deg] (the grid is linear in beta between
#: its sideslips, so any step inside the first interval gives the same slope).
_BETA_STEP_DEG = 0.5
#: Fine alpha grid of the pitch-balance scan [deg].
ALPHA_SCAN_STEP_DEG = 0.25
#: Newton on the three balances: residual bound and iterations.
NEWTON_TOLERANCE = 1e-10
NEWTON_ITERATIONS = 30


def inertia_factors(specimen, density: float) -> dict:
    """K_m, K_l, K_n of the pitch, roll and yaw balances (Ixz = 0 form; module docstring)."""
    m = specimen.mass
    S, b, c = specimen.reference_area, specimen.reference_span, specimen.reference_chord
    return {
        "K_m": 8.0 * (m.Izz - m.Ixx) / (density * S * b * b * c),
        "K_l": 8.0 * (m.Izz - m.Iyy) / (density * S * b**3),
        "K_n": 8.0 * (m.Iyy - m.Ixx) / (density * S * b**3),
    }


def inertial_coefficients(specimen, density: float, alpha, beta, w) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The aerodynamic Cl, Cm, Cn a steady rotation Omega v_hat needs (Euler's equations, module
    docstring), at alpha, beta [rad] and W = Omega b / 2V; arrays broadcast."""
    m = specimen.mass
    S, b, c = specimen.reference_area, specimen.reference_span, specimen.reference_chord
    alpha, beta, w = np.broadcast_arrays(*(np.asarray(x, float) for x in (alpha, beta, w)))
    v1 = np.cos(alpha) * np.cos(beta)
    v2 = np.sin(beta)
    v3 = np.sin(alpha) * np.cos(beta)
    k = 8.0 * w * w / (density * S * b * b)
    cl = k / b * ((m.Izz - m.Iyy) * v2 * v3 - m.Ixz * v1 * v2)
    cm = k / c * ((m.Ixx - m.Izz) * v1 * v3 + m.Ixz * (v1 * v1 - v3 * v3))
    cn = k / b * ((m.Iyy - m.Ixx) * v1 * v2 + m.Ixz * v2 * v3)
    return cl, cm, cn


class SpinCoefficients:
    """The rotary data as smooth functions of (alpha [deg], beta [deg], W): bicubic splines in
    (alpha, W) on each sideslip of the grid (linear where an axis has fewer than four points),
    linear in beta between them; never extrapolated (`inside`)."""

    def __init__(self, grid: RotaryGrid):
        from scipy.interpolate import RectBivariateSpline

        self.grid = grid
        a, w = grid.alpha_deg, grid.omega_b2v
        if len(a) < 2 or len(w) < 2:
            raise ValueError(
                "the rotary run needs at least two angles of attack and two rates Omega b/2V "
                f"(it has {len(a)} and {len(w)})"
            )
        ka, kw = min(3, len(a) - 1), min(3, len(w) - 1)
        self._splines = {
            name: [RectBivariateSpline(a, w, values[:, j, :], kx=ka, ky=kw, s=0) for j in range(len(grid.beta_deg))]
            for name, values in grid.values.items()
        }

    def inside(self, alpha_deg, w, beta_deg=0.0) -> bool:
        g = self.grid
        tol = 1e-9
        return bool(
            g.alpha_deg[0] - tol <= alpha_deg <= g.alpha_deg[-1] + tol
            and g.omega_b2v[0] - tol <= w <= g.omega_b2v[-1] + tol
            and g.beta_deg[0] - tol <= beta_deg <= g.beta_deg[-1] + tol
        )

    def __call__(self, name: str, alpha_deg, beta_deg, w, *, dalpha: int = 0, dw: int = 0):
        """The coefficient ``name`` (or its derivative, per deg of alpha / per unit W)."""
        betas = self.grid.beta_deg
        splines = self._splines[name]
        alpha_deg, beta_deg, w = np.broadcast_arrays(*(np.asarray(x, float) for x in (alpha_deg, beta_deg, w)))

        def on_slice(j):
            return splines[j].ev(alpha_deg, w, dx=dalpha, dy=dw)

        if len(betas) == 1:
            return on_slice(0)
        j = np.clip(np.searchsorted(betas, beta_deg, side="right") - 1, 0, len(betas) - 2)
        out = np.empty(alpha_deg.shape)
        for k in np.unique(j):
            sel = j == k
            t = (beta_deg[sel] - betas[k]) / (betas[k + 1] - betas[k])
            lo = splines[k].ev(alpha_deg[sel], w[sel], dx=dalpha, dy=dw)
            hi = splines[k + 1].ev(alpha_deg[sel], w[sel], dx=dalpha, dy=dw)
            out[sel] = (1 - t) * lo + t * hi
        return out


def _net(coef: SpinCoefficients, specimen, density: float, alpha_deg, beta_deg, w):
    """Aerodynamic minus required (inertial) Cl, Cm, Cn: zero in a steady spin."""
    il, im, inn = inertial_coefficients(specimen, density, np.radians(alpha_deg), np.radians(beta_deg), w)
    return (
        coef("Cl", alpha_deg, beta_deg, w) - il,
        coef("Cm", alpha_deg, beta_deg, w) - im,
        coef("Cn", alpha_deg, beta_deg, w) - inn,
    )


def pitch_balance(coef: SpinCoefficients, specimen, density: float, alpha_deg: float, sign: int) -> list[float]:
    """The rates W of one sign (``sign`` +1: right spins, -1: left) at which the pitching moment
    balances at ``alpha_deg`` and beta = 0: every sign change of Cm - Cm_inertial on the grid's
    W range, refined by bisection."""
    from scipy.optimize import brentq

    w_all = coef.grid.omega_b2v
    w_side = w_all[w_all * sign > 0]
    if w_side.size == 0:
        return []
    edge = float(np.max(np.abs(w_side)))
    ws = sign * np.linspace(1e-3, edge, 241)

    def f(x):
        return float(_net(coef, specimen, density, alpha_deg, 0.0, x)[1])

    values = _net(coef, specimen, density, np.full(ws.shape, alpha_deg), np.zeros(ws.shape), ws)[1]
    roots = []
    for k in np.nonzero(np.sign(values[:-1]) * np.sign(values[1:]) < 0)[0]:
        roots.append(brentq(f, ws[k], ws[k + 1], xtol=1e-12))
    return roots


def _beta_slopes(coef, specimen, density, alpha_deg, w):
    """d(net Cl)/d beta and d(net Cn)/d beta [per deg] at beta = 0 (central difference)."""
    h = _BETA_STEP_DEG
    lp, _, np_ = _net(coef, specimen, density, alpha_deg, h, w)
    lm, _, nm = _net(coef, specimen, density, alpha_deg, -h, w)
    return (lp - lm) / (2 * h), (np_ - nm) / (2 * h)


def yaw_residual(
    coef: SpinCoefficients, specimen, density: float, alpha_deg: float, w: float
) -> tuple[float, float, float]:
    """(the yawing moment left over, the sideslip [deg] that balances the rolling moment, the
    determinant of the two) at a pitch-balanced (alpha, W).

    Linear in the small sideslip: beta_l = -Cl_net / (d Cl_net / d beta), and the yawing moment
    left over is E = Cn_net + (d Cn_net / d beta) beta_l.  E has a pole where d Cl_net / d beta
    vanishes; D = Cn_net (d Cl_net / d beta) - Cl_net (d Cn_net / d beta) = E d Cl_net / d beta
    has none, and vanishes where roll and yaw balance together: the scan looks for its sign
    changes.
    """
    cl, _, cn = _net(coef, specimen, density, alpha_deg, 0.0, w)
    dl, dn = _beta_slopes(coef, specimen, density, alpha_deg, w)
    det = float(cn * dl - cl * dn)
    beta = -float(cl) / float(dl) if dl != 0 else math.nan
    return float(cn + dn * beta), beta, det


@dataclass(frozen=True)
class SpinMode:
    """A steady spin: where pitch, roll and yaw balance (`spin_modes`).

    alpha_deg, beta_deg [deg]; omega_b2v = Omega b / 2V (> 0 a right spin); omega [rad/s];
    velocity: the speed along the spin axis, the descent rate [velocity]; radius: of the
    helix [length]; helix_deg: the helix angle atan(Omega R / V) [deg] (the analysis assumes it
    small); CD, and CL: the aerodynamic force normal to the velocity; rate_slope = dC_s/dW (the
    moment about the spin axis, module docstring) and pitch_slope = d(Cm_net)/d alpha [per deg];
    stable_rate, stable_pitch: their signs (< 0 stable); residual: the largest of the three
    balances' residuals at the solution; converged.
    """

    alpha_deg: float
    beta_deg: float
    omega_b2v: float
    omega: float
    velocity: float
    radius: float
    helix_deg: float
    CD: float
    CL: float
    rate_slope: float
    pitch_slope: float
    stable_rate: bool
    stable_pitch: bool
    residual: float
    converged: bool
    normal_dir: tuple = (0.0, 0.0, -1.0)  # body-axis unit vector of the aerodynamic force normal to the velocity

    @property
    def direction(self) -> str:
        return "right" if self.omega_b2v > 0 else "left"

    @property
    def turn_time(self) -> float:
        """Time of one turn [s]."""
        return 2 * math.pi / abs(self.omega)

    @property
    def stable(self) -> bool:
        return self.stable_rate and self.stable_pitch


def _newton(coef, specimen, density, x0):
    """Newton on the three balances in x = (alpha [deg], beta [deg], W); returns (x, residual, converged)."""
    x = np.array(x0, float)
    steps = np.array([1e-3, 1e-3, 1e-5])

    def F(y):
        return np.array([float(v) for v in _net(coef, specimen, density, y[0], y[1], y[2])])

    f = F(x)
    for _ in range(NEWTON_ITERATIONS):
        if np.max(np.abs(f)) <= NEWTON_TOLERANCE:
            return x, float(np.max(np.abs(f))), True
        J = np.empty((3, 3))
        for k in range(3):
            e = np.zeros(3)
            e[k] = steps[k]
            J[:, k] = (F(x + e) - F(x - e)) / (2 * steps[k])
        try:
            dx = np.linalg.solve(J, -f)
        except np.linalg.LinAlgError:
            return x, float(np.max(np.abs(f))), False
        lam = 1.0
        for _ls in range(20):
            y = x + lam * dx
            if coef.inside(y[0], y[2], y[1]):
                fy = F(y)
                if np.max(np.abs(fy)) < np.max(np.abs(f)):
                    x, f = y, fy
                    break
            lam *= 0.5
        else:
            return x, float(np.max(np.abs(f))), False
    res = float(np.max(np.abs(f)))
    return x, res, res <= NEWTON_TOLERANCE


def spin_modes(grid: RotaryGrid, specimen, density: float) -> list[SpinMode]:
    """Every steady spin the rotary data and the mass properties give (module docstring).

    Parameters
    ----------
    grid : tunnel.results.rotary.RotaryGrid
        Rotary data; the roll and yaw balance through sideslip need at least two sideslips.
    specimen : tunnel.specimen.Specimen
        Its mass properties ([mass]) and reference values (the moment centre is the CG).
    density : float
        Air density of the spin [specimen units].

    Returns
    -------
    list of SpinMode
        Right spins then left spins, each by increasing alpha.
    """
    if specimen.mass is None:
        raise ValueError("mass: the spin analysis needs the specimen's [mass] block")
    if len(grid.beta_deg) < 2 or not (grid.beta_deg[0] < 0.0 < grid.beta_deg[-1]):
        raise ValueError(
            "the roll and yaw balance through sideslip need rotary data on both sides of beta = 0 "
            f"(the run has beta_deg {', '.join(f'{b:g}' for b in grid.beta_deg)})"
        )
    coef = SpinCoefficients(grid)
    modes: list[SpinMode] = []
    for branch in spin_curves(coef, specimen, density):
        a, w, d, beta = (branch[k] for k in ("alpha_deg", "omega_b2v", "determinant", "beta_deg"))
        for k in np.nonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0)[0]:
            t = d[k] / (d[k] - d[k + 1])
            x0 = np.array(
                [a[k] + t * (a[k + 1] - a[k]), beta[k] + t * (beta[k + 1] - beta[k]), w[k] + t * (w[k + 1] - w[k])]
            )
            x, res, ok = _newton(coef, specimen, density, x0)
            if not coef.inside(x[0], x[2], x[1]):
                continue
            if any(abs(m.alpha_deg - x[0]) < 1e-6 and abs(m.omega_b2v - x[2]) < 1e-8 for m in modes):
                continue
            modes.append(_mode(coef, specimen, density, x, res, ok))
    return modes


def spin_curves(coef: SpinCoefficients, specimen, density: float) -> list[dict]:
    """The pitch-balance branches of the rotary data: on the alpha scan (`ALPHA_SCAN_STEP_DEG`)
    the rates W of each sign at which the pitching moment balances at beta = 0, joined from
    angle to angle into branches (the nearest W, within 0.05), each with the sideslip that
    balances roll there, the yawing moment left over and the determinant (`yaw_residual`).

    Returns a list of branches, right spins first: dicts of arrays ``alpha_deg``,
    ``omega_b2v``, ``beta_deg``, ``yaw_residual``, ``determinant``, and ``sign`` (+1 right,
    -1 left).
    """
    grid = coef.grid
    alphas = np.arange(float(grid.alpha_deg[0]), float(grid.alpha_deg[-1]) + 1e-9, ALPHA_SCAN_STEP_DEG)
    branches: list[dict] = []
    for sign in (1, -1):
        open_: list[dict] = []
        for a in alphas:
            roots = pitch_balance(coef, specimen, density, float(a), sign)
            now: list[dict] = []
            for w in roots:
                e, beta, det = yaw_residual(coef, specimen, density, float(a), w)
                point = (float(a), w, beta, e, det)
                near = [br for br in open_ if abs(br["points"][-1][1] - w) < 0.05 and br not in now]
                if near:
                    br = min(near, key=lambda br: abs(br["points"][-1][1] - w))
                    br["points"].append(point)
                else:
                    br = {"sign": sign, "points": [point]}
                    branches.append(br)
                now.append(br)
            open_ = now
    out = []
    for br in branches:
        pts = np.array(br["points"], dtype=float)
        out.append(
            {
                "sign": br["sign"],
                "alpha_deg": pts[:, 0],
                "omega_b2v": pts[:, 1],
                "beta_deg": pts[:, 2],
                "yaw_residual": pts[:, 3],
                "determinant": pts[:, 4],
            }
        )
    return out


def _mode(coef, specimen, density, x, residual, converged) -> SpinMode:
    a_deg, b_deg, w = (float(v) for v in x)
    g = GRAVITY[specimen.units]
    weight = specimen.mass.weight
    S, b = specimen.reference_area, specimen.reference_span
    CD = float(coef("CD", a_deg, b_deg, w))
    a, bt = math.radians(a_deg), math.radians(b_deg)
    vhat = np.array([math.cos(a) * math.cos(bt), math.sin(bt), math.sin(a) * math.cos(bt)])
    force = np.array([float(coef(k, a_deg, b_deg, w)) for k in ("CX", "CY", "CZ")])
    normal_force = force - (force @ vhat) * vhat  # the aerodynamic force normal to the velocity
    normal = float(np.linalg.norm(normal_force))
    velocity = math.sqrt(2.0 * weight / (density * S * CD)) if CD > 0 else math.nan
    omega = 2.0 * velocity * w / b
    radius = g * normal / (CD * omega * omega) if CD > 0 and omega != 0 else math.nan
    helix = math.degrees(math.atan2(abs(omega) * radius, velocity))
    h = 1e-3
    ratio = specimen.reference_chord / b

    def axis_moment(x):  # the aerodynamic moment about the spin axis v_hat, over q S b
        return float(
            coef("Cl", a_deg, b_deg, x) * vhat[0]
            + ratio * coef("Cm", a_deg, b_deg, x) * vhat[1]
            + coef("Cn", a_deg, b_deg, x) * vhat[2]
        )

    rate_slope = (axis_moment(w + h) - axis_moment(w - h)) / (2 * h)
    m_p = _net(coef, specimen, density, a_deg + h, b_deg, w)[1]
    m_m = _net(coef, specimen, density, a_deg - h, b_deg, w)[1]
    pitch_slope = float((m_p - m_m) / (2 * h))
    return SpinMode(
        a_deg,
        b_deg,
        w,
        omega,
        velocity,
        radius,
        helix,
        CD,
        normal,
        rate_slope,
        pitch_slope,
        rate_slope < 0,
        pitch_slope < 0,
        residual,
        converged,
        tuple(float(x) for x in normal_force / normal) if normal > 0 else (0.0, 0.0, -1.0),
    )


def spin_start(mode: SpinMode) -> tuple[np.ndarray, np.ndarray]:
    """The attitude (body -> inertial direction cosines) and body rates [rad/s] of a mode flown
    on its helix: the spin axis vertical (inertial z), the moment centre a radius R from it, its
    velocity along the helix (V cos(eta) down, V sin(eta) along the turn, eta the helix angle)
    and the aerodynamic force normal to the velocity pointing at the axis (the centripetal
    force); the angular velocity Omega about the vertical.

    The body sees the mode's alpha and beta: R v_hat = the velocity's direction and R n = -x
    (inertial), n the body direction of the normal force, so R = [v_in, n_in, v_in x n_in]
    [v_hat, n, v_hat x n]^T.  As the helix angle goes to 0 the velocity is vertical and the body
    rates are Omega v_hat, the rotary balance's coning.
    """
    from tunnel.frames import cross

    a, b = math.radians(mode.alpha_deg), math.radians(mode.beta_deg)
    vb = np.array([math.cos(a) * math.cos(b), math.sin(b), math.sin(a) * math.cos(b)])
    nb = np.asarray(mode.normal_dir, float)
    nb = nb - (nb @ vb) * vb
    nb = nb / np.linalg.norm(nb)
    eta = math.radians(mode.helix_deg)
    side = 1.0 if mode.omega > 0 else -1.0
    vi = np.array([0.0, side * math.sin(eta), math.cos(eta)])
    ni = np.array([-1.0, 0.0, 0.0])
    body = np.stack([vb, nb, cross(vb, nb)], axis=1)
    inertial = np.stack([vi, ni, cross(vi, ni)], axis=1)
    R = inertial @ body.T
    return R, R.T @ np.array([0.0, 0.0, mode.omega])


def spin_maneuver(mode: SpinMode, density: float, *, altitude: float, duration: float, dt: float = 0.01):
    """The free-flight start at a spin mode (`tunnel.config.maneuver.Maneuver`): on its helix
    (`spin_start`: attitude, and body rates Omega about the vertical), at the mode's speed,
    alpha and beta, the density held at the analysis's, no thrust, the specimen's tail incidence.
    """
    from tunnel.config.maneuver import Maneuver
    from tunnel.frames import euler_angles

    R, rates = spin_start(mode)
    phi, theta, psi = (float(x) for x in euler_angles(R))
    return Maneuver(
        velocity=mode.velocity,
        altitude=altitude,
        density=density,
        alpha_deg=mode.alpha_deg,
        beta_deg=mode.beta_deg,
        gamma_deg=math.degrees(theta) - mode.alpha_deg,
        phi_deg=math.degrees(phi),
        psi_deg=math.degrees(psi),
        rates_deg_s=tuple(math.degrees(float(x)) for x in rates),
        duration=duration,
        dt=dt,
        name=f"spin-{mode.direction}-{mode.alpha_deg:.1f}",
    )


@dataclass(frozen=True)
class FlightCheck:
    """A free flight started at a spin mode: its time, alpha, beta, W and V histories, and the
    largest departures from the mode after the first ``settle`` seconds (the flat starting
    wake shed away)."""

    mode: SpinMode
    time: np.ndarray
    alpha_deg: np.ndarray
    beta_deg: np.ndarray
    omega_b2v: np.ndarray
    velocity: np.ndarray
    settle: float
    alpha_error: float
    beta_error: float
    omega_error: float
    velocity_error: float
    converged: bool


def check_in_flight(
    specimen,
    mode: SpinMode,
    density: float,
    options,
    *,
    duration: float = 6.0,
    dt: float = 0.01,
    altitude: float = 10000.0,
    settle: float = 1.0,
) -> FlightCheck:
    """Fly the specimen from the spin mode (`spin_maneuver`, `tunnel.flight.free_flight.fly`) and
    measure how far it moves from it: the largest |alpha - alpha_mode|, |beta - beta_mode| [deg],
    |W - W_mode| and |V - V_mode| / V_mode after ``settle`` seconds.  W here is the projection
    of the body rates on the velocity, (p v1 + q v2 + r v3) b / 2V."""
    from tunnel.flight.free_flight import flight_state, fly

    man = spin_maneuver(mode, density, altitude=altitude, duration=duration, dt=dt)
    result = fly(specimen, man, options)
    st = flight_state(result)
    t = result.history.time
    a, b = np.radians(st["alpha_deg"]), np.radians(st["beta_deg"])
    proj = st["p"] * np.cos(a) * np.cos(b) + st["q"] * np.sin(b) + st["r"] * np.sin(a) * np.cos(b)
    w = proj * specimen.reference_span / (2 * st["V"])
    late = t >= settle
    return FlightCheck(
        mode,
        t,
        st["alpha_deg"],
        st["beta_deg"],
        w,
        st["V"],
        settle,
        float(np.max(np.abs(st["alpha_deg"][late] - mode.alpha_deg))),
        float(np.max(np.abs(st["beta_deg"][late] - mode.beta_deg))),
        float(np.max(np.abs(w[late] - mode.omega_b2v))),
        float(np.max(np.abs(st["V"][late] - mode.velocity)) / mode.velocity),
        bool(np.all(result.history.converged)),
    )
