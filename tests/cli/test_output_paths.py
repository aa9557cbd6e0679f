"""Output paths checked before any work (`tunnel.io.transaction.check_output`).

An output that names a directory, an empty name, one of the command's own input files
(the specimen, the rig or maneuver file, a --compare data file, a section recipe or its
polar), or a directory that cannot be written is refused with one line naming the option
(or the file and key) and exit code 2, before the run: nothing is left behind (no lock
file, no staging directory) and every existing file is byte-identical afterwards.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest
from typer.testing import CliRunner

import tunnel
from tests.conftest import ROOT
from tunnel.cli.main import app
from tunnel.io.transaction import OutputRefused, Transaction, check_output

B = str(ROOT / "specimens" / "basic_wing.toml")
Y = str(ROOT / "specimens" / "yankee.toml")
FAST = ["--alpha", "5", "--cycles", "2", "--steps-per-cycle", "16", "--no-png"]
runner = CliRunner()


# --------------------------------------------------------------------------- helpers


def snapshot(root: Path) -> dict[str, bytes | None]:
    """Every entry under ``root`` (hidden ones included): a file's bytes, None for a directory."""
    return {str(p.relative_to(root)): (p.read_bytes() if p.is_file() else None) for p in sorted(root.rglob("*"))}


def refused(args: list[str], starts: str) -> str:
    """Run the command line; assert exit 2 and one line starting ``error: <starts>``, no traceback."""
    res = runner.invoke(app, args)
    lines = [line for line in res.output.splitlines() if line.strip()]
    assert res.exit_code == 2, res.output
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    assert len(lines) == 1 and "Traceback" not in res.output, res.output
    assert lines[0].startswith(f"error: {starts}"), lines[0]
    return lines[0]


@pytest.fixture
def no_run(monkeypatch):
    """A run that must not start: the refusal has to come before it."""

    def run(*args, **kwargs):
        raise AssertionError("the run started")

    monkeypatch.setattr(tunnel, "run", run)


def _copy_specimen(directory: Path, name: str = "wing.toml") -> Path:
    """basic_wing.toml copied into ``directory`` (its section tables referenced absolutely)."""
    text = (ROOT / "specimens" / "basic_wing.toml").read_text(encoding="utf-8")
    text = text.replace('table = "sections/', f'table = "{(ROOT / "specimens" / "sections").as_posix()}/')
    path = directory / name
    path.write_text(text, encoding="utf-8")
    return path


def _roll_data(path: Path) -> Path:
    """A tunnel-data CSV a roll-oscillation run can be compared with (whatever its name)."""
    path.write_text("# source: a test\nalpha_deg,Clp_plus_Clbetadot_sin_alpha\n5,-0.4\n", encoding="utf-8")
    return path


def _immutable(directory: Path, flag: str) -> bool:
    try:
        return subprocess.run(["chattr", flag, str(directory)], capture_output=True).returncode == 0
    except OSError:
        return False


def _writable(directory: Path) -> bool:
    probe = directory / "probe"
    try:
        probe.write_bytes(b"")
    except OSError:
        return False
    probe.unlink()
    return True


@pytest.fixture
def read_only(tmp_path):
    """A directory nobody can write in, holding an earlier figure: ``chattr +i`` (which stops
    root too), else (not root) no write permission; skipped where neither is possible."""
    d = tmp_path / "RO"
    d.mkdir()
    (d / "show.png").write_bytes(b"an earlier figure")
    if not _immutable(d, "+i"):
        d.chmod(0o555)
    try:
        if _writable(d):
            pytest.skip("no way to make a directory unwritable here")
        yield d
    finally:
        _immutable(d, "-i")
        d.chmod(0o755)


# --------------------------------------------------------------------------- defect 1: --out a directory


@pytest.mark.parametrize("command", [["roll-osc", B, *FAST], ["static", B, "--alpha", "5", "--no-png"]])
def test_out_naming_an_existing_directory_is_refused_before_the_run(tmp_path, no_run, command):
    """roll-osc --out d1/res (a directory) ran the whole solve, then exited 1 with chained
    IsADirectoryError tracebacks, leaving d1/.res.lock and d1/.res.txn-*/ behind."""
    (tmp_path / "d1" / "res").mkdir(parents=True)
    (tmp_path / "d1" / "res" / "kept.txt").write_bytes(b"kept")
    before = snapshot(tmp_path)
    line = refused([*command, "--out", str(tmp_path / "d1" / "res")], "--out: ")
    assert str(tmp_path / "d1" / "res") in line and "directory" in line
    assert snapshot(tmp_path) == before


