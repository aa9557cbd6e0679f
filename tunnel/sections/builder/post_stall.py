"""The post-stall pieces every section table shares: Viterna & Corrigan's extrapolation
(NASA CP-2230, 1981) to 90 deg and the flat-plate-like reversed-flow shape of Sheldahl &
Klimas' NACA 0015 data (SAND80-2114, 1981) from 90 to 180 deg (sections.md).  Angles in deg."""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "sind",
    "cosd",
    "viterna_cd_max",
    "viterna_corrigan",
    "viterna_zero_slope_cl",
    "SHELDAHL_ALPHA_DEG",
    "SHELDAHL_CL",
    "SHELDAHL_CD",
    "sheldahl_shape",
    "reversed_flow_scale",
    "reversed_flow",
    "reversed_cm",
]


def sind(a) -> np.ndarray:
    """sin of degrees, exactly 0 and +-1 at multiples of 90 deg."""
    a = np.asarray(a, dtype=float)
    q, r = np.divmod(a, 90.0)
    exact = np.array([0.0, 1.0, 0.0, -1.0])[q.astype(int) % 4]
    return np.where(r == 0.0, exact, np.sin(np.radians(a)))


def cosd(a) -> np.ndarray:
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


def viterna_corrigan(
    alpha_deg, alpha_s_deg: float, cl_s: float, cd_s: float, cd_max: float
) -> tuple[np.ndarray, np.ndarray]:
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
    ss, cs = sind(alpha_s_deg), cosd(alpha_s_deg)
    k_l = (cl_s - cd_max * ss * cs) * ss / cs**2
    k_d = (cd_s - cd_max * ss**2) / cs
    s, c = sind(alpha_deg), cosd(alpha_deg)
    return cd_max * s * c + k_l * c**2 / s, cd_max * s**2 + k_d * c


def viterna_zero_slope_cl(alpha_s_deg: float, cd_max: float) -> float:
    """The ``Cl_s`` for which the Viterna–Corrigan cl leaves ``a_s`` with zero slope.

    From ``dCl/da = Cd_max cos 2a - K_l cos a (1 + sin^2 a) / sin^2 a = 0``
    at ``a_s``: ``K_l = Cd_max cos 2a_s sin^2 a_s / (cos a_s (1 + sin^2 a_s))``
    and ``Cl_s = Cd_max sin a_s cos a_s + K_l cos^2 a_s / sin a_s``.  A stall
    drop ending at this value joins the post-stall curve smoothly (C1) at its
    local minimum.
    """
    s, c = float(sind(alpha_s_deg)), float(cosd(alpha_s_deg))
    k_l = cd_max * (c * c - s * s) * s * s / (c * (1.0 + s * s))
    return cd_max * s * c + k_l * c * c / s


#: Sheldahl & Klimas, SAND80-2114 (1981), NACA 0015 at Re 1.6e5, alpha 30..180 deg step 5
#: (sections.md, T2): the flat-plate-like shape used from 90 to 180 deg.
SHELDAHL_ALPHA_DEG = np.arange(30.0, 181.0, 5.0)
SHELDAHL_CL = (
    np.array(
        [
            0.8550,
            0.9800,
            1.0350,
            1.0500,
            1.0200,
            0.9550,
            0.8750,
            0.7600,
            0.6300,
            0.5000,
            0.3650,
            0.2300,
            0.0900,
            -0.0500,
            -0.1850,
            -0.3200,
            -0.4500,
            -0.5750,
            -0.6700,
            -0.7600,
            -0.8500,
            -0.9300,
            -0.9800,
            -0.9000,
            -0.7700,
            -0.6700,
            -0.6350,
            -0.6800,
            -0.8500,
            -0.6600,
            -0.0000,
        ]
    )
    + 0.0
)
SHELDAHL_CD = np.array(
    [
        0.5700,
        0.7450,
        0.9200,
        1.0750,
        1.2150,
        1.3450,
        1.4700,
        1.5750,
        1.6650,
        1.7350,
        1.7800,
        1.8000,
        1.8000,
        1.7800,
        1.7500,
        1.7000,
        1.6350,
        1.5550,
        1.4650,
        1.3509,
        1.2250,
        1.0850,
        0.9250,
        0.7550,
        0.5750,
        0.4200,
        0.3200,
        0.2300,
        0.1400,
        0.0550,
        0.0250,
    ]
)


def sheldahl_shape(alpha_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """PCHIP through Sheldahl & Klimas' 30..180 deg data, continued past 180 deg
    with cl odd and cd even about 180 deg (the section is symmetric and periodic)."""
    from scipy.interpolate import PchipInterpolator

    a = np.concatenate((SHELDAHL_ALPHA_DEG, 360.0 - SHELDAHL_ALPHA_DEG[-2::-1]))
    cl = np.concatenate((SHELDAHL_CL, -SHELDAHL_CL[-2::-1]))
    cd = np.concatenate((SHELDAHL_CD, SHELDAHL_CD[-2::-1]))
    return PchipInterpolator(a, cl)(alpha_deg), PchipInterpolator(a, cd)(alpha_deg)


def reversed_flow_scale(cl_45: float, cl_90: float, cd_max: float) -> tuple[float, float, float]:
    """(k_cl, offset, k_cd) of the 90..180 deg piece of a side (see `reversed_flow`).

    ``cl_45``, ``cl_90``: the side's forward cl at 45 and 90 deg.
    """
    s_cl, _ = sheldahl_shape(np.array([45.0, 90.0]))
    _, s_cd90 = sheldahl_shape(np.array([90.0]))
    k_cl = cl_45 / s_cl[0]
    return float(k_cl), float(cl_90 - k_cl * s_cl[1]), float(cd_max / s_cd90[0])


def reversed_flow(t: np.ndarray, k_cl: float, offset: float, k_cd: float) -> tuple[np.ndarray, np.ndarray]:
    """cl, cd for 90 < t <= 180 deg (side coordinates): Sheldahl & Klimas' shape, cl scaled to
    the side's level at 45 deg and shifted by a ramp that vanishes at 180 deg (continuity at
    90 deg), cd scaled to Cd_max; cl(180) = 0."""
    s_cl, s_cd = sheldahl_shape(t)
    cl = k_cl * s_cl + offset * (180.0 - t) / 90.0
    cd = k_cd * s_cd
    cl[t == 180.0] = 0.0
    return cl, cd


def reversed_cm(t: np.ndarray, cn: np.ndarray) -> np.ndarray:
    """Quarter-chord cm for 90 < t <= 180 deg: the normal force ``cn`` at x_cp/c moving
    linearly from 0.5 at 90 deg to 0.75 at 180 deg."""
    return -(0.25 + 0.25 * (t - 90.0) / 90.0) * cn
