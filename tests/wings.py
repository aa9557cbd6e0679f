"""Test specimens built in code: linear-section wings for the verification tests."""

from __future__ import annotations

import numpy as np

from tunnel.sections.tables import Section
from tunnel.specimen import Specimen, Surface

TWO_PI = 2 * np.pi


def linear_section(slope: float = TWO_PI, linear_to_deg: float = 30.0, name: str = "linear") -> Section:
    """cl = slope * alpha exactly for |alpha| <= linear_to_deg (1-deg knots, so the
    shape-preserving interpolant is exactly linear there), then back to zero
    linearly at +-180 deg so that the table is periodic.  cd = cm = 0."""
    a = np.arange(-180, 181, dtype=float)
    r = np.radians(a)
    lim = np.radians(linear_to_deg)
    cl = np.where(np.abs(r) <= lim, slope * r, np.sign(r) * slope * lim * (np.pi - np.abs(r)) / (np.pi - lim))
    return Section(name, r, cl, np.zeros_like(r), np.zeros_like(r), "# source: linear thin-airfoil test section")


def _elliptic_chords(stations: np.ndarray, root_chord: float) -> np.ndarray:
    """Panel chords giving each panel the area of the ellipse over its strip."""
    area = lambda e: 0.5 * (e * np.sqrt(1 - e**2) + np.arcsin(e))
    return root_chord * (area(stations[1:]) - area(stations[:-1])) / np.diff(stations)


def elliptic_wing(aspect_ratio: float, n_half: int, span: float = 10.0, section: Section | None = None) -> Specimen:
    """Elliptic planform, straight unswept quarter-chord line, cosine spacing
    (edges at sin(pi/2 i/n) of the half-span), each panel with the ellipse's
    mean chord over its strip.  S = pi b c0 / 4 exactly."""
    sec = section or linear_section()
    stations = np.sin(np.linspace(0, np.pi / 2, n_half + 1))
    stations[0], stations[-1] = 0.0, 1.0
    c0 = 4 * span / (np.pi * aspect_ratio)
    half = _elliptic_chords(stations, c0)
    chords = np.concatenate([half[::-1], half])
    surf = Surface(
        "wing", "mirrored", np.zeros(3), span, 0.0, 0.0, 0.0, stations, chords, tuple([sec.name] * len(chords))
    )
    area = np.pi * span * c0 / 4
    return Specimen("elliptic", "m-kg-s", area, span, area / span, np.zeros(3), (surf,), {sec.name: sec})


def rectangular_wing(
    aspect_ratio: float,
    n_half: int,
    span: float = 10.0,
    section: Section | None = None,
    dihedral: float = 0.0,
    spacing: str = "uniform",
) -> Specimen:
    sec = section or linear_section()
    if spacing == "uniform":
        stations = np.linspace(0, 1, n_half + 1)
    else:
        stations = np.sin(np.linspace(0, np.pi / 2, n_half + 1))
        stations[0], stations[-1] = 0.0, 1.0
    c = span / aspect_ratio
    surf = Surface(
        "wing",
        "mirrored",
        np.zeros(3),
        span,
        dihedral,
        0.0,
        0.0,
        stations,
        np.full(2 * n_half, c),
        tuple([sec.name] * 2 * n_half),
    )
    return Specimen("rectangular", "m-kg-s", span * c, span, c, np.zeros(3), (surf,), {sec.name: sec})