def test_a_transaction_on_a_directory_is_refused_before_its_lock(tmp_path):
    """The library's own guard: Transaction(a directory) took the lock and staged, and failed
    only at the install (after the commit point), leaving both behind."""
    (tmp_path / "res").mkdir()
    before = snapshot(tmp_path)
    with pytest.raises(IsADirectoryError):
        Transaction(tmp_path / "res")
    assert snapshot(tmp_path) == before


# --------------------------------------------------------------------------- defect 2: --out ''


def test_empty_out_is_refused_in_one_line(tmp_path, monkeypatch, no_run):
    """--out '' gave a traceback: ValueError: not a plain output file name: ''."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "kept.txt").write_bytes(b"kept")
    before = snapshot(tmp_path)
    line = refused(["roll-osc", B, *FAST, "--out", ""], "--out: ")
    assert "file name" in line
    assert snapshot(tmp_path) == before


# --------------------------------------------------------------------------- defect 3: an input overwritten


def test_out_naming_the_specimen_is_refused(tmp_path, no_run):
    """roll-osc X.toml --out X.toml overwrote the specimen with HDF5 (exit 0)."""
    spec = _copy_specimen(tmp_path)
    before = snapshot(tmp_path)
    line = refused(["roll-osc", str(spec), *FAST, "--out", str(spec)], "--out: ")
    assert str(spec) in line and "input" in line
    assert snapshot(tmp_path) == before


def test_out_naming_the_specimen_through_another_path_is_refused(tmp_path, no_run):
    """The same file under another name (a symbolic link, a '..' detour) is the same input."""
    spec = _copy_specimen(tmp_path)
    (tmp_path / "sub").mkdir()
    (tmp_path / "link.h5").symlink_to(spec)
    before = snapshot(tmp_path)
    refused(["roll-osc", str(spec), *FAST, "--out", str(tmp_path / "link.h5")], "--out: ")
    refused(["roll-osc", str(tmp_path / "link.h5"), *FAST, "--out", str(tmp_path / "sub" / ".." / spec.name)], "--out")
    assert snapshot(tmp_path) == before


def test_out_naming_the_rig_file_is_refused(tmp_path, no_run):
    rig = tmp_path / "rig.toml"
    shutil.copy(ROOT / "rigs" / "roll_osc.toml", rig)
    before = snapshot(tmp_path)
    line = refused(["roll-osc", B, "--rig", str(rig), *FAST, "--out", str(rig)], "--out: ")
    assert str(rig) in line
    assert snapshot(tmp_path) == before


def test_out_naming_the_maneuver_file_is_refused(tmp_path, no_run):
    maneuver = tmp_path / "m.toml"
    shutil.copy(ROOT / "rigs" / "departure_seeded.toml", maneuver)
    before = snapshot(tmp_path)
    line = refused(["fly", Y, "--maneuver", str(maneuver), "--no-png", "--out", str(maneuver)], "--out: ")
    assert str(maneuver) in line
    assert snapshot(tmp_path) == before


def test_out_naming_the_compare_data_is_refused(tmp_path, no_run):
    data = _roll_data(tmp_path / "d.csv")
    before = snapshot(tmp_path)
    line = refused(["roll-osc", B, *FAST, "--compare", str(data), "--out", str(data)], "--out: ")
    assert str(data) in line
    assert snapshot(tmp_path) == before


def test_a_figure_beside_the_result_naming_an_input_is_refused(tmp_path, no_run):
    """The figures are written beside the result as <stem>-*.png: an input of that name
    (here the --compare data) would be replaced by one of them."""
    data = _roll_data(tmp_path / "o-data.png")
    before = snapshot(tmp_path)
    line = refused(["roll-osc", B, *FAST, "--compare", str(data), "--out", str(tmp_path / "o.h5")], "--out: ")
    assert str(data) in line and "o-*.png" in line
    assert snapshot(tmp_path) == before


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    """A tiny roll-oscillation result file."""
    out = tmp_path_factory.mktemp("result") / "r.h5"
    res = runner.invoke(app, ["roll-osc", B, *FAST, "--out", str(out)])
    assert res.exit_code == 0, res.output
    return out


def test_compare_out_naming_its_data_file_is_refused(result, tmp_path):
    data = _roll_data(tmp_path / "d.png")
    before = snapshot(tmp_path)
    line = refused(["compare", str(result), str(data), "--out", str(data)], "--out: ")
    assert str(data) in line
    assert snapshot(tmp_path) == before


SUMMARY_RECIPE = """method = "summary"
{output}
[inputs]
alpha_l0 = -2.8
cl_alpha = 0.115
alpha_linear_end = 8.0
alpha_cl_max = 15.0
cl_max = 1.65
cm_ac = -0.070
cd_min = 0.008
stall_drop_deg = 4.0
"""


def test_sections_build_recipe_output_naming_the_recipe_is_refused(tmp_path):
    """sections build r.toml with output = "r.toml" overwrote the recipe with the table."""
    recipe = tmp_path / "r.toml"
    recipe.write_text(SUMMARY_RECIPE.format(output='output = "r.toml"'), encoding="utf-8")
    before = snapshot(tmp_path)
    line = refused(["sections", "build", str(recipe)], f"{recipe}: output: ")
    assert "input" in line
    assert snapshot(tmp_path) == before


def test_sections_build_out_naming_the_recipe_is_refused(tmp_path):
    recipe = tmp_path / "r.toml"
    recipe.write_text(SUMMARY_RECIPE.format(output=""), encoding="utf-8")
    before = snapshot(tmp_path)
    line = refused(["sections", "build", str(recipe), "--out", str(recipe)], "--out: ")
    assert str(recipe) in line
    assert snapshot(tmp_path) == before


def test_sections_build_out_naming_the_polar_is_refused(tmp_path):
    rows = "\n".join(f"{a},{0.1 * a:.3f},0.01,0.0" for a in range(-10, 11))
    polar = tmp_path / "polar.csv"
    polar.write_text("# a made-up polar\nalpha_deg,cl,cd,cm\n" + rows + "\n", encoding="utf-8")
    recipe = tmp_path / "p.toml"
    recipe.write_text('method = "polar"\n[inputs]\nfile = "polar.csv"\n[sources]\nfile = "a test"\n')
    before = snapshot(tmp_path)
    line = refused(["sections", "build", str(recipe), "--out", str(polar)], "--out: ")
    assert str(polar) in line
    assert snapshot(tmp_path) == before


def test_sections_build_recipe_output_not_a_string_is_refused(tmp_path):
    """output = 5 gave a TypeError traceback (a path joined with an integer)."""
    recipe = tmp_path / "r.toml"
    recipe.write_text(SUMMARY_RECIPE.format(output="output = 5"), encoding="utf-8")
    before = snapshot(tmp_path)
    refused(["sections", "build", str(recipe)], f"{recipe}: output: expected a string")
    assert snapshot(tmp_path) == before


def test_sections_build_out_naming_a_directory_is_refused(tmp_path):
    recipe = tmp_path / "r.toml"
    recipe.write_text(SUMMARY_RECIPE.format(output=""), encoding="utf-8")
    (tmp_path / "d").mkdir()
    before = snapshot(tmp_path)
    refused(["sections", "build", str(recipe), "--out", str(tmp_path / "d")], "--out: ")
    assert snapshot(tmp_path) == before


# --------------------------------------------------------------------------- defect 4: a campaign's out

CAMPAIGN = """name = "tiny"
root = "{root}"
{out}
specimens = ["specimens/basic_wing.toml"]
png = false

