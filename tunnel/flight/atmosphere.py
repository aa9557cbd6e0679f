"""The standard atmosphere: ISA density at an altitude, in either unit system (`ambiance`)."""

from __future__ import annotations

import numpy as np

from tunnel.conventions import METRES_PER_LENGTH, convert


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
    return convert(rho, "density", "m-kg-s", units)
