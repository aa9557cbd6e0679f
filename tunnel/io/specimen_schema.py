"""The specimen file's schema (docs/formats.md): one pydantic model per TOML table.

Strict types, no unknown keys, finite numbers; `tunnel.io.toml.load_specimen`
validates a file against `SpecimenFile` and translates it into the data model
of `tunnel.specimen`.  The rules that need more than one key (chords or
panels, section names, coincident panels) are checked in the translation.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field

from tunnel.config.rigs import Separation, StallModel

__all__ = [
    "StrictModel",
    "Positive",
    "Length",
    "PositiveLength",
    "MAX_LENGTH",
    "MIN_LENGTH",
    "Vector3",
    "Chord",
    "Name",
    "ReferenceTable",
    "MassTable",
    "ReynoldsTableEntry",
    "SectionEntry",
    "ControlTable",
    "SurfaceTable",
    "LoadsTable",
    "ModelTable",
    "BodyTable",
    "SpecimenFile",
]


class StrictModel(BaseModel):
    model_config = ConfigDict(strict=True, extra="forbid", allow_inf_nan=False)


#: The lengths a specimen may give, in its own length unit: the induction's segment law forms
#: products of four lengths (|r1 x r2|^2 and rc^2 |r0|^2 in
#: `tunnel.aero.kernels._compiled_induction.segment`), which a double holds from about 1e-77 to
#: 1e77 and which its 1e-300 guard must not swamp; lengths from 1e-30 to 1e30 keep them within
#: 1e-120 .. 1e120, and a reference area within MIN_LENGTH^2 .. MAX_LENGTH^2.  (A chord of
#: 4e155 overflowed into a Jacobian of NaN, a span of 1e300 into a result of NaN.)
MAX_LENGTH = 1e30
MIN_LENGTH = 1e-30


def _length_range(value: float, low: float, high: float, what: str) -> float:
    if not low <= abs(value) <= high and not (low == 0.0 and value == 0.0):
        raise ValueError(
            f"{what} must be within {low:g} .. {high:g} in magnitude, the lengths the solver computes "
            f"with (got {value!r})"
        )
    return value


def length(value: float) -> float:
    """A coordinate or offset: zero or up to `MAX_LENGTH` in magnitude."""
    return _length_range(value, 0.0, MAX_LENGTH, "a length")


def positive_length(value: float) -> float:
    if not value > 0:
        raise ValueError(f"must be > 0 (got {value!r})")
    return _length_range(value, MIN_LENGTH, MAX_LENGTH, "a length")


def positive_area(value: float) -> float:
    if not value > 0:
        raise ValueError(f"must be > 0 (got {value!r})")
    return _length_range(value, MIN_LENGTH**2, MAX_LENGTH**2, "an area")


def positive_chord(value: float) -> float:
    if not value > 0:
        raise ValueError(f"chord must be > 0 (got {value!r})")
    return _length_range(value, MIN_LENGTH, MAX_LENGTH, "a chord")


def three_values(value: list[float]) -> list[float]:
    if len(value) != 3:
        raise ValueError(f"expected 3 values, x y z (got {len(value)})")
    return value


Positive = Annotated[float, Field(gt=0)]
Length = Annotated[float, AfterValidator(length)]
PositiveLength = Annotated[float, AfterValidator(positive_length)]
Vector3 = Annotated[list[Length], AfterValidator(three_values)]
Chord = Annotated[float, AfterValidator(positive_chord)]
Name = Annotated[str, Field(min_length=1)]


class ReferenceTable(StrictModel):
    area: Annotated[float, AfterValidator(positive_area)]
    span: PositiveLength
    chord: PositiveLength
    moment_center: Vector3
    notes: str | None = None


class MassTable(StrictModel):
    weight: Positive
    Ixx: Positive
    Iyy: Positive
    Izz: Positive
    Ixz: float = 0.0
    notes: str | None = None


class ReynoldsTableEntry(StrictModel):
    reynolds: Positive
    table: Name
    roughness: Name = "smooth"
    notes: str | None = None


class SectionEntry(StrictModel):
    table: Name | None = None
    tables: Annotated[list[ReynoldsTableEntry], Field(min_length=1)] | None = None
    roughness: Name = "smooth"
    tau_separation: Annotated[float, Field(ge=0)] | None = None  # semichords; None: the default
    tau_pressure: Annotated[float, Field(ge=0)] | None = None  # semichords; None: the default
    notes: str | None = None


def two_values(value: list[float]) -> list[float]:
    if len(value) != 2:
        raise ValueError(f"expected 2 values, from and to (got {len(value)})")
    return value


Pair = Annotated[list[float], AfterValidator(two_values)]


class ControlTable(StrictModel):
    """One ``[[surfaces.controls]]`` table: a trailing-edge control surface (`tunnel.specimen.ControlSurface`).

    The span range is ``span_fractions`` (of the half-span of a mirrored surface, of the
    span of a single one, root to tip) or ``span_stations`` (the same as distances from
    the root along the span line [length]); the rules that need the surface are checked
    in the translation."""

    name: Name
    span_fractions: Pair | None = None
    span_stations: Pair | None = None
    chord_fraction: Annotated[float, Field(gt=0, le=0.5)]
    gain: float = 1.0
    left_gain: float | None = None
    notes: str | None = None


class SurfaceTable(StrictModel):
    name: Name
    kind: Literal["mirrored", "single"]
    root_quarter_chord: Vector3
    span: PositiveLength
    dihedral_deg: Annotated[float, Field(ge=-180, le=180)] = 0.0
    incidence_deg: Annotated[float, Field(gt=-90, lt=90)] = 0.0
    sweep_deg: Annotated[float, Field(gt=-90, lt=90)] = 0.0
    chords: Annotated[list[Chord], Field(min_length=1)] | None = None
    panel_edges: Annotated[list[float], Field(min_length=2)] | None = None
    twist_deg: Annotated[list[Annotated[float, Field(gt=-90, lt=90)]], Field(min_length=1)] | None = None
    control_fractions: Annotated[list[Annotated[float, Field(gt=0, lt=1)]], Field(min_length=1)] | None = None
    panels: Annotated[int, Field(ge=1, le=10_000)] | None = None
    spacing: Literal["cosine", "uniform"] | None = None
    stations: Annotated[list[float], Field(min_length=2)] | None = None
    station_chords: Annotated[list[Chord], Field(min_length=2)] | None = None
    station_sections: Annotated[list[Name], Field(min_length=2)] | None = None
    sections: Any = None  # a name or a list of names: checked in translation
    tip_refinement_chords: Annotated[float, Field(ge=0)] = 0.0
    controls: list[ControlTable] = []
    notes: str | None = None


class LoadsTable(StrictModel):
    section_moment: bool = True
    axial_force: Name | None = None  # a tunnel-data CSV (alpha_deg, CA), relative to the specimen
    notes: str | None = None


class ModelTable(StrictModel):
    """``[model]``: the model the specimen is meant to be run with; a rig, maneuver or
    campaign key, or a command-line option, overrides each (`tunnel.api.configure`)."""

    stall_model: StallModel | None = None
    separation: Separation | None = None
    notes: str | None = None


class BodyTable(StrictModel):
    name: Name
    stations: Annotated[list[Length], Field(min_length=2)]  # body-axis x, nose first
    radii: Annotated[list[Annotated[Length, Field(ge=0)]], Field(min_length=2)]
    axis: Annotated[list[Length], Field(min_length=2, max_length=2)] = [0.0, 0.0]  # y, z of the axis
    crossflow_cd: Annotated[float, Field(ge=0)] = 1.2
    crossflow_eta: Annotated[float, Field(gt=0, le=1)] = 1.0
    notes: str | None = None


class SpecimenFile(StrictModel):
    name: Name
    units: Literal["ft-slug-s", "m-kg-s"]
    reference: ReferenceTable
    mass: MassTable | None = None
    loads: LoadsTable = LoadsTable()
    model: ModelTable = ModelTable()
    sections: Annotated[dict[str, SectionEntry], Field(min_length=1)]
    surfaces: Annotated[list[SurfaceTable], Field(min_length=1)]
    bodies: list[BodyTable] = []
    notes: str | None = None
