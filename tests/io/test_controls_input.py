"""Bad control input: one line naming the file and key (or the option), exit code 2.

A control outside its surface, a chord fraction out of range, a deflection of 90 deg or
more, an unknown control name in a rig option or a maneuver (issue 31, item 4)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from tests.conftest import ROOT
from tunnel.config.rigs import ConfigError, check_controls, override, rig_for
from tunnel.io.maneuver import load_flight_rig
from tunnel.io.toml import InputError, load_specimen

YANKEE = ROOT / "specimens" / "yankee.toml"


def _specimen_with(tmp_path, control: str):
    text = YANKEE.read_text(encoding="utf-8")
    marker = 'sections = "naca_64_2_415"\n'
    text = text.replace(marker, marker + "\n[[surfaces.controls]]\n" + control + "\n", 1)
    for name in ("naca_64_2-415.csv", "naca_65_1-012.csv"):
        (tmp_path / "sections").mkdir(exist_ok=True)
        (tmp_path / "sections" / name).write_bytes((ROOT / "specimens" / "sections" / name).read_bytes())
    path = tmp_path / "x.toml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    "control, key, words",
    [
        ('name = "flap"\nspan_fractions = [0.2, 1.4]\nchord_fraction = 0.2', "span_fractions", "outside its surface"),
        ('name = "flap"\nspan_stations = [-1.0, 4.0]\nchord_fraction = 0.2', "span_stations", "outside its surface"),
        ('name = "flap"\nspan_fractions = [0.6, 0.2]\nchord_fraction = 0.2', "span_fractions", "outside its surface"),
        ('name = "flap"\nspan_fractions = [0.0, 0.4]\nchord_fraction = 0.7', "chord_fraction", "0.5"),
        ('name = "flap"\nchord_fraction = 0.2', "controls[0]", "span_fractions"),
        ('name = "aileron"\nspan_fractions = [0.0, 0.4]\nchord_fraction = 0.2', "controls[1].name", "twice"),
        ('name = "flap"\nspan_fractions = [0.0, 0.4]\nchord_fraction = 0.2\nhinge = 3', "controls[0].hinge", "unknown"),
    ],
)
def test_bad_specimen_control_is_one_line(tmp_path, control, key, words):
    path = _specimen_with(tmp_path, control)
    with pytest.raises(InputError) as exc:
        load_specimen(path)
    line = str(exc.value)
    assert "\n" not in line and str(path) in line and key in line and words in line, line


def test_span_stations_equal_fractions(tmp_path):
    """span_stations [length from the root] are the fractions times the half-span."""
    a = load_specimen(_specimen_with(tmp_path, 'name = "flap"\nspan_stations = [0.0, 6.115]\nchord_fraction = 0.2'))
    flap = a.surfaces[0].controls[0]
    assert (flap.span_start, flap.span_end) == (0.0, 0.5)


def test_rig_deflections_checked_against_the_specimen():
    spec = load_specimen(YANKEE)
    with pytest.raises(ConfigError) as exc:
        override(rig_for("static"), {"controls": {"aileron": 90.0}})
    assert exc.value.key == "controls.aileron" and "90" in exc.value.message
    with pytest.raises(ConfigError) as exc:
        check_controls(override(rig_for("static"), {"controls": {"elevator": 5.0}}), spec)
    assert exc.value.key == "controls.elevator" and "'aileron', 'rudder'" in exc.value.message
    check_controls(override(rig_for("roll-osc"), {"controls": {"aileron": 10.0, "rudder": -89.0}}), spec)


def test_maneuver_unknown_control_and_bad_history(tmp_path):
    base = (ROOT / "rigs" / "recovery_seeded.toml").read_text(encoding="utf-8")
    bad = tmp_path / "m.toml"
    bad.write_text(base.replace('name = "rudder"', 'name = "elevator"'), encoding="utf-8")
    rig, _ = load_flight_rig(bad)
    with pytest.raises(ConfigError) as exc:
        check_controls(rig, load_specimen(YANKEE))
    assert exc.value.key == "controls[1].name" and "unknown control 'elevator'" in exc.value.message
    for old, new, key in (
        ("deflection_deg = [0.0, 15.0, 15.0, 0.0]", "deflection_deg = [0.0, 95.0, 15.0, 0.0]", "deflection_deg[1]"),
        ("time = [0.0, 0.3, 0.8, 1.1]", "time = [0.0, 0.3, 0.3, 1.1]", "time[2]"),
        ("deflection_deg = [0.0, 15.0, 15.0, 0.0]", "deflection_deg = [0.0, 15.0]", "deflection_deg"),
        ("drop_bank_deg = 15.0", "", "event"),
    ):
        bad.write_text(base.replace(old, new, 1), encoding="utf-8")
        with pytest.raises(InputError) as exc:
            load_flight_rig(bad)
        assert key in str(exc.value) and "\n" not in str(exc.value), str(exc.value)


def _tunnel(*args, cwd):
    return subprocess.run([sys.executable, "-m", "tunnel", *args], capture_output=True, text=True, cwd=cwd)


def test_command_line_exit_2(tmp_path):
    """--control with an unknown name, 90 deg, or no '=': one line, exit 2, nothing written;
    a maneuver with an unknown control name: the same."""
    out = tmp_path / "r.h5"
    for arg, words in (("elevator=5", "unknown control"), ("aileron=90", "90"), ("aileron", "NAME=DEG")):
        r = _tunnel("static", str(YANKEE), "--alpha", "0", "--control", arg, "--out", str(out), cwd=tmp_path)
        assert r.returncode == 2 and "--control" in r.stderr and words in r.stderr, r.stderr
        assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
    bad = tmp_path / "m.toml"
    bad.write_text(
        (ROOT / "rigs" / "recovery_seeded.toml").read_text(encoding="utf-8").replace('"rudder"', '"elevator"'),
        encoding="utf-8",
    )
    r = _tunnel("fly", str(YANKEE), "--maneuver", str(bad), "--out", str(out), cwd=tmp_path)
    assert r.returncode == 2 and "controls[1].name" in r.stderr and "elevator" in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert not out.exists()
