"""Specimen and rig files: the committed ones load, bad ones give one clear line."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import ROOT
from tunnel.config.rigs import FlightRig, PitchOscRig, RollOscRig, StaticRig
from tunnel.io.toml import InputError, load_rig, load_specimen, parse_alpha_list

SPECIMENS = ROOT / "specimens"
RIGS = ROOT / "rigs"

BASIC = "naca_64_2_415"
DROOPED = "naca_64_2_415_drooped"
TAIL = "naca_65_1_012"


# --------------------------------------------------------------------------- committed files


@pytest.mark.parametrize("stem", ["basic_wing", "drooped_wing", "yankee", "yankee_drooped"])
def test_committed_specimens_load(stem):
    path = SPECIMENS / f"{stem}.toml"
    sp = load_specimen(path)
    assert sp.units == "ft-slug-s"
    assert sp.reference_area == pytest.approx(24.46 * 4.0)
    assert sp.reference_span == 24.46 and sp.reference_chord == 4.0
    np.testing.assert_array_equal(sp.moment_center, [0.0, 0.0, 0.0])
    assert sp.source_text == path.read_text(encoding="utf-8")
    assert sp.source_path == str(path)
    assert (sp.mass.weight, sp.mass.Ixx, sp.mass.Iyy, sp.mass.Izz, sp.mass.Ixz) == (1543.0, 609.0, 745.0, 1268.0, 0.0)

    wing = sp.surfaces[sp.surface_index("wing")]
    assert wing.kind == "mirrored" and wing.n_panels == 8 and wing.n_half == 4
    np.testing.assert_allclose(wing.stations, [0.0, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_array_equal(wing.chords, [4.0] * 8)
    np.testing.assert_array_equal(wing.root_quarter_chord, [0.04, 0.0, 0.0])
    assert wing.span == 24.46
    assert wing.dihedral == pytest.approx(math.radians(5.0))
    assert wing.incidence == pytest.approx(math.radians(3.5))
    assert wing.sweep == 0.0
    if "drooped" in stem:
        assert wing.sections == (DROOPED, DROOPED, BASIC, BASIC, BASIC, BASIC, DROOPED, DROOPED)
    else:
        assert wing.sections == (BASIC,) * 8
    for name in set(wing.sections):
        assert name in sp.sections

    if stem.startswith("yankee"):
        assert [s.name for s in sp.surfaces] == ["wing", "tail", "fin"]
        tail = sp.surfaces[1]
        assert tail.kind == "mirrored" and tail.n_panels == 8
        np.testing.assert_array_equal(tail.chords, [1.848, 2.203, 2.559, 2.915, 2.915, 2.559, 2.203, 1.848])
        np.testing.assert_array_equal(tail.root_quarter_chord, [-11.0, 0.0, 0.0])
        assert tail.span == 7.46 and tail.incidence == 0.0 and tail.dihedral == 0.0 and tail.sweep == 0.0
        assert tail.sections == (TAIL,) * 8
        fin = sp.surfaces[2]
        assert fin.kind == "single" and fin.n_panels == 3
        np.testing.assert_allclose(fin.stations, [0.0, 1 / 3, 2 / 3, 1.0])
        np.testing.assert_array_equal(fin.chords, [3.040, 2.527, 2.015])
        np.testing.assert_array_equal(fin.root_quarter_chord, [-10.395, 0.0, -1.053])
        assert fin.span == 3.375
        assert fin.dihedral == pytest.approx(math.pi / 2)
        assert fin.sweep == pytest.approx(math.radians(20.56))
        assert fin.sections == (TAIL,) * 3
    else:
        assert len(sp.surfaces) == 1


def test_committed_rigs_load():
    st = load_rig(RIGS / "static.toml")
    assert isinstance(st, StaticRig) and st.kind == "static" and st.units == "ft-slug-s"
    assert st.velocity == 103.0 and st.density == 0.002377
    np.testing.assert_array_equal(st.alpha_deg, np.arange(-4.0, 25.0))
    assert st.beta_deg == 0.0 and st.direction == "both"
    assert (st.pb2v, st.qc2v, st.rb2v) == (0.0, 0.0, 0.0)

    ro = load_rig(RIGS / "roll_osc.toml")
    assert isinstance(ro, RollOscRig)
    assert len(ro.alpha_deg) == 21 and ro.alpha_deg[-1] == 40.0
    assert ro.amplitude_deg == 15.0
    assert (ro.frequency_hz, ro.cycles, ro.steps_per_cycle) == (0.3, 3, 120)
    assert ro.velocity == 103.0 and ro.density == 0.002377

    po = load_rig(RIGS / "pitch_osc.toml")
    assert isinstance(po, PitchOscRig)
    np.testing.assert_array_equal(po.alpha_deg, np.arange(0.0, 21.0, 2.0))
    assert po.amplitude_deg == 5.0
    assert (po.frequency_hz, po.cycles, po.steps_per_cycle) == (1.0, 3, 120)
    k = 2 * math.pi * po.frequency_hz * 4.0 / (2 * po.velocity)
    assert k == pytest.approx(0.12, abs=0.005)


# --------------------------------------------------------------------------- tmp specimens


def write_table(path: Path, lo: float = -180.0, hi: float = 180.0, step: float = 5.0) -> None:
    """A smooth synthetic section table covering lo..hi deg."""
    lines = ["# source: synthetic table written by tests/io/test_toml.py (not an airfoil)", "alpha_deg,cl,cd,cm"]
    for a in np.arange(lo, hi + step / 2, step):
        r = math.radians(a)
        lines.append(f"{a:.1f},{math.sin(2 * r):.6f},{0.01 + math.sin(r) ** 2:.6f},{-0.1 * math.sin(r):.6f}")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


GOOD = """\
name = "test specimen"
units = "ft-slug-s"

