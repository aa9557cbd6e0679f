"""Control surfaces on the panels: from the deflections of a step to each panel's increments.

A specimen's control surfaces (`tunnel.specimen.ControlSurface`) cover span ranges of
their surfaces; `ControlMap.build` finds the panels each covers and the fraction of
each panel's width it covers.  At a step, `ControlMap.increments` turns the controls'
deflections (C, K) into per-panel increments (`Increments`, docs/theory.md, "Control surfaces"):

- the angle offset, sum over the controls of w tau K'(|g delta|) g delta
  (`tunnel.sections.flaps.equivalent_angle`), which the lifting line adds in its angle
  equation (`tunnel.aero.lifting_line`), so the section's whole cl curve (and its cd and cm)
  is taken at the shifted angle;
- the moment increment w (d cm / d delta) K' g delta of each flap, added to the section cm
  in the loads (`tunnel.aero.loads`, where the specimen includes the section moment);
- the drag increment w cd_min (F(g delta) - 1) (Hoerner's factor), added to the section cd.

w is the fraction of the panel's width the control covers, g its gain on that panel
(`ControlSurface.gain`, ``left_gain`` on the left half of a mirrored surface).  A step
with every deflection exactly zero has no increments (None): the solve is the one
without controls, bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from tunnel.sections import flaps

if TYPE_CHECKING:  # pragma: no cover
    from tunnel.aero.geometry import Lattice
    from tunnel.sections.tables import SectionSet
    from tunnel.specimen import Specimen

__all__ = ["MAX_DEFLECTION_DEG", "ControlMap", "Increments", "deflection_array"]

#: Deflections are below this in magnitude [deg]: the trailing edge of a flap at 90 deg
#: or more no longer trails, and flap theory says nothing there.
MAX_DEFLECTION_DEG = 90.0


@dataclass(frozen=True)
class Increments:
    """Per-panel increments of one step, each (C, n): ``alpha`` the angle offset [rad] of
    the angle equation, ``cm`` and ``cd`` the section moment and drag added in the loads."""

    alpha: np.ndarray
    cm: np.ndarray
    cd: np.ndarray


@dataclass(frozen=True)
class ControlMap:
    """Which panels each control moves, and how (built by `build`).

    names : (K,) the controls, in the specimen's order (`tunnel.specimen.Specimen.control_names`)
    control, panel : (M,) int, one entry per control and panel it covers
    weight : (M,) the fraction of the panel's width covered
    gain : (M,) the surface's deflection per unit control deflection on that panel
    chord_fraction : (M,) the flap chord over the panel's chord
    cd_min : (n,) each panel's least section drag in its attached range (Hoerner's increment)
    n_panels : int
    """

    names: tuple[str, ...]
    control: np.ndarray
    panel: np.ndarray
    weight: np.ndarray
    gain: np.ndarray
    chord_fraction: np.ndarray
    cd_min: np.ndarray
    n_panels: int

    @classmethod
    def build(cls, specimen: Specimen, lattice: Lattice, sections: SectionSet) -> ControlMap | None:
        """The map of ``specimen``'s controls on ``lattice`` (`tunnel.aero.geometry.discretize` of it)
        with the panels' ``sections`` (a `tunnel.sections.tables.SectionSet`), or None when it has none."""
        names = specimen.control_names
        if not names:
            return None
        rows: list[tuple[int, int, float, float, float]] = []
        offset = 0
        for surf in specimen.surfaces:
            n_half = surf.n_half
            for c in surf.controls:
                w = c.panel_weights(surf.stations)
                k = names.index(c.name)
                for j in np.nonzero(w > 0.0)[0]:
                    if surf.kind == "mirrored":
                        rows.append((k, offset + n_half - 1 - int(j), float(w[j]), c.left_gain, c.chord_fraction))
                        rows.append((k, offset + n_half + int(j), float(w[j]), c.gain, c.chord_fraction))
                    else:
                        rows.append((k, offset + int(j), float(w[j]), c.gain, c.chord_fraction))
            offset += surf.n_panels
        if offset != lattice.n_panels:
            raise ValueError(f"the lattice has {lattice.n_panels} panels, the specimen's surfaces {offset}")
        rows.sort(key=lambda r: (r[1], r[0]))  # panel order, then control order: a fixed summation order
        arr = list(zip(*rows))
        return cls(
            names,
            np.array(arr[0], dtype=np.int64),
            np.array(arr[1], dtype=np.int64),
            np.array(arr[2], dtype=float),
            np.array(arr[3], dtype=float),
            np.array(arr[4], dtype=float),
            least_drag(sections, lattice.section),
            lattice.n_panels,
        )

    def increments(self, deflection: np.ndarray | None) -> Increments | None:
        """The panels' increments for the controls' deflections (C, K) [rad], or None when
        every deflection is zero.  Each panel sums its controls' parts in control order."""
        if deflection is None:
            return None
        d = np.asarray(deflection, dtype=float)
        if not np.any(d != 0.0):
            return None
        C = d.shape[0]
        local = d[:, self.control] * self.gain  # (C, M): each entry's own deflection
        e = self.chord_fraction
        da = self.weight * flaps.equivalent_angle(local, e)
        dm = self.weight * flaps.moment_increment(local, e)
        dd = self.weight * flaps.drag_increment(local, self.cd_min[self.panel])
        out = [np.zeros((C, self.n_panels)) for _ in range(3)]
        for m in range(self.panel.size):  # entries in panel order: the same sums on mirror-image panels
            i = self.panel[m]
            for acc, part in zip(out, (da, dm, dd)):
                acc[:, i] += part[:, m]
        return Increments(*out)

    def panel_deflection(self, deflection: np.ndarray) -> np.ndarray:
        """Each panel's surface deflection (C, n) [rad]: the covered-width mean of g delta over its
        controls (for the record and the figures)."""
        d = np.asarray(deflection, dtype=float)
        out = np.zeros((d.shape[0], self.n_panels))
        for m in range(self.panel.size):
            out[:, self.panel[m]] += self.weight[m] * self.gain[m] * d[:, self.control[m]]
        return out


