"""`tunnel import avl` (issue 14, the newcomer's first hour): AVL geometry into a specimen.

Two AVL files: ``tests/data/aerosandbox_glider.avl``, written by AeroSandbox's AVL writer
(``tests/data/make_aerosandbox_avl.py``; its AFILE airfoils beside it), and
``tests/data/hand_tapered.avl``, written by hand from AVL's documented format (SCALE,
TRANSLATE, ANGLE, abbreviated and lower-case keywords, inline AIRFOIL coordinates, a
SECTION without an airfoil, the keywords that are not mapped).  The specimen's geometry
is checked against the AVL numbers, panel by panel, through `tunnel.aero.geometry.discretize`;
`tunnel validate` must accept it; a small static run of the hand-written wing gives the
lift slope of lifting-line theory for its planform; malformed files are one-line refusals
that write nothing.
"""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from tests.conftest import ROOT
from tunnel.aero.geometry import discretize
from tunnel.cli.imports import run_import_avl
from tunnel.cli.main import app
from tunnel.io.toml import load_specimen

DATA = ROOT / "tests" / "data"
runner = CliRunner()


@pytest.fixture(scope="module")
def imported(tmp_path_factory):
    """Both AVL files imported at Re 1e6 into one directory: name -> (toml path, specimen)."""
    work = tmp_path_factory.mktemp("avl")
    for f in DATA.iterdir():
        if f.name.startswith(("aerosandbox_glider.avl", "hand_tapered.avl")):
            shutil.copy(f, work / f.name)
    out = {}
    for name in ("aerosandbox_glider", "hand_tapered"):
        toml = work / f"{name}.toml"
        assert run_import_avl(work / f"{name}.avl", toml, 1e6, None) == 0
        out[name] = (toml, load_specimen(toml))
    return out


def _panels(spec, prefix):
    """Lattice rows of the surfaces whose name starts with ``prefix``."""
    lat = discretize(spec)
    sel = np.array([lat.surface_names[k].startswith(prefix) for k in lat.surface])
    return lat, sel


def _incidence_deg(lat, sel):
    c = lat.chord_dir[sel]
    return np.degrees(np.arctan2(-c[:, 2], c[:, 0]))


def _area(lat, sel):
    """Planform area as AVL's strips have it: chord times the strip's width in the y-z plane."""
    d = lat.b[sel] - lat.a[sel]
    return float(np.sum(lat.chord[sel] * np.hypot(d[:, 1], d[:, 2])))


