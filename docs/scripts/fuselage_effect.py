"""What the fuselage changes (docs/validation.md section 12).

    python docs/scripts/fuselage_effect.py

For specimens/yankee_re.toml (tunnel-Re sections, no fuselage, no section moment),
the same with the section moment, and specimens/yankee_fuselage.toml (the same plus the
slender-body fuselage, section moment kept): the static sweep -10..40 deg against NASA TM-86309
Table III (RMS of CL, CD, Cm; CL_max; Cm at 0 deg and the slope dCm/dalpha from -4 to 4 deg),
the roll-damping curve of the main job's rig (Fig. 6), and the trim and modes at 130 ft/s,
3000 ft (`tunnel modes`).  Then the static sweep and the modes with every radius of the fuselage
10 % smaller and 10 % larger (temporary copies of the specimen), since the radii are stated
assumptions (the specimen's comments).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT.parent / "shared" / "reference" / "tunnel_static_aa1.csv"


def _tunnel(*args) -> str:
    return subprocess.run(
        [sys.executable, "-m", "tunnel", *args], cwd=ROOT, check=True, capture_output=True, text=True
    ).stdout


def main() -> None:
    from tunnel.io.hdf5 import read_run
    from tunnel.io.tables import read_tunnel_csv
    from tunnel.results.comparison import compare

    data = read_tunnel_csv(DATA)
    base = ROOT / "specimens" / "yankee_re.toml"
    with_cm = ROOT / "specimens" / "_yankee_re_section_moment.toml"
    with_cm.write_text(base.read_text().replace("section_moment = false", "section_moment = true"))
    specs = {
        "no fuselage": base,
        "no fuselage, section moment": with_cm,
        "fuselage, section moment": ROOT / "specimens" / "yankee_fuselage.toml",
    }
    fus = ROOT / "specimens" / "yankee_fuselage.toml"
    scaled = {}
    for f in (0.9, 1.1):
        text = fus.read_text()
        line = next(x for x in text.splitlines() if x.startswith("radii"))
        values = [float(v) for v in line.split("[")[1].split("]")[0].split(",")]
        q = ROOT / "specimens" / f"_yankee_fuselage_radii_x{f:.1f}.toml"
        q.write_text(text.replace(line, "radii = [" + ", ".join(f"{v * f:.4f}" for v in values) + "]"))
        scaled[f"fuselage, radii x {f:.1f}"] = q
    rows, fig6, modes = {}, {}, {}
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for label, spec in {**specs, **scaled}.items():
                st = Path(tmp) / f"{spec.stem}-static.h5"
                _tunnel("static", str(spec), "--alpha", "-10:40:1", "--direction", "up", "--out", str(st), "--no-png")
                run = read_run(st)
                res = compare(run, data, columns=["CL", "CD", "Cm"])
                a = np.asarray(run.reduction["alpha_deg"])
                cl, cm = np.asarray(run.reduction["CL"]), np.asarray(run.reduction["Cm"])
                lin = (a >= -4) & (a <= 4)
                rows[label] = (
                    res["CL"]["rms"],
                    res["CD"]["rms"],
                    res["Cm"]["rms"],
                    cl.max(),
                    a[np.argmax(cl)],
                    float(cm[a == 0][0]),
                    float(np.polyfit(a[lin], cm[lin], 1)[0]),
                )
                if label in scaled:
                    modes[label] = _tunnel("modes", str(spec), "--velocity", "130", "--altitude", "3000")
                    continue
                ro = Path(tmp) / f"{spec.stem}-roll-osc.h5"
                _tunnel("roll-osc", str(spec), "--out", str(ro), "--no-png")
                osc = read_run(ro)
                fig6[label] = (
                    np.asarray(osc.reduction["alpha_deg"]),
                    [
                        f"{x:+.3f}" + ("" if c.attrs.get("converged", True) else "*")
                        for x, c in zip(osc.reduction["Clp_plus_Clbetadot_sin_alpha"], osc.cases)
                    ],
                )
                try:
                    modes[label] = _tunnel("modes", str(spec), "--velocity", "130", "--altitude", "3000")
                except subprocess.CalledProcessError as exc:
                    modes[label] = f"modes failed: {exc.stderr.strip().splitlines()[-1] if exc.stderr else exc}"
    finally:
        with_cm.unlink()
        for q in scaled.values():
            q.unlink()
    print("| configuration | CL RMS | CD RMS | Cm RMS | CL_max (at) | Cm(0) | dCm/dalpha per deg |")
    print("|---|---|---|---|---|---|---|")
    for k, (a, b, c, m, at, cm0, slope) in rows.items():
        print(f"| {k} | {a:.3f} | {b:.3f} | {c:.3f} | {m:.2f} ({at:.0f} deg) | {cm0:+.3f} | {slope:+.4f} |")
    data_lin = data[(data["alpha_deg"] >= -4) & (data["alpha_deg"] <= 4)]
    if len(data_lin) >= 2:
        print(
            "\ntunnel data dCm/dalpha (-4..4 deg): "
            f"{np.polyfit(data_lin['alpha_deg'], data_lin['Cm'], 1)[0]:+.4f} per deg"
        )
    print("\n| alpha0 deg | " + " | ".join(fig6) + " |")
    print("|---|" + "---|" * len(fig6))
    alpha = next(iter(fig6.values()))[0]
    for i, a in enumerate(alpha):
        print(f"| {a:.0f} | " + " | ".join(v[1][i] for v in fig6.values()) + " |")
    for k, text in modes.items():
        print(f"\n== modes at 130 ft/s, 3000 ft: {k}\n{text}")


if __name__ == "__main__":
    main()
