"""The standard atmosphere: ISA density at an altitude, in either unit system (`ambiance`)."""

from __future__ import annotations

import numpy as np

from tunnel.config.rigs import ALTITUDE_RANGE_M, OutsideAtmosphere
from tunnel.conventions import METRES_PER_LENGTH, convert

__all__ = ["OutsideAtmosphere", "density_at"]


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

    Raises
    ------
    OutsideAtmosphere
        Outside the model's altitudes.
    """
    from ambiance import Atmosphere

    h_m = float(altitude) * METRES_PER_LENGTH[units]
    lo, hi = ALTITUDE_RANGE_M
    if not lo <= h_m <= hi:
        raise OutsideAtmosphere(
            f"altitude {float(altitude):.6g} {'ft' if units == 'ft-slug-s' else 'm'} is outside the standard "
            f"atmosphere ({lo:g} .. {hi:g} m)"
        )
    rho = float(np.asarray(Atmosphere(h_m).density).ravel()[0])
    return convert(rho, "density", "m-kg-s", units)
