"""`tunnel import avl`: AVL geometry into a specimen (docs/theory.md section 11).

Two AVL files: ``tests/data/aerosandbox_glider.avl``, written by AeroSandbox's AVL writer
(``tests/data/make_aerosandbox_avl.py``; its AFILE airfoils beside it), and
``tests/data/hand_tapered.avl``, written by hand from AVL's documented format (SCALE,
TRANSLATE, ANGLE, abbreviated and lower-case keywords, inline AIRFOIL coordinates, a
SECTION without an airfoil, keywords that are not mapped).  The specimen's geometry is
checked against the AVL numbers, panel by panel, through `tunnel.aero.geometry.discretize`:
the panels are AVL's strips, each panel's normal AVL's strip normal; `tunnel validate` must
accept it; a small static run of the hand-written wing gives the lift slope of lifting-line
theory for its planform; malformed files and options are one-line refusals that write
nothing; lengths in inches (``--length-unit``, AVL's Lunit of a ``.mass`` file) and section
tables that cannot be built (a fallback with a notice, or ``--section NAME=table.csv``).
"""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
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


def _area(lat, sel):
    """Planform area as AVL's strips have it: chord times the strip's width in the y-z plane."""
    d = lat.b[sel] - lat.a[sel]
    return float(np.sum(lat.chord[sel] * np.hypot(d[:, 1], d[:, 2])))


def _avl_incidence(f, c0, c1, a0, a1):
    """AVL's incidence between two sections at the fraction f (amake.f: the chord-weighted
    atan2 of the sections' c sin(Ainc) and c cos(Ainc)) [deg]."""
    r0, r1 = np.radians(a0), np.radians(a1)
    return np.degrees(
        np.arctan2((1 - f) * c0 * np.sin(r0) + f * c1 * np.sin(r1), (1 - f) * c0 * np.cos(r0) + f * c1 * np.cos(r1))
    )


def _avl_chord(ainc_deg, dihedral_deg):
    """AVL's chord direction (towards the leading edge) for an incidence turned about the span line
    projected on the y-z plane, in body axes: (cos a, -sin a sin G, -sin a cos G), G the dihedral."""
    a, g = np.radians(ainc_deg), np.radians(dihedral_deg)
    return np.column_stack([np.cos(a), -np.sin(a) * np.sin(g) * np.ones_like(a), -np.sin(a) * np.cos(g)])


def _seen_chord(lat, sel, dihedral_deg):
    """The panels' chord directions as the flow sees them: without their part along the span line
    projected on the y-z plane (the part a turn about the span line does not change)."""
    g = np.radians(dihedral_deg) * np.ones(int(np.sum(sel)))
    u = np.column_stack([np.zeros_like(g), np.cos(g), -np.sin(g)])
    c = lat.chord_dir[sel]
    c = c - np.sum(c * u, axis=1)[:, None] * u
    return c / np.linalg.norm(c, axis=1)[:, None]


