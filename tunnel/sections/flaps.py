"""Section increments of a deflected trailing-edge control surface (plain flap).

A plain flap of chord fraction E = c_f / c (hinge at x / c = 1 - E) deflected by
delta (trailing edge down positive) changes a section as an angle of attack
would, by the flap's equivalent angle, plus a moment and a drag of its own:

- **Lift**: thin-airfoil theory (Houghton & Carpenter, *Aerodynamics for
  Engineering Students*, sec. 4.5, eq. 4.52) gives dcl = cl_alpha tau delta with
  the flap effectiveness tau = 1 - (theta_f - sin theta_f) / pi,
  cos theta_f = 2 E - 1.  For large deflections the linear increment is
  multiplied by Roskam's empirical plain-flap factor K'(delta, E) (Roskam,
  *Airplane Design* Part VI, Fig. 8.13; the numbers, `K_PRIME`, are the
  digitisation of that figure in the FAST-GA project, ``k_plain_flap.csv``).
  The solver applies the increment as the angle offset tau K' delta
  (`equivalent_angle`) in the lifting line's angle equation, so the section's own
  cl_alpha multiplies it and the whole cl curve shifts in angle
  (docs/theory.md, "Control surfaces").
- **Moment** about the quarter chord: thin-airfoil theory,
  dcm = -(1/2) sin theta_f (1 - cos theta_f) delta (Houghton & Carpenter sec. 4.5;
  a down flap pitches the nose down), with the same factor K' (`moment_increment`).
- **Drag**: Hoerner's fit of the plain-flap section drag (Hoerner, *Fluid-Dynamic
  Drag*, 1965, p. 13-13), a factor F(delta) = 2 + (delta / 11.5 deg)^2 -
  sqrt(1 + (delta / 11.5 deg)^2) on the attached-flow profile drag; applied here
  as the increment cd_min (F - 1) on the section's least drag (`drag_increment`).

Angles in radians unless a name says ``_deg``.  Pure functions of numbers and
arrays; `tunnel.aero.controls` applies them to a model's panels.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "K_PRIME",
    "K_PRIME_CHORD_FRACTIONS",
    "K_PRIME_DEFLECTIONS_DEG",
    "HOERNER_DEFLECTION_DEG",
    "hinge_angle",
    "effectiveness",
    "moment_rate",
    "k_prime",
    "equivalent_angle",
    "moment_increment",
    "drag_factor",
    "drag_increment",
]

#: Deflections of `K_PRIME` [deg].  0 deg is added with K' = 1: the figure's curves start
#: at 1 and stay there to about 10 deg (the linear range of thin-airfoil theory).
K_PRIME_DEFLECTIONS_DEG = np.array([0.0, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0, 50.0, 60.0])
#: Chord fractions c_f / c of the rows of `K_PRIME`.
K_PRIME_CHORD_FRACTIONS = np.array([0.10, 0.15, 0.25, 0.50])
#: Roskam, Airplane Design Part VI, Fig. 8.13: the empirical correction K' of a plain
#: flap's lift increment for large deflections, one row per chord fraction, one column per
#: deflection of `K_PRIME_DEFLECTIONS_DEG`.  Read from the FAST-GA digitisation of the
#: figure (supaero-aircraft-design/FAST-GA, ``models/aerodynamics/components/resources/
#: k_plain_flap.csv``; the two stray rows of its c_f/c = 0.10 column near 0 deg dropped).
K_PRIME = np.array(
    [
        [1.0, 1.00, 0.98, 0.90, 0.79, 0.71, 0.64, 0.60, 0.56],
        [1.0, 1.00, 0.98, 0.89, 0.77, 0.69, 0.62, 0.57, 0.53],
        [1.0, 1.00, 0.98, 0.85, 0.70, 0.64, 0.57, 0.52, 0.48],
        [1.0, 1.00, 0.91, 0.70, 0.59, 0.55, 0.49, 0.45, 0.42],
    ]
)
#: The deflection scale of Hoerner's plain-flap drag fit [deg] (`drag_factor`).
HOERNER_DEFLECTION_DEG = 11.5


def hinge_angle(chord_fraction):
    """theta_f of the hinge, cos theta_f = 2 E - 1 [rad] (x / c = (1 - cos theta) / 2)."""
    e = np.asarray(chord_fraction, dtype=float)
    return np.arccos(np.clip(2.0 * e - 1.0, -1.0, 1.0))


def effectiveness(chord_fraction):
    """Thin-airfoil flap effectiveness tau = d alpha_equivalent / d delta = 1 - (theta_f - sin theta_f) / pi.

    Houghton & Carpenter, sec. 4.5, eq. 4.52 (cl = 2 pi alpha + 2 (pi - theta_f + sin theta_f) delta).
    E = 0.25 gives 0.609; E = 1 (a whole-chord rotation) gives 1.

    Parameters
    ----------
    chord_fraction : float or ndarray
        Flap chord over section chord E, in (0, 1].

    Returns
    -------
    float or ndarray
    """
    t = hinge_angle(chord_fraction)
    return 1.0 - (t - np.sin(t)) / math.pi


def moment_rate(chord_fraction):
    """Thin-airfoil d cm_c/4 / d delta = -(1/2) sin theta_f (1 - cos theta_f) [1/rad].

    Houghton & Carpenter, sec. 4.5 (cm_c/4 = (pi/4)(A2 - A1) with A1 = (2 delta/pi) sin theta_f,
    A2 = (delta/pi) sin 2 theta_f).  E = 0.25 gives -0.650; E = 1 gives 0.
    """
    t = hinge_angle(chord_fraction)
    return -0.5 * np.sin(t) * (1.0 - np.cos(t))


def k_prime(deflection, chord_fraction):
    """Roskam's large-deflection factor K' of a plain flap (`K_PRIME`), linear in both arguments.

    Parameters
    ----------
    deflection : float or ndarray
        Deflection [rad]; the factor is even in it.  Beyond the figure's 60 deg the 60-deg
        value is held.
    chord_fraction : float or ndarray
        E; outside the figure's 0.10-0.50 the nearest row is taken (as FAST-GA clips it).

    Returns
    -------
    ndarray
        K', 1 up to 10 deg.
    """
    d = np.minimum(np.abs(np.degrees(np.asarray(deflection, dtype=float))), K_PRIME_DEFLECTIONS_DEG[-1])
    e = np.clip(np.asarray(chord_fraction, dtype=float), K_PRIME_CHORD_FRACTIONS[0], K_PRIME_CHORD_FRACTIONS[-1])
    d, e = np.broadcast_arrays(d, e)
    rows = np.array([np.interp(d, K_PRIME_DEFLECTIONS_DEG, row) for row in K_PRIME])  # (4, ...)
    out = np.empty(d.shape)
    flat_e, flat_out = e.reshape(-1), out.reshape(-1)
    flat_rows = rows.reshape(len(K_PRIME), -1)
    for k in range(flat_e.size):
        flat_out[k] = np.interp(flat_e[k], K_PRIME_CHORD_FRACTIONS, flat_rows[:, k])
    return out


def equivalent_angle(deflection, chord_fraction):
    """The flap's equivalent change of the section angle, tau K' delta [rad] (odd in delta)."""
    d = np.asarray(deflection, dtype=float)
    return effectiveness(chord_fraction) * k_prime(d, chord_fraction) * d


def moment_increment(deflection, chord_fraction):
    """The flap's quarter-chord moment increment, (d cm / d delta) K' delta [-]."""
    d = np.asarray(deflection, dtype=float)
    return moment_rate(chord_fraction) * k_prime(d, chord_fraction) * d


def drag_factor(deflection):
    """Hoerner's plain-flap profile-drag factor F = 2 + x^2 - sqrt(1 + x^2), x = delta / 11.5 deg.

    Hoerner, Fluid-Dynamic Drag (1965), p. 13-13 (the fit the AeroSandbox airfoil model
    applies to a deflected section's drag).  1 at 0 deg, 1.43 at 10 deg, 3.02 at 20 deg.
    """
    x = np.degrees(np.asarray(deflection, dtype=float)) / HOERNER_DEFLECTION_DEG
    return 2.0 + x * x - np.sqrt(1.0 + x * x)


def drag_increment(deflection, cd_min):
    """The flap's drag increment cd_min (F(delta) - 1) [-] (`drag_factor`), on the section's
    least drag ``cd_min``: Hoerner's factor multiplies the attached-flow profile drag, and is
    applied additively so that it does not multiply the separated-flow drag of a stalled
    section, which the shifted table already carries."""
    return np.asarray(cd_min, dtype=float) * (drag_factor(deflection) - 1.0)
