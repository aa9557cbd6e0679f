"""Static comparison of the complete airplane with and without the section moment
(docs/validation.md section 6).

    python docs/scripts/static_section_moment.py

Runs `tunnel static specimens/yankee.toml --alpha -10:40:1 --direction up` as
committed (``[loads] section_moment = false``) and with the section moment
included (a temporary copy of the specimen beside it, so that its section
tables resolve), compares both with NASA TM-86309 Table III
(`tunnel compare`), prints the two tables and writes the two figures to
docs/figures/.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT.parent / "shared" / "reference" / "tunnel_static_aa1.csv"


def _tunnel(*args: str) -> str:
    done = subprocess.run([sys.executable, "-m", "tunnel", *args], cwd=ROOT, check=True, capture_output=True, text=True)
    return done.stdout


def main() -> None:
    committed = ROOT / "specimens" / "yankee.toml"
    text = committed.read_text(encoding="utf-8")
    if "section_moment = false" not in text:
        raise SystemExit(f"{committed}: expected '[loads] section_moment = false'")
    variant = ROOT / "specimens" / "_yankee_section_moment.toml"
    variant.write_text(text.replace("section_moment = false", "section_moment = true"), encoding="utf-8")
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for spec, figure in (
                (committed, "yankee-static-vs-tunnel.png"),
                (variant, "yankee-static-vs-tunnel-section-moment.png"),
            ):
                out = Path(tmp) / f"{spec.stem}-static.h5"
                _tunnel("static", str(spec), "--alpha", "-10:40:1", "--direction", "up", "--out", str(out), "--no-png")
                print(f"== {spec.name}")
                print(_tunnel("compare", str(out), str(DATA), "--out", str(ROOT / "docs" / "figures" / figure)))
    finally:
        variant.unlink()


if __name__ == "__main__":
    main()