def test_aerosandbox_file_maps_onto_the_specimen(imported):
    """The AeroSandbox glider (make_aerosandbox_avl.py): reference values, mirroring, the
    quarter-chord line, chords, incidences and areas of the wing, the tail and the fin.
    Body axes: x = Xref - X, z = Zref - Z with Xref = 1, Zref = 0 (tunnel.io.avl).  Positions
    and chords are linear maps of the file's numbers: 1e-9; areas are sums over trapezoidal
    strips of the same straight segments, with the panels' chords at their mid-span (exact
    for a linear taper): 1e-9 relative."""
    _, spec = imported["aerosandbox_glider"]
    assert spec.reference_area == pytest.approx(81.34636472899965, rel=1e-11)
    assert spec.reference_chord == pytest.approx(3.4305130184489827, rel=1e-11)
    assert spec.reference_span == pytest.approx(24.11444289957239, rel=1e-11)
    assert np.allclose(spec.moment_center, 0.0)
    lat, wing = _panels(spec, "Main Wing")
    assert all(spec.surfaces[k].kind == "mirrored" for k in set(lat.surface[wing]))
    # quarter-chord points: root (1 - 1, 0, 0), kink (1 - 0.25 - 3.5/4, 6, 0), tip (1 - 0.75 - 2.5/4, 12, -0.8)
    right = wing & (lat.midpoint[:, 1] > 0)
    ends = np.vstack([lat.a[right], lat.b[right]])
    tip = ends[np.argmax(ends[:, 1])]
    assert tip == pytest.approx([1 - 0.75 - 0.625, 12.0, -0.8], abs=1e-9)
    kink = ends[np.argmin(np.abs(ends[:, 1] - 6.0))]
    assert kink == pytest.approx([1 - 0.25 - 0.875, 6.0, 0.0], abs=1e-9)
    assert lat.midpoint[wing, 1].min() == pytest.approx(-lat.midpoint[wing, 1].max(), abs=1e-12)
    assert len(lat.pairs) * 2 == int(np.sum(wing)) + int(np.sum(_panels(spec, "Horizontal")[1]))
    # chords and incidences at each panel's mid-span: 4 -> 3.5 -> 2.5; 2 deg -> 2 deg -> 0 deg
    y = np.abs(lat.midpoint[wing, 1])
    assert lat.chord[wing] == pytest.approx(np.interp(y, [0, 6, 12], [4.0, 3.5, 2.5]), abs=1e-9)
    assert _incidence_deg(lat, wing) == pytest.approx(np.interp(y, [0, 6, 12], [2.0, 2.0, 0.0]), abs=1e-9)
    outer = 3.0 * math.hypot(6.0, 0.8)
    assert _area(lat, wing) == pytest.approx(2 * (6 * 3.75 + outer), rel=1e-9)
    assert int(np.sum(wing)) == 2 * (12 + 12)
    # horizontal tail: mirrored, -2 deg, root quarter chord (1 - 14 - 2.5/4, 0, -0.5)
    lat, tail = _panels(spec, "Horizontal")
    assert _incidence_deg(lat, tail) == pytest.approx(-2.0, abs=1e-9)
    assert _area(lat, tail) == pytest.approx(2 * 4 * (2.5 + 1.8) / 2, rel=1e-9)
    root = lat.a[tail][np.argmin(np.abs(lat.a[tail][:, 1]))]
    assert root == pytest.approx([1 - 14 - 0.625, 0.0, -0.5], abs=1e-9)
    # vertical fin: one single surface, 90 deg dihedral (up is -z), 0.5 -> 4.0 above the AVL origin
    lat, fin = _panels(spec, "Vertical")
    (k_fin,) = set(lat.surface[fin])
    assert spec.surfaces[k_fin].kind == "single"
    assert math.degrees(spec.surfaces[k_fin].dihedral) == pytest.approx(90.0, abs=1e-12)
    assert lat.a[fin][0] == pytest.approx([1 - 14 - 0.7, 0.0, -0.5], abs=1e-9)
    assert lat.b[fin][-1] == pytest.approx([1 - 15.2 - 0.4, 0.0, -4.0], abs=1e-9)
    assert np.all(lat.midpoint[fin, 1] == 0.0)
    assert _area(lat, fin) == pytest.approx(3.5 * (2.8 + 1.6) / 2, rel=1e-9)
    # three AFILEs of one airfoil share one table; the NACA 0012 files another
    assert sorted(spec.sections) == ["naca0012", "naca2412"]


def test_hand_written_file_maps_onto_the_specimen(imported):
    """hand_tapered.avl: SCALE 2 then TRANSLATE (1, 0, 0.5) and ANGLE 2 on the wing (sections
    (0, 0, 0, 1) and (0.25, 3, 0, 0.5) become chords 2 and 1 at y 0 and 6, quarter-chord x
    1.5 and 1.75 against Xref 1.5), 12 cosine panels per half; the fin (no SCALE): single,
    vertical, 8 equal panels (Sspace 3), its inline AIRFOIL on the lower half and the NACA
    0012 of the airfoil-less SECTION on the upper.  Linear maps of the numbers: 1e-9."""
    toml, spec = imported["hand_tapered"]
    assert (spec.reference_area, spec.reference_span, spec.reference_chord) == (18.0, 12.0, 1.5)
    wing = spec.surfaces[0]
    assert (wing.kind, wing.n_half) == ("mirrored", 12)
    assert math.degrees(wing.incidence) == pytest.approx(2.0, abs=1e-12)
    assert math.degrees(wing.sweep) == pytest.approx(math.degrees(math.atan(0.25 / 6.0)), abs=1e-9)
    assert wing.span == pytest.approx(12.0, abs=1e-12)
    assert np.asarray(wing.root_quarter_chord) == pytest.approx([0.0, 0.0, 0.0], abs=1e-12)
    lat, sel = _panels(spec, "Wing")
    y = np.abs(lat.midpoint[sel, 1])
    assert lat.chord[sel] == pytest.approx(2.0 - y / 6.0, abs=1e-9)
    assert _area(lat, sel) == pytest.approx(18.0, rel=1e-9)
    assert len(lat.pairs) == 12
    fin = spec.surfaces[1]
    assert (fin.kind, fin.n_half) == ("single", 8)
    assert np.diff(fin.stations) == pytest.approx(np.full(8, 1 / 8), abs=1e-15)
    assert math.degrees(fin.dihedral) == pytest.approx(90.0, abs=1e-12)
    assert np.asarray(fin.root_quarter_chord) == pytest.approx([1.5 - 8.4, 0.0, 0.5], abs=1e-12)
    assert fin.sections == ("airfoil_line_51",) * 4 + ("naca_0012",) * 4
    assert (toml.parent / "sections" / "hand_tapered-airfoil_line_51.dat").is_file()
    text = toml.read_text(encoding="utf-8")
    for keyword in ("CONTROL", "DESIGN", "BODY", "CLAF", "CDCL", "NOWAKE", "COMPONENT", "Mach", "CDp"):
        assert f": {keyword}: not mapped" in text, keyword