[reference]
area = 10.0
span = 5.0
chord = 2.0
moment_center = [0.0, 0.0, 0.0]

[sections.a]
table = "a.csv"

[sections.b]
table = "b.csv"

[[surfaces]]
name = "wing"
kind = "mirrored"
root_quarter_chord = [0.0, 0.0, 0.0]
span = 5.0
dihedral_deg = 5.0
incidence_deg = 2.0
chords = [2.0, 2.0, 2.0, 2.0]
sections = "a"

[[surfaces]]
name = "tail"
kind = "mirrored"
root_quarter_chord = [-4.0, 0.0, 0.0]
span = 2.0
chords = [1.0, 1.0, 1.0, 1.0]
sections = "b"
"""

TAIL_CHORDS = "chords = [1.0, 1.0, 1.0, 1.0]"


@pytest.fixture
def spec(tmp_path, monkeypatch):
    """Write a specimen ``x.toml`` (with tables a.csv, b.csv) in a fresh cwd; returns a loader."""
    monkeypatch.chdir(tmp_path)
    write_table(tmp_path / "a.csv")
    write_table(tmp_path / "b.csv")

    def make(text: str, name: str = "x.toml"):
        (tmp_path / name).write_text(text, encoding="utf-8")
        return load_specimen(name)

    return make


def error_line(spec, text: str) -> str:
    with pytest.raises(InputError) as info:
        spec(text)
    line = str(info.value)
    assert "\n" not in line
    assert line.startswith("x.toml: ")
    return line


def replaced(old: str, new: str, text: str = GOOD) -> str:
    assert old in text
    return text.replace(old, new)


def test_good_tmp_specimen(spec):
    sp = spec(GOOD)
    assert sp.source_path == "x.toml" and sp.source_text == GOOD
    assert sp.mass is None
    assert sp.surfaces[0].incidence == pytest.approx(math.radians(2.0))
    assert sp.surfaces[1].dihedral == 0.0 and sp.surfaces[1].sweep == 0.0  # defaults
    assert set(sp.sections) == {"a", "b"}


def test_negative_chord(spec):
    line = error_line(spec, replaced(TAIL_CHORDS, "chords = [1.0, 1.0, 1.0, -4.0]"))
    assert line == "x.toml: surfaces[1].chords[3]: chord must be > 0 (got -4.0)"


@pytest.mark.parametrize(
    "old, new, message",
    [
        (
            TAIL_CHORDS,
            "chords = [1.0, 1.0, 1.0, 4e155]",
            "surfaces[1].chords[3]: a chord must be within 1e-30 .. 1e+30",
        ),
        (
            TAIL_CHORDS,
            "chords = [1.0, 1.0, 1.0, 1e-31]",
            "surfaces[1].chords[3]: a chord must be within 1e-30 .. 1e+30",
        ),
        ("span = 5.0\nchord", "span = 1e300\nchord", "reference.span: a length must be within 1e-30 .. 1e+30"),
        ("area = 10.0", "area = 1e61", "reference.area: an area must be within 1e-60 .. 1e+60"),
        (
            "[-4.0, 0.0, 0.0]",
            "[-4.0, 0.0, -2e30]",
            "surfaces[1].root_quarter_chord[2]: a length must be within 0 .. 1e+30",
        ),
        ("span = 2.0", "span = 1e31", "surfaces[1].span: a length must be within 1e-30 .. 1e+30"),
    ],
)
def test_lengths_outside_what_the_solver_computes_with(spec, old, new, message):
    """A length beyond 1e30 (or a chord or span below 1e-30, an area outside their squares) is
    refused in one line: the segment law's products of four lengths would overflow (a chord of
    4e155 ended in a LinAlgError traceback, a span of 1e300 in a result of NaN) or sink under
    its 1e-300 guard.  The bounds themselves load."""
    from tunnel.io.specimen_schema import MAX_LENGTH, MIN_LENGTH

    got = {"4e155": 4e155, "1e-31": 1e-31, "1e300": 1e300, "1e61": 1e61, "-2e30": -2e30, "1e31": 1e31}
    (value,) = (v for k, v in got.items() if k in new)
    assert error_line(spec, replaced(old, new)) == (
        f"x.toml: {message} in magnitude, the lengths the solver computes with (got {value!r})"
    )
    edge = replaced(TAIL_CHORDS, f"chords = [1.0, 1.0, {MAX_LENGTH!r}, {MIN_LENGTH!r}]")
    assert list(spec(edge).surfaces[1].chords[2:]) == [MAX_LENGTH, MIN_LENGTH]


def test_a_key_shaped_like_a_union_tag_stays_in_the_path(spec):
    """Section names with a dash (``wing-tip``) have the form of pydantic's union member tags
    (``constrained-str``), which the error's key path drops after a union field; after a table
    of sections they are the file's keys and stay, with two sections wrong at once too."""
    text = replaced("[sections.a]\n", "[sections.wing-tip]\ntau_separation = -1.0\n")
    text = replaced("[sections.b]\n", "[sections.root-cut]\ntau_separation = -2.0\n", text)
    text = replaced('sections = "a"', 'sections = "wing-tip"', text)
    text = replaced('sections = "b"', 'sections = "root-cut"', text)
    assert error_line(spec, text) == "x.toml: sections.wing-tip.tau_separation: must be >= 0 (got -1.0)"