[[runs]]
rig = "rigs/roll_osc.toml"
alpha_deg = [5]
cycles = 2
steps_per_cycle = 16
"""


def _campaign(tmp_path: Path, out: Path | None) -> Path:
    path = tmp_path / "c.toml"
    line = f'out = "{out.as_posix()}"' if out is not None else ""
    path.write_text(CAMPAIGN.format(root=ROOT.as_posix(), out=line), encoding="utf-8")
    return path


def test_campaign_out_naming_an_existing_file_is_refused(tmp_path):
    """A campaign whose out is an existing file: FileExistsError traceback from _lock_file."""
    existing = tmp_path / "results"
    existing.write_bytes(b"not a directory")
    camp = _campaign(tmp_path, existing)
    before = snapshot(tmp_path)
    line = refused(["batch", str(camp), "--workers", "1"], f"{camp}: out: ")
    assert str(existing) in line
    assert snapshot(tmp_path) == before


def test_campaign_out_inside_an_existing_file_is_refused(tmp_path):
    existing = tmp_path / "results"
    existing.write_bytes(b"not a directory")
    camp = _campaign(tmp_path, existing / "sub")
    before = snapshot(tmp_path)
    refused(["batch", str(camp), "--workers", "1"], f"{camp}: out: ")
    assert snapshot(tmp_path) == before


def test_campaign_out_in_a_read_only_directory_is_refused(tmp_path, read_only):
    """A campaign whose out is in a directory that cannot be written: PermissionError traceback."""
    camp = _campaign(tmp_path, read_only / "out")
    before = snapshot(tmp_path)
    line = refused(["batch", str(camp), "--workers", "1"], f"{camp}: out: ")
    assert str(read_only) in line and "cannot write" in line
    assert snapshot(tmp_path) == before


def test_batch_out_option_naming_an_existing_file_is_refused(tmp_path):
    existing = tmp_path / "results"
    existing.write_bytes(b"not a directory")
    camp = _campaign(tmp_path, None)
    before = snapshot(tmp_path)
    line = refused(["batch", str(camp), "--workers", "1", "--out", str(existing)], "--out: ")
    assert str(existing) in line
    assert snapshot(tmp_path) == before


# --------------------------------------------------------------------------- defect 5: show, unwritable


@pytest.mark.parametrize("name", ["new.png", "show.png"])
def test_show_into_a_read_only_directory_is_refused(tmp_path, read_only, name):
    """show --out RO/new.png: a PermissionError traceback from PIL; show --out RO/show.png
    (an earlier figure) was overwritten in place, exit 0, the directory notwithstanding."""
    before = snapshot(tmp_path)
    refused(["show", B, "--out", str(read_only / name)], f"{read_only}: cannot write the figures (")
    assert snapshot(tmp_path) == before


def test_roll_osc_into_a_read_only_directory_is_refused_before_the_run(tmp_path, read_only, no_run):
    """What show now does too: the output's directory is checked before any work."""
    before = snapshot(tmp_path)
    out = read_only / "o.h5"
    refused(["roll-osc", B, *FAST, "--out", str(out)], f"{out}: cannot write the result file (")
    assert snapshot(tmp_path) == before


