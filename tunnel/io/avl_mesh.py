"""AVL's spanwise strips: its spacing function and how it distributes strips over a surface.

`spacer` is AVL's SPACER (``sgutil.f``): N points on 0..1 for a spacing parameter
``p`` (0 and +-3 equal, +-1 cosine, 2 sine, -2 -sine, and the linear blends between).
`surface_strips` gives the strip edges AVL's MAKESURF (``amake.f``) lays on one surface:

* surface mode (the SURFACE line's Nspan > 0): one SPACER(2 Nspan + 1, Sspace) over the
  length of the leading-edge polyline projected on the y-z plane (measured on the section
  numbers as written, before SCALE); each interior section takes the nearest strip edge
  (the first on a tie), and the edges between two sections' edges are stretched linearly so
  that they land on the sections; two sections on one edge are refused (AVL stops);
* per-section mode (no Nspan on the SURFACE line, or 0): each interval between two
  sections gets its own SPACER(2 Nspan + 1, Sspace) of the interval's first section; an
  interval with Nspan 0 has no strips.

Of the 2N + 1 points of a SPACER call the odd ones are the strip edges and the even ones the
strips' control stations, where AVL evaluates chord and incidence (docs/theory.md section 11).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tunnel.io.toml import InputError

__all__ = ["IntervalStrips", "spacer", "surface_strips"]


def spacer(n: int, pspace: float) -> np.ndarray:
    """AVL's SPACER: ``n`` points from 0 to 1 for the spacing parameter ``pspace``.

    With frac = (k-1)/(n-1) and theta = pi frac: equal spacing frac, cosine
    (1 - cos theta)/2, sine 1 - cos(theta/2) for ``pspace`` > 0 (fine at 0) or sin(theta/2)
    for ``pspace`` < 0 (fine at 1), weighted by |pspace|: below 1 equal and cosine, from 1 to
    2 cosine and sine, from 2 on sine and equal (beyond 3 the last blend extrapolates).
    """
    if n < 2:
        return np.zeros(max(n, 0))
    pabs = abs(float(pspace))
    nabs = int(pabs) + 1
    if nabs == 1:
        pequ, pcos, psin = 1.0 - pabs, pabs, 0.0
    elif nabs == 2:
        pequ, pcos, psin = 0.0, 2.0 - pabs, pabs - 1.0
    else:
        pequ, pcos, psin = pabs - 2.0, 0.0, 3.0 - pabs
    frac = np.arange(n, dtype=float) / (n - 1)
    theta = frac * math.pi
    sine = 1.0 - np.cos(0.5 * theta) if pspace >= 0 else np.sin(0.5 * theta)
    return pequ * frac + pcos * 0.5 * (1.0 - np.cos(theta)) + psin * sine


@dataclass(frozen=True)
class IntervalStrips:
    """The strips AVL lays between sections ``k`` and ``k + 1`` of a surface: their edges and
    control stations as fractions of the interval (0 at section ``k``), 0 strips for a hole."""

    k: int
    edges: np.ndarray
    controls: np.ndarray

    @property
    def count(self) -> int:
        return max(len(self.edges) - 1, 0)


#: The most spanwise strips AVL 3.40 takes on one surface (its array limit; 6000 vortices and 500
#: strips in all): a file beyond it is not one AVL runs, and its mesh (Nspan = 1e8 filled the
#: memory) is refused before it is built.
AVL_MAX_STRIPS = 500


def surface_strips(
    file: str,
    line: int,
    name: str,
    nspan: int,
    sspace: float,
    sections: list[tuple[float, float, int, float, int]],
) -> list[IntervalStrips]:
    """AVL's strips on one surface, interval by interval.

    Parameters
    ----------
    file, line, name : str, int, str
        For messages: the AVL file, the SURFACE's line and name.
    nspan, sspace : int, float
        The SURFACE line's Nspan (0: per-section mode) and Sspace.
    sections : list of (yle, zle, nspan, sspace, line)
        Each SECTION's Yle and Zle as written (before SCALE), its Nspan, Sspace and line.

    Returns
    -------
    list of IntervalStrips
        One per interval between consecutive sections.

    Raises
    ------
    InputError
        Two sections on one strip edge in surface mode (AVL stops: "Cannot adjust spanwise
        spacing"), an interval of zero length carrying strips, or more strips than AVL takes
        (`AVL_MAX_STRIPS`).
    """
    nsec = len(sections)
    strips = nspan if nspan > 0 else sum(max(0, sec[2]) for sec in sections[:-1])
    if strips > AVL_MAX_STRIPS:
        raise InputError(
            file,
            f"line {line}",
            f"SURFACE: {name!r}: {strips} spanwise strips, more than the {AVL_MAX_STRIPS} AVL 3.40 takes on a surface",
        )
    out: list[IntervalStrips] = []
    yz = np.zeros(nsec)
    for k in range(1, nsec):
        dy = sections[k][0] - sections[k - 1][0]
        dz = sections[k][1] - sections[k - 1][1]
        yz[k] = yz[k - 1] + math.sqrt(dy * dy + dz * dz)
    if nspan <= 0:
        for k in range(nsec - 1):
            n_k, s_k = sections[k][2], sections[k][3]
            if n_k <= 0:
                out.append(IntervalStrips(k, np.zeros(0), np.zeros(0)))
                continue
            if yz[k + 1] == yz[k]:
                raise InputError(
                    file,
                    f"line {sections[k + 1][4]}",
                    f"SECTION: at the y and z of the SECTION before it (line {sections[k][4]}), with {n_k} strips "
                    "between them: strips of zero width",
                )
            f = spacer(2 * n_k + 1, s_k)
            out.append(IntervalStrips(k, f[0::2].copy(), f[1::2].copy()))
        return out
    if yz[-1] == 0.0:
        raise InputError(file, f"line {line}", f"SURFACE: {name!r}: every SECTION at one y and z: no span")
    fs = spacer(2 * nspan + 1, sspace)
    ypt = yz[0] + (yz[-1] - yz[0]) * fs[0::2]
    ycp = yz[0] + (yz[-1] - yz[0]) * fs[1::2]
    npt = nspan + 1
    iptsec = [0] * nsec
    for k in range(1, nsec - 1):
        iptsec[k] = int(np.argmin(np.abs(yz[k] - ypt)))  # the first on a tie, as AVL's strict '<'
    iptsec[-1] = npt - 1
    ypt, ycp = ypt.copy(), ycp.copy()
    for k in range(1, nsec - 1):
        for a, b, lo in ((iptsec[k - 1], iptsec[k], True), (iptsec[k], iptsec[k + 1], False)):
            if a == b:
                raise InputError(
                    file,
                    f"line {sections[k][4]}",
                    f"SECTION: this and the SECTION of line {sections[k - 1 if lo else k + 1][4]} fall on one strip "
                    f"edge of SURFACE {name!r}'s {nspan} strips (AVL stops: 'Cannot adjust spanwise spacing'): "
                    "give the surface more strips, or Nspan per section",
                )
        # stretch the nodes between the previous section's node and this one onto the interval
        a, b = iptsec[k - 1], iptsec[k]
        y1 = ypt[a]
        scale = (yz[k] - yz[k - 1]) / (ypt[b] - y1)
        ypt[a:b] = yz[k - 1] + scale * (ypt[a:b] - y1)
        ycp[a:b] = yz[k - 1] + scale * (ycp[a:b] - y1)
        # and those from this section's node to the next section's node
        a, b = iptsec[k], iptsec[k + 1]
        y1 = ypt[a]
        scale = (ypt[b] - yz[k]) / (ypt[b] - y1)
        ypt[a:b] = yz[k] + scale * (ypt[a:b] - y1)
        ycp[a:b] = yz[k] + scale * (ycp[a:b] - y1)
    for k in range(nsec - 1):
        a, b = iptsec[k], iptsec[k + 1]
        length = yz[k + 1] - yz[k]
        if b == a:
            out.append(IntervalStrips(k, np.zeros(0), np.zeros(0)))
            continue
        if length == 0.0:
            raise InputError(
                file,
                f"line {sections[k + 1][4]}",
                f"SECTION: at the y and z of the SECTION before it (line {sections[k][4]}): strips of zero width",
            )
        edges = (ypt[a : b + 1] - yz[k]) / length
        edges[0], edges[-1] = 0.0, 1.0
        controls = (ycp[a:b] - yz[k]) / length
        out.append(IntervalStrips(k, edges, controls))
    return out