def test_aerosandbox_file_maps_onto_the_specimen(imported):
    """The AeroSandbox glider (make_aerosandbox_avl.py).  Its wing's SURFACE line asks 12 strips
    over the whole surface (cosine): 12 per half, an edge on the dihedral break at y = 6, in two
    straight pieces.  Body axes: x = Xref - X, z = Zref - Z with Xref = 1, Zref = 0.  Positions
    and chords are linear maps of the file's numbers: 1e-9; each panel's chord and chord direction,
    as the flow sees it (without its part along the span line in the y-z plane), are AVL's at
    AVL's control station of the strip, where the panel's control point is (AVL's incidence rule,
    turned about the span line): 1e-12; areas are AVL's strip areas (the chord at the control
    station times the width), within 0.3 % of the planform's for these 12 cosine strips."""
    _, spec = imported["aerosandbox_glider"]
    assert spec.reference_area == pytest.approx(81.34636472899965, rel=1e-11)
    assert spec.reference_chord == pytest.approx(3.4305130184489827, rel=1e-11)
    assert spec.reference_span == pytest.approx(24.11444289957239, rel=1e-11)
    assert np.allclose(spec.moment_center, 0.0)
    lat, wing = _panels(spec, "Main Wing")
    assert [spec.surfaces[k].name for k in sorted(set(lat.surface[wing]))] == ["Main Wing 1", "Main Wing 2"]
    assert all(spec.surfaces[k].kind == "mirrored" for k in set(lat.surface[wing]))
    assert int(np.sum(wing)) == 2 * 12
    right = wing & (lat.midpoint[:, 1] > 0)
    ends = np.vstack([lat.a[right], lat.b[right]])
    tip = ends[np.argmax(ends[:, 1])]
    assert tip == pytest.approx([1 - 0.75 - 0.625, 12.0, -0.8], abs=1e-9)
    kink = ends[np.argmin(np.abs(ends[:, 1] - 6.0))]
    assert kink == pytest.approx([1 - 0.25 - 0.875, 6.0, 0.0], abs=1e-9)
    assert lat.midpoint[wing, 1].min() == pytest.approx(-lat.midpoint[wing, 1].max(), abs=1e-12)
    assert len(lat.pairs) * 2 == int(np.sum(wing)) + int(np.sum(_panels(spec, "Horizontal")[1]))
    # chords at each panel's control station (AVL's): 4 -> 3.5 -> 2.5; chord directions there: 2 deg inboard,
    # 2 -> 0 deg outboard by AVL's rule
    y = np.abs(lat.control[right, 1])
    assert lat.chord[right] == pytest.approx(np.interp(y, [0, 6, 12], [4.0, 3.5, 2.5]), abs=1e-9)
    f = np.clip((y - 6.0) / 6.0, 0.0, 1.0)
    ainc = np.where(y < 6.0, 2.0, _avl_incidence(f, 3.5, 2.5, 2.0, 0.0))
    dihedral = np.where(y < 6.0, 0.0, math.degrees(math.atan2(0.8, 6.0)))
    np.testing.assert_allclose(_seen_chord(lat, right, dihedral), _avl_chord(ainc, dihedral), rtol=0, atol=1e-12)
    outer = 3.0 * math.hypot(6.0, 0.8)
    assert _area(lat, wing) == pytest.approx(2 * (6 * 3.75 + outer), rel=3e-3)
    # horizontal tail: mirrored, -2 deg, root quarter chord (1 - 14 - 2.5/4, 0, -0.5)
    lat, tail = _panels(spec, "Horizontal")
    right_t = tail & (lat.midpoint[:, 1] > 0)
    np.testing.assert_allclose(
        _seen_chord(lat, right_t, 0.0), _avl_chord(np.full(int(right_t.sum()), -2.0), 0.0), rtol=0, atol=1e-12
    )
    assert _area(lat, tail) == pytest.approx(2 * 4 * (2.5 + 1.8) / 2, rel=3e-3)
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
    assert _area(lat, fin) == pytest.approx(3.5 * (2.8 + 1.6) / 2, rel=3e-3)
    # three AFILEs of one airfoil share one table; the NACA 0012 files another
    assert sorted(spec.sections) == ["naca0012", "naca2412"]


