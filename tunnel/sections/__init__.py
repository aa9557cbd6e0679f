"""Two-dimensional sections: tables over the full circle of incidence at run time, their files, and their builders.

==========================  =======================================================================================
module                      what it is
==========================  =======================================================================================
`tunnel.sections.builder`   Building full -180..180 deg section tables, one module per input kind.
`tunnel.sections.files`     Section tables as CSV files: read, write, and the in-memory equivalent of a round trip.
`tunnel.sections.flaps`     Section increments of a deflected plain trailing-edge flap (thin airfoil, Roskam's K',
                            Hoerner's drag).
`tunnel.sections.reynolds`  Reynolds-number-indexed sections: one section given by tables at several Reynolds
                            numbers, and each panel's table at its own Reynolds number.
`tunnel.sections.tables`    Two-dimensional section characteristics over the full circle of incidence.
==========================  =======================================================================================
"""

from tunnel.sections.files import CSV_DECIMALS, TABLE_COLUMNS, read_section_csv, section_from_table, write_section_csv
from tunnel.sections.reynolds import ReynoldsSection, panel_sections
from tunnel.sections.tables import GRID_STEP_DEG, Section, SectionSet, pchip

__all__ = [
    "CSV_DECIMALS",
    "TABLE_COLUMNS",
    "read_section_csv",
    "write_section_csv",
    "section_from_table",
    "ReynoldsSection",
    "panel_sections",
    "GRID_STEP_DEG",
    "pchip",
    "Section",
    "SectionSet",
]
