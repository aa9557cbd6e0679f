"""The aerodynamic model of a specimen: everything that does not change during a run.

`build_model` discretises the specimen, picks each panel's section table (at its
Reynolds number where the sections are Reynolds-indexed), sets the vortex core
and gathers the constant arrays the kernels take.  A `Model` is immutable; the
step (`tunnel.aero.step`) and its parts (`tunnel.aero.wake`, `tunnel.aero.influence`,
`tunnel.aero.recovery`, `tunnel.aero.loads`, `tunnel.aero.guesses`) are plain functions of it.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from tunnel.aero import lifting_line, stall_model
from tunnel.aero.geometry import Lattice
from tunnel.aero.options import SolverOptions

if TYPE_CHECKING:  # pragma: no cover
    from tunnel.aero.controls import ControlMap
    from tunnel.aero.dynamic_stall import SeparationLag
    from tunnel.sections.tables import SectionSet
    from tunnel.specimen import AxialForceTable, Specimen

#: Largest core radius as a fraction of the panel width (`default_core_radius`).
CORE_WIDTH_FRACTION = 0.05


def default_core_radius(
    chord: np.ndarray | float, width: np.ndarray | float, velocity: float, kinematic_viscosity: float
) -> np.ndarray:
    """Vortex core radius of each panel's rings [length]: the trailing-edge
    boundary-layer thickness, capped at `CORE_WIDTH_FRACTION` of the panel width.

    The physical radius is delta = 0.37 Re_c^(-1/5) c (turbulent flat plate,
    Schlichting, *Boundary-Layer Theory*, eq. 21.11): the shed vorticity leaves
    the trailing edge as a shear layer of about that thickness.  At Re 2.6e6
    (AA-1, 103 ft/s, 4 ft chord) it is 0.019 c.

    The cap is the lattice's resolution.  A trailing leg stands for the
    vorticity shed across a whole panel strip, and the lifting line's
    quadrature of the trailing sheet is exact only with the singular kernel at
    the nearest control points, half a panel width away; a Scully core rc
    lowers that induction by the factor 1 / (1 + (2 rc / w)^2).  With rc <=
    0.05 w the error there is at most 1 %, so the core cannot set the answer:
    it follows the physics on a coarse lattice and goes to zero with the panel
    width as the lattice is refined (docs/theory.md section 3).

    Parameters
    ----------
    chord, width : array (n,)
        Panel chords and widths [length].
    velocity : float
        Reference speed [length/time].
    kinematic_viscosity : float
        [length^2/time], in the specimen's unit system.
    """
    chord = np.asarray(chord, dtype=float)
    re = velocity * chord / kinematic_viscosity
    physical = 0.37 * re ** (-0.2) * chord
    return np.minimum(physical, CORE_WIDTH_FRACTION * np.asarray(width, dtype=float))


@dataclass(frozen=True)
class Model:
    """A specimen's lattice, sections, reference values, core and the kernels' constant arrays.

    Built by `build_model`; the fields after ``bodies`` are derived from the others.
    Points (``points``, ``trailing_edge``, ``bound_a``, ``bound_b``) are body axes
    relative to the moment reference point: ``points`` holds the n control points then
    the n bound-vortex midpoints.
    """

    lattice: Lattice
    sections: SectionSet  # one table per lattice.section index
    system: lifting_line.PanelSystem
    reference_area: float
    reference_span: float
    reference_chord: float
    moment_center: np.ndarray
    core: np.ndarray  # (n,) core radius of each panel's rings [length]
    options: SolverOptions
    section_moment: bool = True  # include the sections' cm in the loads
    reynolds_info: dict | None = None  # per panel Re and table, for Reynolds-indexed sections
    bodies: tuple = ()  # tunnel.aero.bodies.Body: slender-body + crossflow loads
    separation_lag: SeparationLag | None = None  # with memory, else None
    controls: ControlMap | None = None  # the specimen's control surfaces on the panels, or None
    axial_force: AxialForceTable | None = None  # the panels' body-x force from a static table, or None
    stall_pos: np.ndarray = field(init=False)  # (n,) each panel's positive and negative stall angles
    stall_neg: np.ndarray = field(init=False)
    deep_pos: np.ndarray = field(init=False)  # (n,) angles well past the stall (the stalled guess)
    deep_neg: np.ndarray = field(init=False)
    points: np.ndarray = field(init=False)  # (2n, 3) control points, then midpoints
    trailing_edge: np.ndarray = field(init=False)  # (n, 2, 3) trailing-edge points behind a and b
    bound_a: np.ndarray = field(init=False)  # (n, 3) bound-vortex ends
    bound_b: np.ndarray = field(init=False)
    pairs: np.ndarray = field(init=False)  # (P, 2) int64 mirror pairs of panels
    singles: np.ndarray = field(init=False)  # int64 panels without a mirror image
    section_index: np.ndarray = field(init=False)  # (n,) int64 table of each panel
    chord: np.ndarray = field(init=False)
    chord_dir: np.ndarray = field(init=False)
    normal: np.ndarray = field(init=False)
    table_points: int = field(init=False)  # the tables' samples per half turn, and their spacing
    table_step: float = field(init=False)
    smoothing: tuple = field(init=False)  # the regularised stall model's arguments
    table_system: lifting_line.PanelSystem = field(init=False)  # the table's lift (spread: the first solve)
    flip_groups: list = field(init=False)  # mirror groups of panels in panel order
    flip_in_plane: np.ndarray = field(init=False)  # (len(flip_groups),) bool: the group is a panel in the mirror plane

    def __post_init__(self):
        set_ = object.__setattr__
        secs = [self.sections.sections[i] for i in self.lattice.section]
        set_(self, "stall_pos", np.array([s.alpha_stall_pos for s in secs]))
        set_(self, "stall_neg", np.array([s.alpha_stall_neg for s in secs]))
        set_(self, "deep_pos", np.array([s.alpha_deep_pos for s in secs]))
        set_(self, "deep_neg", np.array([s.alpha_deep_neg for s in secs]))
        from tunnel.sections.tables import TABLE_POINTS, TABLE_STEP

        lat = self.lattice
        set_(self, "core", np.ascontiguousarray(self.core, dtype=float))
        set_(self, "pairs", np.ascontiguousarray(np.asarray(lat.pairs).reshape(-1, 2), dtype=np.int64))
        set_(self, "singles", np.ascontiguousarray(self.system.singles, dtype=np.int64))
        set_(self, "section_index", np.ascontiguousarray(lat.section, dtype=np.int64))
        set_(self, "chord", np.ascontiguousarray(lat.chord, dtype=float))
        set_(self, "chord_dir", np.ascontiguousarray(self.system.chord_dir, dtype=float))
        set_(self, "normal", np.ascontiguousarray(self.system.normal, dtype=float))
        set_(self, "table_points", int(TABLE_POINTS))
        set_(self, "table_step", float(TABLE_STEP))
        set_(self, "smoothing", stall_model.smoothing_arguments(self.system))
        set_(self, "table_system", self.system if self.system.spread is None else replace(self.system, spread=None))
        mc = self.moment_center
        set_(self, "points", np.concatenate([lat.control, lat.midpoint]) - mc)
        set_(self, "trailing_edge", np.stack([lat.trailing_a, lat.trailing_b], axis=1) - mc)
        set_(self, "bound_a", lat.a - mc)
        set_(self, "bound_b", lat.b - mc)
        groups = [np.sort(p) for p in lat.pairs] + [np.array([i]) for i in (*lat.in_plane, *lat.lone)]
        set_(self, "flip_groups", sorted(groups, key=lambda g: int(g[0])))
        set_(self, "flip_in_plane", np.array([np.isin(g, lat.in_plane).any() for g in self.flip_groups], dtype=bool))


def build_model(
    specimen: Specimen, options: SolverOptions, velocity: float, density: float, lattice: Lattice | None = None
) -> Model:
    """The model of ``specimen`` for a run at ``velocity`` and ``density``.

    The speed and density (with the unit system's viscosity) set each panel's
    Reynolds number: it picks the core radius (`default_core_radius`, unless
    ``options.core_radius`` fixes it, in reference chords) and, for
    Reynolds-indexed sections, the table each panel takes
    (`tunnel.sections.reynolds.panel_sections`).  ``lattice``: a lattice to use instead of
    `tunnel.aero.geometry.discretize` of the specimen.
    """
    from tunnel.aero.controls import ControlMap
    from tunnel.aero.geometry import discretize
    from tunnel.conventions import DYNAMIC_VISCOSITY_SEA_LEVEL
    from tunnel.sections.reynolds import panel_sections
    from tunnel.sections.tables import SectionSet

    lattice = lattice or discretize(specimen)
    nu = DYNAMIC_VISCOSITY_SEA_LEVEL[specimen.units] / density
    # Reynolds-indexed sections: each panel's table at its own Re (tunnel.sections.reynolds.panel_sections)
    per_panel = panel_sections(specimen.sections, lattice.section_names, lattice.section, lattice.chord, velocity, nu)
    if per_panel is None:
        sections = SectionSet([specimen.sections[name] for name in lattice.section_names])
        reynolds_info = None
    else:
        secs, index, names, reynolds, labels = per_panel
        lattice = replace(lattice, section=index, section_names=names)
        sections = SectionSet(secs)
        reynolds_info = {"reynolds": reynolds, "section_table": np.array(labels, dtype=object).astype(str)}
    system = lifting_line.PanelSystem.build(lattice, sections, options.stall_model)
    lag = None
    if options.separation == "memory":
        from tunnel.aero.dynamic_stall import SeparationLag

        lag = SeparationLag(sections)
    if options.core_radius is None:
        core = default_core_radius(lattice.chord, lattice.width, velocity, nu)
    else:
        core = np.full(lattice.n_panels, float(options.core_radius) * specimen.reference_chord)
    return Model(
        lattice,
        sections,
        system,
        specimen.reference_area,
        specimen.reference_span,
        specimen.reference_chord,
        np.asarray(specimen.moment_center, float),
        core,
        options,
        specimen.section_moment,
        reynolds_info,
        tuple(getattr(specimen, "bodies", ())),
        lag,
        ControlMap.build(specimen, lattice, sections),
        getattr(specimen, "axial_force", None),
    )