@pytest.mark.parametrize("name", ["aerosandbox_glider", "hand_tapered"])
def test_validate_accepts_the_imported_specimen(imported, name):
    res = runner.invoke(app, ["validate", str(imported[name][0])])
    assert res.exit_code == 0, res.output
    assert "valid" in res.output.splitlines()[-1]


def _glauert_tapered(root, tip, span, a0, n_terms=40):
    """CL_alpha [1/rad] of a straight linearly tapered wing by Glauert's series for Prandtl's
    lifting line (monoplane equation, mu = a0 c / 4b, collocated at n_terms points)."""
    t = np.linspace(0, np.pi, n_terms + 2)[1:-1]
    c = root + (tip - root) * np.abs(np.cos(t))
    mu = a0 * c / (4 * span)
    n = np.arange(1, n_terms + 1)
    A = np.linalg.solve(np.sin(np.outer(t, n)) * (mu[:, None] * n[None, :] + np.sin(t)[:, None]), mu * np.sin(t))
    area = span * (root + tip) / 2
    return np.pi * span**2 / area * A[0]


def test_imported_wing_has_the_lifting_line_lift_slope(imported):
    """The hand-written wing (AR 8, taper 0.5, 2.4 deg quarter-chord sweep) in a static run at
    -1 and +1 deg (its 2 deg incidence keeps every panel in the linear range): CL_alpha against
    Glauert's series for the same planform with the section slope a0 of the table the import
    built (fitted over -4..4 deg).  The product's 3/4-chord method tends to lifting-surface
    theory, which lies below Prandtl's lifting line (docs/theory.md section 8: 5.5 % at AR 6.1,
    less at AR 8), so the bound is 6 % below and 1 % above Glauert."""
    from tunnel.aero.options import SolverOptions
    from tunnel.rigs.runs import StaticParameters, run_static

    toml, spec = imported["hand_tapered"]
    sec = spec.sections["naca_0012"]
    a = np.radians(np.arange(-4.0, 4.5, 1.0))
    a0 = np.polyfit(a, sec.evaluate(a)[0], 1)[0]
    run = run_static(
        spec,
        StaticParameters(alpha_deg=np.array([-1.0, 1.0]), velocity=100.0, density=0.002377, direction="up"),
        SolverOptions(),
    )
    assert all(c.attrs["converged"] for c in run.cases)
    cl = run.reduction["CL"]
    cla = (cl[1] - cl[0]) / math.radians(2.0)
    ref = _glauert_tapered(2.0, 1.0, 12.0, a0)
    assert 0.94 * ref <= cla <= 1.01 * ref, (cla, ref, a0)


# --------------------------------------------------------------------------- malformed files

HEADER = "w\n0\n0 0 0\n18 1.5 12\n0 0 0\n"
GOOD = HEADER + "SURFACE\nWing\n8 1.0 6 1.0\nYDUPLICATE\n0\nSECTION\n0 0 0 2 0\nSECTION\n0 6 0 1 0\n"

