"""Issue 14, hostile input: every listed traceback, crash or silent "ok" is now one line and exit 2.

Each test names the case of the issue it reproduces.  A refusal is checked for: exit code 2,
exactly one non-empty output line, that line naming the option or the file and key, no
traceback, and no result file written.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import pytest
from typer.testing import CliRunner

from tests.conftest import ROOT
from tunnel.cli.main import app

B = str(ROOT / "specimens" / "basic_wing.toml")
Y = str(ROOT / "specimens" / "yankee.toml")
TINY = ["--alpha", "4", "--cycles", "2", "--steps-per-cycle", "16", "--no-png"]
runner = CliRunner()


def refused(args, name, tmp_path=None):
    """Run the command line; assert a one-line refusal naming ``name``; return the line."""
    res = runner.invoke(app, args)
    lines = [line for line in res.output.splitlines() if line.strip()]
    assert res.exit_code == 2, res.output
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    assert len(lines) == 1 and name in lines[0] and "Traceback" not in res.output, res.output
    if tmp_path is not None:
        assert not (tmp_path / "o.h5").exists()
    return lines[0]


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    """A tiny roll-oscillation result file (one angle, 2 cycles of 16 steps)."""
    out = tmp_path_factory.mktemp("result") / "r.h5"
    res = runner.invoke(app, ["roll-osc", B, *TINY, "--out", str(out)])
    assert res.exit_code == 0, res.output
    return out


@pytest.fixture
def short_maneuver(tmp_path):
    """The seeded departure cut to 0.1 s (issue 14 item 6)."""

    def make(**replace):
        text = (ROOT / "rigs" / "departure_seeded.toml").read_text(encoding="utf-8")
        text = text.replace("duration = 6.0", "duration = 0.1")
        for old, new in replace.items():
            text = text.replace(old, new)
        path = tmp_path / "short.toml"
        path.write_text(text, encoding="utf-8")
        return str(path)

    return make


# --------------------------------------------------------------------------- item 2: wrong numbers as "ok"


@pytest.mark.parametrize(
    "option, value",
    [
        ("--amplitude", "1e9"),
        ("--amplitude", "91"),
        ("--amplitude", "0"),
        ("--velocity", "1e30"),
        ("--wake-chords", "inf"),
        ("--frequency", "nan"),
        ("--velocity", "-inf"),
    ],
)
def test_oscillation_option_outside_the_rules_is_refused(tmp_path, option, value):
    """roll-osc B S --amplitude 1e9 gave Clp -800763, --velocity 1e30 gave 2.2e24: refused now,
    by the rules that already held in rig files (amplitude (0, 90]) and the distance-flown rule."""
    name = option
    refused(["roll-osc", B, *TINY, option, value, "--out", str(tmp_path / "o.h5")], name, tmp_path)


@pytest.mark.parametrize(
    "option, value",
    [
        ("--beta", "1e9"),
        ("--beta", "nan"),
        ("--beta", "inf"),
        ("--pb2v", "nan"),
        ("--qc2v", "inf"),
        ("--velocity", "1e-300"),
    ],
)
def test_static_option_outside_the_rules_is_refused(tmp_path, option, value):
    """static B --pb2v nan ran to NaN with exit 0; --beta 1e9 was accepted; --velocity 1e-300
    gave a traceback (the dynamic pressure underflows to 0)."""
    refused(["static", B, "--alpha", "4", "--no-png", option, value, "--out", str(tmp_path / "o.h5")], option, tmp_path)


def test_frequency_1000_is_refused(tmp_path):
    """roll-osc B S --frequency 1000 gave Clp -38 as "ok": k = omega c/2V = 122, a shed wave of
    0.026 chords, which one chordwise element cannot represent."""
    line = refused(
        ["roll-osc", B, *TINY, "--frequency", "1000", "--out", str(tmp_path / "o.h5")], "--frequency", tmp_path
    )
    assert "shorter than the chord" in line


def test_frequency_beyond_the_verified_range_is_run_and_flagged(tmp_path):
    """roll-osc B S --frequency 5 (k = omega c/2V = 0.61): legal, but the summary says it is
    outside the verified range and the file records it."""
    out = tmp_path / "o.h5"
    res = runner.invoke(app, ["roll-osc", B, *TINY, "--frequency", "5", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "outside the verified range" in res.output and "reduced frequency" in res.output
    with h5py.File(out) as f:
        assert "above the verified 0.2" in f["rig"].attrs["outside_verified_range"]


# --------------------------------------------------------------------------- item 6: the segfault


@pytest.mark.parametrize("value", ["nan", "inf"])
def test_fly_tail_incidence_nan_or_inf(tmp_path, short_maneuver, value):
    """fly Y --maneuver <seeded, 0.1 s> --tail-incidence nan gave exit 139 (inf a traceback);
    run as a process, so that a crash would show as its signal."""
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "tunnel",
            "fly",
            Y,
            "--maneuver",
            short_maneuver(),
            "--tail-incidence",
            value,
            "--no-png",
            "--out",
            str(tmp_path / "o.h5"),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 2, proc.stderr
    lines = [line for line in (proc.stdout + proc.stderr).splitlines() if line.strip()]
    assert len(lines) == 1 and "--tail-incidence" in lines[0] and "finite" in lines[0]
    assert not (tmp_path / "o.h5").exists()


# --------------------------------------------------------------------------- item 9: tracebacks


def test_two_identical_surfaces_are_refused_by_validate(tmp_path):
    """Two identical surfaces: LinAlgError (singular matrix) in a run while validate said valid."""
    text = (
        Path(B)
        .read_text(encoding="utf-8")
        .replace('table = "sections/', f'table = "{(ROOT / "specimens" / "sections").as_posix()}/')
    )
    start = text.index("[[surfaces]]")
    twin = text + "\n" + text[start:].replace('name = "wing"', 'name = "wing_copy"', 1)
    path = tmp_path / "twin.toml"
    path.write_text(twin, encoding="utf-8")
    line = refused(["validate", str(path)], "twin.toml: surfaces[1]")
    assert "coincides" in line and "surfaces[0]" in line
    refused(["static", str(path), "--alpha", "4", "--no-png", "--out", str(tmp_path / "o.h5")], "surfaces[1]", tmp_path)


@pytest.mark.parametrize("altitude", ["1e9", "-1e6"])
def test_maneuver_altitude_outside_the_atmosphere_model(tmp_path, short_maneuver, altitude):
    """Maneuver altitude 1e9 or -1e6 ft: the atmosphere model covers -5..81 km."""
    path = short_maneuver(**{"altitude = 3000.0": f"altitude = {altitude}"})
    line = refused(
        ["fly", Y, "--maneuver", path, "--no-png", "--out", str(tmp_path / "o.h5")], "short.toml: altitude", tmp_path
    )
    assert "atmosphere" in line


def test_fly_and_modes_on_a_wing_only_specimen(tmp_path, short_maneuver):
    """fly / modes on the basic wing (no tail): tracebacks before."""
    line = refused(
        ["fly", B, "--maneuver", short_maneuver(), "--no-png", "--out", str(tmp_path / "o.h5")],
        "basic_wing.toml: surfaces",
        tmp_path,
    )
    assert "tail" in line
    refused(["modes", B, "--velocity", "130"], "basic_wing.toml: surfaces")


def test_modes_altitude_nan():
    refused(["modes", Y, "--velocity", "130", "--altitude", "nan"], "--altitude")
    refused(["modes", Y, "--velocity", "130", "--altitude", "1e9"], "--altitude")


def _damaged(result: Path, tmp_path: Path, name: str, change) -> str:
    path = tmp_path / name
    shutil.copy(result, path)
    with h5py.File(path, "r+") as f:
        change(f)
    return str(path)


def _shorten_time(f):
    t = f["cases/0000/time"][()]
    del f["cases/0000/time"]
    f["cases/0000/time"] = t[:5]


@pytest.mark.parametrize(
    "name, change, says",
    [
        ("no_reduction_alpha.h5", lambda f: f.__delitem__("reduction/alpha_deg"), "reduction/alpha_deg"),
        ("no_cl.h5", lambda f: f.__delitem__("cases/0000/coefficients/CL"), "coefficients/CL"),
        ("no_cases.h5", lambda f: f.__delitem__("cases/0000"), "no cases"),
        ("short_time.h5", _shorten_time, "time has 5 samples"),
        ("no_datasets.h5", lambda f: [f.__delitem__(k) for k in list(f)], "incomplete"),
        ("other_kind.h5", lambda f: f.attrs.__setitem__("rig", "pitch-osc"), "disagrees"),
    ],
)
def test_report_on_an_inconsistent_result_file(result, tmp_path, name, change, says):
    """report on a dataset-less or inconsistent HDF5: tracebacks or figures of nonsense before."""
    line = refused(["report", _damaged(result, tmp_path, name, change), "--out", str(tmp_path / "figs")], name)
    assert says in line
    assert not (tmp_path / "figs").exists() or not list((tmp_path / "figs").iterdir())


def test_report_on_a_corrupted_file(tmp_path):
    path = tmp_path / "corrupt.h5"
    path.write_bytes(b"\x89HDF\r\n\x1a\n" + os.urandom(4096))
    refused(["report", str(path)], "corrupt.h5")


def test_report_out_naming_an_existing_file(result, tmp_path):
    existing = tmp_path / "figures.txt"
    existing.write_text("keep", encoding="utf-8")
    refused(["report", str(result), "--out", str(existing)], "--out")
    assert existing.read_text(encoding="utf-8") == "keep"


@pytest.mark.parametrize(
    "args, name",
    [
        (["--alpha", "nan"], "--alpha"),
        (["--wake-chords", "-5"], "--wake-chords"),
        (["--out", "s.xyz"], "--out"),
        (["--out", ""], "--out"),
    ],
)
def test_show_bad_options(tmp_path, monkeypatch, args, name):
    monkeypatch.chdir(tmp_path)
    refused(["show", B, *args], name)
    assert not list(tmp_path.rglob("*.png"))


# --------------------------------------------------------------------------- item 11: unclear messages


def test_show_out_naming_a_directory(tmp_path, monkeypatch):
    """show Y --out out (a directory) wrote ./out.png and said 'wrote out'."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "out").mkdir()
    line = refused(["show", Y, "--out", "out"], "--out")
    assert "directory" in line and not (tmp_path / "out.png").exists()


