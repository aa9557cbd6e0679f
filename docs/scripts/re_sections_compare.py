"""Static comparison and Fig. 6 for the paper's sections and the tunnel-Re sections
(docs/validation.md section 11).

    python docs/scripts/re_sections_compare.py [--jobs N]

For each of the basic wing, the drooped wing and the complete configuration, and for each
section variant -- the paper's (``specimens/STEM.toml``, Report 824 values near Re 6e6), the
tunnel-Re smooth sections (``specimens/STEM_re.toml``) and the same with standard roughness (a
temporary copy with ``roughness = "standard"``) -- runs

    tunnel static SPECIMEN --alpha -10:40:1 --direction up
    tunnel roll-osc SPECIMEN                (the main job's rig: the paper's Fig. 6)

compares the static sweep with NASA TM-86309 Table III (`tunnel.results.comparison.compare`; the data
are the complete airplane's, so for the wing-alone specimens the figures say how far a wing
alone stands from the airplane), and prints the Markdown tables: RMS of CL, CD, Cm, the model's
CL_max and its angle, and the roll-damping curve ``Clp + Clbetadot sin alpha`` (``*`` marks an
unconverged step).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT.parent / "shared" / "reference" / "tunnel_static_aa1.csv"
STEMS = ("basic_wing", "drooped_wing", "yankee")
VARIANTS = ("paper", "re smooth", "re standard")


def _specimen(stem: str, variant: str) -> Path:
    if variant == "paper":
        return ROOT / "specimens" / f"{stem}.toml"
    p = ROOT / "specimens" / f"{stem}_re.toml"
    if variant == "re smooth":
        return p
    q = ROOT / "specimens" / f"_{stem}_re_standard.toml"  # beside it, so its tables resolve
    q.write_text(p.read_text().replace('roughness = "smooth"             #', 'roughness = "standard"           #'))
    return q


def _run(args, cwd=ROOT):
    subprocess.run([sys.executable, "-m", "tunnel", *args], cwd=cwd, check=True, capture_output=True)


def main() -> None:
    from tunnel.io.hdf5 import read_run
    from tunnel.io.tables import read_tunnel_csv
    from tunnel.results.comparison import compare

    ap = argparse.ArgumentParser()
    ap.add_argument("--jobs", type=int, default=2)
    jobs = ap.parse_args().jobs
    data = read_tunnel_csv(DATA)
    made = []
    with tempfile.TemporaryDirectory() as tmp:
        tasks = []
        for stem in STEMS:
            for v in VARIANTS:
                spec = _specimen(stem, v)
                if spec.name.startswith("_"):
                    made.append(spec)
                tag = f"{stem}-{v.replace(' ', '_')}"
                tasks.append(
                    (
                        "static",
                        spec,
                        Path(tmp) / f"{tag}-static.h5",
                        ["--alpha", "-10:40:1", "--direction", "up", "--no-png"],
                    )
                )
                tasks.append(("roll-osc", spec, Path(tmp) / f"{tag}-roll-osc.h5", ["--no-png"]))
        try:
            with ThreadPoolExecutor(jobs) as ex:
                list(ex.map(lambda t: _run([t[0], str(t[1]), *t[3], "--out", str(t[2])]), tasks))
        finally:
            for p in made:
                p.unlink()
        static, fig6 = {}, {}
        for stem in STEMS:
            for v in VARIANTS:
                tag = f"{stem}-{v.replace(' ', '_')}"
                run = read_run(Path(tmp) / f"{tag}-static.h5")
                res = compare(run, data, columns=["CL", "CD", "Cm"])
                cl = np.asarray(run.reduction["CL"])
                i = int(np.argmax(cl))
                static[stem, v] = (
                    res["CL"]["rms"],
                    res["CD"]["rms"],
                    res["Cm"]["rms"],
                    cl[i],
                    float(run.reduction["alpha_deg"][i]),
                )
                osc = read_run(Path(tmp) / f"{tag}-roll-osc.h5")
                conv = [bool(c.attrs.get("converged", True)) for c in osc.cases]
                fig6[stem, v] = (
                    np.asarray(osc.reduction["alpha_deg"]),
                    [
                        f"{x:+.3f}" + ("" if ok else "*")
                        for x, ok in zip(osc.reduction["Clp_plus_Clbetadot_sin_alpha"], conv)
                    ],
                )
    tunnel_clmax = float(np.nanmax(data["CL"]))
    print(f"Static, -10..40 deg up, against NASA TM-86309 Table III (tunnel CL_max {tunnel_clmax:.2f}):\n")
    print("| specimen | sections | CL RMS | CD RMS | Cm RMS | CL_max (at alpha) |")
    print("|---|---|---|---|---|---|")
    for stem in STEMS:
        for v in VARIANTS:
            a, b, c, m, at = static[stem, v]
            print(f"| {stem} | {v} | {a:.3f} | {b:.3f} | {c:.3f} | {m:.2f} ({at:.0f} deg) |")
    print("\nFig. 6, Clp + Clbetadot sin alpha (roll-osc, the main job's rig):\n")
    cols = [(s, v) for s in STEMS for v in VARIANTS]
    print("| alpha0 deg | " + " | ".join(f"{s} {v}" for s, v in cols) + " |")
    print("|---|" + "---|" * len(cols))
    alpha = fig6[cols[0]][0]
    for i, a in enumerate(alpha):
        print(f"| {a:.0f} | " + " | ".join(fig6[c][1][i] for c in cols) + " |")


if __name__ == "__main__":
    main()