MALFORMED = [
    ("", "line 1: header"),
    ("w\n0\n0 0\n", "line 3: header"),
    (HEADER.replace("18 1.5 12", "18 -1.5 12"), "line 4: header: Cref"),
    (HEADER.replace("18 1.5 12", "18 nan 12"), "line 4: header"),
    (HEADER, "no SURFACE"),
    (HEADER + "SECTION\n0 0 0 1 0\n", "line 6: SECTION"),
    (HEADER + "SURFACE\nWing\n8 1.0 6\n", "line 8: SURFACE"),
    (GOOD.replace("0 6 0 1 0", "0 6 0 1"), "line 14: SECTION"),
    (GOOD.replace("0 6 0 1 0", "0 6 0 -1 0"), "line 14: SECTION: Chord"),
    (GOOD.replace("0 6 0 1 0", "0 6 0 1 95"), "line 14: SECTION: Ainc"),
    (GOOD.replace("0 6 0 1 0", "0 0 0 1 0"), "line 14: SECTION: at the same y and z"),
    (
        GOOD.replace("0 6 0 1 0", "0 -6 0 1 0").replace("0 0 0 2 0", "0 6 0 2 0"),
        "line 14: SECTION: this segment crosses",
    ),
    (GOOD.replace("8 1.0 6 1.0", "8 1.0"), "line 12: SECTION: no Nspan"),
    (GOOD + "NACA\n23012\n", "line 16: NACA"),
    (GOOD + "AFILE\nmissing.dat\n", "line 16: AFILE"),
    (GOOD + "AIRFOIL\n1 0\n0 0\n1 0\n", "line 15: AIRFOIL"),
    (GOOD + "NACA\n0012\nNACA\n0012\n", "line 17: NACA: this SECTION already has an airfoil"),
    (GOOD + "FOOBAR\n", "line 15: FOOBAR: unknown keyword"),
    (GOOD + "1 2 3\n", "line 15: expected a keyword"),
    (GOOD + "SCALE\n1 1 1\n", "line 15: SCALE: must come before"),
    (GOOD + "CLAF\n", "line 15: CLAF: missing"),
    (GOOD.replace("YDUPLICATE\n0\n", "YDUPLICATE\nzero\n"), "line 10: YDUPLICATE"),
    (GOOD.replace("w\n0\n0 0 0\n", "w\n0\n1 0 0\n"), "line 9: YDUPLICATE: the header's iYsym"),
    (HEADER + "SURFACE\nWing\n8 1.0 6 1.0\nSECTION\n0 0 0 2 0\n", "line 6: SURFACE: 'Wing' needs at least two"),
    (HEADER + "BODY\nF\n12 1\nSECTION\n0 0 0 1 0\n", "line 9: SECTION: belongs to a SURFACE"),
]


@pytest.mark.parametrize("text, expected", MALFORMED)
def test_malformed_avl_file_is_one_line_and_writes_nothing(tmp_path, text, expected):
    src = tmp_path / "bad.avl"
    src.write_text(text, encoding="utf-8")
    res = runner.invoke(app, ["import", "avl", str(src), "--reynolds", "1e6"])
    lines = [line for line in res.output.splitlines() if line.strip()]
    assert res.exit_code == 2, res.output
    assert len(lines) == 1 and "Traceback" not in res.output, res.output
    assert lines[0].startswith(f"error: {src}: ") and expected in lines[0], lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.avl"]


@pytest.mark.parametrize(
    "args, expected",
    [
        ([], "--reynolds RE or --velocity V"),
        (["--reynolds", "1e6", "--velocity", "100"], "--reynolds RE or --velocity V"),
        (["--reynolds", "nan"], "--reynolds"),
        (["--velocity", "-3"], "--velocity"),
        (["--reynolds", "1e6", "--units", "furlongs"], "--units"),
        (["--reynolds", "1e6", "--out", "x.csv"], "--out"),
    ],
)
def test_bad_import_option_is_one_line(tmp_path, args, expected):
    src = tmp_path / "w.avl"
    src.write_text(GOOD, encoding="utf-8")
    res = runner.invoke(app, ["import", "avl", str(src), *args])
    lines = [line for line in res.output.splitlines() if line.strip()]
    assert res.exit_code == 2 and len(lines) == 1 and expected in lines[0], res.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["w.avl"]


@settings(
    max_examples=25,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(
    edits=st.lists(
        st.tuples(st.integers(0, 15), st.sampled_from(["drop", "dup", "swap", "junk", "num"])), min_size=1, max_size=3
    )
)
def test_fuzz_avl_lines(tmp_path_factory, edits):
    """Random line edits of a small valid file (fixed seed, 25 examples): exit 0 or 2, no
    traceback, one line on exit 2 and then nothing written; on exit 0 the specimen loads."""
    work = tmp_path_factory.mktemp("fuzz")
    lines = GOOD.splitlines()
    for i, op in edits:
        i %= len(lines)
        if op == "drop" and len(lines) > 1:
            del lines[i]
        elif op == "dup":
            lines.insert(i, lines[i])
        elif op == "swap" and i + 1 < len(lines):
            lines[i], lines[i + 1] = lines[i + 1], lines[i]
        elif op == "junk":
            lines[i] = "SECT ! not data"
        elif op == "num":
            lines[i] = "1e400 0 -0 2 nan"
    src = work / "f.avl"
    src.write_text("\n".join(lines) + "\n", encoding="utf-8")
    res = runner.invoke(app, ["import", "avl", str(src), "--reynolds", "1e6"])
    assert res.exit_code in (0, 2), res.output
    assert "Traceback" not in res.output and (res.exception is None or isinstance(res.exception, SystemExit))
    if res.exit_code == 2:
        assert len([x for x in res.output.splitlines() if x.strip()]) == 1, res.output
        assert sorted(p.name for p in work.iterdir()) == ["f.avl"]
    else:
        load_specimen(work / "f.toml")
