"""Reynolds-number-indexed sections (tunnel.sections.reynolds.ReynoldsSection, specimen ``tables``).

Interpolation is linear in ln(Re) between neighbouring tables, per coefficient and knot:
exact (the table itself) at a tabulated Re, monotone between, the nearest table outside.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import ROOT
from tunnel.io.toml import InputError, load_specimen
from tunnel.sections.builder import build_section_table
from tunnel.sections.files import section_from_table, write_section_csv
from tunnel.sections.reynolds import ReynoldsSection, panel_sections


def _table(cl_max, alpha_cl_max, cd_min):
    return build_section_table(
        alpha_l0=-2.0,
        cl_alpha=0.105,
        alpha_linear_end=8.0,
        alpha_cl_max=alpha_cl_max,
        cl_max=cl_max,
        cm_ac=-0.06,
        cd_min=cd_min,
        stall_drop_deg=4.0,
        title="a test table",
    )


TABLES = {1.0e6: _table(1.35, 13.0, 0.010), 3.0e6: _table(1.50, 14.0, 0.008), 9.0e6: _table(1.62, 15.0, 0.006)}


@pytest.fixture(scope="module")
def rsec():
    secs = [section_from_table(t, t.header_lines, f"t{i}") for i, t in enumerate(TABLES.values())]
    return ReynoldsSection("wing", list(TABLES), secs, [f"re{r:g}.csv" for r in TABLES])


def test_exact_at_tabulated_reynolds_numbers(rsec):
    for re, sec in zip(rsec.reynolds, rsec.tables):
        got, label = rsec.at(re)
        assert got is sec and "outside" not in label


def test_monotone_between_and_nearest_outside(rsec):
    res = np.geomspace(1.0e6, 9.0e6, 41)
    stack = {k: np.array([getattr(rsec.at(r)[0], k) for r in res]) for k in ("cl", "cd", "cm")}
    for k, v in stack.items():
        for lo, hi in ((0, 20), (20, 40)):  # each interval between two tables
            d = np.diff(v[lo : hi + 1], axis=0)
            # per knot, all steps of one sign (or zero): monotone in Re
            assert np.all((d >= -1e-15).all(axis=0) | (d <= 1e-15).all(axis=0)), k
    mid, label = rsec.at(math.sqrt(1.0e6 * 3.0e6))  # halfway in ln Re
    np.testing.assert_allclose(mid.cl, 0.5 * (rsec.tables[0].cl + rsec.tables[1].cl), rtol=0, atol=1e-15)
    assert "0.5000" in label
    low, label = rsec.at(2.0e5)
    assert low is rsec.tables[0] and "outside" in label
    assert rsec.at(5.0e7)[0] is rsec.tables[-1]


def test_panel_sections_take_each_panel_at_its_reynolds_number(rsec):
    """Panels of different chords get the section at Re = V c / nu; plain sections are untouched;
    equal chords share one interpolated section."""
    plain = rsec.tables[1]
    chord = np.array([2.0, 4.0, 4.0, 2.0, 1.0])
    index = np.array([0, 0, 0, 0, 1])
    nu = 1.6e-4
    out = panel_sections({"wing": rsec, "tail": plain}, ("wing", "tail"), index, chord, 120.0, nu)
    secs, new_index, names, reynolds, labels = out
    np.testing.assert_allclose(reynolds, 120.0 * chord / nu)
    assert new_index[1] == new_index[2] and new_index[0] == new_index[3] and len(secs) == 3
    assert secs[new_index[4]] is plain and labels[4] == "tail"
    expect, _ = rsec.at(120.0 * 4.0 / nu)
    assert np.array_equal(secs[new_index[1]].cl, expect.cl)
    assert panel_sections({"tail": plain}, ("tail",), np.array([0]), np.array([1.0]), 100.0, nu) is None


def _specimen(tmp_path, tables_toml: str, extra: str = "") -> Path:
    for re, t in TABLES.items():
        write_section_csv(tmp_path / f"re{re:g}.csv", t, t.header_lines)
    text = (ROOT / "specimens" / "basic_wing.toml").read_text()
    text = text.replace(
        'table = "sections/naca_64_2-415.csv"   # NACA 64(2)-415, the paper\'s Fig. 3', tables_toml + extra
    )
    p = tmp_path / "w.toml"
    p.write_text(text)
    return p


GOOD = (
    'tables = [{ reynolds = 1.0e6, table = "re1e+06.csv" }, { reynolds = 9.0e6, table = "re9e+06.csv" }, '
    '{ reynolds = 3.0e6, table = "re3e+06.csv" }]'
)


def test_specimen_tables_are_read_sorted_by_reynolds(tmp_path):
    spec = load_specimen(_specimen(tmp_path, GOOD))
    sec = spec.sections["naca_64_2_415"]
    assert isinstance(sec, ReynoldsSection) and sec.reynolds == (1.0e6, 3.0e6, 9.0e6)
    assert sec.labels == ("re1e+06.csv", "re3e+06.csv", "re9e+06.csv") and sec.roughness == "smooth"


@pytest.mark.parametrize(
    "tables, extra, key",
    [
        ("tables = []", "", "sections.naca_64_2_415.tables"),
        ('tables = [{ reynolds = 1.0e6, table = "re1e+06.csv" }]\ntable = "re1e+06.csv"', "", "sections.naca_64_2_415"),
        ('tables = [{ reynolds = -1.0, table = "re1e+06.csv" }]', "", "sections.naca_64_2_415.tables[0].reynolds"),
        ('tables = [{ reynolds = 1.0e6, table = "nope.csv" }]', "", "sections.naca_64_2_415.tables[0].table"),
        (
            'tables = [{ reynolds = 1.0e6, table = "re1e+06.csv" }, { reynolds = 1.0e6, table = "re3e+06.csv" }]',
            "",
            "sections.naca_64_2_415.tables[1].reynolds",
        ),
        (GOOD, '\nroughness = "standard"', "sections.naca_64_2_415.roughness"),
    ],
)
def test_specimen_table_errors_name_the_key(tmp_path, tables, extra, key):
    with pytest.raises(InputError) as err:
        load_specimen(_specimen(tmp_path, tables, extra))
    assert err.value.key == key, str(err.value)


def test_roughness_selects_the_tables(tmp_path):
    toml = (
        'tables = [{ reynolds = 1.0e6, table = "re1e+06.csv" }, '
        '{ reynolds = 3.0e6, table = "re3e+06.csv", roughness = "standard" }]\nroughness = "standard"'
    )
    sec = load_specimen(_specimen(tmp_path, toml)).sections["naca_64_2_415"]
    assert sec.reynolds == (3.0e6,) and sec.roughness == "standard"


def test_aerodynamics_records_each_panels_reynolds_number_and_table(tmp_path):
    """`tunnel.aero.model.build_model`: the wing's panels (chord 4 ft) at 103 ft/s, sea-level viscosity and the
    run's density get Re = rho V c / mu and the interpolated table; the record carries both."""
    from tunnel.aero.model import build_model
    from tunnel.aero.options import SolverOptions
    from tunnel.conventions import DYNAMIC_VISCOSITY_SEA_LEVEL
    from tunnel.rigs.runs import panel_geometry

    spec = load_specimen(_specimen(tmp_path, GOOD))
    rho = 0.0023769
    aero = build_model(spec, SolverOptions(), 103.0, rho)
    re = rho * 103.0 * 4.0 / DYNAMIC_VISCOSITY_SEA_LEVEL["ft-slug-s"]
    geo = panel_geometry(aero)
    np.testing.assert_allclose(geo["reynolds"], re, rtol=1e-14)
    assert all("re1e+06.csv x" in x and "re3e+06.csv x" in x for x in geo["section_table"])
    expect, _ = spec.sections["naca_64_2_415"].at(re)
    assert np.array_equal(aero.sections.sections[0].cl, expect.cl)
    assert len(aero.sections) == 1
    plain = build_model(load_specimen(ROOT / "specimens" / "basic_wing.toml"), SolverOptions(), 103.0, rho)
    assert plain.reynolds_info is None and "reynolds" not in panel_geometry(plain)