def test_missing_key(spec):
    assert error_line(spec, replaced("area = 10.0\n", "")) == "x.toml: reference.area: missing key"
    assert error_line(spec, replaced('name = "tail"\n', "")) == "x.toml: surfaces[1].name: missing key"


def test_wrong_type(spec):
    line = error_line(spec, replaced("span = 2.0", 'span = "2.0"'))
    assert line == "x.toml: surfaces[1].span: expected a number (got string '2.0')"
    line = error_line(spec, replaced("moment_center = [0.0, 0.0, 0.0]", "moment_center = [0.0, 0.0]"))
    assert line == "x.toml: reference.moment_center: expected 3 values, x y z (got 2)"
    line = error_line(
        spec, replaced("[sections.b]\n", "[sections.b]\ntable = 3\n", GOOD.replace('table = "b.csv"\n', ""))
    )
    assert line == "x.toml: sections.b.table: expected a string (got number 3)"
    line = error_line(
        spec, replaced('kind = "mirrored"\nroot_quarter_chord = [-4.0', 'kind = "double"\nroot_quarter_chord = [-4.0')
    )
    assert line == "x.toml: surfaces[1].kind: expected 'mirrored' or 'single' (got string 'double')"
    assert error_line(spec, replaced("area = 10.0", "area = 0.0")) == "x.toml: reference.area: must be > 0 (got 0.0)"


def test_unknown_key(spec):
    line = error_line(spec, replaced('name = "tail"\n', 'name = "tail"\ndihedral = 5.0\n'))
    assert line.startswith("x.toml: surfaces[1].dihedral: unknown key 'dihedral' (allowed: name, kind,")
    assert "dihedral_deg" in line
    line = error_line(spec, replaced("chord = 2.0\n", "chord = 2.0\nmac = 2.0\n"))
    assert line.startswith("x.toml: reference.mac: unknown key 'mac'")


def test_unknown_section(spec):
    line = error_line(spec, replaced('sections = "b"', 'sections = "c"'))
    assert line == "x.toml: surfaces[1].sections: unknown section 'c' (known: a, b)"
    line = error_line(spec, replaced('sections = "b"', 'sections = ["b", "b", "x", "b"]'))
    assert line == "x.toml: surfaces[1].sections[2]: unknown section 'x' (known: a, b)"
    line = error_line(spec, replaced('sections = "b"', 'sections = ["b", "b"]'))
    assert line == "x.toml: surfaces[1].sections: 4 panels need 4 section names (got 2)"


def test_chords_and_panels(spec):
    both = replaced(TAIL_CHORDS, TAIL_CHORDS + "\npanels = 4\nstations = [0.0, 1.0]\nstation_chords = [1.0, 1.0]")
    line = error_line(spec, both)
    assert line.startswith("x.toml: surfaces[1]: give either 'chords' or 'panels'")
    line = error_line(spec, replaced(TAIL_CHORDS + "\n", ""))
    assert line.startswith("x.toml: surfaces[1].chords: missing key")
    line = error_line(spec, replaced(TAIL_CHORDS, "chords = [1.0, 1.0, 1.0]"))
    assert line.startswith("x.toml: surfaces[1].chords: a mirrored surface needs an even number of chords")
    line = error_line(spec, replaced(TAIL_CHORDS, TAIL_CHORDS + '\nspacing = "uniform"'))
    assert line.startswith("x.toml: surfaces[1].spacing: only with 'panels'")


PLANFORM = """\
panels = 4
spacing = "uniform"
stations = [0.0, 0.5, 1.0]
station_chords = [2.0, 2.0, 1.0]
station_sections = ["a", "b", "b"]"""


