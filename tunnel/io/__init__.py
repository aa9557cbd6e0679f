"""File formats at the edge of the product: TOML in, HDF5, CSV and PNG out (docs/formats.md).

===========================  ======================================================================================
module                       what it is
===========================  ======================================================================================
`tunnel.io.avl`              AVL geometry files read as AVL reads them (its lexical rules, keywords, notices).
`tunnel.io.avl_mesh`         AVL's spanwise strips: its spacing function and its distribution over a surface.
`tunnel.io.avl_specimen`     An AVL geometry as a specimen TOML: AVL's strips as panels, mirroring, references,
                             bodies, and the section tables to build (docs/theory.md section 11 states the mapping).
`tunnel.io.hdf5`             The HDF5 result file (docs/formats.md, "Result file"): write, read, check.
`tunnel.io.jsbsim`           A JSBSim aircraft from the tunnel's runs: the table model as JSBSim's XML.
`tunnel.io.jsbsim_flight`    Fly an exported aircraft in the `jsbsim` package (the optional extra ``jsbsim``).
`tunnel.io.maneuver`         Maneuver files (``kind = "free-flight"``): TOML -> `tunnel.config.maneuver.Maneuver`.
`tunnel.io.section_recipe`   Recipe files (``tunnel sections build RECIPE.toml``): read a recipe, check it, build
                             its table by the method it names (summary values, a polar CSV, an airfoil through
                             NeuralFoil; the builders are `tunnel.sections.builder`).
`tunnel.io.specimen_schema`  The specimen file's schema (docs/formats.md): one pydantic model per TOML table.
`tunnel.io.tables`           Tabulated tunnel data (docs/formats.md, "Tabulated tunnel data"): reading and checking
                             a file.
`tunnel.io.toml`             Specimen and rig files (TOML): reading, validating, translating.
`tunnel.io.transaction`      The output transaction: every file of one result replaced together, or none.
===========================  ======================================================================================
"""

#: Each public name and the module that defines it (imported on first use).
from tunnel.lazy import exports

_EXPORTS = {
    "AvlAirfoil": "tunnel.io.avl",
    "AvlBody": "tunnel.io.avl",
    "AvlControl": "tunnel.io.avl",
    "AvlDesign": "tunnel.io.avl",
    "AvlGeometry": "tunnel.io.avl",
    "AvlSection": "tunnel.io.avl",
    "AvlSurface": "tunnel.io.avl",
    "Notices": "tunnel.io.avl",
    "TableRequest": "tunnel.io.avl",
    "parse_avl": "tunnel.io.avl",
    "spacer": "tunnel.io.avl_mesh",
    "surface_strips": "tunnel.io.avl_mesh",
    "ImportOptions": "tunnel.io.avl_specimen",
    "specimen_toml": "tunnel.io.avl_specimen",
    "check_reduction": "tunnel.io.hdf5",
    "write_file": "tunnel.io.hdf5",
    "previous_outputs": "tunnel.io.hdf5",
    "read_run": "tunnel.io.hdf5",
    "read_metadata": "tunnel.io.hdf5",
    "check_run_file": "tunnel.io.hdf5",
    "default_units": "tunnel.io.hdf5",
    "default_frame": "tunnel.io.hdf5",
    "FORMAT": "tunnel.io.hdf5",
    "SCHEMA_VERSION": "tunnel.io.hdf5",
    "aircraft_xml": "tunnel.io.jsbsim",
    "write_aircraft": "tunnel.io.jsbsim",
    "fly_jsbsim": "tunnel.io.jsbsim_flight",
    "load_flight_rig": "tunnel.io.maneuver",
    "flight_table": "tunnel.io.maneuver",
    "maneuver_name": "tunnel.io.maneuver",
    "load_maneuver": "tunnel.io.maneuver",
    "read_polar_csv": "tunnel.io.section_recipe",
    "build_from_recipe": "tunnel.io.section_recipe",
    "StrictModel": "tunnel.io.specimen_schema",
    "Positive": "tunnel.io.specimen_schema",
    "Length": "tunnel.io.specimen_schema",
    "PositiveLength": "tunnel.io.specimen_schema",
    "MAX_LENGTH": "tunnel.io.specimen_schema",
    "MIN_LENGTH": "tunnel.io.specimen_schema",
    "Vector3": "tunnel.io.specimen_schema",
    "Chord": "tunnel.io.specimen_schema",
    "Name": "tunnel.io.specimen_schema",
    "ReferenceTable": "tunnel.io.specimen_schema",
    "MassTable": "tunnel.io.specimen_schema",
    "ReynoldsTableEntry": "tunnel.io.specimen_schema",
    "SectionEntry": "tunnel.io.specimen_schema",
    "SurfaceTable": "tunnel.io.specimen_schema",
    "LoadsTable": "tunnel.io.specimen_schema",
    "BodyTable": "tunnel.io.specimen_schema",
    "SpecimenFile": "tunnel.io.specimen_schema",
    "read_tunnel_csv": "tunnel.io.tables",
    "InputError": "tunnel.io.toml",
    "load_specimen": "tunnel.io.toml",
    "section_files": "tunnel.io.toml",
    "load_rig": "tunnel.io.toml",
    "panel_edges": "tunnel.io.toml",
    "parse_alpha_list": "tunnel.io.toml",
    "Transaction": "tunnel.io.transaction",
    "OutputBusy": "tunnel.io.transaction",
    "DirectoryLock": "tunnel.io.transaction",
    "recover": "tunnel.io.transaction",
    "COMMIT_RECORD": "tunnel.io.transaction",
    "write_run": "tunnel.io.transaction",
    "write_result": "tunnel.io.transaction",
}

__all__ = list(_EXPORTS)


__getattr__ = exports(__name__, _EXPORTS)
