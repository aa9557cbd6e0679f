"""Section tables and their evaluation (tunnel.sections.tables, specimens/sections/).

References: NACA Report 824 summary values (Abbott, von Doenhoff & Stivers,
1945); Viterna & Corrigan, NASA CP-2230, 1981; Sheldahl & Klimas,
SAND80-2114, 1981.  The committed CSVs carry 6 decimals, so comparisons of
table values with formulas allow 1e-6 (one unit of the last written digit).
"""

from __future__ import annotations

import importlib.util
import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.conftest import ROOT
from tunnel.sections.builder import build_section_table, viterna_cd_max, viterna_corrigan, viterna_zero_slope_cl
from tunnel.sections.files import read_section_csv, section_from_table, write_section_csv
from tunnel.sections.tables import GRID_STEP_DEG, Section, SectionSet

TABLE_DIR = ROOT / "specimens" / "sections"
FILES = ("naca_64_2-415.csv", "naca_65_1-012.csv", "naca_64_2-415_drooped.csv")
CSV_TOL = 1e-6  # 6 decimals in the files (rounding error <= 5e-7)
DEG = math.pi / 180.0


def _load_build_tables():
    spec = importlib.util.spec_from_file_location("build_tables", TABLE_DIR / "build_tables.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def bt():
    return _load_build_tables()


@pytest.fixture(scope="module")
def basic():
    return read_section_csv(TABLE_DIR / "naca_64_2-415.csv", "basic")


@pytest.fixture(scope="module")
def tail():
    return read_section_csv(TABLE_DIR / "naca_65_1-012.csv", "tail")


@pytest.fixture(scope="module")
def drooped():
    return read_section_csv(TABLE_DIR / "naca_64_2-415_drooped.csv", "drooped")


def _table(section: Section, deg: float) -> tuple[float, float, float]:
    """Table row (cl, cd, cm) at an integer angle [deg] of a 1-deg table."""
    i = int(round(deg)) + 180
    return section.cl[i], section.cd[i], section.cm[i]


def _viterna_reference(a_deg, a_s_deg, cl_s, cd_s, cd_max):
    """Viterna & Corrigan as written in sections.md, independently of the module."""
    a, a_s = np.radians(a_deg), math.radians(a_s_deg)
    k_l = (cl_s - cd_max * math.sin(a_s) * math.cos(a_s)) * math.sin(a_s) / math.cos(a_s) ** 2
    k_d = (cd_s - cd_max * math.sin(a_s) ** 2) / math.cos(a_s)
    cl = cd_max / 2 * np.sin(2 * a) + k_l * np.cos(a) ** 2 / np.sin(a)
    cd = cd_max * np.sin(a) ** 2 + k_d * np.cos(a)
    return cl, cd


# ---------------------------------------------------------------------------------------------
# the committed tables
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", FILES)
def test_tables_cover_full_circle_on_1deg_grid(name):
    """docs/formats.md: a section table covers -180..180 deg; the product's are on a 1-deg grid."""
    s = read_section_csv(TABLE_DIR / name, name)
    assert s.alpha[0] == -math.pi and s.alpha[-1] == math.pi
    np.testing.assert_allclose(np.degrees(s.alpha), np.arange(-180.0, 181.0), atol=1e-12)
    for v in (s.cl, s.cd, s.cm):
        assert v[0] == v[-1]  # periodic
    assert s.cl[0] == 0.0  # cl(+-180) = 0 (method)
    assert np.all(s.cd > 0)
    assert "source" in s.source.lower() and "input cl_max" in s.source


@pytest.mark.parametrize("name", FILES)
def test_tables_continuous(name):
    """No jumps: on the 1-deg grid no step exceeds the steepest slope the method builds in.

    Bounds [per deg]: cl 0.25 (steepest part: the basic stall drop, peak
    (pi/2)(1.65 - 1.06)/4 = 0.232); cd 0.15 (steepest: the wing's negative
    stall drop, cd 0.016 -> Cd_max sin^2(24.6 deg) = 0.348 over 4 deg, peak
    (pi/2)(0.332)/4 = 0.130; Viterna Cd_max sin 2a <= 0.035); cm 0.1
    (reversed flow near 180 deg: lift at x_cp 0.75, d(0.5 cn) about 0.085).
    Checked across the +-180 deg wrap too.
    """
    s = read_section_csv(TABLE_DIR / name, name)
    for v, bound in ((s.cl, 0.25), (s.cd, 0.15), (s.cm, 0.1)):
        steps = np.abs(np.diff(np.concatenate((v, v[1:2]))))
        assert steps.max() < bound


def test_linear_range_reproduces_report_824(basic, tail, drooped):
    """Zero-lift angle and lift slope of Report 824 (sections.md, T2).

    The tables are exactly linear there, so only the 6-decimal rounding
    matters: 1e-5 deg on alpha_L0, 1e-4 relative on the slope.
    """
    for s, a0, slope, end in ((basic, -2.8, 0.115, 8.0), (tail, 0.0, 0.111, 11.0), (drooped, -2.8, 0.115, 10.0)):
        assert math.degrees(s.alpha_zero_lift) == pytest.approx(a0, abs=1e-5)
        a = np.linspace(math.radians(a0) + 0.01, math.radians(end) - 0.02, 50)
        _, dcl, _, _ = s.evaluate(a)
        np.testing.assert_allclose(dcl * DEG, slope, rtol=1e-4)
        cl, _, _, _ = s.evaluate(a)
        np.testing.assert_allclose(cl, slope * (np.degrees(a) - a0), atol=2 * CSV_TOL)


def test_cl_max_and_its_angle(basic, tail, drooped):
    """cl_max at its angle (Report 824: 1.65 at 15.0; 1.45 at 14.5) and the drooped assumption (1.85 at 23).

    14.5 deg is off the 1-deg grid: the table's maximum is then the nearest
    knot, within 0.5 deg, and lower by the rounding curve's drop over half a
    degree (< 0.01).  The evaluated curve never exceeds the table maximum
    (PCHIP is shape preserving).
    """
    fine = np.radians(np.arange(-180.0, 180.0, 0.01))
    for s, a_max, c_max, tol in (
        (basic, 15.0, 1.65, CSV_TOL),
        (drooped, 23.0, 1.85, CSV_TOL),
        (tail, 14.5, 1.45, 0.01),
    ):
        assert math.degrees(s.alpha_stall_pos) == pytest.approx(a_max, abs=0.5 if tol > CSV_TOL else 1e-9)
        assert s.cl.max() == pytest.approx(c_max, abs=tol) and s.cl.max() <= c_max + CSV_TOL
        cl, _, _, _ = s.evaluate(fine)
        assert cl.max() <= s.cl.max() + 1e-12
    # symmetric section: cl_min = -cl_max
    assert tail.cl.min() == -tail.cl.max()


@pytest.mark.parametrize(
    "name, builder, a_s",
    [
        ("naca_64_2-415.csv", "basic_table", 19.0),
        ("naca_65_1-012.csv", "tail_table", 18.5),
        ("naca_64_2-415_drooped.csv", "drooped_table", 40.0),
    ],
)
def test_viterna_corrigan_reproduced(bt, name, builder, a_s):
    """Post-stall to 90 deg follows Viterna & Corrigan (NASA CP-2230; formulas of sections.md),
    started at the end of the stall drop (Cl_s, Cd_s as built) with the 2-D Cd_max = 2.01;
    to the CSV rounding (1e-6)."""
    s = read_section_csv(TABLE_DIR / name, name)
    inputs = getattr(bt, builder)().inputs
    assert inputs["alpha_cl_max"] + inputs["stall_drop_deg"] == a_s
    cl_s, cd_s = inputs["cl_after_drop"], inputs["cd_after_drop"]
    assert cd_s == pytest.approx(2.01 * math.sin(math.radians(a_s)) ** 2, rel=1e-14)  # K_d = 0
    angles = np.array([a for a in (25.0, 30.0, 45.0, 60.0, 75.0, 89.0) if a > a_s])
    cl_ref, cd_ref = _viterna_reference(angles, a_s, cl_s, cd_s, 2.01)
    rows = np.array([_table(s, a) for a in angles])
    np.testing.assert_allclose(rows[:, 0], cl_ref, rtol=0, atol=CSV_TOL)
    np.testing.assert_allclose(rows[:, 1], cd_ref, rtol=0, atol=CSV_TOL)
    assert _table(s, 90.0)[0] == 0.0 and _table(s, 90.0)[1] == pytest.approx(2.01, abs=CSV_TOL)


def test_viterna_functions():
    """viterna_corrigan against the written formulas, with K_d != 0 and a finite aspect ratio
    (Cd_max = 1.11 + 0.018 AR); and the zero-slope join has zero slope (central difference)."""
    assert viterna_cd_max() == 2.01 and viterna_cd_max(60.0) == 2.01
    cd_max = viterna_cd_max(6.1)
    assert cd_max == pytest.approx(1.11 + 0.018 * 6.1, rel=1e-15)
    a = np.array([20.0, 33.0, 47.5, 71.0, 90.0])
    cl, cd = viterna_corrigan(a, 17.0, 1.2, 0.3, cd_max)
    cl_ref, cd_ref = _viterna_reference(a, 17.0, 1.2, 0.3, cd_max)
    np.testing.assert_allclose(cl, cl_ref, rtol=1e-13, atol=1e-14)
    np.testing.assert_allclose(cd, cd_ref, rtol=1e-13, atol=1e-14)
    for a_s in (12.0, 19.0, 30.0):
        c = viterna_zero_slope_cl(a_s, 2.01)
        lo, hi = viterna_corrigan(np.array([a_s - 1e-4, a_s + 1e-4]), a_s, c, 0.2, 2.01)[0]
        assert float(viterna_corrigan(a_s, a_s, c, 0.2, 2.01)[0]) == pytest.approx(c, rel=1e-14)
        assert abs(hi - lo) / 2e-4 < 1e-6


def test_reversed_flow_follows_sheldahl_shape(basic):
    """90..180 deg: Sheldahl & Klimas' NACA 0015 shape (sections.md, T2), cl scaled by
    k_cl = cl(45)/1.05 plus a ramp vanishing at 180 deg, cd by 2.01/1.80; cl(180) = 0."""
    cl45 = _table(basic, 45.0)[0]
    k_cl = cl45 / 1.05
    offset = 0.0 - k_cl * 0.09  # cl(90) = 0 from Viterna-Corrigan
    for a, s_cl, s_cd in ((135.0, -0.93, 1.085), (150.0, -0.77, 0.575), (170.0, -0.85, 0.14)):
        cl, cd, _ = _table(basic, a)
        # k_cl uses the table's (rounded) cl(45): a few 1e-6
        assert cl == pytest.approx(k_cl * s_cl + offset * (180.0 - a) / 90.0, abs=3 * CSV_TOL)
        assert cd == pytest.approx(2.01 / 1.80 * s_cd, abs=CSV_TOL)
    assert _table(basic, 180.0)[0] == 0.0 and _table(basic, -180.0)[0] == 0.0


# ---------------------------------------------------------------------------------------------
# symmetry, derivative, wrap, determinism
# ---------------------------------------------------------------------------------------------


def test_symmetric_section_exactly_odd_in_table(tail, bt):
    """64(1)-012 (symmetric): cl and cm exactly odd, cd exactly even, bit for bit, cl(0) = 0.0."""
    for cl, cd, cm in ((tail.cl, tail.cd, tail.cm), (lambda t: (t.cl, t.cd, t.cm))(bt.tail_table())):
        assert np.array_equal(cl, -cl[::-1]) and np.array_equal(cm, -cm[::-1])
        assert np.array_equal(cd, cd[::-1])
        assert cl[180] == 0.0 and cm[180] == 0.0
    assert tail.alpha_stall_neg == -tail.alpha_stall_pos and tail.alpha_deep_neg == -tail.alpha_deep_pos
    assert tail.alpha_zero_lift == 0.0


def _special_angles():
    rng = np.random.default_rng(7)
    return np.concatenate(
        (
            rng.uniform(-math.pi, math.pi, 5000),
            rng.uniform(-60.0, 60.0, 2000),
            [
                0.0,
                math.pi,
                math.pi / 2,
                1e-300,
                0.25 * DEG,
                14.5 * DEG,
                2 * math.pi,
                3 * math.pi,
                1e4,
                math.nextafter(math.pi, 0.0),
                math.nextafter(math.pi, 4.0),
            ],
        )
    )


def test_symmetric_section_exactly_odd_through_evaluate(tail, basic):
    """The evaluation is exactly symmetric: cl(-a) == -cl(a), cm odd, cd and dcl/dalpha even, bit
    for bit, alone and inside a SectionSet with other sections (the solver's mirror symmetry)."""
    a = _special_angles()
    sset = SectionSet([basic, tail])
    for ev in (tail.evaluate, lambda x: sset.evaluate(1, x)):
        cl, dcl, cd, cm = ev(a)
        cln, dcln, cdn, cmn = ev(-a)
        assert np.array_equal(cln, -cl) and np.array_equal(cmn, -cm)
        assert np.array_equal(cdn, cd) and np.array_equal(dcln, dcl)
    assert tail.evaluate(0.0)[0] == 0.0


@settings(max_examples=300, deadline=None)
@given(x=st.floats(min_value=-1e3, max_value=1e3, allow_nan=False))
def test_odd_and_periodic_property(tail, x):
    """Any real angle: exact oddness of the symmetric section; periodicity to round-off."""
    cl, dcl, cd, cm = (float(v) for v in tail.evaluate(x))
    cln, dcln, cdn, cmn = (float(v) for v in tail.evaluate(-x))
    assert (cln, dcln, cdn, cmn) == (-cl, dcl, cd, -cm)
    # x + 2 pi is rounded: the argument moves by up to ulp(1e3) ~ 1e-13, times |dcl| <= ~15
    cl2 = float(tail.evaluate(x + 2 * math.pi)[0])
    assert cl2 == pytest.approx(cl, abs=1e-11)


@pytest.mark.parametrize("name", FILES)
def test_dcl_dalpha_is_the_derivative_of_cl(name):
    """dcl/dalpha (Newton's Jacobian) is the exact derivative of the evaluated cl.

    Central difference, step 1e-7 rad, at points not within 2e-7 of a grid
    node (the cubic pieces are C1 but not C2 at nodes): truncation error
    eps^2 |cl'''|/6 < 1e-8, round-off 1e-16/1e-7 = 1e-9.  Across nodes the
    slope is continuous (PCHIP slopes at the nodes, both sides).
    """
    s = read_section_csv(TABLE_DIR / name, name)
    rng = np.random.default_rng(3)
    a = rng.uniform(-math.pi, math.pi, 20000)
    h = GRID_STEP_DEG * DEG
    frac = np.abs(a) / h - np.floor(np.abs(a) / h)
    a = a[(frac > 0.01) & (frac < 0.99)]
    eps = 1e-7
    _, dcl, _, _ = s.evaluate(a)
    fd = (s.evaluate(a + eps)[0] - s.evaluate(a - eps)[0]) / (2 * eps)
    np.testing.assert_allclose(fd, dcl, atol=1e-6, rtol=1e-7)
    nodes = np.arange(-719, 720) * h
    left, right = s.evaluate(nodes - 1e-12)[1], s.evaluate(nodes + 1e-12)[1]
    np.testing.assert_allclose(left, right, atol=1e-7)


def test_periodic_wrap(basic, drooped):
    """alpha and alpha + 2 pi k give the same coefficients, to the round-off of alpha + 2 pi k
    and of the wrap (|delta alpha| ~ 2 ulp(40) ~ 1.5e-14): times |dcl| < 20 for cl, cd, cm
    (atol 1e-12), times |d2cl/dalpha2| < 1e4 for dcl/dalpha (atol 1e-9)."""
    a = np.random.default_rng(5).uniform(-math.pi, math.pi, 3000)
    for s in (basic, drooped):
        ref = s.evaluate(a)
        for k in (-3, -1, 1, 6):
            for v, w, tol in zip(ref, s.evaluate(a + 2 * math.pi * k), (1e-12, 1e-9, 1e-12, 1e-12)):
                np.testing.assert_allclose(w, v, rtol=0, atol=tol)
        at_pi = s.evaluate(np.array([-math.pi, math.pi]))
        for v in at_pi:
            assert v[0] == pytest.approx(v[1], abs=1e-12)


def test_section_set_matches_single_sections_and_is_deterministic(basic, tail, drooped):
    """A SectionSet gives, bit for bit, each section's own results; the same value gives the same
    output wherever it sits (shape, position, neighbours, strides)."""
    rng = np.random.default_rng(11)
    a = rng.uniform(-7.0, 7.0, (37, 19))
    idx = rng.integers(0, 3, a.shape)
    sset = SectionSet([basic, tail, drooped])
    assert len(sset) == 3 and sset.index_of("tail") == 1
    got = sset.evaluate(idx, a)
    for i, s in enumerate((basic, tail, drooped)):
        own = s.evaluate(a)
        alone = SectionSet([s]).evaluate(0, a)
        for g, o, al in zip(got, own, alone):
            assert np.array_equal(g[idx == i], o[idx == i]) and np.array_equal(o, al)
    x = 0.3172
    probes = [
        np.float64(x),
        np.full(7, x),
        np.concatenate((a.ravel()[:101], [x], a.ravel()[101:])),
        np.full((6, 5), x)[::2, 1::3],
        np.full(1000, x),
    ]
    ref = tuple(float(v) for v in sset.evaluate(2, x))
    for p in probes:
        res = sset.evaluate(2, p)
        mask = np.asarray(p) == x
        for r, v in zip(ref, res):
            assert np.all(np.asarray(v)[mask] == r)
    # the derived angles are exposed per section
    np.testing.assert_array_equal(
        sset.alpha_stall_pos, [basic.alpha_stall_pos, tail.alpha_stall_pos, drooped.alpha_stall_pos]
    )


def test_section_pickles_without_its_cache(basic):
    import pickle

    basic.evaluate(0.1)
    data = pickle.dumps(basic)
    assert len(data) < 50_000
    again = pickle.loads(data)
    assert again.alpha_stall_pos == basic.alpha_stall_pos
    assert all(np.array_equal(u, v) for u, v in zip(again.evaluate(0.3), basic.evaluate(0.3)))


def test_section_set_input_checks(basic):
    sset = SectionSet([basic])
    with pytest.raises(IndexError):
        sset.evaluate(1, 0.1)
    with pytest.raises(TypeError):
        sset.evaluate(0.0, 0.1)
    cl, dcl, cd, cm = sset.evaluate(0, np.array([np.nan, np.inf, 0.1]))
    assert np.all(np.isnan([cl[:2], dcl[:2], cd[:2], cm[:2]])) and np.isfinite(cl[2])
    with pytest.raises(ValueError):
        SectionSet([])
    assert sset.evaluate(np.zeros((2, 3), dtype=int), 0.1)[0].shape == (2, 3)


# ---------------------------------------------------------------------------------------------
# stall and deep-stall angles
# ---------------------------------------------------------------------------------------------


def test_stall_and_deep_angles_of_basic_section(basic):
    """Stall at cl_max (15 deg, Report 824); the deep guess at the end of the assumed 4-deg drop
    (19 deg), beyond the stall, with negative dcl/dalpha in between (the region that makes the
    lifting-line solutions non-unique); the negative side below the zero-lift angle."""
    assert math.degrees(basic.alpha_stall_pos) == pytest.approx(15.0, abs=1e-9)
    assert math.degrees(basic.alpha_deep_pos) == pytest.approx(19.0, abs=1e-9)
    a = np.linspace(basic.alpha_stall_pos, basic.alpha_deep_pos, 60)[1:-1]
    assert np.all(basic.evaluate(a)[1] < 0)
    assert basic.alpha_deep_neg < basic.alpha_stall_neg < basic.alpha_zero_lift < basic.alpha_stall_pos
    assert math.degrees(basic.alpha_stall_neg) == pytest.approx(-20.6, abs=1.0)  # mirror about -2.8


def test_deep_angle_fallback():
    """No local minimum within 40 deg after the stall -> stall + 10 deg (Section docstring)."""
    a = np.radians(np.arange(-180.0, 181.0))
    cl = 0.8 * np.sin(a)  # maximum at 90 deg, minimum at -90 deg
    cl[0] = cl[-1] = 0.0
    s = Section("sine", a, cl, np.zeros_like(a), np.zeros_like(a), "source: test")
    assert math.degrees(s.alpha_stall_pos) == pytest.approx(90.0)
    assert math.degrees(s.alpha_deep_pos) == pytest.approx(100.0)
    assert math.degrees(s.alpha_stall_neg) == pytest.approx(-90.0)
    assert math.degrees(s.alpha_deep_neg) == pytest.approx(-100.0)


def test_drooped_section_stalls_later(basic, drooped):
    """The droop delays the outboard stall and flattens the curve beyond it (sections.md,
    qualitative): later stall, at least the basic lift from zero lift to 60 deg (table rows; between
    rows the PCHIPs differ by < 1e-3 where one table bends and the other does not), a peak negative
    slope under a third of the basic one, and the basic curves beyond the end of its drop (40 deg)."""
    assert drooped.alpha_stall_pos > basic.alpha_stall_pos + math.radians(5.0)
    assert drooped.alpha_deep_pos > basic.alpha_deep_pos
    rows = slice(-2 + 180, 61 + 180)
    assert np.all(drooped.cl[rows] >= basic.cl[rows])
    a = np.radians(np.arange(-2.0, 60.0, 0.1))
    cl_b, dcl_b, _, _ = basic.evaluate(a)
    cl_d, dcl_d, _, _ = drooped.evaluate(a)
    assert np.all(cl_d >= cl_b - 1e-3)
    assert -dcl_d.min() < -dcl_b.min() / 3
    i = slice(40 + 180, 91 + 180)
    assert np.array_equal(drooped.cl[i], basic.cl[i]) and np.array_equal(drooped.cd[i], basic.cd[i])
    # the negative side is the basic one
    assert drooped.alpha_stall_neg == basic.alpha_stall_neg
    assert np.array_equal(drooped.cl[: 180 - 14], basic.cl[: 180 - 14])


@pytest.mark.parametrize("dstall", [-3.0, 0.0, 3.0])
@pytest.mark.parametrize("dcl", [-0.1, 0.0, 0.1])
def test_drooped_perturbations(bt, basic, dstall, dcl):
    """build_tables.drooped_table for perturbed assumptions (stall +-3 deg, cl_max +-0.1): the
    stall and cl_max move as asked, the section still stalls later than the basic one and is
    continuous, and beyond its drop it is the basic curve."""
    t = bt.drooped_table(stall_shift_deg=dstall, cl_max_shift=dcl)
    s = section_from_table(t, t.header_lines, "p")
    assert math.degrees(s.alpha_stall_pos) == pytest.approx(23.0 + dstall, abs=1e-9)
    assert s.cl.max() == pytest.approx(1.85 + dcl, abs=CSV_TOL)
    assert s.alpha_stall_pos > basic.alpha_stall_pos
    assert np.abs(np.diff(s.cl)).max() < 0.25
    join = int(23 + dstall + 17)
    assert np.allclose(s.cl[join + 180 : 271], basic.cl[join + 180 : 271], atol=CSV_TOL)
    assert ("PERTURBED" in t.header_lines[0]) == (dstall != 0.0 or dcl != 0.0)


# ---------------------------------------------------------------------------------------------
# the builder and the files
# ---------------------------------------------------------------------------------------------


def test_committed_csvs_are_what_build_tables_generates(bt, tmp_path):
    """Regenerate into tmp_path: the header text is identical and the numbers agree to one unit of
    the last written digit (allows last-ulp differences of sin/cos between platforms)."""
    bt.write_all(tmp_path)
    for name in FILES:
        new = (tmp_path / name).read_text().splitlines()
        old = (TABLE_DIR / name).read_text().splitlines()
        assert [x for x in new if x.startswith("#")] == [x for x in old if x.startswith("#")], name
        rows_new = [x for x in new if not x.startswith("#")]
        rows_old = [x for x in old if not x.startswith("#")]
        assert rows_new[0] == rows_old[0] == "alpha_deg,cl,cd,cm"
        a = np.array([[float(v) for v in r.split(",")] for r in rows_new[1:]])
        b = np.array([[float(v) for v in r.split(",")] for r in rows_old[1:]])
        np.testing.assert_allclose(a, b, rtol=0, atol=1.01 * CSV_TOL)


#: sha256 of the data rows (everything after the comment lines) of the committed tables as they
#: were before the builder moved to tunnel.sections.builder: the builder must reproduce today's
#: tables from today's inputs bit for bit.
DATA_SHA256 = {
    "naca_64_2-415.csv": "b64d3bec1817fcfacb2436650740ea8a8b3042a3e76489dd96e19c86b62aa022",
    "naca_65_1-012.csv": "bd7fe37e9e5bd3f490afac6fa1cad6fc4c990912c59af29db90a9bf619b66fd5",
    "naca_64_2-415_drooped.csv": "b937735683144694a45e69f1502bbc6b46f8bb593c3753976f7b67568810a77d",
}


def test_builder_reproduces_todays_tables_bitwise(bt, tmp_path):
    """The data rows written by build_tables.py hash to the pinned values (and so do the files)."""
    import hashlib

    bt.write_all(tmp_path)
    for name, digest in DATA_SHA256.items():
        for path in (tmp_path / name, TABLE_DIR / name):
            rows = "".join(x + "\n" for x in path.read_text().splitlines() if not x.startswith("#"))
            assert hashlib.sha256(rows.encode()).hexdigest() == digest, path


def test_headers_state_every_input_and_its_source(bt):
    """Each committed table lists every input value with a source/trust tag."""
    for name, build in bt.TABLES.items():
        t = build()
        text = "\n".join(t.header_lines)
        for key in t.inputs:
            line = next(x for x in t.header_lines if x.startswith(f"input {key} = "))
            assert "(source not stated)" not in line, (name, key)
        assert "Viterna" in text and "Sheldahl" in text
    assert "Re ~6e6" in "\n".join(bt.basic_table().header_lines)
    assert "64(1)-012" in bt.tail_table().header_lines[0]
    assert "NO DATA" in bt.drooped_table().header_lines[0]


def test_in_memory_table_equals_its_csv(bt, tmp_path):
    """section_from_table gives exactly what writing and reading the CSV gives."""
    t = bt.drooped_table(stall_shift_deg=-3.0)
    write_section_csv(tmp_path / "d.csv", t, t.header_lines)
    a = read_section_csv(tmp_path / "d.csv", "d")
    b = section_from_table(t, t.header_lines, "d")
    for k in ("alpha", "cl", "cd", "cm"):
        assert np.array_equal(getattr(a, k), getattr(b, k))
    assert a.source == b.source


def test_builder_generic_properties():
    """A user's section: periodic, continuous, cl(+-180) = 0, C1 at the join of the rounding,
    linear range exact; the default negative side is the point mirror about alpha_l0."""
    t = build_section_table(
        alpha_l0=-2.0,
        cl_alpha=0.1,
        alpha_linear_end=9.0,
        alpha_cl_max=16.0,
        cl_max=1.5,
        cm_ac=-0.05,
        cd_min=0.007,
        stall_drop_deg=5.0,
        aspect_ratio=8.0,
    )
    assert t.cl[0] == t.cl[-1] == 0.0 and t.cd[0] == t.cd[-1] and t.cm[0] == t.cm[-1]
    assert np.abs(np.diff(t.cl)).max() < 0.25
    i = np.arange(-2, 10) + 180
    np.testing.assert_allclose(t.cl[i], 0.1 * (t.alpha_deg[i] + 2.0), rtol=1e-14, atol=1e-15)
    assert t.cl.max() == 1.5 and t.alpha_deg[np.argmax(t.cl)] == 16.0
    assert t.cl.min() == pytest.approx(-1.5) and t.alpha_deg[np.argmin(t.cl)] == -20.0
    assert t.inputs["alpha_cl_min"] == -20.0 and t.inputs["alpha_linear_start"] == -13.0
    assert t.cd[180 + 90] == pytest.approx(1.11 + 0.018 * 8.0)
    assert any(x.startswith("input aspect_ratio = 8") for x in t.header_lines)
    frame = t.to_frame()
    assert list(frame.columns) == ["alpha_deg", "cl", "cd", "cm"] and len(frame) == 361


@pytest.mark.parametrize(
    "change, match",
    [
        (dict(cl_max=2.5), "extension"),  # above the linear lift at 15 deg
        (dict(cl_max=1.0), "linear lift at the end"),  # below the linear lift at 8 deg
        (dict(alpha_linear_end=16.0), "end of linear range"),
        (dict(stall_drop_deg=0.0), "stall_drop_deg"),
        (dict(cd_min=0.0), "cd_min"),
        (dict(cl_after_drop=1.9), "after the drop"),
        (dict(alpha_cl_min=-40.0, cl_min=-1.0), "negative side"),
        (dict(sources={"cl_maximum": "x"}), "unknown input"),
    ],
)
def test_builder_rejects_bad_inputs(change, match):
    kw = dict(
        alpha_l0=-2.8,
        cl_alpha=0.115,
        alpha_linear_end=8.0,
        alpha_cl_max=15.0,
        cl_max=1.65,
        cm_ac=-0.07,
        cd_min=0.008,
        stall_drop_deg=4.0,
    )
    kw.update(change)
    with pytest.raises(ValueError, match=match):
        build_section_table(**kw)


# ---------------------------------------------------------------------------------------------
# the reader
# ---------------------------------------------------------------------------------------------


def _csv(rows, header="alpha_deg,cl,cd,cm", comments=("# source: a test table",)):
    return "\n".join([*comments, header, *rows]) + "\n"


def _full_rows(n=361, cd=True, cm=True, bad=None):
    a = np.linspace(-180.0, 180.0, n)
    cl = np.sin(np.radians(2 * a)) * 0.9
    rows = []
    for i, x in enumerate(a):
        cells = (
            [f"{x:g}", f"{cl[i]:.6f}"]
            + ([f"{0.01 + abs(cl[i]) * 0.1:.6f}"] if cd else [])
            + (["-0.050000" if abs(x) < 170 else "0.000000"] if cm else [])
        )
        rows.append(",".join(cells))
    if bad:
        rows = bad(rows)
    return rows


def test_reader_accepts_a_good_table_and_defaults_cd_cm(tmp_path):
    p = tmp_path / "ok.csv"
    p.write_text(
        _csv(
            _full_rows(cd=False, cm=False),
            header="alpha_deg,cl",
            comments=("# source: made up for a test", "#second line"),
        )
    )
    s = read_section_csv(p, "ok")
    assert s.name == "ok" and np.all(s.cd == 0.0) and np.all(s.cm == 0.0)
    assert s.source == "source: made up for a test\nsecond line"
    assert s.alpha[0] == -math.pi and s.alpha[-1] == math.pi
    with pytest.raises(ValueError):
        s.cl[3] = 1.0  # read-only arrays


@pytest.mark.parametrize(
    "content, match",
    [
        (None, "cannot read table"),
        (_csv(_full_rows(), header="alpha_deg,cd,cm"), "missing column 'cl'"),
        (_csv(_full_rows(cd=False, cm=False), header="cl,cd"), "unknown column 'cd'|missing column"),
        (_csv(_full_rows(cm=False), header="alpha_deg,cl,cdd"), "unknown column 'cdd'"),
        (_csv(_full_rows(bad=lambda r: r[:5] + ["1.0,abc,0.1,0.0"] + r[6:])), "cannot read 'abc' as a number"),
        (_csv(_full_rows(bad=lambda r: r[:5] + ["1.0,0.1"] + r[6:])), "2 values for 4 columns"),
        (_csv(_full_rows(bad=lambda r: r[:5] + [r[4]] + r[6:])), "alpha_deg must increase strictly"),
        (
            _csv(
                _full_rows(bad=lambda r: r[:5] + [r[5].replace("-175", "nan", 1).split(",")[0] + ",0.1,0.1,0"] + r[6:])
            ),
            "non-finite",
        ),
        (_csv(_full_rows(bad=lambda r: r[:7] + ["-173,inf,0.1,0"] + r[8:])), "non-finite value 'inf'"),
        (
            _csv([f"{a},{0.1 * a:.4f},0.01,0.0" for a in range(-10, 31)]),
            r"table covers -10\.\.30 deg, needs -180\.\.180",
        ),
        (_csv(_full_rows(bad=lambda r: r[:-1])), r"table covers -180\.\.179 deg"),
        (_csv(_full_rows(bad=lambda r: r[:-1] + ["180,0.5,0.01,0.0"])), "rows at -180 and 180 deg differ"),
        (_csv(_full_rows(), comments=("# a table",)), "where the numbers come from"),
        (_csv(_full_rows(), comments=()), "where the numbers come from"),
        (_csv([], header="alpha_deg,cl"), "only 0 data rows"),
        ("# source: x\n", "no header line"),
        (_csv(_full_rows(), header="alpha_deg,cl,cl,cm"), "named twice"),
    ],
)
def test_reader_error_messages(tmp_path, content, match):
    """Each bad input gives a one-line ValueError that does not contain the path."""
    p = tmp_path / "bad_table.csv"
    if content is not None:
        p.write_text(content)
    with pytest.raises(ValueError, match=match) as info:
        read_section_csv(p, "x")
    msg = str(info.value)
    assert "\n" not in msg and str(tmp_path) not in msg and "bad_table" not in msg


def test_reader_rejects_binary_and_directories(tmp_path):
    (tmp_path / "b.csv").write_bytes(b"\xff\xfe\x00\x81binary")
    for p in (tmp_path / "b.csv", tmp_path):
        with pytest.raises(ValueError, match="cannot read table"):
            read_section_csv(p, "x")


def test_section_validation():
    a = np.radians(np.arange(-180.0, 181.0))
    cl = 0.5 * np.sin(2 * a)
    z = np.zeros_like(a)
    with pytest.raises(ValueError, match="covers"):
        Section("x", a[1:], cl[1:], z[1:], z[1:], "s")
    with pytest.raises(ValueError, match="periodic"):
        Section("x", np.concatenate(([-math.pi], a[1:-1], [math.pi])), cl + (a > 3.1) * 0.1, z, z, "s")
    with pytest.raises(ValueError, match="increase"):
        Section("x", np.concatenate(([-math.pi], a[2:3], a[1:2], a[3:-1], [math.pi])), cl, z, z, "s")
    with pytest.raises(ValueError, match="cd: 361 knots"):
        Section("x", np.concatenate(([-math.pi], a[1:-1], [math.pi])), cl, z[1:], z, "s")


def test_import_loads_numpy_only():
    """conventions.md: kernels import nothing heavier than numpy (scipy only when a SectionSet is built)."""
    code = "import sys, tunnel.sections.tables; print(any(m.split('.')[0] in ('scipy', 'pandas') for m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert out.stdout.strip() == "False"


def test_pchip_matches_scipy():
    """The written-out shape-preserving interpolant equals scipy's PchipInterpolator
    (Fritsch-Butland slopes, three-point ends) to round-off: 1e-12 in value and
    1e-10 in slope on a random table with flat runs and sign changes."""
    from scipy.interpolate import PchipInterpolator

    from tunnel.sections.tables import pchip

    rng = np.random.default_rng(1)
    x = np.unique(np.sort(rng.uniform(-4, 4, 50)))
    y = rng.normal(size=x.size)
    y[10:15] = 1.0
    t = np.linspace(x[0], x[-1], 3001)
    value, slope = pchip(x, y, t)
    ref = PchipInterpolator(x, y)
    assert np.max(np.abs(value - ref(t))) < 1e-12
    assert np.max(np.abs(slope - ref(t, 1))) < 1e-10
