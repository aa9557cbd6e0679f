"""The specimen: an immutable description of the aircraft or wing under test.

Lengths, masses and forces are in the specimen's own consistent unit system
("ft-slug-s" or "m-kg-s"); the aerodynamic kernels are unit-agnostic, and only
gravity and air viscosity need to know the system (`tunnel.conventions`).
Angles are radians.  Only `tunnel.io.toml` knows file keys.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from tunnel.sections.tables import Section


class FieldError(ValueError):
    """A bad value of a specimen's field, carried as data.

    Attributes
    ----------
    field : str
        The field (``chords``, ``span``, ``reference_area``, ``Ixx``, ...).
    message : str
        What is wrong, one line.
    index : int or None
        The element of an array field, if one is at fault.
    surface : str or None
        The surface whose field it is, where the field belongs to the specimen's
        surfaces as a whole (an unknown section name).

    The specimen loader turns it into the file's key path (`tunnel.io.toml`).
    """

    def __init__(self, field: str, message: str, *, index: int | None = None, surface: str | None = None) -> None:
        self.field, self.message, self.index, self.surface = field, message, index, surface
        super().__init__(self._text())

    def _text(self) -> str:
        if self.surface is not None:
            return f"surface {self.surface!r}: {self.message}"
        return f"{self.field}{'' if self.index is None else f'[{self.index}]'}: {self.message}"

    def __str__(self) -> str:
        return self._text()


@dataclass(frozen=True, slots=True)
class ControlSurface:
    """A trailing-edge control surface (plain flap) over a span range of its surface.

    Parameters
    ----------
    name : str
        The control's name; the same name on several surfaces is one control (one
        deflection moves them all, each with its gain).
    span_start, span_end : float
        Its span range as fractions of the half-span (mirrored: on each half) or of
        the span (single), root to tip, 0 <= start < end <= 1.
    chord_fraction : float
        Flap chord over the local chord, E = c_f / c in (0, 0.5] (hinge at x / c = 1 - E;
        the range of the large-deflection factor, `tunnel.sections.flaps.k_prime`).
    gain : float
        Deflection of the surface per unit of the control's deflection on a single
        surface and on the right half of a mirrored one [-].  Positive: the trailing
        edge moves against the panel normal (down on a wing, towards +y on a fin built
        bottom to top), which raises the section's lift.
    left_gain : float
        The same on the left half of a mirrored surface (an aileron: -gain).
    """

    name: str
    span_start: float
    span_end: float
    chord_fraction: float
    gain: float = 1.0
    left_gain: float = 1.0

    def __post_init__(self) -> None:
        if not self.name:
            raise ValueError("name: must not be empty")
        for k in ("span_start", "span_end", "chord_fraction", "gain", "left_gain"):
            if not math.isfinite(getattr(self, k)):
                raise ValueError(f"{k}: must be finite (got {getattr(self, k)!r})")
        if not (0.0 <= self.span_start < self.span_end <= 1.0):
            raise ValueError(
                f"span: the control must lie on its surface, 0 <= start < end <= 1 of the span "
                f"(got {self.span_start:g} to {self.span_end:g})"
            )
        if not (0.0 < self.chord_fraction <= 0.5):
            raise ValueError(f"chord_fraction: must be in (0, 0.5] (got {self.chord_fraction!r})")

    def panel_weights(self, stations: np.ndarray) -> np.ndarray:
        """The fraction of each panel's width ``stations`` (edges, root to tip) that the control
        covers, (n_half,)."""
        st = np.asarray(stations, dtype=float)
        lo = np.maximum(st[:-1], self.span_start)
        hi = np.minimum(st[1:], self.span_end)
        return np.maximum(hi - lo, 0.0) / (st[1:] - st[:-1])


@dataclass(frozen=True, slots=True)
class Surface:
    """One lifting surface: a row of spanwise panels.

    Parameters
    ----------
    name : str
        Label (``"wing"``, ``"tail"``, ``"fin"``); used for output only.
    kind : {"mirrored", "single"}
        ``mirrored``: two halves about the body x-z plane; ``single``: one
        straight piece from its root (the point given) to its tip.
    root_quarter_chord : ndarray, shape (3,)
        Quarter-chord point of the root, body axes [length].
    span : float
        Tip to tip (mirrored) or root to tip (single), measured along the
        dihedral line [length].
    dihedral, incidence, sweep : float
        [rad].  Dihedral rotates the span line about body x (tip up positive);
        90 deg makes a single surface a fin pointing up (-z).  Incidence is
        leading edge up about the span line.  Sweep is of the quarter-chord
        line, tip aft positive.
    stations : ndarray, shape (n_half + 1,)
        Panel edges as fractions of the half-span (mirrored) or span (single),
        root to tip, strictly increasing from 0 to 1.
    chords : ndarray, shape (n_panels,)
        One chord per panel [length], in file order: left tip to right tip
        (mirrored), root to tip (single).
    sections : tuple of str, length n_panels
        Section name per panel, same order as ``chords``.
    controls : tuple of ControlSurface
        Its trailing-edge control surfaces (none by default).
    """

    name: str
    kind: str
    root_quarter_chord: np.ndarray
    span: float
    dihedral: float
    incidence: float
    sweep: float
    stations: np.ndarray
    chords: np.ndarray
    sections: tuple[str, ...]
    controls: tuple[ControlSurface, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in ("mirrored", "single"):
            raise FieldError("kind", f"must be 'mirrored' or 'single' (got {self.kind!r})")
        if not self.span > 0:
            raise FieldError("span", f"must be > 0 (got {self.span})")
        st = np.asarray(self.stations, dtype=float)
        if st.ndim != 1 or st.size < 2 or st[0] != 0.0 or st[-1] != 1.0 or np.any(np.diff(st) <= 0):
            raise FieldError("stations", "must increase strictly from 0 to 1")
        n = self.n_panels
        if len(self.chords) != n:
            raise FieldError("chords", f"{n} panels need {n} chords (got {len(self.chords)})")
        if len(self.sections) != n:
            raise FieldError("sections", f"{n} panels need {n} section names (got {len(self.sections)})")
        for i, c in enumerate(self.chords):
            if not c > 0:
                raise FieldError("chords", f"chord must be > 0 (got {c})", index=i)
        seen = set()
        for i, c in enumerate(self.controls):
            if c.name in seen:
                raise FieldError("controls", f"the control {c.name!r} is given twice on this surface", index=i)
            seen.add(c.name)

    @property
    def n_half(self) -> int:
        """Panels per half (mirrored) or in total (single)."""
        return len(self.stations) - 1

    @property
    def n_panels(self) -> int:
        return 2 * self.n_half if self.kind == "mirrored" else self.n_half

    def with_uniform_panels(self, n_half: int) -> Surface:
        """A copy with ``n_half`` equal panels per half (mirrored) or in all (single).

        Defined for a surface of one chord and one section only (the mesh studies
        refine the basic wing this way); anything else raises ValueError, since
        re-gridding a tapered or mixed surface would change its geometry.
        """
        from dataclasses import replace

        if len(set(self.sections)) != 1 or np.ptp(np.asarray(self.chords, dtype=float)) != 0.0:
            raise ValueError(f"surface {self.name!r}: uniform panels need one chord and one section")
        n = 2 * n_half if self.kind == "mirrored" else n_half
        return replace(
            self,
            stations=np.linspace(0.0, 1.0, n_half + 1),
            chords=np.full(n, float(self.chords[0])),
            sections=(self.sections[0],) * n,
        )

    def with_split_panels(self, factor: int) -> Surface:
        """A copy with each panel split into ``factor`` equal panels, each keeping its panel's
        chord and section (the geometry unchanged: a tapered or mixed surface stays itself)."""
        from dataclasses import replace

        if factor == 1:
            return self
        st = np.asarray(self.stations, dtype=float)
        fine = np.concatenate([np.linspace(a, b, factor + 1)[:-1] for a, b in zip(st[:-1], st[1:])] + [st[-1:]])
        return replace(
            self,
            stations=fine,
            chords=np.repeat(np.asarray(self.chords), factor),
            sections=tuple(x for x in self.sections for _ in range(factor)),
        )

    def with_tips_refined(self, tip_chords: float) -> Surface:
        """A copy with each panel whose inner edge lies within ``tip_chords`` tip chords of its
        tip cut into two equal panels, each keeping its panel's chord and section.

        The distance is along the span line, in the chord of the tip panel; a mirrored
        surface is refined at both tips, a single one at its tip (station 1).  This is
        the specimen key ``tip_refinement_chords``: past the stall the tip vortex holds an
        attached zone a fifth of a chord wide at the tip, which the forced roll's damping
        needs resolved (docs/validation.md section 10).  ``tip_chords <= 0`` returns the
        surface itself.
        """
        from dataclasses import replace

        if not tip_chords > 0.0:
            return self
        st = np.asarray(self.stations, dtype=float)
        chords = np.asarray(self.chords, dtype=float)
        length = 0.5 * self.span if self.kind == "mirrored" else self.span
        cut = (1.0 - st[:-1]) * (length / float(chords[-1])) <= tip_chords + 1e-9
        edges = [st[0]]
        for k in range(len(st) - 1):
            if cut[k]:
                edges.append(0.5 * (st[k] + st[k + 1]))
            edges.append(st[k + 1])
        # file order: left tip -> right tip (mirrored: half panel k is n_half + k and n_half - 1 - k)
        times = np.where(np.concatenate([cut[::-1], cut]) if self.kind == "mirrored" else cut, 2, 1)
        return replace(
            self,
            stations=np.array(edges),
            chords=np.repeat(chords, times),
            sections=tuple(x for x, t in zip(self.sections, times) for _ in range(t)),
        )

    def with_incidence(self, incidence: float) -> Surface:
        """A copy at another incidence [rad] (the all-moving tail is the pitch control)."""
        from dataclasses import replace

        return replace(self, incidence=float(incidence))


@dataclass(frozen=True, slots=True)
class MassProperties:
    """Mass and inertia about the moment reference point, body axes.

    ``weight`` [force]; ``inertia`` Ixx, Iyy, Izz, Ixz [mass length^2]
    (Ixz as the product of inertia with the sign convention of Etkin:
    Ixz = integral of x z dm).
    """

    weight: float
    Ixx: float
    Iyy: float
    Izz: float
    Ixz: float = 0.0

    def __post_init__(self) -> None:
        for k in ("weight", "Ixx", "Iyy", "Izz"):
            if not getattr(self, k) > 0:
                raise FieldError(k, f"must be > 0 (got {getattr(self, k)})")


@dataclass(frozen=True, slots=True, eq=False)
class AxialForceTable:
    """The specimen's axial force coefficient against its angle of attack, from a static test.

    The paper's drag model ("the axial force coefficients obtained from static wind
    tunnel tests were used"): with it each panel's force along body x is its share of
    ``CA(alpha)`` instead of the body-x component of its lifting-line and section-drag
    force (docs/theory.md section 13, "The axial force from a static table").

    ``alpha_deg`` [deg] strictly increasing; ``ca`` the axial force coefficient on the
    reference area, positive aft (along -x); outside the table's angles the end values
    hold.  ``path`` as the specimen names it, ``sha256`` of the file, ``source`` its
    ``# source:`` line.
    """

    alpha_deg: np.ndarray
    ca: np.ndarray
    path: str = ""
    sha256: str = ""
    source: str = ""

    def __post_init__(self) -> None:
        a = np.asarray(self.alpha_deg, dtype=float)
        c = np.asarray(self.ca, dtype=float)
        if a.ndim != 1 or a.size < 2 or a.shape != c.shape:
            raise ValueError("alpha_deg, CA: need two or more angles, one CA each")
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(c))):
            raise ValueError("alpha_deg, CA: non-finite value")
        if np.any(np.diff(a) <= 0):
            k = int(np.flatnonzero(np.diff(a) <= 0)[0])
            raise ValueError(f"alpha_deg: must increase strictly ({a[k]:g} then {a[k + 1]:g})")
        object.__setattr__(self, "alpha_deg", a)
        object.__setattr__(self, "ca", c)

    def __call__(self, alpha_rad: np.ndarray) -> np.ndarray:
        """CA at angles of attack [rad] (the end values beyond the table)."""
        return np.interp(np.degrees(alpha_rad), self.alpha_deg, self.ca)


@dataclass(frozen=True, slots=True)
class Specimen:
    """An aircraft or wing under test.

    ``reference_area`` S, ``reference_span`` b and ``reference_chord`` c_ref
    normalise forces and moments (docs/formats.md); ``moment_center`` [length]
    is the moment reference point, body axes (the CG of a flying specimen).
    ``section_moment`` says whether the panel loads include the sections'
    pitching moment cm (the specimen file's ``[loads]``; docs/theory.md
    section 4); ``axial_force``, if given, is the axial force table that replaces
    the panels' force along body x (`AxialForceTable`).  ``section_files`` records the
    provenance of the section tables the surfaces use, as the specimen loader read them
    (`tunnel.io.toml.section_files`: per section name its ``path``, ``sha256`` and
    ``text``); every result file holds it.  ``model`` holds the settings of the file's
    ``[model]`` table (``stall_model``, ``separation``: the model the specimen is meant to be
    run with, where it states one); a rig, maneuver or campaign key, or a command-line
    option, overrides each (`tunnel.api.configure`).
    """

    name: str
    units: str
    reference_area: float
    reference_span: float
    reference_chord: float
    moment_center: np.ndarray
    surfaces: tuple[Surface, ...]
    sections: dict[str, Section] = field(hash=False)
    mass: MassProperties | None = None
    section_moment: bool = True
    source_text: str = ""
    source_path: str = ""
    bodies: tuple = ()  # tunnel.aero.bodies.Body: optional fuselage(s), no circulation
    axial_force: AxialForceTable | None = None  # [loads] axial_force: the paper's drag model
    section_files: dict = field(default_factory=dict, hash=False)
    model: dict = field(default_factory=dict, hash=False)

    def __post_init__(self) -> None:
        if self.units not in ("ft-slug-s", "m-kg-s"):
            raise FieldError("units", f"must be 'ft-slug-s' or 'm-kg-s' (got {self.units!r})")
        for k in ("reference_area", "reference_span", "reference_chord"):
            if not getattr(self, k) > 0:
                raise FieldError(k, f"must be > 0 (got {getattr(self, k)})")
        for s in self.surfaces:
            for name in s.sections:
                if name not in self.sections:
                    raise FieldError("sections", f"unknown section {name!r}", surface=s.name)

    @property
    def control_names(self) -> tuple[str, ...]:
        """The names of the controls of every surface, in file order, each once."""
        names: list[str] = []
        for s in self.surfaces:
            names += [c.name for c in s.controls if c.name not in names]
        return tuple(names)

    def surface_index(self, name: str) -> int:
        for i, s in enumerate(self.surfaces):
            if s.name == name:
                return i
        raise KeyError(name)

    def with_uniform_panels(self, index: int, n_half: int) -> Specimen:
        """A copy whose surface ``index`` has ``n_half`` equal panels per half
        (`Surface.with_uniform_panels`)."""
        return self.with_surface(index, self.surfaces[index].with_uniform_panels(n_half))

    def with_split_panels(self, name: str, factor: int) -> Specimen:
        """A copy whose surface ``name`` has each panel split into ``factor`` equal panels
        (`Surface.with_split_panels`)."""
        k = [s.name for s in self.surfaces].index(name)
        return self.with_surface(k, self.surfaces[k].with_split_panels(factor))

    def with_surface(self, index: int, surface: Surface) -> Specimen:
        from dataclasses import replace

        surfaces = list(self.surfaces)
        surfaces[index] = surface
        return replace(self, surfaces=tuple(surfaces))
