"""The AVL corpus (tests/data/avl/): importing a file, solving it, comparing it with AVL.

Shared by tests/io/test_avl_corpus.py and docs/scripts/avl_corpus.py (the closing table of
docs/notes/avl.md).  `import_thin` imports a corpus file with thin-airfoil tables (AVL's own
section model, so that the comparison is of the methods alone); `derivatives` runs the static
rig at alpha -1, +1 deg and at pb/2V -0.02, +0.02 (alpha 0) and returns CL_alpha, Cm_alpha
(about the moment centre, AVL's Xref) and Clp, per radian and per unit pb/2V, with the solver's
status; `strip_mismatch` measures the largest distance between the panels' bound-vortex ends
and AVL's strips' quarter-chord edge points, and between the panels' chords and AVL's.
"""

from __future__ import annotations

import contextlib
import csv
import io
import math
import shutil
import time
from pathlib import Path

import numpy as np

from tests.conftest import ROOT

CORPUS = ROOT / "tests" / "data" / "avl"
ALPHA_STEP_DEG = 1.0
RATE_STEP = 0.02


def corpus_files() -> list[str]:
    return sorted(p.name for p in CORPUS.glob("*.avl"))


def copy_corpus(work: Path) -> None:
    for f in CORPUS.iterdir():
        if f.suffix in (".avl", ".dat", ".mass"):
            shutil.copy(f, work / f.name)


def import_thin(path: Path, **options):
    """Import one file with thin-airfoil tables: (toml path, specimen, output lines, seconds)."""
    from tunnel.cli.imports import run_import_avl
    from tunnel.io.toml import load_specimen

    toml = path.with_suffix(".toml")
    out = io.StringIO()
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
        code = run_import_avl(path, toml, None, None, airfoils="thin", **options)
    seconds = time.perf_counter() - t0
    if code != 0:
        raise AssertionError(out.getvalue())
    return toml, load_specimen(toml), out.getvalue().splitlines(), seconds


def derivatives(spec, velocity: float = 100.0, density: float = 0.002377, core_radius: float | None = None) -> dict:
    """CL_alpha, Cm_alpha [1/rad] and Clp [per unit pb/2V] by central differences of the static
    rig (the wake flat along the flight path, AVL's quasi-steady rates), with the solver's status."""
    from tunnel.aero.options import SolverOptions
    from tunnel.rigs.runs import StaticParameters, run_static

    t0 = time.perf_counter()
    da = ALPHA_STEP_DEG
    a = run_static(
        spec,
        StaticParameters(alpha_deg=np.array([-da, da]), velocity=velocity, density=density, direction="up"),
        SolverOptions(core_radius=core_radius),
    )
    rates = [
        run_static(
            spec,
            StaticParameters(alpha_deg=np.array([0.0]), velocity=velocity, density=density, direction="up", pb2v=p),
            SolverOptions(core_radius=core_radius),
        )
        for p in (-RATE_STEP, RATE_STEP)
    ]
    seconds = time.perf_counter() - t0
    cases = list(a.cases) + [c for r in rates for c in r.cases]
    cl, cm = a.reduction["CL"], a.reduction["Cm"]
    roll = [r.reduction["Cl"][0] for r in rates]
    return {
        "CL_alpha": float((cl[1] - cl[0]) / math.radians(2 * da)),
        "Cm_alpha": float((cm[1] - cm[0]) / math.radians(2 * da)),
        "Clp": float((roll[1] - roll[0]) / (2 * RATE_STEP)),
        "converged": all(bool(c.attrs["converged"]) for c in cases),
        "iterations": max(int(np.max(c.solver["iterations"])) for c in cases),
        "residual": max(float(np.max(c.solver["residual"])) for c in cases),
        "seconds": seconds,
    }


