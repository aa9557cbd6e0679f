"""Generate the product's section tables (the CSV files beside this script).

    python specimens/sections/build_tables.py [OUT_DIR]

writes ``naca_64_2-415.csv``, ``naca_65_1-012.csv`` and
``naca_64_2-415_drooped.csv`` (default: this directory) with
`tunnel.sections.builder.build_section_table`.  Every input value, its source and
trust tag (T tabulated in the source, T2 a table as
transcribed by a third party, D derived here, ? assumption / unconfirmed) is
in the header of each file.  Do not edit the CSV files by hand: change this
script and regenerate (a test checks that the committed files are what it
writes).

`drooped_table` rebuilds the drooped-leading-edge table for perturbed
assumptions (stall angle, cl_max, drop width), so tests can show that a
conclusion does not hinge on a knife-edge choice.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
try:
    import tunnel  # noqa: F401
except ModuleNotFoundError:  # run from a checkout without installing the package
    sys.path.insert(0, str(HERE.parents[1]))

from tunnel.sections.builder import SectionTable, build_section_table, viterna_cd_max, viterna_corrigan
from tunnel.sections.files import section_from_table, write_section_csv

R824 = "T2: NACA Report 824 summary values, third-party transcription (reference/sections.md)"
R824_RE = R824 + "; Re not stated there, Report 824 summaries are usually quoted near Re 6e6"
CD_MIN_NOTE = (
    "?: assumption, no section drag in the reference set: order of a 12-15 % section with a "
    "practical (not laminar-smooth) surface at Re 2-6e6; drag only enters the axial force"
)
DROP_NOTE = (
    "?: assumption: a 15 % 64-series section near Re 3e6 stalls with mixed leading/trailing-edge "
    "separation, more gradually than the abrupt leading-edge stall of Sheldahl & Klimas' NACA 0015 "
    "at Re 1.6e5 (cl 0.83 -> 0.24 from 10 to 14 deg, sections.md) and faster than a pure "
    "trailing-edge stall; 4 deg lets the drop end on the Viterna-Corrigan deep-stall level"
)
JOIN_NOTE = (
    "D: zero-slope join with Viterna-Corrigan at the end of the drop (C1, the drop ends at the "
    "deep-stall minimum); the deep-stall level it starts, about 1.1 at 25-45 deg, is near the "
    "flat-plate-like 0.98-1.05 of Sheldahl & Klimas at 35-45 deg"
)
NEG_MIRROR = (
    "?: no negative-stall data; point mirror of the positive side about the zero-lift angle "
    "(tunnel.sections.builder default)"
)

# ---- NACA 64(2)-415, the AA-1 wing (Report 824 row) -----------------------------------------
BASIC = dict(
    alpha_l0=-2.8,
    cl_alpha=0.115,
    alpha_linear_end=8.0,
    alpha_cl_max=15.0,
    cl_max=1.65,
    cm_ac=-0.070,
    cd_min=0.008,
    stall_drop_deg=4.0,
)
BASIC_SOURCES = {
    "alpha_l0": R824_RE,
    "cl_alpha": R824,
    "alpha_linear_end": R824,
    "alpha_cl_max": R824,
    "cl_max": R824 + "; the Re ~6e6 value, kept as reported although the AA-1 flies and was "
    "tunnel-tested near Re 2-3e6, where cl_max is somewhat lower",
    "cm_ac": R824 + "; about the a.c. at x/c 0.264, applied about c/4 (offset neglected)",
    "cd_min": CD_MIN_NOTE,
    "stall_drop_deg": DROP_NOTE,
    "cl_after_drop": JOIN_NOTE,
    "alpha_linear_start": NEG_MIRROR,
    "alpha_cl_min": NEG_MIRROR,
    "cl_min": NEG_MIRROR,
    "stall_drop_deg_neg": NEG_MIRROR,
}

# ---- NACA 65(1)-012 tail and fin, represented by the 64(1)-012 row --------------------------
TAIL = dict(
    alpha_l0=0.0,
    cl_alpha=0.111,
    alpha_linear_end=11.0,
    alpha_cl_max=14.5,
    cl_max=1.45,
    cm_ac=0.0,
    cd_min=0.008,
    stall_drop_deg=4.0,
)
R824_TAIL = (
    R824 + ", row of the 64(1)-012: the tail's 65(1)-012 itself was not found, the 64(1)-012 is "
    "the nearest 12 % symmetric 6-series section found"
)
TAIL_SOURCES = {
    "alpha_l0": R824_TAIL,
    "cl_alpha": R824_TAIL,
    "alpha_linear_end": R824_TAIL,
    "alpha_cl_max": R824_TAIL,
    "cm_ac": R824_TAIL,
    "cl_max": R824_TAIL + "; the Re ~6e6 value (the tail flies near Re 1-2e6)",
    "cd_min": CD_MIN_NOTE,
    "stall_drop_deg": DROP_NOTE.replace("a 15 % 64-series section near Re 3e6", "a 12 % 6-series section near Re 2e6"),
    "cl_after_drop": JOIN_NOTE,
    "alpha_linear_start": "D: symmetric section, mirror",
    "alpha_cl_min": "D: symmetric section, mirror",
    "cl_min": "D: symmetric section, mirror",
    "stall_drop_deg_neg": "D: symmetric section, mirror",
}

# ---- drooped leading edge: no data, derived from the basic section --------------------------
#: Stall angle of the drooped section [deg]: the basic 15 deg delayed by 8 deg.
DROOP_ALPHA_CL_MAX = 23.0
#: cl_max of the drooped section: the basic 1.65 raised by 0.20.
DROOP_CL_MAX = 1.85
#: Width of the drooped section's (gentle) post-stall drop [deg].
DROOP_DROP_DEG = 17.0
#: End of the drooped section's linear range [deg] (the basic 8 deg extended by 2).
DROOP_LINEAR_END = 10.0

DROOP_SOURCES_FIXED = {
    "alpha_l0": R824_RE + " (basic section; the droop is assumed not to change the linear lift)",
    "cl_alpha": R824 + " (basic section)",
    "cm_ac": R824 + " (basic section; droop effect on cm neglected)",
    "cd_min": CD_MIN_NOTE,
    "alpha_linear_end": "?: assumption: the basic 8 deg extended by 2 deg, as the droop delays the "
    "leading-edge separation that bends the basic lift curve; with 8 deg the drooped "
    "curve would dip up to 0.003 below the basic one at 9-11 deg",
    "alpha_linear_start": "D: as the basic section (the droop is not expected to help at negative incidence; no data)",
    "alpha_cl_min": "D: as the basic section",
    "cl_min": "D: as the basic section",
    "stall_drop_deg_neg": "D: as the basic section",
    "cl_after_drop_neg": "D: as the basic section",
}
DROOP_NOTES = (
    "note: NO tabulated data exist for the drooped-leading-edge section (reference/sections.md). What is "
    "known is qualitative: the droop delays the stall of the outboard panels to a much higher angle and "
    "flattens the lift curve beyond it, so the outboard panels keep their lift while the inboard wing "
    "stalls (the paper's Fig. 5; Anderson, Corda & Van Wie, J. Aircraft 17(12), 1980).",
    "note: every number marked ? is a stated assumption; specimens/sections/build_tables.py drooped_table() "
    "rebuilds the table for perturbed values (stall angle +-3 deg, cl_max +-0.1) so that conclusions can be "
    "tested for robustness.",
    "note: cd_after_drop (default flat plate Cd_max sin^2 a_s) equals the basic section's cd at the same "
    "angle, so beyond the end of the drop cl and cd are exactly the basic section's curves.",
)


def basic_table() -> SectionTable:
    """The NACA 64(2)-415 table of the AA-1 wing."""
    return build_section_table(
        **BASIC,
        sources=BASIC_SOURCES,
        title="NACA 64(2)-415, AA-1 Yankee wing (basic leading edge): -180..180 deg table built from the "
        "NACA Report 824 summary values by specimens/sections/build_tables.py "
        "(tunnel.sections.builder.build_section_table); regenerate, do not edit",
        notes=(
            "note: cl_max and the other summary values are for Re ~6e6; the AA-1 flies near Re 2-3e6, "
            "where cl_max is somewhat lower (reference/sections.md).",
        ),
    )


def tail_table() -> SectionTable:
    """The tail and fin table (NACA 65(1)-012, represented by the 64(1)-012 row); exactly odd."""
    return build_section_table(
        **TAIL,
        sources=TAIL_SOURCES,
        title="NACA 65(1)-012, AA-1 Yankee horizontal tail and fin, represented by the NACA 64(1)-012 "
        "summary values of NACA Report 824 (the 65(1)-012 itself was not found): -180..180 deg table "
        "built by specimens/sections/build_tables.py (tunnel.sections.builder.build_section_table); "
        "regenerate, do not edit",
        notes=(
            "note: symmetric section: the negative half is generated by negation, cl and cm are exactly "
            "odd and cd exactly even in alpha.",
        ),
    )


def _basic_deep_curve_cl(alpha_deg: float) -> float:
    """cl of the basic section's Viterna-Corrigan curve at ``alpha_deg`` (> its start)."""
    b = basic_table().inputs
    a_s = BASIC["alpha_cl_max"] + BASIC["stall_drop_deg"]
    cl, _ = viterna_corrigan(alpha_deg, a_s, b["cl_after_drop"], b["cd_after_drop"], viterna_cd_max())
    return float(cl)