def test_hand_written_file_maps_onto_the_specimen(imported):
    """hand_tapered.avl: SCALE 2 then TRANSLATE (1, 0, 0.5) and ANGLE 2 on the wing (sections
    (0, 0, 0, 1) and (0.25, 3, 0, 0.5) become chords 2 and 1 at y 0 and 6, quarter-chord x
    1.5 and 1.75 against Xref 1.5), 12 cosine strips per half (per-section mode: AVL's cosine
    over the interval, fine at both ends, the control points at AVL's control stations); the fin
    (no SCALE): single, vertical, 8 equal strips
    (Sspace 3), its inline AIRFOIL on the lower half and the flat plate of the airfoil-less
    SECTION on the upper.  Linear maps of the numbers: 1e-9."""
    from tunnel.io.avl_mesh import spacer

    toml, spec = imported["hand_tapered"]
    assert (spec.reference_area, spec.reference_span, spec.reference_chord) == (18.0, 12.0, 1.5)
    wing = spec.surfaces[0]
    assert (wing.kind, wing.n_half) == ("mirrored", 12)
    assert math.degrees(wing.incidence) == pytest.approx(2.0, abs=1e-12)
    assert math.degrees(wing.sweep) == pytest.approx(math.degrees(math.atan(0.25 / 6.0)), abs=1e-9)
    assert wing.span == pytest.approx(12.0, abs=1e-12)
    assert np.asarray(wing.root_quarter_chord) == pytest.approx([0.0, 0.0, 0.0], abs=1e-12)
    np.testing.assert_allclose(wing.stations, spacer(25, 1.0)[0::2], rtol=0, atol=1e-11)
    lat, sel = _panels(spec, "Wing")
    y = np.abs(lat.control[sel, 1])
    assert lat.chord[sel] == pytest.approx(2.0 - y / 6.0, abs=1e-9)
    np.testing.assert_allclose(
        wing.control_fractions[12:],
        (spacer(25, 1.0)[1::2] - wing.stations[:-1]) / np.diff(wing.stations),
        rtol=0,
        atol=1e-9,
    )
    assert _area(lat, sel) == pytest.approx(18.0, rel=3e-3)
    assert len(lat.pairs) == 12
    fin = spec.surfaces[1]
    assert (fin.kind, fin.n_half) == ("single", 8)
    assert np.diff(fin.stations) == pytest.approx(np.full(8, 1 / 8), abs=1e-12)
    assert math.degrees(fin.dihedral) == pytest.approx(90.0, abs=1e-12)
    assert np.asarray(fin.root_quarter_chord) == pytest.approx([1.5 - 8.4, 0.0, 0.5], abs=1e-12)
    assert fin.sections == ("airfoil_line_51",) * 4 + ("flat_plate",) * 4
    assert (toml.parent / "sections" / "hand_tapered-airfoil_line_51.dat").is_file()
    text = toml.read_text(encoding="utf-8")
    for keyword in ("CONTROL", "DESIGN", "CDCL", "NOLOAD", "COMPONENT", "Mach", "CDp"):
        assert f": {keyword}: " in text, keyword
    assert "# CONTROL aileron at SECTION line 38" in text and "SgnDup -1" in text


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


# --------------------------------------------------------------------------- units, sections


INCHES = "Inch wing\n0.0\n0 0 0\n2160 18 120\n4.5 0 0\nSURFACE\nWing\n1 1.0 8 0.0\nYDUPLICATE\n0.0\n"
INCHES += "SECTION\n0 0 0 18 0\nSECTION\n0 60 0 18 0\n"


def test_lengths_in_inches(tmp_path):
    """Item 7: --length-unit in scales every length (1/12 into ft, 0.0254 into m), and a Reynolds
    number from --velocity uses the converted Cref; AVL's Lunit in a .mass file beside the input
    (``Lunit = 0.0254 m``) says the same without the option.  Exact factors: 1e-12."""
    src = tmp_path / "w.avl"
    src.write_text(INCHES, encoding="utf-8")
    assert run_import_avl(src, tmp_path / "ft.toml", None, None, length_unit="in", airfoils="thin") == 0
    ft = load_specimen(tmp_path / "ft.toml")
    assert (ft.reference_area, ft.reference_span, ft.reference_chord) == pytest.approx((15.0, 10.0, 1.5), rel=1e-12)
    assert ft.surfaces[0].span == pytest.approx(10.0, rel=1e-12) and ft.surfaces[0].chords[0] == pytest.approx(1.5)
    assert run_import_avl(src, tmp_path / "m.toml", None, None, "m-kg-s", length_unit="in", airfoils="thin") == 0
    m = load_specimen(tmp_path / "m.toml")
    assert m.reference_span == pytest.approx(120 * 0.0254, rel=1e-12)
    (tmp_path / "w.mass").write_text("# mass file\nLunit = 0.0254 m\nMunit = 0.001 kg\n", encoding="utf-8")
    res = runner.invoke(app, ["import", "avl", str(src), "--out", str(tmp_path / "mass.toml"), "--airfoils", "thin"])
    assert res.exit_code == 0, res.output
    assert load_specimen(tmp_path / "mass.toml").reference_span == pytest.approx(10.0, rel=1e-12)
    assert "Lunit = 0.0254 m" in (tmp_path / "mass.toml").read_text(encoding="utf-8")
    # the Reynolds number of --velocity: 100 ft/s over Cref 18 in = 1.5 ft at sea level
    from tunnel.cli.imports import _reynolds
    from tunnel.conventions import DYNAMIC_VISCOSITY_SEA_LEVEL, convert

    re_number, _ = _reynolds(1.5, None, 100.0, "ft-slug-s", "neuralfoil")
    rho = convert(1.225, "density", "m-kg-s", "ft-slug-s")
    assert re_number == pytest.approx(100.0 * 1.5 * rho / DYNAMIC_VISCOSITY_SEA_LEVEL["ft-slug-s"], rel=1e-12)


