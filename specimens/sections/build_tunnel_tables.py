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
Regenerate, do not edit the tables.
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
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
