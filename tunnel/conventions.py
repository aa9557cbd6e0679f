"""Conventions fixed once for the whole product.

Axes (docs/formats.md): body x forward, y to the right wing tip, z down; origin at
the moment reference point.  Inertial (earth) axes: x north, y east, z down;
the air is at rest in them (no wind), so the wake is fixed in them.
Attitude: Euler angles psi, theta, phi (3-2-1 sequence).
Signs as in NASA reports: Cl > 0 right wing down, Cm > 0 nose up, Cn > 0 nose
right, CY > 0 toward the right wing.  CL, CD in wind axes; Cl, Cm, Cn, CY in
body axes about the moment reference point.

Oscillations: displacement ``A sin(omega t)``; "in-phase" is the sin part,
"out-of-phase" the cos part.  Reduced frequency k = omega b / 2V for roll and
yaw, k = omega c_ref / 2V for pitch.  Rates: p b / 2V, q c_ref / 2V, r b / 2V.
"""

from __future__ import annotations

import math

#: Standard gravity per unit system [length / s^2].
GRAVITY = {"ft-slug-s": 32.174049, "m-kg-s": 9.80665}

#: One unit of length in metres (the international foot).
METRES_PER_LENGTH = {"ft-slug-s": 0.3048, "m-kg-s": 1.0}

#: One unit of mass in kilograms (the slug: 1 lbf s^2 / ft = 0.45359237 kg x 9.80665 m/s^2 / 0.3048 m).
KILOGRAMS_PER_MASS = {"ft-slug-s": 0.45359237 * 9.80665 / 0.3048, "m-kg-s": 1.0}

#: Dynamic viscosity of air at sea level, ISA 15 C [mass / (length time)]: 1.7894e-5 Pa s
#: (ISO 2533), the same quantity in each system (the ft-slug-s value, 3.7372e-7 slug/(ft s),
#: is the exact conversion, so that a specimen gives the same Reynolds number in either).
DYNAMIC_VISCOSITY_SEA_LEVEL = {
    "m-kg-s": 1.7894e-5,
    "ft-slug-s": 1.7894e-5 / (KILOGRAMS_PER_MASS["ft-slug-s"] / METRES_PER_LENGTH["ft-slug-s"]),
}

#: The unit system of the committed rig files (rigs/*.toml) and so of the rig defaults.
RIG_DEFAULT_UNITS = "ft-slug-s"


def convert(value: float, quantity: str, from_units: str, to_units: str) -> float:
    """A velocity [length/time] or a density [mass/length^3] in another unit system.

    Identity (the same float) when the systems are the same.
    """
    if from_units == to_units:
        return value
    length = METRES_PER_LENGTH[from_units] / METRES_PER_LENGTH[to_units]
    if quantity == "velocity":
        return value * length
    if quantity == "density":
        return value * (KILOGRAMS_PER_MASS[from_units] / KILOGRAMS_PER_MASS[to_units]) / length**3
    raise ValueError(f"convert: unknown quantity {quantity!r}")


UNIT_LABELS = {
    "ft-slug-s": {"length": "ft", "velocity": "ft/s", "circulation": "ft^2/s", "force": "lbf", "density": "slug/ft^3"},
    "m-kg-s": {"length": "m", "velocity": "m/s", "circulation": "m^2/s", "force": "N", "density": "kg/m^3"},
}


def cos_deg(angle_deg: float) -> float:
    """Cosine of an angle in degrees, exact at multiples of 90 deg.

    Exactness matters: a fin at 90 deg dihedral must lie exactly in the
    body x-z plane, or round-off breaks the mirror symmetry of the arithmetic.
    """
    q, r = divmod(float(angle_deg), 90.0)
    if r == 0.0:
        return (1.0, 0.0, -1.0, 0.0)[int(q) % 4]
    return math.cos(math.radians(angle_deg))


def sin_deg(angle_deg: float) -> float:
    """Sine of an angle in degrees, exact at multiples of 90 deg."""
    q, r = divmod(float(angle_deg), 90.0)
    if r == 0.0:
        return (0.0, 1.0, 0.0, -1.0)[int(q) % 4]
    return math.sin(math.radians(angle_deg))


#: Quantities measured in the unit system's length unit.
LENGTH_NAMES = frozenset({"x", "y", "z", "altitude", "chord", "span", "span_station", "x_le", "z_le", "core_radius"})


def quantity_unit(name: str, unit_system: str) -> str:
    """Unit string of a named quantity (the HDF5 ``units`` attribute, axis labels).

    "deg" for ``*_deg``, "Hz" for ``*_hz``, "s" for time, "rad/s" for p, q, r,
    the system's velocity / length / circulation / density label for V and
    velocity / lengths / gamma / density, "1/rad" for the combined
    oscillation derivatives (``*_plus_*``, ``*_minus_*``), "1" otherwise
    (coefficients, flags, counts, ratios).
    """
    labels = UNIT_LABELS.get(unit_system, UNIT_LABELS["ft-slug-s"])
    if name == "time":
        return "s"
    if name.endswith("_deg"):
        return "deg"
    if name.endswith("_hz"):
        return "Hz"
    if name in ("p", "q", "r"):
        return "rad/s"
    if name in ("V", "velocity"):
        return labels["velocity"]
    if name in LENGTH_NAMES:
        return labels["length"]
    if name == "gamma":
        return labels["circulation"]
    if name == "density":
        return labels["density"]
    if "_plus_" in name or "_minus_" in name:
        return "1/rad"
    return "1"
