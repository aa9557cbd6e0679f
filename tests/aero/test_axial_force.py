"""`[loads] axial_force`: the paper's drag, each panel's body-x force from a static table.

Reference: the definition itself (docs/theory.md section 13).  In a static test every panel
moves through the air at the airplane's angle of attack and dynamic pressure, so the panels'
shares add up to the table's axial force: CD cos(alpha) - CL sin(alpha) = CA(alpha) to
round-off, whatever the lift.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tunnel.aero.options import SolverOptions
from tunnel.config.rigs import rig_for
from tunnel.io.toml import InputError, load_specimen
from tunnel.rigs.runs import run_static

ROOT = Path(__file__).resolve().parents[2]


def specimen_with(tmp_path: Path, table: str | None) -> Path:
    text = (ROOT / "specimens/yankee.toml").read_text().replace('"sections/', f'"{ROOT}/specimens/sections/')
    if table is not None:
        (tmp_path / "axial.csv").write_text(table)
        text = text.replace("section_moment = false ", 'section_moment = false\naxial_force = "axial.csv"  ', 1)
    path = tmp_path / "yankee.toml"
    path.write_text(text)
    return path


TABLE = "# source: a test table\nalpha_deg,CA\n-20,0.08\n0,0.03\n10,-0.02\n25,0.05\n45,0.3\n"


def test_static_axial_force_is_the_table(tmp_path):
    spec = load_specimen(specimen_with(tmp_path, TABLE))
    assert spec.axial_force is not None and spec.axial_force.path == "axial.csv"
    alpha = [-10.0, 0.0, 5.0, 12.0, 20.0, 30.0]
    rig = rig_for("static", {"alpha_deg": alpha, "direction": "up"})
    run = run_static(spec, rig, SolverOptions())
    red = run.reduction
    a = np.radians(red["alpha_deg"])
    ca = red["CD"] * np.cos(a) - red["CL"] * np.sin(a)
    # round-off of sums over 19 panels of forces of order q S
    np.testing.assert_allclose(
        ca, np.interp(red["alpha_deg"], [-20, 0, 10, 25, 45], [0.08, 0.03, -0.02, 0.05, 0.3]), atol=1e-12
    )
    assert run.rig["drag"] == "axial force table" and run.rig["axial_force_table"] == "axial.csv"
    assert len(run.rig["axial_force_sha256"]) == 64
    # the lift is the lifting line's: the same circulation as with the section drag
    (tmp_path / "plain").mkdir()
    plain = run_static(load_specimen(specimen_with(tmp_path / "plain", None)), rig, SolverOptions())
    np.testing.assert_array_equal(
        np.array([c.panels["gamma"] for c in run.cases]), np.array([c.panels["gamma"] for c in plain.cases])
    )
    assert "drag" not in plain.rig


@pytest.mark.parametrize(
    "table, message",
    [
        ("# source: x\nalpha_deg,CD\n0,0.1\n10,0.2\n", "no CA column"),
        ("# source: x\nalpha_deg,CA\n0,0.1\n-5,0.2\n", "alpha_deg: must increase strictly"),
        ("alpha_deg,CA\n0,0.1\n5,0.2\n", "no '# source:' comment line"),
    ],
)
def test_bad_axial_table_names_the_key(tmp_path, table, message):
    with pytest.raises(InputError) as info:
        load_specimen(specimen_with(tmp_path, table))
    text = str(info.value)
    assert "loads.axial_force" in text and message in text, text
