"""Bitwise output check for refactors: run a fixed set of commands, then compare two sets.

    python benchmarks/outputs.py run DIR [--quick]   # every command's outputs into DIR
    python benchmarks/outputs.py compare DIR_A DIR_B # dataset by dataset, PNGs byte by byte

A refactor that must leave the numbers unchanged runs `run` before and after it (each from
its own checkout) and `compare`s the two directories.  HDF5 files are compared node by node:
every dataset's dtype, shape and bytes (NaN-aware), every attribute except the ones that
name the time of the run or its command line (`IGNORED_ATTRS`); PNG, CSV, TOML and text
files byte for byte.  Exit code 1 on any difference, each named on one line.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

#: Attributes that differ between two runs of the same code (when and how it was started).
IGNORED_ATTRS = {"created_utc", "command", "tunnel_version"}


def commands(out: Path, quick: bool) -> list[tuple[str, list[str]]]:
    """(name, argv) of each command; every output goes under ``out``."""
    s = "specimens"
    osc = ["--alpha", "0:40:8"] if quick else []
    cmds = [
        ("main", ["roll-osc", f"{s}/basic_wing.toml", *osc, "--out", f"{out}/main.h5"]),
        ("static", ["static", f"{s}/yankee.toml", "--alpha", "-10:40:2", "--out", f"{out}/static.h5"]),
        (
            "static-rates",
            [
                "static",
                f"{s}/basic_wing.toml",
                "--alpha",
                "0:20:4",
                "--pb2v",
                "0.05",
                "--beta",
                "5",
                "--direction",
                "up",
                "--out",
                f"{out}/static-rates.h5",
            ],
        ),
        (
            "pitch",
            [
                "pitch-osc",
                f"{s}/yankee.toml",
                "--alpha",
                "0:30:6",
                "--cycles",
                "2",
                "--steps-per-cycle",
                "60",
                "--out",
                f"{out}/pitch.h5",
            ],
        ),
        (
            "roll-branches",
            [
                "roll-osc",
                f"{s}/basic_wing.toml",
                "--alpha",
                "14,18",
                "--cycles",
                "2",
                "--steps-per-cycle",
                "60",
                "--branches",
                "--out",
                f"{out}/roll-branches.h5",
            ],
        ),
        (
            "static-branches",
            [
                "static",
                f"{s}/basic_wing.toml",
                "--alpha",
                "14:20:2",
                "--branches",
                "--out",
                f"{out}/static-branches.h5",
            ],
        ),
        (
            "spread-memory",
            [
                "roll-osc",
                f"{s}/basic_wing_tips.toml",
                "--alpha",
                "14,20,30,38",
                "--cycles",
                "2",
                "--steps-per-cycle",
                "60",
                "--stall-model",
                "spread",
                "--separation",
                "memory",
                "--out",
                f"{out}/spread-memory.h5",
            ],
        ),
        (
            "spread",
            [
                "roll-osc",
                f"{s}/yankee.toml",
                "--alpha",
                "16,24,34",
                "--cycles",
                "2",
                "--steps-per-cycle",
                "60",
                "--stall-model",
                "spread",
                "--out",
                f"{out}/spread.h5",
            ],
        ),
        (
            "regularised",
            [
                "static",
                f"{s}/basic_wing.toml",
                "--alpha",
                "10:30:4",
                "--stall-model",
                "regularised",
                "--separation",
                "memory",
                "--direction",
                "up",
                "--out",
                f"{out}/regularised.h5",
            ],
        ),
        (
            "fly-seeded",
            [
                "fly",
                f"{s}/yankee.toml",
                "--maneuver",
                "rigs/departure_seeded.toml",
                "--duration",
                "2" if quick else "6",
                "--out",
                f"{out}/fly-seeded.h5",
            ],
        ),
        (
            "fly-trim",
            [
                "fly",
                f"{s}/yankee.toml",
                "--maneuver",
                "rigs/trim_130.toml",
                "--duration",
                "1",
                "--out",
                f"{out}/fly-trim.h5",
            ],
        ),
        (
            "rotary",
            [
                "rotary",
                f"{s}/yankee.toml",
                "--alpha",
                "20,40" if quick else "10,20,40,70",
                "--beta",
                "-5,0,5",
                "--omega",
                "-0.3,0,0.3",
                "--wake-lengths",
                "2",
                "--out",
                f"{out}/rotary.h5",
            ],
        ),
        ("spin", ["spin", f"{s}/yankee.toml", "--rotary", f"{out}/rotary.h5"]),
        ("re", ["static", f"{s}/yankee_re.toml", "--alpha", "0:30:5", "--out", f"{out}/re.h5"]),
        ("fuselage", ["static", f"{s}/yankee_fuselage.toml", "--alpha", "0:30:10", "--out", f"{out}/fuselage.h5"]),
        ("compare", ["compare", f"{out}/static.h5", "tests/data/tunnel_static_aa1.csv", "--out", f"{out}/compare.png"]),
        ("show", ["show", f"{s}/yankee.toml", "--out", f"{out}/show.png"]),
        ("modes", ["modes", f"{s}/yankee.toml", "--velocity", "130", "--altitude", "3000"]),
        ("validate", ["validate", f"{s}/yankee_drooped.toml"]),
        (
            "import",
            ["import", "avl", "tests/data/hand_tapered.avl", "--out", f"{out}/imported.toml", "--reynolds", "2e6"],
        ),
        ("batch", ["batch", f"{out}/campaign.toml", "--workers", "2", "--out", f"{out}/batch"]),
    ]
    return cmds


CAMPAIGN = """\
name = "bitwise check"
root = "{root}"
specimens = ["specimens/basic_wing.toml", "specimens/drooped_wing.toml"]
png = true

