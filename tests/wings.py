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


def avl_spacing(n_strips: int, sspace: float) -> np.ndarray:
    """Strip edges on [0, 1] as AVL spaces ``n_strips`` strips with the spacing parameter
    ``sspace`` (AVL's SPACER, sgutil.f, Drela & Youngren): 2 n + 1 points at frac = k / (2 n),
    theta = pi frac, equal = frac, cosine = (1 - cos theta) / 2 (fine at both ends), sine
    = 1 - cos(theta / 2) for sspace > 0 (fine at 0), sin(theta / 2) for sspace < 0 (fine at 1),
    blended by |sspace| (0 equal, 1 cosine, 2 sine, 3 equal again, linearly between); the
    strips' edges are the even points (the odd ones are AVL's control stations)."""
    frac = np.arange(2 * n_strips + 1) / (2 * n_strips)
    theta = np.pi * frac
    cosine = 0.5 * (1.0 - np.cos(theta))
    sine = 1.0 - np.cos(0.5 * theta) if sspace > 0 else np.sin(0.5 * theta)
    p = abs(sspace)
    if p < 1.0:
        x = (1.0 - p) * frac + p * cosine
    elif p < 2.0:
        x = (2.0 - p) * cosine + (p - 1.0) * sine
    else:
        x = (p - 2.0) * frac + (3.0 - p) * sine
    edges = x[::2].copy()
    edges[0], edges[-1] = 0.0, 1.0
    return edges


def with_half_span_edges(specimen: Specimen, edges: np.ndarray, surface: int = 0) -> Specimen:
    """``specimen`` with the mirrored surface ``surface`` (constant chord and one section) cut at
    the half-span fractions ``edges`` (root -> tip) on each side."""
    from dataclasses import replace

    s = specimen.surfaces[surface]
    n = 2 * (len(edges) - 1)
    return specimen.with_surface(
        surface,
        replace(
            s, stations=np.asarray(edges, dtype=float), chords=np.full(n, s.chords[0]), sections=(s.sections[0],) * n
        ),
    )
