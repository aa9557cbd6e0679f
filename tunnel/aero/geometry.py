"""Panel geometry in body axes: bound vortices, control points, panel frames.

Each panel i has a bound vortex segment on its quarter-chord line, head
``a[i]`` to tail ``b[i]`` (left to right on a mirrored surface, root to tip
on a single one), a control point at 75 % chord at mid-span, and a fixed
frame: ``chord_dir`` (unit, along the chord toward the leading edge),
``span_dir`` (unit, a -> b) and ``normal`` (unit, ``span_dir x chord_dir``
normalised: the lift side).  The trailing edge points behind ``a`` and ``b``
are where the panel's wake leaves it.

Mirror structure: ``mirror[i]`` is the panel that is the exact mirror image of
panel i about the body x-z plane (``i`` itself for a panel lying in that plane,
such as a fin, and -1 for a panel with no mirror image).  Mirror images are
constructed by negating y exactly, so that a symmetric specimen in symmetric
motion gives bit-for-bit mirrored arithmetic (see `tunnel.aero.induction`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tunnel.frames import cross
from tunnel.specimen import Specimen, Surface

#: Reflection about the body x-z plane.
MIRROR = np.array([1.0, -1.0, 1.0])


@dataclass(frozen=True)
class Lattice:
    """Discretised specimen: per-panel arrays, body axes [length].

    a, b : (n, 3)        bound vortex head and tail (quarter-chord line)
    control : (n, 3)     control point (75 % chord, mid-span)
    midpoint : (n, 3)    bound vortex midpoint (where loads are evaluated)
    trailing_a, trailing_b : (n, 3)   trailing-edge points behind a and b
    chord_dir, span_dir, normal : (n, 3)   panel frame (unit vectors)
    chord : (n,)         panel chord [length]
    width : (n,)         panel span perpendicular to the chord [length]
    section : (n,) int   index into ``section_names``
    surface : (n,) int   index into ``surface_names``
    mirror : (n,) int    mirror panel index (self for in-plane, -1 for none)
    pairs : (n_pairs, 2) int   (left, right) mirror pairs, left = y < 0
    in_plane : (m,) int  panels lying in the mirror plane (odd under mirror)
    lone : (l,) int      panels without a mirror image
    """

    a: np.ndarray
    b: np.ndarray
    control: np.ndarray
    midpoint: np.ndarray
    trailing_a: np.ndarray
    trailing_b: np.ndarray
    chord_dir: np.ndarray
    span_dir: np.ndarray
    normal: np.ndarray
    chord: np.ndarray
    width: np.ndarray
    section: np.ndarray
    surface: np.ndarray
    mirror: np.ndarray
    pairs: np.ndarray
    in_plane: np.ndarray
    lone: np.ndarray
    section_names: tuple[str, ...]
    surface_names: tuple[str, ...]
    surface_kinds: tuple[str, ...]

    @property
    def n_panels(self) -> int:
        return self.a.shape[0]

    def span_station(self) -> np.ndarray:
        """Signed mid-span coordinate of each panel along its surface [length].

        y of the midpoint for horizontal surfaces; for a fin, height above its
        root (-z).  Used for span-load plots.
        """
        y = self.midpoint[:, 1].copy()
        for k in np.unique(self.surface):
            sel = self.surface == k
            if self.surface_kinds[k] == "single" and np.all(self.span_dir[sel, 1] == 0.0):
                y[sel] = -(self.midpoint[sel, 2] - self.a[sel, 2].max())
        return y


def _exact_trig(angle: float) -> tuple[float, float]:
    """cos and sin of an angle [rad], exact at multiples of 90 deg."""
    c, s = math.cos(angle), math.sin(angle)
    c = 0.0 if abs(c) < 1e-14 else (1.0 if abs(c - 1) < 1e-15 else (-1.0 if abs(c + 1) < 1e-15 else c))
    s = 0.0 if abs(s) < 1e-14 else (1.0 if abs(s - 1) < 1e-15 else (-1.0 if abs(s + 1) < 1e-15 else s))
    return c, s


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.sqrt(v[..., 0] ** 2 + v[..., 1] ** 2 + v[..., 2] ** 2)[..., None]


def _half_panels(surface: Surface, chords: np.ndarray):
    """Panels of one straight piece running from the root point outward.

    Returns a, b (inner and outer quarter-chord points), chord_dir, normal.
    """
    cd, sd = _exact_trig(surface.dihedral)
    ci, si = _exact_trig(surface.incidence)
    tan_sweep = math.tan(surface.sweep)
    length = surface.span / 2 if surface.kind == "mirrored" else surface.span
    line = np.array([-tan_sweep, cd, -sd])  # quarter-chord line per unit span
    root = np.asarray(surface.root_quarter_chord, dtype=float)
    edges = root + np.outer(surface.stations * length, line)
    a, b = edges[:-1], edges[1:]
    e_x = np.array([1.0, 0.0, 0.0])
    if surface.kind == "mirrored":
        # sections parallel to the plane of symmetry: the two halves' root
        # chords coincide, so the wing is closed at the root
        n0 = np.array([0.0, 0.0, -1.0])
    else:
        # sections perpendicular to the surface's dihedral direction (a fin's are horizontal)
        n0 = cross(np.array([0.0, cd, -sd]), e_x)
    chord_dir = np.broadcast_to(ci * e_x + si * n0, a.shape).copy()
    span_dir = _unit(b - a)
    normal = _unit(cross(span_dir, chord_dir))
    return a, b, chord_dir, span_dir, normal


def discretize(specimen: Specimen, core_fraction: float | None = None) -> Lattice:
    """Lay out the panels of every surface of a specimen in body axes.

    Panel order follows the file: surfaces in order; a mirrored surface left
    tip -> right tip, a single surface root -> tip.  The left half of a
    mirrored surface is built as the exact reflection of the right half.
    """
    names = tuple(specimen.sections)
    cols: dict[str, list] = {
        k: [] for k in ("a", "b", "chord_dir", "span_dir", "normal", "chord", "section", "surface")
    }
    for k_surf, surf in enumerate(specimen.surfaces):
        chords = np.asarray(surf.chords, dtype=float)
        sec = np.array([names.index(s) for s in surf.sections])
        n = surf.n_half
        if surf.kind == "mirrored":
            right = slice(n, 2 * n)
            a, b, cdir, sdir, nrm = _half_panels(surf, chords[right])
            # left half, tip -> root: mirror of the right half, reversed, head/tail swapped
            la, lb = (b * MIRROR)[::-1], (a * MIRROR)[::-1]
            lc, ls, ln = (cdir * MIRROR)[::-1], (-sdir * MIRROR)[::-1], (nrm * MIRROR)[::-1]
            parts = (
                np.vstack([la, a]),
                np.vstack([lb, b]),
                np.vstack([lc, cdir]),
                np.vstack([ls, sdir]),
                np.vstack([ln, nrm]),
            )
        else:
            parts = _half_panels(surf, chords)
        for key, arr in zip(("a", "b", "chord_dir", "span_dir", "normal"), parts):
            cols[key].append(arr)
        cols["chord"].append(chords)
        cols["section"].append(sec)
        cols["surface"].append(np.full(len(chords), k_surf))
    a, b, cdir, sdir, nrm = (np.vstack(cols[k]) for k in ("a", "b", "chord_dir", "span_dir", "normal"))
    chord = np.concatenate(cols["chord"])
    section = np.concatenate(cols["section"])
    surface = np.concatenate(cols["surface"])
    mid = (a + b) / 2
    control = mid - 0.5 * chord[:, None] * cdir
    te_a = a - 0.75 * chord[:, None] * cdir
    te_b = b - 0.75 * chord[:, None] * cdir
    lvec = b - a
    lperp = lvec - np.sum(lvec * cdir, axis=1)[:, None] * cdir
    width = np.sqrt(np.sum(lperp**2, axis=1))
    mirror = mirror_map(a, b, control, chord, section)
    idx = np.arange(len(a))
    in_plane = idx[mirror == idx]
    lone = idx[mirror < 0]
    left = idx[(mirror >= 0) & (mirror != idx) & (mid[:, 1] < 0)]
    pairs = np.stack([left, mirror[left]], axis=1) if len(left) else np.zeros((0, 2), int)
    return Lattice(
        a=a,
        b=b,
        control=control,
        midpoint=mid,
        trailing_a=te_a,
        trailing_b=te_b,
        chord_dir=cdir,
        span_dir=sdir,
        normal=nrm,
        chord=chord,
        width=width,
        section=section,
        surface=surface,
        mirror=mirror,
        pairs=pairs,
        in_plane=in_plane,
        lone=lone,
        section_names=names,
        surface_names=tuple(s.name for s in specimen.surfaces),
        surface_kinds=tuple(s.kind for s in specimen.surfaces),
    )


def mirror_map(a: np.ndarray, b: np.ndarray, control: np.ndarray, chord: np.ndarray, section: np.ndarray) -> np.ndarray:
    """Index of each panel's exact mirror image (equal coordinates after y -> -y, equal chord
    and section), or -1; the first such panel if there are several.  Panels are looked up
    by their coordinates' bytes (with -0.0 made +0.0, so that the lookup is the
    floating-point equality), in time linear in the panel count."""
    n = len(a)
    mirror = np.full(n, -1)
    ma, mb, mc = a * MIRROR, b * MIRROR, control * MIRROR

    def key(p, q, r, i):
        return (
            (p[i] + 0.0).tobytes(),
            (q[i] + 0.0).tobytes(),
            (r[i] + 0.0).tobytes(),
            float(chord[i]),
            int(section[i]),
        )

    first: dict = {}
    for i in range(n):
        first.setdefault(key(a, b, control, i), i)
    for i in range(n):
        if a[i, 1] == 0.0 and b[i, 1] == 0.0 and control[i, 1] == 0.0:
            mirror[i] = i
            continue
        mirror[i] = first.get(key(mb, ma, mc, i), -1)
    return mirror
