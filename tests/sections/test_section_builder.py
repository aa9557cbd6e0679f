"""The section-table builder (tunnel.sections.builder) and ``tunnel sections build``.

References: NACA Report 824 summary values (Abbott, von Doenhoff & Stivers, 1945); Viterna &
Corrigan, NASA CP-2230, 1981.  NeuralFoil (PyPI ``neuralfoil``, trained on XFOIL) is the
third input kind; its attached-range lift slope and zero-lift angle are checked against Report
824 with the issue's tolerances (5 %, 0.5 deg), its cl_max is only recorded (XFOIL over-predicts
it).
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import ROOT
from tunnel.io.section_recipe import build_from_recipe
from tunnel.sections.builder import build_from_airfoil, build_from_polar, cap_stall, viterna_cd_max, viterna_corrigan
from tunnel.sections.files import read_section_csv

TABLE_DIR = ROOT / "specimens" / "sections"

# a smooth made-up polar (points every 1.5 deg, so not all on the table's 1-deg grid)
_A = np.arange(-17.0, 16.5, 1.5)
_CL = 1.45 * np.tanh(0.11 * (_A + 2.0) / 1.45) - 0.002 * np.maximum(_A - 12.0, 0.0) ** 3
_CD = 0.007 + 0.0002 * (_A + 2.0) ** 2
_CM = -0.05 + 0.0005 * _A


def _slope(v, alpha):
    """Central differences per degree at interior points."""
    return (v[2:] - v[:-2]) / (alpha[2:] - alpha[:-2])


def test_polar_table_reproduces_the_polar_and_viterna_beyond_the_blend():
    """Inside the polar: the PCHIP through its points (exact at the points on the grid); beyond
    the blend: exactly Viterna-Corrigan started at the polar's end (the formulas of sections.md)."""
    t = build_from_polar(_A, _CL, _CD, _CM, polar_source="test polar")
    on = np.isin(t.alpha_deg, _A)
    k = np.isin(_A, t.alpha_deg)
    np.testing.assert_allclose(t.cl[on], _CL[k], rtol=0, atol=1e-14)
    np.testing.assert_allclose(t.cd[on], _CD[k], rtol=0, atol=1e-14)
    a_s = _A[-1]
    far = (t.alpha_deg >= a_s + 5.0) & (t.alpha_deg <= 90.0)
    cl_ref, cd_ref = viterna_corrigan(t.alpha_deg[far], a_s, _CL[-1], _CD[-1], viterna_cd_max())
    np.testing.assert_allclose(t.cl[far], cl_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(t.cd[far], cd_ref, rtol=0, atol=1e-12)
    assert t.cl[0] == t.cl[-1] == 0.0 and t.cd[0] == t.cd[-1] and t.cm[0] == t.cm[-1]
    assert t.inputs["polar_alpha_max"] == a_s and "test polar" in "\n".join(t.header_lines)


def test_polar_blend_is_c1():
    """C1 at both ends of the blend: on a fine grid of the same construction, the slope just
    before and just after each join differ by O(h) only.  Built with a 0.5-deg polar end so
    that the joins fall between 1-deg table points, checked through the pieces' formulas."""
    from tunnel.sections.builder import PolarSide

    side = PolarSide(
        t_s=15.0, cl_s=1.4, dcl_s=-0.03, cd_s=0.03, dcd_s=0.004, cm_s=-0.05, dcm_s=-0.002, blend=5.0, cd_max=2.01
    )
    h = 1e-6
    for join in (15.0, 20.0):
        t = np.array([join - 2 * h, join - h, join, join + h, join + 2 * h])
        cl, cd, cm = side.forward(np.maximum(t, 15.0))
        if join == 15.0:  # left of the start: the polar's tangent line
            lin = {"cl": 1.4 + -0.03 * (t - 15.0), "cd": 0.03 + 0.004 * (t - 15.0), "cm": -0.05 - 0.002 * (t - 15.0)}
            for key, v in (("cl", cl), ("cd", cd), ("cm", cm)):
                v = np.where(t < 15.0, lin[key], v)
                left, right = (v[1] - v[0]) / h, (v[4] - v[3]) / h
                assert abs(left - right) < 1e-4, (key, join, left, right)
        else:
            for v in (cl, cd, cm):
                left, right = (v[1] - v[0]) / h, (v[4] - v[3]) / h
                assert abs(left - right) < 1e-4, (join, left, right)


def test_polar_input_errors():
    with pytest.raises(ValueError, match="increase"):
        build_from_polar(_A[::-1], _CL, _CD, _CM)
    with pytest.raises(ValueError, match="negative side"):  # does not reach below zero lift
        build_from_polar(_A[_A > 0], _CL[_A > 0], _CD[_A > 0], _CM[_A > 0])
    with pytest.raises(ValueError, match="at least 4"):
        build_from_polar(_A[:3], _CL[:3], _CD[:3], _CM[:3])


def test_cap_stall_moves_the_extreme_and_stays_monotone_and_c1():
    """cap_stall: the extreme becomes exactly the measured value at the measured angle; the
    rising branch stays increasing; below the remap start nothing changes."""
    a = np.arange(-10.0, 22.01, 0.25)
    cl = 1.8 * np.sin(np.radians(5.2 * (a + 3.0)))  # extreme 1.8 at a = 14.3 deg
    a2, cl2, done = cap_stall(a, cl, cl_max=1.6, alpha_cl_max=12.0)
    i = int(np.argmax(cl2))
    assert cl2[i] == pytest.approx(1.6, abs=1e-12) and a2[i] == pytest.approx(12.0, abs=0.3)
    assert np.all(np.diff(a2) > 0)
    rising = a2 <= a2[i]
    assert np.all(np.diff(cl2[rising]) > 0)
    low = cl < done["cl_remap_from"]
    below = a < done["alpha_remap_from"]
    np.testing.assert_array_equal(cl2[low], cl[low])
    np.testing.assert_array_equal(a2[below], a[below])
    # C1: the remapped curve's slope on either side of the remap start matches
    j = int(np.searchsorted(cl2[rising], done["cl_remap_from"]))
    s = np.diff(cl2[rising]) / np.diff(a2[rising])
    assert abs(s[j] - s[j - 1]) < 0.01
    with pytest.raises(ValueError, match="too far"):
        cap_stall(a, cl, cl_max=0.5)


@pytest.mark.parametrize(
    "airfoil, slope, alpha_l0, cl_max",
    [
        ("64(2)-415", 0.115, -2.8, 1.65),  # Report 824 row (sections.md)
        ("64(2)-015", 0.112, 0.0, 1.48),
    ],
)
def test_neuralfoil_tables_reproduce_report_824_attached_range(airfoil, slope, alpha_l0, cl_max):
    """NeuralFoil at Re 6e6 (Report 824's summary values are usually quoted near Re 6e6): lift
    slope within 5 % and zero-lift angle within 0.5 deg (the issue's tolerances), from a
    least-squares line through the table's 1-deg points from -4 to 4 deg (inside every section's
    linear range in sections.md).  The distance of cl_max from Report 824's is recorded in the
    header (XFOIL, NeuralFoil's teacher, over-predicts it)."""
    t = build_from_airfoil(
        airfoil,
        6e6,
        reference_cl_max=cl_max,
        sources={"reynolds": "Report 824 summaries near Re 6e6", "reference_cl_max": "Report 824 (sections.md)"},
    )
    i = (t.alpha_deg >= -4) & (t.alpha_deg <= 4)
    p = np.polyfit(t.alpha_deg[i], t.cl[i], 1)
    assert p[0] == pytest.approx(slope, rel=0.05)
    assert abs(-p[1] / p[0] - alpha_l0) < 0.5
    line = next(x for x in t.header_lines if "from the reference cl_max" in x)
    assert f"{t.inputs['cl_max'] - cl_max:+.4g}" in line
    assert any("NeuralFoil" in x and "xlarge" in x for x in t.header_lines)
    s = read_section_csv.__globals__["_make_section"]("x", t.alpha_deg, t.cl, t.cd, t.cm, "source: t")
    assert s.alpha_stall_pos > 0


def _recipe(tmp_path, text, name="r.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _run(*args, cwd):
    """The real command line, in a subprocess (used once: exit code and stderr end to end)."""
    return subprocess.run([sys.executable, "-m", "tunnel", *args], capture_output=True, text=True, cwd=cwd)


def _build(recipe, capsys):
    """``tunnel sections build RECIPE`` in-process: (exit code, stderr lines)."""
    from tunnel.cli.sections import run_build

    code = run_build(Path(recipe))
    return code, capsys.readouterr().err.strip().splitlines()


def test_cli_summary_recipe_reproduces_todays_wing_table(tmp_path, capsys):
    """(a) summary values: today's wing inputs in a recipe give today's table, data rows bit for bit."""
    r = _recipe(
        tmp_path,
        """method = "summary"
output = "wing.csv"
[inputs]
alpha_l0 = -2.8
cl_alpha = 0.115
alpha_linear_end = 8.0
alpha_cl_max = 15.0
cl_max = 1.65
cm_ac = -0.070
cd_min = 0.008
stall_drop_deg = 4.0
[sources]
cl_max = "NACA Report 824 (sections.md)"
""",
    )
    code, err = _build(r, capsys)
    assert code == 0, err
    assert (tmp_path / "wing.png").stat().st_size > 10_000
    new = [x for x in (tmp_path / "wing.csv").read_text().splitlines() if not x.startswith("#")]
    old = [x for x in (TABLE_DIR / "naca_64_2-415.csv").read_text().splitlines() if not x.startswith("#")]
    assert new == old
    assert "NACA Report 824 (sections.md)" in (tmp_path / "wing.csv").read_text()


def test_cli_polar_and_airfoil_recipes(tmp_path, capsys):
    """(b) a polar CSV and (c) a NACA designation + Re through NeuralFoil, with a stall cap:
    each writes a table that the specimen reader accepts, and its figure."""
    rows = "\n".join(f"{a:g},{c:.6f},{d:.6f},{m:.6f}" for a, c, d, m in zip(_A, _CL, _CD, _CM))
    (tmp_path / "polar.csv").write_text("# a made-up polar\nalpha_deg,cl,cd,cm\n" + rows + "\n")
    p = _recipe(tmp_path, 'method = "polar"\n[inputs]\nfile = "polar.csv"\n[sources]\nfile = "a test"\n', "p.toml")
    a = _recipe(
        tmp_path,
        """method = "airfoil"
[inputs]
airfoil = "64(2)-415"
reynolds = 2.6e6
cl_max = 1.55
[sources]
reynolds = "test"
cl_max = "test cap"
""",
        "a.toml",
    )
    for recipe in (p, a):
        code, err = _build(recipe, capsys)
        assert code == 0, err
        csv = recipe.with_suffix(".csv")
        s = read_section_csv(csv, "x")
        assert recipe.with_suffix(".png").stat().st_size > 10_000
        assert "source" in s.source
    text = a.with_suffix(".csv").read_text()
    assert "CAPPED" in text and "test cap" in text
    s = read_section_csv(a.with_suffix(".csv"), "x")
    # the capped polar peaks at exactly 1.55 at NeuralFoil's 19.5 deg; the 1-deg table samples
    # the rounded top up to 0.5 deg away (curvature ~0.0015/deg^2 there): within 2e-3
    assert float(np.max(s.cl[np.abs(s.alpha) < 0.8])) == pytest.approx(1.55, abs=2e-3)
    assert "a test" in p.with_suffix(".csv").read_text()


@pytest.mark.parametrize(
    "text, match",
    [
        ('method = "sketch"\n', "method: expected"),
        ('method = "summary"\n[inputs]\nalpha_l0 = -2.8\n', "inputs.cl_alpha: missing key"),
        ('method = "summary"\n[inputs]\ncl_maximum = 1\n', "inputs.cl_maximum: unknown input"),
        ('method = "polar"\n[inputs]\nfile = "none.csv"\n[sources]\nfile = "x"\n', "inputs.file: none.csv"),
        ('method = "polar"\n[inputs]\nfile = "none.csv"\n', "sources.file: missing"),
        ('method = "airfoil"\n[inputs]\nairfoil = "no-such-foil"\nreynolds = 1e6\n', "inputs.airfoil"),
        ("method = [\n", "TOML syntax"),
    ],
)
def test_cli_bad_recipe_one_line_exit_2_nothing_written(tmp_path, capsys, text, match):
    r = _recipe(tmp_path, text)
    code, lines = _build(r, capsys)
    assert code == 2
    assert len(lines) == 1 and match in lines[0] and str(r) in lines[0], lines
    assert not list(tmp_path.glob("*.csv")) and not list(tmp_path.glob("*.png"))


def test_cli_bad_recipe_through_the_command_line(tmp_path):
    """The installed command: exit code 2, one line on stderr, no traceback."""
    r = _recipe(tmp_path, 'method = "sketch"\n')
    out = _run("sections", "build", str(r), cwd=tmp_path)
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert out.stderr.strip().splitlines() == [
        f"error: {r}: method: expected 'summary', 'polar' or 'airfoil' (got 'sketch')"
    ]


def test_recipe_builder_api_matches_cli_inputs(tmp_path):
    r = _recipe(
        tmp_path,
        'method = "summary"\naspect_ratio = 6.1\n[inputs]\nalpha_l0 = 0\ncl_alpha = 0.11\n'
        "alpha_linear_end = 10\nalpha_cl_max = 14\ncl_max = 1.4\ncm_ac = 0\ncd_min = 0.008\n"
        "stall_drop_deg = 4\n",
    )
    t, out = build_from_recipe(r)
    assert out == tmp_path / "r.csv"
    assert t.cd[180 + 90] == pytest.approx(1.11 + 0.018 * 6.1)
    assert math.isclose(t.cl.max(), 1.4)
