"""Generate the Reynolds-indexed AA-1 section tables (``re/*.csv`` beside this script).

    python specimens/sections/build_re_tables.py [OUT_DIR]

Each table is built by `tunnel.sections.builder.build_from_airfoil` (NeuralFoil on the
section's coordinates at the table's Reynolds number) with its stall moved to a value derived
from 2-D measurements only:

* smooth: NACA Report 824's summary cl_max and its angle (near Re 6e6, sections.md, T2),
  carried to the table's Re by NeuralFoil's own Re trend (D):
  ``cl_max(Re) = cl_max_824 * cl_max_NF(Re) / cl_max_NF(6e6)`` and
  ``alpha_cl_max(Re) = alpha_824 + alpha_NF(Re) - alpha_NF(6e6)``;
* standard roughness: the smooth table's cl_max lowered by 19 % (Timmer, AIAA 2009-268:
  wrap-around roughness lowers cl_max of 63- and 64-series sections by 18-20 %; the middle),
  through the same C1 monotone remap of the lift curve (`cap_stall`).  Roughness enters through
  cl_max only: its (smaller) effects on the lift slope and drag are not modelled (no data in the
  reference set; NeuralFoil with transition forced near the leading edge leaves its training
  range for the 12 % section).

The drooped-leading-edge table has no data (sections.md): it is the basic one with the stall
delayed by 8 deg and cl_max raised by 0.20, the assumptions of the paper variant
(build_tables.py, ``DROOP_ALPHA_CL_MAX``, ``DROOP_CL_MAX``).  No number here comes from the 3-D
tunnel data.  Do not edit the CSVs by hand: change this script and regenerate (a test checks
the committed files against it).
"""

from __future__ import annotations

import sys
from functools import cache
from pathlib import Path

HERE = Path(__file__).resolve().parent
try:
    import tunnel  # noqa: F401
except ModuleNotFoundError:  # run from a checkout without installing the package
    sys.path.insert(0, str(HERE.parents[1]))

from tunnel.sections.builder import (
    SectionTable,
    airfoil_coordinates,
    attached_range,
    build_from_airfoil,
    neuralfoil_polar,
)
from tunnel.sections.files import write_section_csv

#: Reynolds numbers of the tables: the AA-1's tail and fin (chords 1.8-3.0 ft at 100 ft/s: 1.2-2.0e6)
#: and wing (4 ft: 2.6e6) in the tunnel, and Report 824's 6e6.
REYNOLDS = (1.0e6, 2.6e6, 6.0e6)
R824 = "T2: NACA Report 824 summary values (reference/sections.md), near Re 6e6"
NF_TREND = (
    "D: carried from Re 6e6 to this Re by NeuralFoil's own trend (cl_max ratio, stall-angle "
    "difference; build_re_tables.py)"
)
TIMMER = (
    "T2: Timmer, AIAA 2009-268: wrap-around roughness lowers cl_max of 63/64-series sections by 18-20 % (19 % used)"
)

#: name -> (airfoil, Report 824 cl_max, alpha at cl_max, what)
SECTIONS = {
    "naca_64_2-415": ("64(2)-415", 1.65, 15.0, "NACA 64(2)-415, AA-1 wing"),
    "naca_64_1-012": (
        "64-012",
        1.45,
        14.5,
        "NACA 64(1)-012 (AeroSandbox's 'NASA/LANGLEY 64-012' coordinates, the "
        "older designation without the subscript), AA-1 tail and fin: the nearest 12 % symmetric "
        "6-series section with data, the 65(1)-012 itself was not found",
    ),
}
#: roughness -> cl_max factor on the smooth value
ROUGHNESS = {"smooth": 1.0, "standard": 0.81}
DROOP_STALL_DELAY_DEG = 8.0
DROOP_CL_MAX_RISE = 0.20