def test_file_name_once_in_a_message(result, tmp_path, monkeypatch):
    """compare RUN data/x.csv printed 'data/x.csv: data/x.csv: ...'."""
    monkeypatch.chdir(tmp_path)
    line = refused(["compare", str(result), "data/x.csv"], "data/x.csv")
    assert line.count("data/x.csv") == 1


@pytest.mark.parametrize("command", [["validate"], ["static", "--no-png"], ["compare", "RESULT"]])
def test_a_directory_given_as_a_file(result, tmp_path, command):
    """A directory gave "no such file": it is called a directory now."""
    d = tmp_path / "adir"
    d.mkdir()
    if command[0] == "compare":
        args = ["compare", str(result), str(d)]
    else:
        args = [command[0], str(d), *command[1:]]
    line = refused(args, str(d))
    assert "directory" in line.lower()


@pytest.mark.parametrize(
    "rows, says",
    [
        ("0,0.1\n5,inf\n", "line 4, column CL: must be a finite number"),
        ("0,nan\n5,0.5\n", "line 3, column CL: must be a finite number"),
        ("0,0.1\n5,0.5\n5,0.5\n", "line 5: the same row as line 4"),
    ],
)
def test_tunnel_csv_with_inf_nan_or_duplicate_rows(result, tmp_path, rows, says):
    """inf/NaN/duplicate rows of a tunnel-data CSV were silently dropped or used; refused now
    (an empty cell still marks a missing value)."""
    path = tmp_path / "data.csv"
    path.write_text("# source: written by this test\nalpha_deg,CL\n" + rows, encoding="utf-8")
    line = refused(["compare", str(result), str(path)], "data.csv")
    assert says in line


def test_a_usage_error_is_one_line():
    """A usage error printed 4 lines (usage, hint, blank, error)."""
    proc = subprocess.run(
        [sys.executable, "-m", "tunnel", "roll-osc", B, "--bogus", "1"], capture_output=True, text=True, timeout=120
    )
    lines = [line for line in (proc.stdout + proc.stderr).splitlines() if line.strip()]
    assert proc.returncode == 2 and len(lines) == 1 and "--bogus" in lines[0], proc.stderr
    res = runner.invoke(app, ["roll-osc", B, "--cycles", "two"])
    lines = [line for line in res.output.splitlines() if line.strip()]
    assert res.exit_code == 2 and len(lines) == 1 and "--cycles" in lines[0], res.output