def test_planform_form(spec):
    text = replaced(TAIL_CHORDS, PLANFORM).replace('sections = "b"\n', "")
    tail = spec(text).surfaces[1]
    np.testing.assert_allclose(tail.stations, [0.0, 0.25, 0.5, 0.75, 1.0])
    half = [2.0, 2.0, 1.75, 1.25]  # chord interpolated at each panel's mid-span
    np.testing.assert_allclose(tail.chords, half[::-1] + half)
    half_sections = ["a", "a", "b", "b"]  # section of the nearest station inboard of the midpoint
    assert tail.sections == tuple(half_sections[::-1] + half_sections)

    cosine = spec(text.replace('"uniform"', '"cosine"')).surfaces[1]
    np.testing.assert_allclose(cosine.stations, np.sin(np.pi / 2 * np.arange(5) / 4))
    assert cosine.stations[-1] == 1.0
    single = spec(
        text.replace('"uniform"', '"cosine"').replace(
            'kind = "mirrored"\nroot_quarter_chord = [-4.0', 'kind = "single"\nroot_quarter_chord = [-4.0'
        )
    )
    fin = single.surfaces[1]
    assert fin.n_panels == 4 and len(fin.chords) == 4
    np.testing.assert_allclose(fin.stations, 0.5 * (1 - np.cos(np.pi * np.arange(5) / 4)))

    one_name = spec(replaced(TAIL_CHORDS, PLANFORM.replace('station_sections = ["a", "b", "b"]', "")))
    assert one_name.surfaces[1].sections == ("b",) * 8

    line = error_line(spec, replaced(TAIL_CHORDS, PLANFORM))
    assert line == "x.toml: surfaces[1].sections: give either 'sections' or 'station_sections', not both"
    bad = text.replace("stations = [0.0, 0.5, 1.0]", "stations = [0.0, 0.5, 0.9]")
    assert error_line(spec, bad).startswith("x.toml: surfaces[1].stations: must increase strictly from 0 to 1")
    bad = text.replace("station_chords = [2.0, 2.0, 1.0]", "station_chords = [2.0, 1.0]")
    assert error_line(spec, bad) == "x.toml: surfaces[1].station_chords: expected 3 chords, one per station (got 2)"
    bad = text.replace("station_chords = [2.0, 2.0, 1.0]", "station_chords = [2.0, 2.0, -1.0]")
    assert error_line(spec, bad) == "x.toml: surfaces[1].station_chords[2]: chord must be > 0 (got -1.0)"
    bad = text.replace('["a", "b", "b"]', '["a", "z", "b"]')
    assert error_line(spec, bad) == "x.toml: surfaces[1].station_sections[1]: unknown section 'z' (known: a, b)"


def test_mass_block(spec):
    text = replaced("[sections.a]", "[mass]\nweight = 100.0\nIxx = 1.0\nIyy = 2.0\nIzz = 3.0\n\n[sections.a]")
    m = spec(text).mass
    assert (m.weight, m.Ixx, m.Iyy, m.Izz, m.Ixz) == (100.0, 1.0, 2.0, 3.0, 0.0)
    assert error_line(spec, text.replace("Iyy = 2.0", "Iyy = -2.0")) == "x.toml: mass.Iyy: must be > 0 (got -2.0)"


def test_loads_block(spec):
    assert spec(GOOD).section_moment is True  # default: cm included
    text = replaced("[sections.a]", "[loads]\nsection_moment = false\n\n[sections.a]")
    assert spec(text).section_moment is False
    line = error_line(spec, text.replace("section_moment = false", 'section_moment = "no"'))
    assert line.startswith("x.toml: loads.section_moment: ")
    line = error_line(spec, text.replace("section_moment = false", "moment = false"))
    assert line.startswith("x.toml: loads.moment: unknown key 'moment'")


def test_duplicate_surface_name(spec):
    line = error_line(spec, replaced('name = "tail"', 'name = "wing"'))
    assert line == "x.toml: surfaces[1].name: duplicate surface name 'wing' (also surfaces[0])"


def test_table_not_covering_full_circle(spec, tmp_path):
    write_table(tmp_path / "b.csv", lo=-20.0, hi=20.0)
    line = error_line(spec, GOOD)
    assert line.startswith("x.toml: sections.b.table: ")
    assert "b.csv" in line  # names the table
    assert "-20..20" in line and "180" in line  # and the gap: what it covers, what it needs


def test_missing_table(spec, tmp_path):
    (tmp_path / "b.csv").unlink()
    line = error_line(spec, GOOD)
    assert line.startswith("x.toml: sections.b.table: ")
    assert "b.csv" in line


def test_unreadable_toml(spec):
    line = error_line(spec, replaced("span = 2.0", "span = = 2.0"))
    assert line.startswith("x.toml: line 30, column 8: invalid TOML: ")
    assert "span = = 2.0" in line


def test_missing_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(InputError) as info:
        load_specimen("nope.toml")
    assert str(info.value).startswith("nope.toml: cannot read file")


