"""The AVL corpus's generated inputs and its reference values (tests/io/test_avl_corpus.py).

    python tests/data/avl/make_data.py airfoils    # the coordinate files, from the NACA formulas
    python tests/data/avl/make_data.py reference   # reference.csv: AVL (optvl) on each file, refined

The ``.avl`` files themselves are written by hand for tunnel from AVL's reading rules (none is
an AVL sample file).  ``airfoils`` writes the airfoil and body coordinate files they name: NACA
4-digit sections by the formulas of Abbott & von Doenhoff, *Theory of Wing Sections* (1959),
section 6.4, and a nacelle's side view (a NACA 0025 thickness form, 20 % thick at 2 ft long).
``reference`` runs AVL itself (optvl 2.5.0, the ``avl`` extra) on each corpus file as written and
on copies with every Nspan multiplied (k = 2, 4, 6) and every Nchord 12 (within AVL's limits of
5000 vortices and 500 strips), and writes CL_alpha, Cm_alpha (about Xref, per rad) and Clp (stability
axes, per unit p'b/2V) at alpha 0 (a file with iYsym solved as the same geometry without it,
`tests.avl_corpus.without_y_symmetry`, since AVL gives no Clp under iYsym): the file's own
values and the refined ones, the finest taken
as the converged reference, the difference between the two finest as its uncertainty.
"""

from __future__ import annotations

import csv
import re
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

CORPUS = sorted(p.name for p in HERE.glob("*.avl"))
#: The refinement: every Nspan times k, every Nchord NCHORD (AVL's limits: 5000 vortices, 500 strips).
LEVELS = (2, 4, 6)
NCHORD = 12
MAX_VORTICES = 3500  # AVL's limit is 5000; above 3500 a solve takes minutes on a busy machine


def naca4(code: str, n: int = 41, closed: bool = True) -> np.ndarray:
    """Contour of a NACA 4-digit section, trailing edge - upper - leading edge - lower - trailing
    edge, cosine-spaced (Abbott & von Doenhoff 6.4; the closed trailing edge's -0.1036)."""
    m, p, t = int(code[0]) / 100, int(code[1]) / 10, int(code[2:]) / 100
    x = 0.5 * (1 - np.cos(np.linspace(0, np.pi, n)))
    a4 = -0.1036 if closed else -0.1015
    yt = 5 * t * (0.2969 * np.sqrt(x) - 0.1260 * x - 0.3516 * x**2 + 0.2843 * x**3 + a4 * x**4)
    if m == 0:
        yc, th = np.zeros_like(x), np.zeros_like(x)
    else:
        yc = np.where(x < p, m / p**2 * (2 * p * x - x**2), m / (1 - p) ** 2 * ((1 - 2 * p) + 2 * p * x - x**2))
        th = np.arctan(np.where(x < p, 2 * m / p**2 * (p - x), 2 * m / (1 - p) ** 2 * (p - x)))
    up = np.column_stack([x - yt * np.sin(th), yc + yt * np.cos(th)])
    lo = np.column_stack([x + yt * np.sin(th), yc - yt * np.cos(th)])
    return np.vstack([up[::-1], lo[1:]])


def write_airfoils() -> None:
    for name, code, title in (
        ("naca4415.dat", "4415", "NACA 4415"),
        ("my foil.dat", "2410", "NACA 2410"),
    ):
        c = naca4(code)
        text = f"{title} (Abbott & von Doenhoff 6.4 formulas, closed trailing edge; tests/data/avl/make_data.py)\n"
        text += "".join(f"{x:9.6f} {z:9.6f}\n" for x, z in np.round(c, 6) + 0.0)
        (HERE / name).write_text(text, encoding="utf-8")
    # the nacelle: a 2 ft body whose side view is a NACA 0025 thickness form (diameter 0.5 ft)
    c = naca4("0025") * 2.0
    text = "Nacelle side view, NACA 0025 thickness form, 2 ft long (tests/data/avl/make_data.py)\n"
    text += "".join(f"{x:9.6f} {z:9.6f}\n" for x, z in np.round(c, 6) + 0.0)
    (HERE / "nacelle.dat").write_text(text, encoding="utf-8")


def refined(path: Path, k: int, nchord: int | None = None) -> str:
    """The file's text with every Nspan multiplied by ``k`` and every Nchord multiplied by ``k``
    (at most 50), or set to ``nchord``."""
    from tunnel.io.avl import parse_avl

    g = parse_avl(path)
    lines = path.read_text(encoding="utf-8").splitlines()

    def scale(line: int, positions: dict[int, int]) -> None:
        text = lines[line - 1]
        body, bang, comment = text.partition("!")
        words = re.split(r"(\s+|,)", body)
        idx = [i for i, w in enumerate(words) if w.strip() and w != ","]
        for pos, factor in positions.items():
            i = idx[pos]
            n = int(float(words[i]) + 0.001)
            words[i] = str(nchord if (pos == 0 and nchord) else min(n * factor, 50 if pos == 0 else 10**6))
        lines[line - 1] = "".join(words) + bang + comment

    for s in g.surfaces:
        scale(s.numbers_line, {0: k, 2: k} if s.given == 4 else {0: k})
        for sec in s.sections:
            if sec.given == 7:
                scale(sec.line, {5: k})
    return "\n".join(lines) + "\n"


def write_reference() -> None:
    from tests.avl_corpus import avl_derivatives

    rows = []
    for name in CORPUS:
        src = HERE / name
        row = {"file": name}
        own = avl_derivatives(src)
        row.update({f"avl_{k}": v for k, v in own.items()})
        levels = []
        with tempfile.TemporaryDirectory() as tmp:
            for f in HERE.iterdir():
                if f.suffix in (".dat", ".mass"):
                    shutil.copy(f, Path(tmp) / f.name)
            for k in LEVELS:
                if own["strips"] * k * NCHORD > MAX_VORTICES:
                    continue
                p = Path(tmp) / name
                p.write_text(refined(src, k, NCHORD), encoding="utf-8")
                try:
                    levels.append((k, avl_derivatives(p)))
                except RuntimeError as exc:
                    print(f"{name}: k {k}: {exc}")
        k, fine = levels[-1]
        coarse = levels[-2][1] if len(levels) > 1 else own
        row["refined_k"] = k
        for q in ("CL_alpha", "Cm_alpha", "Clp"):
            row[f"ref_{q}"] = fine[q]
            row[f"ref_{q}_spread"] = abs(fine[q] - coarse[q])
        rows.append(row)
        print(name, {q: round(row[f"ref_{q}"], 4) for q in ("CL_alpha", "Cm_alpha", "Clp")}, flush=True)
    import optvl

    with open(HERE / "reference.csv", "w", newline="", encoding="utf-8") as fh:
        fh.write(
            f"# AVL (optvl {optvl.__version__ if hasattr(optvl, '__version__') else '2.5.0'}) on each corpus "
            "file at alpha 0: avl_* as written; ref_* with every Nspan times refined_k and every Nchord "
            f"{NCHORD}, "
            "ref_*_spread the change from the next coarser level; written by tests/data/avl/make_data.py reference\n"
        )
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


if __name__ == "__main__":
    what = sys.argv[1] if len(sys.argv) > 1 else ""
    if what == "airfoils":
        write_airfoils()
    elif what == "reference":
        write_reference()
    else:
        sys.exit(__doc__)
