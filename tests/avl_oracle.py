"""AVL itself as the oracle of the AVL import: `optvl` (AVL's Fortran with a Python interface).

`optvl.OVLSolver(geo_file=...)` reads an AVL file with AVL's own reader, builds AVL's strips and
solves AVL's vortex lattice.  It runs here in a child process (``python -m tests.avl_oracle FILE
OUT.json [ALPHA]``): AVL stops the whole program on some inputs (fewer than two sections, a
spanwise spacing it cannot adjust), prints to the terminal from Fortran, and keeps its state in
Fortran common blocks, so each file gets a fresh interpreter.

`avl(path)` returns what AVL made of the file (the reader's values per surface and section, the
strips, the reference values, the stability derivatives at ``alpha``), or ``{"failed": ...}``
when AVL stopped or reported a read error; results are cached per file content.
`have_optvl()` says whether the oracle can run (tests that need it skip without it).
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

_CACHE: dict[tuple[str, float], dict] = {}
ROOT = Path(__file__).resolve().parents[1]


def have_optvl() -> bool:
    """Whether optvl (pip install optvl==2.5.0, the ``avl`` extra) is importable."""
    return importlib.util.find_spec("optvl") is not None


def avl(path: str | os.PathLike, alpha: float = 0.0, timeout: float = 120.0) -> dict:
    """AVL's reading and solution of an AVL file (see the module notes)."""
    p = Path(path)
    key = (hashlib.sha256(p.read_bytes()).hexdigest() + str(p.resolve().parent), float(alpha))
    if key in _CACHE:
        return _CACHE[key]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out.json"
        env = dict(os.environ, PYTHONPATH=str(ROOT))
        try:
            r = subprocess.run(
                [sys.executable, "-m", "tests.avl_oracle", str(p.resolve()), str(out), repr(float(alpha))],
                capture_output=True,
                text=True,
                timeout=timeout,
                cwd=str(p.resolve().parent),
                env=env,
            )
            text = r.stdout + r.stderr
        except subprocess.TimeoutExpired:
            text, r = "timeout", None
        if r is not None and r.returncode == 0 and out.is_file():
            data = json.loads(out.read_text())
            data["output"] = text
            if "Read error" in text:
                data["failed"] = "read error"
        else:
            data = {"failed": "AVL stopped", "output": text}
    _CACHE[key] = data
    return data


def _main(path: str, out: str, alpha: float) -> None:  # pragma: no cover - runs in the child process
    import numpy as np
    import optvl

    def plain(v):
        if isinstance(v, np.ndarray):
            return v.tolist()
        if isinstance(v, (list, tuple)):
            return [plain(x) for x in v]
        if isinstance(v, (np.floating, np.integer, np.bool_)):
            return v.item()
        if isinstance(v, bytes | np.bytes_):
            return bytes(v).decode(errors="replace").strip()
        return v

    s = optvl.OVLSolver(geo_file=path)
    n = int(s.get_num_strips())
    nj = [int(x) for x in np.asarray(s.get_avl_fort_arr("SURF_I", "NJ"))[: int(s.get_num_surfaces())]]
    params = s.get_surface_params(
        include_geom=True, include_paneling=True, include_con_surf=True, include_des_vars=True, include_airfoils=True
    )
    surfaces = {name: {k: plain(v) for k, v in d.items() if k != "airfoils"} for name, d in params.items()}

    def strips(key):
        return plain(np.asarray(s.get_avl_fort_arr("STRP_R", key))[:n])

    data = {
        "header": {k: plain(v) for k, v in s.get_header_params().items()},
        "reference": {k: plain(v) for k, v in s.get_reference_data().items()},
        "surfaces": surfaces,
        "surface_names": list(s.get_surface_names()),
        "controls": list(s.get_control_names()),
        "strips_per_surface": nj,
        "rle1": strips("RLE1"),
        "rle2": strips("RLE2"),
        "rle": strips("RLE"),
        "chord": strips("CHORD"),
        "chord1": strips("CHORD1"),
        "chord2": strips("CHORD2"),
        "ainc": strips("AINC"),
        "wstrip": strips("WSTRIP"),
        "bodies": list(s.get_body_names()),
    }
    if n:
        s.set_variable("alpha", alpha)
        s.execute_run()
        data["forces"] = {k: float(v) for k, v in s.get_total_forces().items()}
        data["derivatives"] = {k: float(v) for k, v in s.get_stab_derivs().items()}
        if data["controls"]:
            data["control_derivatives"] = {k: float(v) for k, v in s.get_control_stab_derivs().items()}
    Path(out).write_text(json.dumps(data))


if __name__ == "__main__":  # pragma: no cover
    _main(sys.argv[1], sys.argv[2], float(sys.argv[3]) if len(sys.argv) > 3 else 0.0)