def drooped_table(
    stall_shift_deg: float = 0.0, cl_max_shift: float = 0.0, drop_deg: float = DROOP_DROP_DEG
) -> SectionTable:
    """The drooped-leading-edge table, optionally for perturbed assumptions.

    Parameters
    ----------
    stall_shift_deg : float
        Added to the assumed stall angle `DROOP_ALPHA_CL_MAX` (23 deg) [deg];
        e.g. -3 and +3 for a robustness check.
    cl_max_shift : float
        Added to the assumed `DROOP_CL_MAX` (1.85); e.g. -0.1 and +0.1.
    drop_deg : float
        Width of the gentle post-stall drop [deg]; it always ends on the
        basic section's Viterna-Corrigan curve.

    Returns
    -------
    SectionTable
        With (0, 0, 17) the table of ``naca_64_2-415_drooped.csv``.
    """
    a_max = DROOP_ALPHA_CL_MAX + stall_shift_deg
    c_max = DROOP_CL_MAX + cl_max_shift
    a_join = a_max + drop_deg
    cl_join = _basic_deep_curve_cl(a_join)
    b = basic_table().inputs
    peak_slope = (c_max - cl_join) * math.pi / (2.0 * drop_deg)
    perturbed = stall_shift_deg != 0.0 or cl_max_shift != 0.0 or drop_deg != DROOP_DROP_DEG
    sources = dict(DROOP_SOURCES_FIXED)
    sources.update(
        {
            "alpha_cl_max": f"?: assumption: the basic stall (15 deg) delayed by {a_max - 15.0:g} deg, so that "
            "the outboard panels keep lifting while the inboard wing is stalled"
            + (" (PERTURBED)" if stall_shift_deg else ""),
            "cl_max": f"?: assumption: the basic 1.65 raised by {c_max - 1.65:.2f} (modest: the droop mainly "
            "delays leading-edge separation rather than adding camber)" + (" (PERTURBED)" if cl_max_shift else ""),
            "stall_drop_deg": f"?: assumption: flattened post-stall, a slow half-cosine drop (peak slope "
            f"-{peak_slope:.3f}/deg against -0.232/deg for the basic section) ending at "
            f"{a_join:g} deg on the basic section's deep-stall curve",
            "cl_after_drop": f"D: the basic section's Viterna-Corrigan cl at {a_join:g} deg (a_s 19 deg), so "
            "the drooped curve merges into the same deep-stall level",
        }
    )
    title = (
        "NACA 64(2)-415 with drooped leading edge, AA-1 outboard wing panels: NO DATA, -180..180 deg "
        "table derived from the basic section by the stated assumptions, built by "
        "specimens/sections/build_tables.py (tunnel.sections.builder.build_section_table); regenerate, do not edit"
    )
    if perturbed:
        title = (
            f"PERTURBED drooped-leading-edge table (stall {stall_shift_deg:+g} deg, cl_max "
            f"{cl_max_shift:+g}, drop {drop_deg:g} deg): " + title
        )
    return build_section_table(
        alpha_l0=BASIC["alpha_l0"],
        cl_alpha=BASIC["cl_alpha"],
        alpha_linear_end=DROOP_LINEAR_END,
        alpha_cl_max=a_max,
        cl_max=c_max,
        cm_ac=BASIC["cm_ac"],
        cd_min=BASIC["cd_min"],
        stall_drop_deg=drop_deg,
        cl_after_drop=cl_join,
        alpha_linear_start=b["alpha_linear_start"],
        alpha_cl_min=b["alpha_cl_min"],
        cl_min=b["cl_min"],
        stall_drop_deg_neg=b["stall_drop_deg_neg"],
        cl_after_drop_neg=b["cl_after_drop_neg"],
        sources=sources,
        title=title,
        notes=DROOP_NOTES,
    )


def drooped_section(
    stall_shift_deg: float = 0.0, cl_max_shift: float = 0.0, drop_deg: float = DROOP_DROP_DEG, name: str = "drooped"
):
    """`drooped_table` as a `tunnel.sections.tables.Section`, identical to reading its CSV."""
    t = drooped_table(stall_shift_deg, cl_max_shift, drop_deg)
    return section_from_table(t, t.header_lines, name)


#: File name -> builder of every committed table.
TABLES = {
    "naca_64_2-415.csv": basic_table,
    "naca_65_1-012.csv": tail_table,
    "naca_64_2-415_drooped.csv": drooped_table,
}


def write_all(out_dir: str | Path = HERE) -> list[Path]:
    """Write every table into ``out_dir``; returns the paths written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, build in TABLES.items():
        t = build()
        write_section_csv(out / name, t, t.header_lines)
        paths.append(out / name)
    return paths


if __name__ == "__main__":
    for p in write_all(sys.argv[1] if len(sys.argv) > 1 else HERE):
        print(p)