@cache
def _nf_stall(airfoil: str, reynolds: float, **kw) -> tuple[float, float]:
    coords, _ = airfoil_coordinates(airfoil)
    p = neuralfoil_polar(coords, reynolds, **kw)
    keep = attached_range(p)
    cl, a = p["cl"][keep], p["alpha_deg"][keep]
    i = int(cl.argmax())
    return float(cl[i]), float(a[i])


def table(name: str, reynolds: float, roughness: str = "smooth", drooped: bool = False) -> SectionTable:
    """One table: section ``name`` of `SECTIONS` at ``reynolds`` and ``roughness``."""
    airfoil, cl_824, a_824, what = SECTIONS[name]
    nf_re = _nf_stall(airfoil, reynolds)
    nf_6 = _nf_stall(airfoil, 6.0e6)
    cl_max = cl_824 * nf_re[0] / nf_6[0]
    a_max = a_824 + nf_re[1] - nf_6[1]
    sources = {
        "reynolds": "D: table of the Reynolds-indexed set (tail/fin ~1.2-2e6, wing 2.6e6, Report 824's 6e6)",
        "cl_max": f"{R824}: {cl_824:g}; {NF_TREND}: NeuralFoil {nf_re[0]:.4f} at this Re / {nf_6[0]:.4f} at 6e6",
        "alpha_cl_max": f"{R824}: {a_824:g} deg; {NF_TREND}: NeuralFoil {nf_re[1]:g} deg here, {nf_6[1]:g} deg at 6e6",
        "reference_cl_max": R824,
    }
    notes = [f"note: roughness {roughness!r}."]
    if roughness != "smooth":
        cl_max *= ROUGHNESS[roughness]
        sources["cl_max"] += f"; times {ROUGHNESS[roughness]:g} for {roughness} roughness [{TIMMER}]"
    if drooped:
        cl_max += DROOP_CL_MAX_RISE
        a_max += DROOP_STALL_DELAY_DEG
        for k, d in (("cl_max", f"+{DROOP_CL_MAX_RISE:g}"), ("alpha_cl_max", f"+{DROOP_STALL_DELAY_DEG:g} deg")):
            sources[k] += (
                f"; DROOPED LEADING EDGE, NO DATA: {d}, the paper variant's assumption (build_tables.py DROOP_*), ?"
            )
        notes.append(
            "note: NO tabulated data exist for the drooped-leading-edge section (reference/sections.md); "
            "its stall is the basic section's moved by the paper variant's stated assumptions."
        )
    title = (
        f"{what}{', DROOPED LEADING EDGE (no data: assumptions)' if drooped else ''}, Re {reynolds:.3g}, "
        f"{roughness}: -180..180 deg table built by specimens/sections/build_re_tables.py "
        "(tunnel.sections.builder.build_from_airfoil); regenerate, do not edit"
    )
    return build_from_airfoil(
        airfoil,
        reynolds,
        cl_max=cl_max,
        alpha_cl_max=a_max,
        reference_cl_max=cl_824,
        sources=sources,
        title=title,
        notes=notes,
    )


def file_name(name: str, reynolds: float, roughness: str, drooped: bool = False) -> str:
    return f"{name}{'_drooped' if drooped else ''}_re{reynolds / 1e6:.1f}e6_{roughness}.csv"


def all_tables():
    """(file name, builder) of every committed table."""
    out = []
    for rough in ROUGHNESS:
        for re in REYNOLDS:
            for name in SECTIONS:
                out.append((file_name(name, re, rough), lambda n=name, r=re, g=rough: table(n, r, g)))
            out.append(
                (
                    file_name("naca_64_2-415", re, rough, True),
                    lambda r=re, g=rough: table("naca_64_2-415", r, g, drooped=True),
                )
            )
    return out


def write_all(out_dir: str | Path = HERE / "re") -> list[Path]:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, build in all_tables():
        t = build()
        write_section_csv(out / name, t, t.header_lines)
        paths.append(out / name)
    return paths


if __name__ == "__main__":
    for p in write_all(sys.argv[1] if len(sys.argv) > 1 else HERE / "re"):
        print(p)