def test_committed_re_tables_are_what_build_re_tables_generates(tmp_path):
    """specimens/sections/re/*.csv are what build_re_tables.py writes: identical headers, numbers
    within one unit of the 6th decimal (last-ulp differences of NeuralFoil's float arithmetic
    between platforms)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("brt", ROOT / "specimens" / "sections" / "build_re_tables.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.write_all(tmp_path)
    committed = sorted((ROOT / "specimens" / "sections" / "re").glob("*.csv"))
    assert [p.name for p in committed] == sorted(p.name for p in tmp_path.glob("*.csv"))
    for p in committed:
        new, old = (tmp_path / p.name).read_text().splitlines(), p.read_text().splitlines()
        assert [x for x in new if x.startswith("#")] == [x for x in old if x.startswith("#")], p.name
        a, b = (
            [[float(v) for v in r.split(",")] for r in [x for x in rows if not x.startswith("#")][1:]]
            for rows in (new, old)
        )
        np.testing.assert_allclose(np.array(a), np.array(b), rtol=0, atol=1.01e-6)


def test_re_tables_carry_report_824_stall_at_6e6_and_lower_stall_below():
    """The smooth 6e6 tables reproduce Report 824's cl_max and its angle (sections.md); the
    tunnel-Re wing table stalls lower (NeuralFoil's Re trend), the rough one 19 % lower still."""
    from tunnel.sections.files import read_section_csv

    d = ROOT / "specimens" / "sections" / "re"

    def stall(name):
        s = read_section_csv(d / name, "x")
        return float(np.interp(s.alpha_stall_pos, s.alpha, s.cl)), math.degrees(s.alpha_stall_pos)

    assert stall("naca_64_2-415_re6.0e6_smooth.csv") == pytest.approx((1.65, 15.0), abs=1e-6)
    assert stall("naca_64_1-012_re6.0e6_smooth.csv")[0] == pytest.approx(
        1.45, abs=2e-3
    )  # stall at 14.5 deg, off the grid
    smooth, rough = stall("naca_64_2-415_re2.6e6_smooth.csv")[0], stall("naca_64_2-415_re2.6e6_standard.csv")[0]
    assert 1.5 < smooth < 1.65 and rough == pytest.approx(0.81 * smooth, abs=2e-3)
    for stem in ("basic_wing", "drooped_wing", "yankee", "yankee_drooped"):
        load_specimen(ROOT / "specimens" / f"{stem}_re.toml")
