"""Round trips of `tunnel sections infer`: static curves made by the model with the committed
AA-1 tables, inferred from a different prior, compared with the committed tables.

    python docs/scripts/infer_study.py [--specimen specimens/yankee.toml] [--surface wing --surface tail]
        [--stall-model paper] [--separation static] [--noise SEED] [--out DIR]

The data are the model's static sweep at NASA TM-86309 Table III's angles (-10..40 deg) with
the specimen's own (committed) tables; the prior of each unknown section is the NeuralFoil
table of the same section at Re 2.6e6 (specimens/sections/re/, smooth), the tail's the
64(1)-012.  With ``--noise SEED`` the data get Gaussian noise at the repeatability of
`tunnel.rigs.inference.InferenceSettings.sigma_data`.  Prints, per section and per range of
the section's angle (attached -8..12, through the stall 12..25, far past it 25..45 deg),
the largest error of the inferred and of the prior table where the data determine the
function, the share of those knots whose error lies within the 2-sigma band, and the time
of the inference.  docs/notes/infer.md records the runs.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from tunnel.aero.options import SolverOptions  # noqa: E402
from tunnel.config.rigs import rig_for  # noqa: E402
from tunnel.io.toml import load_specimen  # noqa: E402
from tunnel.rigs.inference import InferenceSettings, SweepData, infer_sections, table_grid  # noqa: E402
from tunnel.rigs.runs import run_static  # noqa: E402

TM_ANGLES = [-10, -5, 0, 5, 10, 12, 14, 16, 18, 20, 25, 30, 35, 40]
PRIORS = {
    "sections/naca_64_2-415.csv": "sections/re/naca_64_2-415_re2.6e6_smooth.csv",
    "sections/naca_65_1-012.csv": "sections/re/naca_64_1-012_re2.6e6_smooth.csv",
    "sections/naca_64_2-415_drooped.csv": "sections/re/naca_64_2-415_drooped_re2.6e6_smooth.csv",
}
RANGES = (("attached", -8.0, 12.0), ("through the stall", 12.0, 25.0), ("far past it", 25.0, 45.0))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--specimen", default="specimens/yankee.toml")
    p.add_argument("--surface", action="append", default=None)
    p.add_argument("--stall-model", default="paper")
    p.add_argument("--separation", default="static")
    p.add_argument("--noise", type=int, default=None)
    args = p.parse_args(argv)
    surfaces = args.surface or ["wing", "tail"]
    truth_path = ROOT / args.specimen
    options = SolverOptions(stall_model=args.stall_model, separation=args.separation)
    V, rho = 103.0, 0.002377
    truth = load_specimen(truth_path)
    rig = rig_for("static", {"alpha_deg": TM_ANGLES, "direction": "up", "velocity": V, "density": rho})
    t0 = time.perf_counter()
    red = run_static(truth, rig, options).reduction
    values = {k: np.asarray(red[k], dtype=float).copy() for k in ("CL", "CD", "Cm")}
    settings = InferenceSettings()
    if args.noise is not None:
        rng = np.random.default_rng(args.noise)
        for k in values:
            values[k] += settings.sigma_data[k] * rng.standard_normal(values[k].size)
    with tempfile.TemporaryDirectory() as tmp:
        text = truth_path.read_text()
        for committed, prior in PRIORS.items():
            if committed in text:
                name = Path(prior).name
                shutil.copy(truth_path.parent / prior, Path(tmp) / name)
                text = text.replace(f'"{committed}"', f'"{name}"')
        (Path(tmp) / "prior.toml").write_text(text)
        prior_spec = load_specimen(Path(tmp) / "prior.toml")
        t1 = time.perf_counter()
        result = infer_sections(
            prior_spec,
            [SweepData("up", np.array(TM_ANGLES, float), values)],
            surfaces,
            options,
            velocity=V,
            density=rho,
            settings=settings,
            progress=lambda e: (
                print(
                    f"  {e['kind']} {e['iteration']}: objective {e['objective']:.4g}, "
                    + ", ".join(f"{k} {v:.4f}" for k, v in e["rms"].items()),
                    flush=True,
                )
                if e["kind"] == "sweep"
                else None
            ),
        )
        seconds = time.perf_counter() - t1
    print(
        f"{args.specimen}, {args.stall_model} + {args.separation}, surfaces {', '.join(surfaces)}, "
        f"noise {args.noise}: converged {result.converged} in {result.iterations} sweeps, {seconds:.0f} s "
        f"(data {t1 - t0:.0f} s)"
    )
    for k, v in result.reproduction.items():
        print(f"  {k}: RMS {v['rms']:.4f} (prior {result.prior_reproduction[k]['rms']:.4f})")
    for u in result.unknowns:
        true = table_grid(truth.sections[u.section])[u.function]
        band = result.band[u.section][u.function]
        a = band["alpha_deg"]
        idx = np.searchsorted(result.tables[u.section]["alpha_deg"], a)
        err = np.abs(result.tables[u.section][u.function][idx] - true[idx])
        perr = np.abs(result.prior[u.section][u.function][idx] - true[idx])
        for label, lo, hi in RANGES:
            m = (a >= lo) & (a <= hi)
            d = m & band["determined"]
            inside = np.mean(err[d] <= 2 * band["sigma"][d]) if d.any() else float("nan")
            e_d = err[d].max() if d.any() else float("nan")
            p_d = perr[d].max() if d.any() else float("nan")
            print(
                f"  {u.section} {u.function} {label} ({lo:g}..{hi:g}): determined at {d.sum()}/{m.sum()} knots; "
                f"largest error {e_d:.4f} (prior {p_d:.4f}); "
                f"within 2 sigma {inside:.0%}; all knots: {err[m].max():.4f} (prior {perr[m].max():.4f})"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
