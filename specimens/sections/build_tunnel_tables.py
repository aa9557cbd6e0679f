"""The AA-1's sections inferred from its own static tunnel data (specimens/sections/tunnel/).

    python specimens/sections/build_tunnel_tables.py [--from DIR]

runs (or, with ``--from DIR``, takes the output of)

    tunnel sections infer specimens/yankee_tips.toml tests/data/tunnel_static_aa1.csv \
        --surface wing --surface tail --stall-model spread --separation memory --out DIR

that is the wing and tail (and fin: the same 65(1)-012 section) of the complete airplane on
the tip-resolving mesh, under the prediction model (spread + memory), from NASA TM-86309
Table III (tests/data/tunnel_static_aa1.csv, -10..40 deg).  It copies the two inferred tables
into specimens/sections/tunnel/ and writes the drooped-leading-edge table as the inferred
basic table plus the paper variant's droop increment,

    cl_droop,tunnel(a) = cl_tunnel(a) + (cl_droop,paper(a) - cl_basic,paper(a))   (and cd, cm),

so the drooped panels keep their increment (no drooped-wing data are in the reference set).
It then writes the specimens that use them: specimens/yankee_tunnel.toml (yankee_tips.toml with
the inferred tables), specimens/yankee_drooped_tunnel.toml (the same with the drooped outer half of
each semi-span), specimens/basic_wing_tunnel.toml and specimens/drooped_wing_tunnel.toml
(basic_wing_tips.toml's mesh with the inferred wing section, and with the drooped outer half
of each semi-span).  Regenerate, do not edit the tables or those specimens.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT))

from tunnel.rigs.inference import table_grid  # noqa: E402
from tunnel.sections.files import read_section_csv, write_section_csv  # noqa: E402

OUT = HERE / "tunnel"
COMMAND = [
    "sections",
    "infer",
    "specimens/yankee_tips.toml",
    "tests/data/tunnel_static_aa1.csv",
    "--surface",
    "wing",
    "--surface",
    "tail",
    "--stall-model",
    "spread",
    "--separation",
    "memory",
]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--from", dest="source", type=Path, default=None, help="an existing output of the command")
    args = p.parse_args(argv)
    source = args.source
    if source is None:
        source = ROOT / "reports" / "yankee_tips-infer"
        subprocess.run([sys.executable, "-m", "tunnel", *COMMAND, "--out", str(source)], cwd=ROOT, check=True)
    OUT.mkdir(exist_ok=True)
    for name, target in (("naca_64_2_415", "naca_64_2-415.csv"), ("naca_65_1_012", "naca_65_1-012.csv")):
        shutil.copy(source / f"{name}.csv", OUT / target)
        shutil.copy(source / f"{name}-band.csv", OUT / target.replace(".csv", "-band.csv"))
    for extra in ("inference.png", "inference.json"):
        if (source / extra).exists():
            shutil.copy(source / extra, OUT / extra)
    basic_paper = table_grid(read_section_csv(HERE / "naca_64_2-415.csv", "basic"))
    droop_paper = table_grid(read_section_csv(HERE / "naca_64_2-415_drooped.csv", "droop"))
    inferred = read_section_csv(OUT / "naca_64_2-415.csv", "tunnel")
    tunnel = table_grid(inferred)
    table = {"alpha_deg": tunnel["alpha_deg"]}
    for k in ("cl", "cd", "cm"):
        table[k] = tunnel[k] + (droop_paper[k] - basic_paper[k])
        table[k][-1] = table[k][0]
    first = inferred.source.splitlines()[0] if inferred.source else ""
    header = [
        "source: NACA 64(2)-415 with the drooped leading edge, AA-1 outboard wing: the basic section inferred "
        "from NASA TM-86309 (specimens/sections/tunnel/naca_64_2-415.csv) plus the paper variant's droop "
        "increment (specimens/sections/naca_64_2-415_drooped.csv minus naca_64_2-415.csv, cl, cd and cm at each "
        "angle); written by specimens/sections/build_tunnel_tables.py; regenerate, do not edit",
        "note: no drooped-wing data are in the reference set; the droop increment is the paper variant's "
        "stated assumption (see the header of naca_64_2-415_drooped.csv)",
        f"basic: {first[:300]}",
    ]
    write_section_csv(OUT / "naca_64_2-415_drooped.csv", table, header)
    print(f"wrote {OUT}: naca_64_2-415.csv, naca_65_1-012.csv, naca_64_2-415_drooped.csv (and the bands)")
    for name, text in specimens().items():
        (ROOT / "specimens" / name).write_text(text)
        print(f"wrote specimens/{name}")
    return 0


HEADER = """# {what}, with {whose} inferred from the complete airplane's own static tunnel data,
# NASA TM-86309 Table III (tests/data/tunnel_static_aa1.csv), under the prediction model, by
#   tunnel sections infer specimens/yankee_tips.toml tests/data/tunnel_static_aa1.csv \\
#       --surface wing --surface tail --stall-model spread --separation memory
# (specimens/sections/build_tunnel_tables.py wrote this file; docs/notes/infer.md).  Its [model]
# table states the model the tables were inferred under (spread + memory): run it with that model.
# Geometry, mass and mesh: {base} (whose comments give the sources).
"""

#: The model the tables were inferred under, stated in each specimen that uses them.
MODEL = """
[model]                            # the model the tables were inferred under (docs/notes/infer.md)
stall_model = "spread"
separation = "memory"
"""


def _with_model(text: str) -> str:
    """``text`` with the `MODEL` table after its ``units`` line."""
    i = text.index("\nunits = ")
    j = text.index("\n", i + 1) + 1
    return text[:j] + MODEL + text[j:]


def specimens() -> dict:
    """The specimens of the inferred tables, written from yankee_tips.toml and basic_wing_tips.toml."""
    spec = ROOT / "specimens"
    y = (spec / "yankee_tips.toml").read_text()
    y = (
        HEADER.format(
            what="AA-1 Yankee, complete configuration",
            whose="its wing and tail (and fin) sections",
            base="yankee_tips.toml",
        )
        + y[y.index("name = ") :]
    )
    y = y.replace(
        'name = "AA-1 Yankee, complete configuration, tip-resolving mesh"',
        'name = "AA-1 Yankee, complete configuration, sections from its static tunnel data"',
    )
    y = y.replace('table = "sections/naca_64_2-415.csv"', 'table = "sections/tunnel/naca_64_2-415.csv"')
    y = y.replace('table = "sections/naca_65_1-012.csv"', 'table = "sections/tunnel/naca_65_1-012.csv"')
    # The fin keeps the paper's symmetric section: the data (a longitudinal sweep at beta 0) say
    # nothing of it, and the tail's inferred table is not odd in alpha (cl(0) = -0.024), which on
    # the fin would give the symmetric airplane a side force, rolling and yawing moments at beta 0.
    fin = y.index('name = "fin"')
    y = y[:fin] + y[fin:].replace(
        'sections = "naca_65_1_012"         # not printed in the paper; assumed the tail\'s section',
        "sections = \"naca_65_1_012_fin\"     # the paper's assumption (the tail's section), not inferred",
        1,
    )
    y = y.replace(
        "[[surfaces]]",
        "[sections.naca_65_1_012_fin]\n"
        'table = "sections/naca_65_1-012.csv"   # the fin: the paper\'s section (not inferred)\n'
        "\n[[surfaces]]",
        1,
    )
    w = (spec / "basic_wing_tips.toml").read_text()
    body = w[w.index("name = ") :].replace(
        'table = "sections/naca_64_2-415.csv"', 'table = "sections/tunnel/naca_64_2-415.csv"'
    )
    basic = HEADER.format(
        what="AA-1 Yankee, basic wing alone", whose="its wing section", base="basic_wing_tips.toml"
    ) + body.replace(
        'name = "AA-1 Yankee, basic wing, tip-refined mesh"',
        'name = "AA-1 Yankee, basic wing, section from the static tunnel data"',
    )
    names = ['"naca_64_2_415_drooped"'] * 8 + ['"naca_64_2_415"'] * 16 + ['"naca_64_2_415_drooped"'] * 8
    listed = "sections = [\n    " + ",\n    ".join(", ".join(names[k : k + 4]) for k in range(0, 32, 4)) + ",\n]"
    droop = HEADER.format(
        what="AA-1 Yankee, wing with the drooped outboard leading edge\n"
        "# (the outer half of each semi-span, the paper's model)",
        whose="its basic section (the drooped panels keep the paper variant's increment)",
        base="basic_wing_tips.toml",
    ) + body.replace(
        'name = "AA-1 Yankee, basic wing, tip-refined mesh"',
        'name = "AA-1 Yankee, drooped outboard wing, sections from the static tunnel data"',
    ).replace(
        'sections = "naca_64_2_415"', listed + "  # left tip -> right tip: drooped on the outer 8 of 16 per half"
    ).replace(
        "[[surfaces]]",
        '[sections.naca_64_2_415_drooped]\ntable = "sections/tunnel/naca_64_2-415_drooped.csv"\n\n[[surfaces]]',
        1,
    )
    yd = y.replace(
        "# AA-1 Yankee, complete configuration, with",
        "# AA-1 Yankee, complete configuration with the drooped outboard wing (the outer half of each\n"
        "# semi-span, the paper's model; the drooped panels keep the paper variant's increment), with",
        1,
    ).replace(
        'name = "AA-1 Yankee, complete configuration, sections from its static tunnel data"',
        'name = "AA-1 Yankee, complete configuration, drooped wing, sections from its static tunnel data"',
    )
    wing = yd.index('name = "wing"')
    yd = yd[:wing] + yd[wing:].replace(
        'sections = "naca_64_2_415"',
        listed + "  # left tip -> right tip: drooped on the outer 8 of 16 per half",
        1,
    )
    yd = yd.replace(
        "[sections.naca_65_1_012]",
        '[sections.naca_64_2_415_drooped]\ntable = "sections/tunnel/naca_64_2-415_drooped.csv"\n\n'
        "[sections.naca_65_1_012]",
        1,
    )
    return {
        name: _with_model(text)
        for name, text in (
            ("yankee_tunnel.toml", y),
            ("yankee_drooped_tunnel.toml", yd),
            ("basic_wing_tunnel.toml", basic),
            ("drooped_wing_tunnel.toml", droop),
        )
    }


if __name__ == "__main__":
    raise SystemExit(main())