def test_input_error_attributes():
    e = InputError("a/x.toml", "surfaces[0].span", "bad\nvalue")
    assert (e.file, e.key, e.message) == ("a/x.toml", "surfaces[0].span", "bad; value")
    assert str(e) == "a/x.toml: surfaces[0].span: bad; value"
    import pickle

    assert str(pickle.loads(pickle.dumps(e))) == str(e)


# --------------------------------------------------------------------------- tmp rigs


@pytest.fixture
def rig(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)

    def make(text: str):
        Path("x.toml").write_text(text, encoding="utf-8")
        return load_rig("x.toml")

    return make


def rig_error(rig, text: str) -> str:
    with pytest.raises(InputError) as info:
        rig(text)
    line = str(info.value)
    assert "\n" not in line and line.startswith("x.toml: ")
    return line


OSC = 'kind = "roll-osc"\nunits = "ft-slug-s"\nvelocity = 100.0\nalpha_deg = 10\namplitude_deg = 10.0\n'


def test_rig_values(rig):
    r = rig(OSC)
    assert r.alpha_deg == (10.0,) and r.amplitude_deg == 10.0
    assert r.cycles == 3 and r.density == 0.002377 and r.far_wake is None  # the kind's defaults
    assert rig(OSC.replace("alpha_deg = 10", "alpha_deg = [0, 5.5, -2]")).alpha_deg == (0.0, 5.5, -2.0)
    r = rig(OSC.replace("alpha_deg = 10", "alpha_deg = {start = 20, stop = 0, step = -5}"))
    assert r.alpha_deg == (20.0, 15.0, 10.0, 5.0, 0.0)
    assert rig(OSC.replace("alpha_deg = 10", 'alpha_deg = "0:10:5"')).alpha_deg == (0.0, 5.0, 10.0)
    static = rig('kind = "static"\nunits = "m-kg-s"\nbeta_deg = 4.0\npb2v = 0.05\nfar_wake = "truncate"\n')
    assert static.beta_deg == 4.0 and static.pb2v == 0.05 and static.units == "m-kg-s"
    assert static.alpha_deg == StaticRig().alpha_deg and static.far_wake == "truncate"
    with pytest.raises(ValueError, match="frozen"):  # a configuration is immutable
        static.pb2v = 1.0


def test_rig_errors(rig):
    assert rig_error(rig, OSC + "cycles = 1\n") == "x.toml: cycles: must be >= 2, the first 1 discarded (got 1)"
    assert rig_error(rig, OSC + "steps_per_cycle = 4\n") == "x.toml: steps_per_cycle: must be >= 8 (got 4)"
    assert rig_error(rig, OSC + "cycles = 2.5\n") == "x.toml: cycles: expected an integer (got number 2.5)"
    assert (
        rig_error(rig, OSC.replace("velocity = 100.0", "velocity = -1.0")) == "x.toml: velocity: must be > 0 (got -1.0)"
    )
    assert (
        rig_error(rig, OSC.replace("velocity = 100.0", "velocity = nan"))
        == "x.toml: velocity: must be a finite number (got nan)"
    )
    assert rig_error(rig, OSC + "frequency_hz = 0\n") == "x.toml: frequency_hz: must be > 0 (got 0)"
    assert (
        rig_error(rig, OSC.replace("amplitude_deg = 10.0", "amplitude_deg = 91.0"))
        == "x.toml: amplitude_deg: must be <= 90 (got 91.0)"
    )
    assert rig_error(rig, OSC.replace('"roll-osc"', '"yaw-osc"')).startswith(
        "x.toml: kind: expected 'static', 'pitch-osc', 'roll-osc', 'rotary' or 'free-flight' (got string 'yaw-osc')"
    )
    assert rig_error(rig, OSC.replace('kind = "roll-osc"\n', "")) == "x.toml: kind: missing key"
    assert rig_error(rig, OSC.replace('units = "ft-slug-s"\n', "")) == "x.toml: units: missing key"
    assert (
        rig_error(rig, OSC.replace('"ft-slug-s"', '"SI"'))
        == "x.toml: units: expected 'ft-slug-s' or 'm-kg-s' (got string 'SI')"
    )
    line = rig_error(rig, OSC.replace("roll-osc", "static"))
    assert line.startswith("x.toml: amplitude_deg: unknown key 'amplitude_deg'")
    line = rig_error(rig, OSC + 'direction = "up"\n')
    assert line.startswith("x.toml: direction: unknown key 'direction'")
    line = rig_error(rig, OSC + "beta_deg = 5.0\n")  # an oscillation rig has no sideslip
    assert line.startswith("x.toml: beta_deg: unknown key 'beta_deg'")
    assert (
        rig_error(rig, 'kind = "static"\nunits = "m-kg-s"\nbeta_deg = 91.0\n')
        == "x.toml: beta_deg: must be <= 90 (got 91.0)"
    )
    line = rig_error(rig, OSC.replace("alpha_deg = 10", "alpha_deg = {start = 0, stop = 10}"))
    assert line == "x.toml: alpha_deg.step: missing key"
    line = rig_error(rig, OSC.replace("alpha_deg = 10", "alpha_deg = {start = 0, stop = 10, step = -1}"))
    assert line.startswith("x.toml: alpha_deg: step -1 does not lead from 0 to 10")
    line = rig_error(rig, OSC.replace("alpha_deg = 10", 'alpha_deg = [0, "5"]'))
    assert line == "x.toml: alpha_deg[1]: expected a number (got string '5')"
    line = rig_error(rig, OSC.replace("alpha_deg = 10", 'alpha_deg = "0:x:2"'))
    assert line.startswith("x.toml: alpha_deg: not a number: 'x'")
    assert (
        rig_error(rig, 'kind = "static"\nunits = "m-kg-s"\ndirection = "sideways"\n')
        == "x.toml: direction: expected 'up', 'down' or 'both' (got string 'sideways')"
    )
    assert rig_error(rig, "kind = static\n").startswith("x.toml: line 1, column 8: invalid TOML")