def test_show_writes_its_figure_through_the_transaction(tmp_path):
    """show's figure replaces an earlier one whole, and leaves no lock or staging behind."""
    target = tmp_path / "figs" / "show.png"
    target.parent.mkdir()
    target.write_bytes(b"an earlier figure")
    res = runner.invoke(app, ["show", B, "--out", str(target)])
    assert res.exit_code == 0, res.output
    assert res.output.strip().endswith(f"wrote {target}")
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in target.parent.iterdir()) == ["show.png"]


# --------------------------------------------------------------------------- the check itself


def test_check_output(tmp_path):
    spec = _copy_specimen(tmp_path)
    (tmp_path / "d").mkdir()
    (tmp_path / "r-vs-x.png").write_bytes(b"png")
    os.link(spec, tmp_path / "hard.h5")
    assert check_output(tmp_path / "new" / "r.h5", [spec]) == tmp_path / "new" / "r.h5"
    assert not (tmp_path / "new").exists()
    for path, inputs, says in [
        (Path(""), [], "not a file name"),
        (tmp_path / "d", [], "is a directory"),
        (spec, [spec], "an input of the command"),
        (tmp_path / "hard.h5", [spec], "the same file as the input"),
        (tmp_path / "r.h5", [tmp_path / "r-vs-x.png"], "r-*.png"),
        (tmp_path / "wing.toml" / "r.h5", [], "is a file, not a directory"),
    ]:
        with pytest.raises(OutputRefused) as info:
            check_output(path, [*inputs, None])
        assert says in str(info.value), (path, str(info.value))
    check_output(tmp_path / "r.h5", [tmp_path / "r-vs-x.png"], figures=False)  # no figures: no clash
    with pytest.raises(OutputRefused, match="is a file, not a directory"):
        check_output(spec, directory=True)
    check_output(tmp_path / "d", directory=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d", "hard.h5", "r-vs-x.png", "wing.toml"]


def test_check_output_in_a_read_only_directory(read_only):
    with pytest.raises(OSError):
        check_output(read_only / "o.h5")
    with pytest.raises(OSError):
        check_output(read_only / "sub" / "deeper", directory=True)
    assert sorted(p.name for p in read_only.iterdir()) == ["show.png"]
