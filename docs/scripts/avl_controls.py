"""The control-derivative table of docs/notes/avl.md: AVL CONTROL lines imported, deflected, and
their derivatives against AVL's on the same file.

Run from the repository root: ``python docs/scripts/avl_controls.py`` (needs optvl, the ``avl``
extra; about two minutes, most of it AVL's lattice at Nchord 48).  The files: the AR 8 wing with
a flap, an aileron and a fin with a rudder of tests/io/test_avl_controls.py at Nchord 12, 24 and
48 (AVL's chordwise convergence), and tests/data/avl/tail_fin.avl as written.  Each is imported
with thin-airfoil tables (AVL's section model); the tunnel's derivatives are central differences
of the static rig at alpha 0 and deflections -1, +1 deg, per degree.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from tests.avl_corpus import CORPUS, copy_corpus, import_thin  # noqa: E402
from tests.avl_oracle import avl  # noqa: E402
from tests.io.test_avl_controls import FILE  # noqa: E402

#: The derivatives shown per control: (coefficient, control).
SHOWN = {"flap": ("CL", "Cm"), "aileron": ("Cl", "Cn"), "elevator": ("CL", "Cm"), "rudder": ("Cn", "Cl")}


def rates(spec, names) -> dict[tuple[str, str], float]:
    from tunnel.aero.options import SolverOptions
    from tunnel.rigs.runs import StaticParameters, run_static

    out = {}
    for name in names:
        r = {}
        for deg in (-1.0, 1.0):
            rec = run_static(
                spec,
                StaticParameters(
                    alpha_deg=np.array([0.0]), velocity=100.0, density=0.002377, direction="up", controls={name: deg}
                ),
                SolverOptions(),
            )
            if not all(bool(c.attrs["converged"]) for c in rec.cases):
                raise SystemExit(f"{name}: not converged")
            r[deg] = rec.reduction
        for q in SHOWN[name]:
            out[(name, q)] = 0.5 * float(r[1.0][q][0] - r[-1.0][q][0])
    return out


def main() -> None:
    print("| file | Nchord (AVL) | derivative /deg | tunnel | AVL | tunnel / AVL |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        copy_corpus(work)
        cases = []
        for nc in (12, 24, 48):
            p = work / f"controls_nc{nc}.avl"
            p.write_text(FILE.format(nc=nc))
            cases.append((p, "test_avl_controls wing + fin", nc))
        cases.append((work / "tail_fin.avl", "tail_fin.avl", 8))
        assert (CORPUS / "tail_fin.avl").is_file()
        for path, label, nc in cases:
            _, spec, _, _ = import_thin(path)
            ours = rates(spec, spec.control_names)
            ref = avl(path, timeout=600.0)["control_derivatives"]
            for (name, q), v in ours.items():
                a = ref[f"d{q}/d{name}"]
                print(f"| {label} | {nc} | {q}_{name} | {v:.5f} | {a:.5f} | {v / a:.3f} |")


if __name__ == "__main__":
    main()