def test_free_flight_rig_is_a_flight_configuration(rig):
    fr = rig('kind = "free-flight"\nunits = "ft-slug-s"\nalpha_deg = 12.0\ndt = 0.02\n')
    assert isinstance(fr, FlightRig) and fr.alpha_deg == 12.0 and fr.dt == 0.02 and fr.velocity is None
    assert rig_error(rig, 'kind = "free-flight"\n') == "x.toml: units: missing key"
    assert rig_error(rig, 'kind = "free-flight"\nunits = "ft-slug-s"\n[initial]\nalpha_deg = 10.0\n').startswith(
        "x.toml: initial: unknown key 'initial'"
    )


# --------------------------------------------------------------------------- angle lists


def test_parse_alpha_list():
    a = parse_alpha_list("0:40:2")
    assert a.size == 21 and a[0] == 0.0 and a[-1] == 40.0
    np.testing.assert_array_equal(parse_alpha_list("-4:24:1"), np.arange(-4.0, 25.0))
    np.testing.assert_array_equal(parse_alpha_list("0:0.3:0.1"), [0.0, 0.1, 0.2, 0.3])
    np.testing.assert_array_equal(parse_alpha_list("0:1:0.1"), np.round(np.arange(11) * 0.1, 10))
    assert parse_alpha_list("0:1:0.1")[3] == 0.3
    np.testing.assert_array_equal(parse_alpha_list("40:0:-10"), [40.0, 30.0, 20.0, 10.0, 0.0])
    np.testing.assert_array_equal(parse_alpha_list("0:5:2"), [0.0, 2.0, 4.0])  # stop not on the grid
    np.testing.assert_array_equal(parse_alpha_list("7:7:1"), [7.0])
    np.testing.assert_array_equal(parse_alpha_list(" 10, 0 ,-5.5"), [10.0, 0.0, -5.5])
    np.testing.assert_array_equal(parse_alpha_list("12"), [12.0])


@pytest.mark.parametrize("text", ["-0.9:0.9:0.3", "-2.1:0.7:0.35", "0.9:-0.9:-0.15", "-2:0:1", "2:0:-1"])
def test_a_grid_through_zero_holds_positive_zero(text):
    """The zero of a start:stop:step grid is +0.0, never -0.0 (which would print as "-0" in a
    file or a table).  -0.9 + 3 * 0.3 is -1.1e-16 in floating point, which the rounding to 10
    decimals makes -0.0: the first two grids give -0.0 without the guard of
    `tunnel.config.validation.angle_range`.  (``-0.0 == 0.0`` is true, so only the sign bit
    can tell them apart.)"""
    values = parse_alpha_list(text)
    zeros = values[values == 0.0]
    assert zeros.size == 1 and not np.signbit(zeros[0])


@pytest.mark.parametrize(
    "text",
    [
        "",
        "  ",
        "0:40",
        "0:40:2:1",
        "0:40:0",
        "0:40:-2",
        "40:0:2",
        "a,b",
        "1,,2",
        "0:x:1",
        "nan",
        "0:inf:1",
        "0:1e9:1e-9",
    ],
)
def test_parse_alpha_list_rejects(text):
    with pytest.raises(ValueError):
        parse_alpha_list(text)