def test_section_fallback_and_user_table(tmp_path):
    """Item 5: a section whose NeuralFoil polar is unusable (NACA 0000: a plate of no thickness,
    confidence 0.07) gets the thin-airfoil table with a one-line notice naming the remedy; with
    --section NAME=table.csv the given table is used; no RuntimeWarning reaches the terminal."""
    src = tmp_path / "w.avl"
    src.write_text(INCHES + "NACA\n0000\n", encoding="utf-8")
    res = runner.invoke(app, ["import", "avl", str(src), "--reynolds", "1e6", "--length-unit", "in"])
    assert res.exit_code == 0, res.output
    assert "Warning" not in res.output and "Traceback" not in res.output
    fallback = [line for line in res.output.splitlines() if "NeuralFoil's polar not usable" in line]
    assert len(fallback) == 1 and "--section naca_0000=TABLE.csv" in fallback[0], res.output
    table = tmp_path / "sections" / "w-naca_0000.csv"
    assert "thin-airfoil theory" in table.read_text(encoding="utf-8")
    mine = tmp_path / "mine.csv"
    shutil.copy(table, mine)
    res = runner.invoke(
        app,
        [
            "import",
            "avl",
            str(src),
            "--out",
            str(tmp_path / "u.toml"),
            "--reynolds",
            "1e6",
            "--section",
            f"naca_0000={mine}",
            "--section",
            f"flat_plate={mine}",
            "--length-unit",
            "in",
        ],
    )
    assert res.exit_code == 0, res.output
    assert "NeuralFoil" not in res.output
    assert (tmp_path / "sections" / "u-naca_0000.csv").read_bytes() == mine.read_bytes()


# --------------------------------------------------------------------------- malformed files

HEADER = "w\n0\n0 0 0\n18 1.5 12\n0 0 0\n"
GOOD = HEADER + "SURFACE\nWing\n8 1.0 6 1.0\nYDUPLICATE\n0\nSECTION\n0 0 0 2 0\nSECTION\n0 6 0 1 0\n"

MALFORMED = [
    ("", "line 1: header"),
    ("w\n0\n0 0\n", "line 3: header"),
    (HEADER.replace("18 1.5 12", "18 nan 12"), "line 4: header"),
    (HEADER, "no SURFACE"),
    (HEADER + "SURFACE\nWing\n8\n", "line 8: SURFACE: expected at least 2 numbers"),
    (GOOD.replace("0 6 0 1 0", "0 6 0 1"), "line 14: SECTION"),
    (GOOD.replace("0 6 0 1 0", "0 6 0 -1 0"), "line 14: SECTION: Chord"),
    (GOOD.replace("0 6 0 1 0", "0 6 0 1 95"), "line 14: SECTION: Ainc"),
    (GOOD.replace("0 6 0 1 0", "0 0 0 1 0"), "every SECTION at one y and z"),
    (GOOD.replace("0 6 0 1 0", "0 -6 0 1 0").replace("0 0 0 2 0", "0 6 0 2 0"), "crosses y = 0"),
    (GOOD + "NACA\n2412x\n", "line 16: NACA"),
    (GOOD + "AIRFOIL\n1 0\n0 0\n", "line 15: AIRFOIL"),
    (GOOD + "CLAF\n", "line 15: CLAF: missing"),
    (GOOD.replace("YDUPLICATE\n0\n", "YDUPLICATE\nzero\n"), "line 10: YDUPLICATE"),
    (HEADER + "SURFACE\nWing\n8 1.0 6 1.0\nSECTION\n0 0 0 2 0\n", "line 6: SURFACE: 'Wing' needs at least two"),
    (GOOD.replace("SURFACE\nWing\n8 1.0 6 1.0", "SURFACE\nWing\n8 1.0 6 1.0\nNOWAKE"), "no lifting surface left"),
]