def strip_mismatch(spec, geom, data: dict, scale: float, skip: tuple[str, ...] = ()) -> tuple[int, int, float, float]:
    """(AVL's strip count, the import's panel count, the largest distance between AVL's strips'
    quarter-chord edge points and the panels' bound-vortex ends, the largest difference between the
    panels' chords and AVL's strip chords (at AVL's control stations)),
    lengths in the specimen's unit; AVL's strips are matched to the nearest panel.  The strips of
    AVL surfaces named in ``skip`` (and their images) are left out (a surface mapped to a body)."""
    from tunnel.aero.geometry import discretize

    lat = discretize(spec)
    keep = np.concatenate(
        [
            np.full(n, not any(name == s or name == f"{s} (YDUP)" for s in skip))
            for n, name in zip(data["strips_per_surface"], data["surface_names"])
        ]
    ).astype(bool)
    r1, r2 = np.array(data["rle1"])[keep], np.array(data["rle2"])[keep]
    c1, c2 = np.array(data["chord1"])[keep], np.array(data["chord2"])[keep]
    cc = np.array(data["chord"])[keep]
    xr, _, zr = geom.ref

    def body(p, c):
        q = p + np.column_stack([0.25 * c, 0 * c, 0 * c])
        return scale * np.column_stack([xr - q[:, 0], q[:, 1], zr - q[:, 2]])

    q1, q2 = body(r1, c1), body(r2, c2)
    mid = 0.5 * (q1 + q2)
    ends = 0.0
    chords = 0.0
    for k in range(len(mid)):
        i = int(np.argmin(np.linalg.norm(lat.midpoint - mid[k], axis=1)))
        d = min(
            max(np.linalg.norm(lat.a[i] - q1[k]), np.linalg.norm(lat.b[i] - q2[k])),
            max(np.linalg.norm(lat.a[i] - q2[k]), np.linalg.norm(lat.b[i] - q1[k])),
        )
        ends = max(ends, d)
        chords = max(chords, abs(lat.chord[i] - scale * cc[k]))
    return len(mid), lat.n_panels, ends, chords


def reference() -> dict[str, dict[str, float]]:
    """tests/data/avl/reference.csv: per file, AVL's derivatives as written and refined."""
    with open(CORPUS / "reference.csv", encoding="utf-8") as fh:
        rows = [r for r in csv.DictReader(line for line in fh if not line.startswith("#"))]
    return {r["file"]: {k: float(v) for k, v in r.items() if k != "file"} for r in rows}


def without_y_symmetry(text: str) -> str:
    """An AVL file with iYsym != 0 as the same geometry without it: iYsym 0 and YDUPLICATE 0 on
    every surface (AVL with iYsym imposes a symmetric flow, and has no Clp; the geometry is the
    same)."""
    from tunnel.io.avl import _Lines

    lines = text.splitlines()
    sig = _Lines("", text).items  # (line number, text) of the significant lines
    n_sym = sig[2][0]
    words = lines[n_sym - 1].replace(",", " ").split()
    lines[n_sym - 1] = " ".join(["0", *words[1:3]])
    out = []
    surface_lines = {n for (n, t), nxt in zip(sig, sig[1:] + [(0, "")]) if t[:4].upper() == "SURF"}
    pending = 0
    for k, line in enumerate(lines, start=1):
        out.append(line)
        if k in surface_lines:
            pending = 2  # the name line, then the numbers line
            continue
        if pending and any(k == n for n, _ in sig):
            pending -= 1
            if pending == 0:
                out += ["YDUPLICATE", "0.0"]
    return "\n".join(out) + "\n"


def avl_derivatives(path: Path) -> dict:
    """AVL's (optvl's) CL_alpha, Cm_alpha [1/rad] and Clp (stability axes, per unit p'b/2V) at
    alpha 0 and its strip count; a file with iYsym != 0 is solved as `without_y_symmetry` makes
    it (the same geometry, so that AVL has a Clp)."""
    import tempfile

    from tests.avl_oracle import avl
    from tunnel.io.avl import parse_avl

    geom = parse_avl(path)
    with tempfile.TemporaryDirectory(dir=path.parent) as tmp:
        target = path
        if geom.iysym != 0:
            target = Path(tmp) / path.name
            target.write_text(without_y_symmetry(path.read_text(encoding="utf-8")), encoding="utf-8")
            for f in path.parent.iterdir():
                if f.suffix in (".dat", ".mass"):
                    shutil.copy(f, Path(tmp) / f.name)
        d = avl(target)
    if "failed" in d:
        raise RuntimeError(f"{path}: AVL: {d['failed']}: {d['output'][-500:]}")
    der = d["derivatives"]
    return {
        "CL_alpha": der["dCL/dalpha"],
        "Cm_alpha": der["dCm/dalpha"],
        "Clp": der["dCl'/dp'"],
        "strips": sum(d["strips_per_surface"]),
    }
