"""Building full -180..180 deg section tables, one module per input kind.

===========================================  ==========================================
module                                       builds a table from
===========================================  ==========================================
`tunnel.sections.builder.summary`             the summary values of a NACA report
                                             (`build_section_table`)
`tunnel.sections.builder.polar`               a polar over the attached range
                                             (`build_from_polar`)
`tunnel.sections.builder.airfoil`             an airfoil and a Reynolds number through
                                             NeuralFoil (`build_from_airfoil`)
`tunnel.sections.builder.thin`                a camber line by thin-airfoil theory
                                             (`build_thin_airfoil`)
`tunnel.io.section_recipe`                   a recipe file (`build_from_recipe`,
                                             ``tunnel sections build``)
===========================================  ==========================================

`build_section_table` is for sections that have no post-stall data: a linear
lift curve, a C1 rounding to cl_max, a monotone post-stall drop, Viterna &
Corrigan's extrapolation to 90 deg (NASA CP-2230, 1981) and the
flat-plate-like reversed-flow shape of Sheldahl & Klimas' NACA 0015 data
(SAND80-2114, 1981) from 90 to 180 deg; the last two are
`tunnel.sections.builder.post_stall`, which every builder shares, and every
builder returns a `tunnel.sections.builder.table.SectionTable`.  Formulas and
numbers are those of the project's section reference (sections.md).  The
runtime side (reading, evaluating) is `tunnel.sections.tables`; the figure of a
table is `tunnel.plots.sections.plot_section_table`.

Angles are degrees here.
"""

from tunnel.sections.builder.airfoil import (
    AIRFOIL_ALPHA_DEG,
    AIRFOIL_MIN_CONFIDENCE,
    AIRFOIL_POST_STALL_DEG,
    airfoil_coordinates,
    attached_range,
    build_from_airfoil,
    cap_stall,
    neuralfoil_polar,
)
from tunnel.sections.builder.polar import POLAR_BLEND_DEG, PolarSide, build_from_polar
from tunnel.sections.builder.post_stall import (
    SHELDAHL_ALPHA_DEG,
    SHELDAHL_CD,
    SHELDAHL_CL,
    viterna_cd_max,
    viterna_corrigan,
    viterna_zero_slope_cl,
)
from tunnel.sections.builder.summary import build_section_table
from tunnel.sections.builder.table import SectionTable
from tunnel.sections.builder.thin import (
    THIN_STALL,
    build_thin_airfoil,
    camber_from_coordinates,
    naca4_camber_slope,
    thin_airfoil_coefficients,
)

__all__ = [
    "SHELDAHL_ALPHA_DEG",
    "SHELDAHL_CD",
    "SHELDAHL_CL",
    "SectionTable",
    "build_section_table",
    "viterna_cd_max",
    "viterna_corrigan",
    "viterna_zero_slope_cl",
    "POLAR_BLEND_DEG",
    "PolarSide",
    "build_from_polar",
    "AIRFOIL_ALPHA_DEG",
    "AIRFOIL_MIN_CONFIDENCE",
    "AIRFOIL_POST_STALL_DEG",
    "airfoil_coordinates",
    "neuralfoil_polar",
    "attached_range",
    "cap_stall",
    "build_from_airfoil",
    "THIN_STALL",
    "build_thin_airfoil",
    "camber_from_coordinates",
    "naca4_camber_slope",
    "thin_airfoil_coefficients",
]
