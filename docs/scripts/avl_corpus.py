"""The closing table of docs/notes/avl.md: each file of the AVL corpus (tests/data/avl/) imported,
solved, and its CL_alpha, Cm_alpha and Clp against AVL's converged values.

Run from the repository root: ``python docs/scripts/avl_corpus.py [--neuralfoil] [--core 0]``.
Each file is imported with thin-airfoil tables (AVL's own section model), and with
``--neuralfoil`` also with NeuralFoil's tables (the default of ``tunnel import avl``, at the
Reynolds number of 100 ft/s over Cref); the reference is tests/data/avl/reference.csv (AVL via
optvl on the file refined, tests/data/avl/make_data.py).  The tests
(tests/io/test_avl_corpus.py) check the same numbers against their bounds.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from tests.avl_corpus import copy_corpus, corpus_files, derivatives, import_thin, reference  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--neuralfoil", action="store_true", help="also import with NeuralFoil's tables")
    ap.add_argument("--core", type=float, default=None, help="fixed core radius [reference chords]; default auto")
    args = ap.parse_args()
    ref = reference()
    print(
        "| file | panels | imported [s] | solved | iterations (max) | solve [s] | CL_alpha /rad (AVL) | "
        "x_np - x_ref [Cref] (AVL) | Clp (AVL) |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        copy_corpus(work)
        for name in corpus_files():
            toml, spec, _, t_imp = import_thin(work / name)
            from tunnel.aero.geometry import discretize

            d = derivatives(spec, core_radius=args.core)
            r = ref[name]
            xnp, xnp_ref = -d["Cm_alpha"] / d["CL_alpha"], -r["ref_Cm_alpha"] / r["ref_CL_alpha"]
            print(
                f"| {name} | {discretize(spec).n_panels} | {t_imp:.1f} | {'yes' if d['converged'] else 'NO'} | "
                f"{d['iterations']} | {d['seconds']:.1f} | {d['CL_alpha']:.3f} ({r['ref_CL_alpha']:.3f}, "
                f"{100 * (d['CL_alpha'] / r['ref_CL_alpha'] - 1):+.1f} %) | {xnp:.3f} ({xnp_ref:.3f}, "
                f"{xnp - xnp_ref:+.3f}) | {d['Clp']:.3f} ({r['ref_Clp']:.3f}, "
                f"{100 * (d['Clp'] / r['ref_Clp'] - 1):+.1f} %) |",
                flush=True,
            )
        if args.neuralfoil:
            from tunnel.cli.imports import run_import_avl
            from tunnel.io.toml import load_specimen

            print()
            print("| file | imported with NeuralFoil tables [s] | tables | CL_alpha /rad | solved |")
            print("|---|---|---|---|---|")
            for name in corpus_files():
                out = io.StringIO()
                t0 = time.perf_counter()
                with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
                    code = run_import_avl(work / name, work / f"nf-{Path(name).stem}.toml", None, 100.0)
                t = time.perf_counter() - t0
                if code:
                    print(f"| {name} | refused: {out.getvalue().strip()} | | | |")
                    continue
                spec = load_specimen(work / f"nf-{Path(name).stem}.toml")
                d = derivatives(spec)
                print(
                    f"| {name} | {t:.1f} | {len(spec.sections)} | {d['CL_alpha']:.3f} | "
                    f"{'yes' if d['converged'] else 'NO'} ({d['iterations']} it) |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