def compare_reading(geom, data: dict, tol: float = 1e-9) -> list[str]:
    """Where the import's reading of a file (`tunnel.io.avl.AvlGeometry`) differs from AVL's
    (`avl(path)`): the header, and per surface its numbers, flags, sections, CLAF, controls and
    design variables as written in the file (before SCALE).  Returns one line per difference."""
    import math

    out: list[str] = []

    def close(a, b) -> bool:
        return math.isclose(float(a), float(b), rel_tol=tol, abs_tol=tol)

    h = data["header"]
    for name, mine, theirs in (
        ("Mach", geom.mach, h["mach"]),
        ("iYsym", geom.iysym, h["iysym"]),
        ("iZsym", geom.izsym, h["izsym"]),
        ("Zsym", geom.zsym, h["zsym"]),
        ("Sref", geom.sref, h["Sref"]),
        ("Cref", geom.cref, h["Cref"]),
        ("Bref", geom.bref, h["Bref"]),
        ("CDp", geom.cdp, h["CDp"]),
    ):
        if not close(mine, theirs):
            out.append(f"header {name}: {mine!r} against AVL's {theirs!r}")
    for k, (mine, theirs) in enumerate(zip(geom.ref, h["XYZref"])):
        if not close(mine, theirs):
            out.append(f"header {'XYZ'[k]}ref: {mine!r} against AVL's {theirs!r}")
    names = [s.name for s in geom.surfaces]
    theirs_names = [n for n in data["surfaces"]]
    if names != theirs_names:
        out.append(f"surfaces {names} against AVL's {theirs_names}")
        return out
    controls = data["controls"]
    for s in geom.surfaces:
        t = data["surfaces"][s.name]
        secs = s.sections
        pairs = [
            ("scale", list(s.scale), t["scale"]),
            ("translate", list(s.translate), t["translate"]),
            ("angle", [s.angle], [t["angle"]]),
            ("xles", [c.xle for c in secs], t["xles"]),
            ("yles", [c.yle for c in secs], t["yles"]),
            ("zles", [c.zle for c in secs], t["zles"]),
            ("chords", [c.chord for c in secs], t["chords"]),
            ("aincs", [c.ainc for c in secs], t["aincs"]),
            ("claf", [c.claf for c in secs], t["claf"]),
            ("nchordwise", [s.nchord], [t["nchordwise"]]),
            ("cspace", [s.cspace], [t["cspace"]]),
            ("surface spacing", [s.nspan > 0], [bool(t["use surface spacing"])]),
            ("nspans", [c.nspan for c in secs], t["nspans"]),
            ("sspaces", [c.sspace for c in secs], t["sspaces"]),
        ]
        if "yduplicate" in t or s.ydup is not None:
            pairs.append(("yduplicate", [s.ydup if s.ydup is not None else math.nan], [t.get("yduplicate", math.nan)]))
        if s.nspan > 0:
            pairs += [("nspan", [s.nspan], [t["nspan"]]), ("sspace", [s.sspace], [t["sspace"]])]
        if s.component is not None:
            pairs.append(("component", [s.component], [t["component"]]))
        for key, mine, theirs in pairs:
            mine, theirs = list(mine), list(theirs)
            if len(mine) != len(theirs) or not all(
                (isinstance(a, float) and math.isnan(a) and isinstance(b, float) and math.isnan(b)) or close(a, b)
                for a, b in zip(mine, theirs)
            ):
                out.append(f"{s.name} {key}: {mine} against AVL's {theirs}")
        for flag, attr in (("wake", "nowake"), ("albe", "noalbe"), ("load", "noload")):
            if bool(t[flag]) != (getattr(s, attr) is None):
                out.append(f"{s.name} {flag}: {getattr(s, attr) is None} against AVL's {bool(t[flag])}")
        for k, c in enumerate(secs):
            mine_c = [(x.name, x.gain, x.xhinge, *x.hinge, x.sgndup) for x in c.controls]
            theirs_c = [
                (controls[i - 1], g, xh, *v, r)
                for i, g, xh, v, r in zip(
                    t["icontd"][k], t["gaind"][k], t["xhinged"][k], t["vhinged"][k], t["refld"][k]
                )
            ]
            if len(mine_c) != len(theirs_c) or any(
                a[0] != b[0] or not all(close(x, y) for x, y in zip(a[1:], b[1:])) for a, b in zip(mine_c, theirs_c)
            ):
                out.append(f"{s.name} section {k + 1} controls: {mine_c} against AVL's {theirs_c}")
            mine_d = [d.weight for d in c.designs]
            if len(mine_d) != len(t["gaing"][k]) or not all(close(a, b) for a, b in zip(mine_d, t["gaing"][k])):
                out.append(f"{s.name} section {k + 1} design weights: {mine_d} against AVL's {t['gaing'][k]}")
    return out