[[runs]]
rig = "rigs/roll_osc.toml"
alpha_deg = [4.0, 16.0]
cycles = 2
steps_per_cycle = 40

[[runs]]
kind = "static"
specimens = ["specimens/basic_wing.toml"]
alpha_deg = {{ start = 0.0, stop = 20.0, step = 5.0 }}
"""


def run(out: Path, quick: bool) -> int:
    out = out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    (out / "campaign.toml").write_text(CAMPAIGN.format(root=ROOT))
    failed = 0
    for name, argv in commands(out, quick):
        proc = subprocess.run([sys.executable, "-m", "tunnel", *argv], cwd=ROOT, capture_output=True, text=True)
        stdout = proc.stdout.replace(str(out), "<OUT>").replace(str(ROOT), "<ROOT>")
        if name in ("modes", "validate", "import"):
            (out / f"{name}.txt").write_text(stdout)
        print(f"{name:16s} exit {proc.returncode}")
        if proc.returncode not in (0, 3):
            failed += 1
            print(textwrap.indent(proc.stderr[-2000:], "    "))
    return 1 if failed else 0


def _same_array(a: np.ndarray, b: np.ndarray) -> bool:
    if a.dtype != b.dtype or a.shape != b.shape:
        return False
    if a.dtype.kind in "fc":
        return a.tobytes() == b.tobytes() or bool(
            np.array_equal(a, b, equal_nan=True) and np.array_equal(np.signbit(a), np.signbit(b))
        )
    return bool(np.array_equal(a, b))


def _attr_equal(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype.kind in "fc" or b.dtype.kind in "fc":
        return _same_array(a, b)
    return a.shape == b.shape and bool(np.all(a == b))


def compare_h5(a: Path, b: Path, rel: str) -> list[str]:
    import h5py

    diffs: list[str] = []
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        names_a, names_b = [], []
        fa.visit(names_a.append)
        fb.visit(names_b.append)
        for name in sorted(set(names_a) ^ set(names_b)):
            diffs.append(f"{rel}: /{name} only in {'A' if name in names_a else 'B'}")
        for name in ["/"] + sorted(set(names_a) & set(names_b)):
            na, nb = fa[name], fb[name]
            if isinstance(na, h5py.Dataset) != isinstance(nb, h5py.Dataset):
                diffs.append(f"{rel}: {name} is a dataset in one file only")
                continue
            if isinstance(na, h5py.Dataset) and not _same_array(
                na[()] if na.shape else np.asarray(na[()]), nb[()] if nb.shape else np.asarray(nb[()])
            ):
                diffs.append(f"{rel}: {name} differs")
            keys = (set(na.attrs) | set(nb.attrs)) - IGNORED_ATTRS
            for key in sorted(keys):
                if key not in na.attrs or key not in nb.attrs:
                    diffs.append(f"{rel}: {name} attribute {key} only in one file")
                elif not _attr_equal(na.attrs[key], nb.attrs[key]):
                    diffs.append(f"{rel}: {name} attribute {key} differs")
    return diffs


def _text(path: Path, top: Path) -> str:
    """A text output without what names its machine or its place: the free memory, the
    output directory, an import's staging directory."""
    text = path.read_text().replace(str(top.resolve()), "<OUT>")
    text = re.sub(r"available memory [^)]*", "available memory <M>", text)
    text = re.sub(r"[ \t]+", " ", text)
    return re.sub(r"\.[\w.-]+\.import-\d+-[0-9a-f]+", "<STAGING>", text)


def compare(a: Path, b: Path) -> int:
    files_a = {p.relative_to(a) for p in a.rglob("*") if p.is_file()}
    files_b = {p.relative_to(b) for p in b.rglob("*") if p.is_file()}
    diffs = [
        f"{p}: only in {'A' if p in files_a else 'B'}" for p in sorted(files_a ^ files_b) if not p.name.startswith(".")
    ]
    checked = 0
    for rel in sorted(files_a & files_b):
        if rel.name.startswith("."):
            continue
        pa, pb = a / rel, b / rel
        checked += 1
        if rel.suffix == ".h5":
            diffs += compare_h5(pa, pb, str(rel))
        elif rel.suffix == ".html" or rel.name == "campaign.toml":
            continue  # the index page names its times; the campaign names its root
        elif rel.suffix in (".txt", ".csv", ".toml"):
            if _text(pa, a) != _text(pb, b):
                diffs.append(f"{rel}: text differs")
        elif pa.read_bytes() != pb.read_bytes():
            diffs.append(f"{rel}: bytes differ")
    for line in diffs:
        print(line)
    print(f"{checked} files compared, {len(diffs)} differences")
    return 1 if diffs else 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="what", required=True)
    r = sub.add_parser("run")
    r.add_argument("out", type=Path)
    r.add_argument("--quick", action="store_true", help="fewer angles and a shorter flight")
    c = sub.add_parser("compare")
    c.add_argument("a", type=Path)
    c.add_argument("b", type=Path)
    args = parser.parse_args()
    if args.what == "run":
        return run(args.out, args.quick)
    return compare(args.a, args.b)


if __name__ == "__main__":
    sys.exit(main())