def test_data_model_errors_map_to_key_paths(spec, monkeypatch):
    """A `tunnel.specimen.FieldError` of the dataclasses carries its field (and element, or
    surface) as data; the loader names the file key from those attributes, not from the text."""
    import tunnel.specimen as model
    from tunnel.specimen import FieldError

    real_surface = model.Surface

    def raising(field, message, **where):
        def build(*args, **kwargs):
            raise FieldError(field, message, **where)

        return build

    # the attributes decide the key: a message that reads like another field changes nothing
    monkeypatch.setattr(model, "Surface", raising("chords", "span: chord must be > 0 (got 0.0)", index=2))
    assert error_line(spec, GOOD) == "x.toml: surfaces[0].chords[2]: span: chord must be > 0 (got 0.0)"
    monkeypatch.setattr(model, "Surface", raising("span", "must be > 0 (got 0.0)"))
    assert error_line(spec, GOOD) == "x.toml: surfaces[0].span: must be > 0 (got 0.0)"
    monkeypatch.setattr(model, "Surface", real_surface)
    monkeypatch.setattr(model, "Specimen", raising("reference_chord", "must be > 0 (got 0.0)"))
    assert error_line(spec, GOOD) == "x.toml: reference.chord: must be > 0 (got 0.0)"
    monkeypatch.setattr(model, "Specimen", raising("sections", "unknown section 'q'", surface="tail"))
    assert error_line(spec, GOOD) == "x.toml: surfaces[1].sections: unknown section 'q'"
    monkeypatch.setattr(model, "MassProperties", raising("Izz", "must be > 0 (got 0.0)"))
    text = replaced("[sections.a]", "[mass]\nweight = 100.0\nIxx = 1.0\nIyy = 2.0\nIzz = 3.0\n\n[sections.a]")
    assert error_line(spec, text) == "x.toml: mass.Izz: must be > 0 (got 0.0)"


def test_field_errors_of_the_data_model_carry_their_field():
    """The dataclasses' own checks raise `FieldError` with the field and element as attributes."""
    import numpy as np

    from tunnel.specimen import FieldError, Surface

    with pytest.raises(FieldError) as err:
        Surface(
            "w", "single", np.zeros(3), 1.0, 0.0, 0.0, 0.0, np.array([0.0, 0.5, 1.0]), np.array([1.0, 0.0]), ("a",) * 2
        )
    assert (err.value.field, err.value.index, err.value.message) == ("chords", 1, "chord must be > 0 (got 0.0)")
    assert str(err.value) == "chords[1]: chord must be > 0 (got 0.0)"


def test_tip_refinement(spec):
    """``tip_refinement_chords``: each panel whose inner edge lies within that many tip chords
    of a tip is cut into two equal panels with its chord and section (the tip zone of the
    deep stall, docs/validation.md section 10); both tips of a mirrored surface, the tip of
    a single one; 0 (the default) is the surface itself."""
    from tunnel.aero.geometry import discretize

    text = replaced(TAIL_CHORDS, PLANFORM).replace('sections = "b"\n', "")
    plain = spec(text).surfaces[1]
    zero = spec(text.replace("station_sections", "tip_refinement_chords = 0.0\nstation_sections")).surfaces[1]
    assert np.array_equal(zero.stations, plain.stations) and np.array_equal(zero.chords, plain.chords)
    # half-span 1.0, tip chord 1.25: 0.5 tip chords reach the inner edges at 0.5 and 0.75
    sp = spec(text.replace("station_sections", "tip_refinement_chords = 0.5\nstation_sections"))
    tail = sp.surfaces[1]
    np.testing.assert_array_equal(tail.stations, [0.0, 0.25, 0.5, 0.625, 0.75, 0.875, 1.0])
    half = [2.0, 2.0, 1.75, 1.75, 1.25, 1.25]
    np.testing.assert_array_equal(tail.chords, half[::-1] + half)
    assert tail.sections == tuple(["b"] * 4 + ["a"] * 4 + ["b"] * 4)
    lat = discretize(sp)
    tail_rows = np.arange(lat.n_panels)[-12:]
    widths = lat.width[tail_rows]
    np.testing.assert_allclose(widths, widths[::-1], rtol=0, atol=1e-15)  # the halves mirror each other
    np.testing.assert_allclose(widths.sum(), 2.0, rtol=1e-14)  # the span is unchanged

    single = spec(
        text.replace(
            'kind = "mirrored"\nroot_quarter_chord = [-4.0', 'kind = "single"\nroot_quarter_chord = [-4.0'
        ).replace("station_sections", "tip_refinement_chords = 0.45\nstation_sections")
    ).surfaces[1]
    # span 2.0, tip chord 1.25: 0.5625 from the tip reaches the last panel's inner edge (0.5 from it) only
    np.testing.assert_array_equal(single.stations, [0.0, 0.25, 0.5, 0.75, 0.875, 1.0])
    np.testing.assert_array_equal(single.chords, [2.0, 2.0, 1.75, 1.25, 1.25])

    line = error_line(spec, text.replace("station_sections", "tip_refinement_chords = -1.0\nstation_sections"))
    assert line.startswith("x.toml: surfaces[1].tip_refinement_chords: ")
    assert "-1.0" in line