def least_drag(sections: SectionSet, index: np.ndarray) -> np.ndarray:
    """Each panel's least section cd between its section's negative and positive stall angles."""
    out = np.empty(len(index))
    for i, s in enumerate(index):
        sec = sections.sections[int(s)]
        inside = (sec.alpha >= sec.alpha_stall_neg) & (sec.alpha <= sec.alpha_stall_pos)
        out[i] = float(np.min(sec.cd[inside])) if np.any(inside) else float(np.min(sec.cd))
    return out


def deflection_array(names: tuple[str, ...], values: dict, n_cases: int) -> np.ndarray | None:
    """(C, K) deflections [rad] of the controls ``names`` from ``values`` (name -> deg, a number
    for every case or an array (C,)); controls not given are at 0.  None when ``values`` is empty."""
    if not values:
        return None
    out = np.zeros((n_cases, len(names)))
    for name, v in values.items():
        out[:, names.index(name)] = np.radians(np.broadcast_to(np.asarray(v, dtype=float), (n_cases,)))
    return out


def check_deflection(specimen: Specimen, name: str, command_deg: float) -> str | None:
    """A one-line problem with commanding the control ``name`` of ``specimen`` to ``command_deg``
    [deg], or None: an unknown name, a non-finite value, or a surface deflection (the command
    times a gain) of `MAX_DEFLECTION_DEG` or more."""
    known = specimen.control_names
    if name not in known:
        have = ", ".join(repr(n) for n in known) if known else "none"
        return f"unknown control {name!r} (the specimen's controls: {have})"
    if not math.isfinite(command_deg):
        return f"must be finite (got {command_deg!r})"
    gains = [abs(g) for s in specimen.surfaces for c in s.controls if c.name == name for g in (c.gain, c.left_gain)]
    big = max(gains) * abs(command_deg)
    if not big < MAX_DEFLECTION_DEG:
        return (
            f"{command_deg:g} deg deflects a surface by {big:g} deg (the command times its gain); "
            f"deflections must be below {MAX_DEFLECTION_DEG:g} deg"
        )
    return None