@pytest.mark.parametrize("text, expected", MALFORMED)
def test_malformed_avl_file_is_one_line_and_writes_nothing(tmp_path, text, expected):
    src = tmp_path / "bad.avl"
    src.write_text(text, encoding="utf-8")
    res = runner.invoke(app, ["import", "avl", str(src), "--airfoils", "thin"])
    lines = [line for line in res.output.splitlines() if line.strip() and not line.startswith("notice:")]
    assert res.exit_code == 2, res.output
    assert len(lines) == 1 and "Traceback" not in res.output, res.output
    assert lines[0].startswith(f"error: {src}: ") and expected in lines[0], lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.avl"]


@pytest.mark.parametrize(
    "args, expected",
    [
        ([], "--reynolds RE or --velocity V"),
        (["--reynolds", "1e6", "--velocity", "100"], "--reynolds RE or --velocity V, not both"),
        (["--reynolds", "nan"], "--reynolds"),
        (["--velocity", "-3"], "--velocity"),
        (["--reynolds", "1e6", "--units", "furlongs"], "--units"),
        (["--reynolds", "1e6", "--out", "x.csv"], "--out"),
        (["--airfoils", "xfoil"], "--airfoils"),
        (["--airfoils", "thin", "--length-unit", "yd"], "--length-unit"),
        (["--airfoils", "thin", "--low-aspect", "maybe"], "--low-aspect"),
        (["--airfoils", "thin", "--section", "naca"], "--section: expected NAME=TABLE.csv"),
        (["--airfoils", "thin", "--section", "flat_plate=missing.csv"], "--section flat_plate: no such file"),
    ],
)
def test_bad_import_option_is_one_line(tmp_path, args, expected):
    src = tmp_path / "w.avl"
    src.write_text(GOOD, encoding="utf-8")
    res = runner.invoke(app, ["import", "avl", str(src), *args])
    lines = [line for line in res.output.splitlines() if line.strip()]
    assert res.exit_code == 2 and len(lines) == 1 and expected in lines[0], res.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["w.avl"]


def test_a_mass_file_is_read_as_every_input_is(tmp_path, monkeypatch):
    """The .mass file beside the AVL file goes through the bounded reader: one larger than the
    limit (`tunnel.sections.textfile.MAX_TEXT_BYTES`, lowered here) is refused in one line
    naming it and its size, before it is read, and nothing is written."""
    from tunnel.sections import textfile

    src = tmp_path / "w.avl"
    src.write_text(GOOD, encoding="utf-8")
    (tmp_path / "w.mass").write_text("# mass file\n" + "#\n" * 600 + "Lunit = 0.0254 m\n", encoding="utf-8")
    monkeypatch.setattr(textfile, "MAX_TEXT_BYTES", 1000)
    res = runner.invoke(app, ["import", "avl", str(src), "--out", str(tmp_path / "w.toml"), "--airfoils", "thin"])
    lines = [line for line in res.output.splitlines() if line.strip()]
    assert res.exit_code == 2 and len(lines) == 1, res.output
    assert "w.mass" in lines[0] and "1000" in lines[0], res.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["w.avl", "w.mass"]


def test_a_bad_mass_file_unit_is_one_line(tmp_path):
    src = tmp_path / "w.avl"
    src.write_text(GOOD, encoding="utf-8")
    (tmp_path / "w.mass").write_text("Lunit = 1.0 furlong\n", encoding="utf-8")
    res = runner.invoke(app, ["import", "avl", str(src), "--airfoils", "thin"])
    assert res.exit_code == 2 and "Lunit" in res.output and "--length-unit" in res.output, res.output
    res = runner.invoke(app, ["import", "avl", str(src), "--airfoils", "thin", "--length-unit", "ft"])
    assert res.exit_code == 0, res.output