def test_panel_edges_and_twist(spec):
    """``panel_edges``, ``twist_deg`` and ``control_fractions`` with ``chords`` (the panels of an imported AVL surface,
    docs/theory.md section 11): the panels' bound vortices end at the given fractions of the
    half-span, and each panel's chord turns by its twist on top of ``incidence_deg``, nose up
    about the span line.  Closed form (linear maps of the numbers): 1e-12."""
    from tunnel.aero.geometry import discretize

    text = replaced(
        TAIL_CHORDS,
        "chords = [1.0, 1.0, 1.0, 1.0]\npanel_edges = [0.0, 0.2, 1.0]\ntwist_deg = [-3.0, 1.0, 1.0, -3.0]",
    )
    sp = spec(text)
    tail = sp.surfaces[1]
    np.testing.assert_array_equal(tail.stations, [0.0, 0.2, 1.0])
    np.testing.assert_allclose(np.degrees(tail.twist), [-3.0, 1.0, 1.0, -3.0], rtol=0, atol=1e-12)
    lat = discretize(sp)
    rows = np.arange(lat.n_panels)[-4:]
    np.testing.assert_allclose(lat.b[rows, 1], [-0.2, 0.0, 0.2, 1.0], rtol=0, atol=1e-12)
    incidence = np.degrees(np.arctan2(-lat.chord_dir[rows, 2], lat.chord_dir[rows, 0]))
    np.testing.assert_allclose(incidence, [-3.0, 1.0, 1.0, -3.0], rtol=0, atol=1e-12)
    assert lat.pairs.tolist()[-2:] == [[rows[0], rows[3]], [rows[1], rows[2]]]  # still exact mirror images
    # an untwisted surface is the same lattice, bit for bit, with or without twist_deg = 0
    flat = spec(replaced(TAIL_CHORDS, "chords = [1.0, 1.0, 1.0, 1.0]\ntwist_deg = [0.0, 0.0, 0.0, 0.0]"))
    a, b = discretize(flat), discretize(spec(GOOD))
    for key in ("a", "b", "control", "chord_dir", "normal"):
        assert np.array_equal(getattr(a, key), getattr(b, key)), key

    # control_fractions: the control point at that fraction of the panel from its edge nearer the root
    cf = spec(text.replace("twist_deg", "control_fractions = [0.75, 0.25, 0.25, 0.75]\ntwist_deg"))
    lat2 = discretize(cf)
    span_y = lat2.control[rows, 1]
    np.testing.assert_allclose(span_y, [-(0.2 + 0.75 * 0.8), -0.25 * 0.2, 0.25 * 0.2, 0.2 + 0.75 * 0.8], atol=1e-12)
    assert lat2.pairs.tolist()[-2:] == [[rows[0], rows[3]], [rows[1], rows[2]]]
    assert np.array_equal(lat2.midpoint, lat.midpoint)  # loads stay at the bound vortices' midpoints
    for old, new, key, what in (
        ("[0.0, 0.2, 1.0]", "[0.0, 1.0]", "panel_edges", "need 3 edges"),
        ("[0.0, 0.2, 1.0]", "[0.0, 0.5, 0.4]", "panel_edges", "must increase strictly"),
        ("[-3.0, 1.0, 1.0, -3.0]", "[1.0, 1.0]", "twist_deg", "4 panels need 4 angles"),
        ("[-3.0, 1.0, 1.0, -3.0]", "[-3.0, 1.0, 1.0, -2.0]", "twist_deg", "must mirror"),
        ("twist_deg", "control_fractions = [0.5, 0.4, 0.5, 0.5]\ntwist_deg", "control_fractions", "must mirror"),
        ("twist_deg", "control_fractions = [0.5, 0.5]\ntwist_deg", "control_fractions", "need 4 fractions"),
    ):
        line = error_line(spec, replaced(old, new, text))
        assert line.startswith(f"x.toml: surfaces[1].{key}: ") and what in line, line
    line = error_line(
        spec, replaced(TAIL_CHORDS, PLANFORM).replace("station_sections", "twist_deg = [1.0]\nstation_sections")
    )
    assert line.startswith("x.toml: surfaces[1].twist_deg: only with 'chords'"), line


def test_close_pairs_are_the_k_d_tree_pairs():
    """The coincident-panel check finds its pairs without scipy.spatial below 4096 points; the
    reference is scipy's k-d tree (`cKDTree.query_pairs`, Euclidean distance <= r), on
    integer-lattice points (many exact ties, scaled by 1e-10 to 1) at radii 0 to 1."""
    from scipy.spatial import cKDTree

    from tunnel.io.toml import _close_pairs

    rng = np.random.default_rng(1)
    for _ in range(100):
        n = int(rng.integers(2, 40))
        points = rng.integers(0, 4, (n, 3)).astype(float) * rng.choice([1e-10, 0.3, 1.0])
        tolerance = float(rng.choice([0.0, 1e-9, 0.5, 1.0]))
        expected = cKDTree(points).query_pairs(tolerance, output_type="ndarray").reshape(-1, 2)
        expected = expected[np.lexsort((expected[:, 1], expected[:, 0]))]
        np.testing.assert_array_equal(_close_pairs(points, tolerance), expected)
