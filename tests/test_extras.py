"""The optional extras ([batch], [sections]): a command that needs a missing one says so.

Reference: pyproject.toml's ``[project.optional-dependencies]`` (`tunnel.extras.EXTRAS` must
name the same libraries).  A missing library is simulated by ``sys.modules[name] = None``,
which makes ``importlib.util.find_spec`` (and any import of it) report it absent.
"""

from __future__ import annotations

import tomllib

import pytest
from typer.testing import CliRunner

from tests.conftest import ROOT
from tunnel.cli.main import app
from tunnel.extras import EXTRAS, MissingExtra, require

runner = CliRunner()


def _absent(monkeypatch, *modules):
    for name in modules:
        monkeypatch.setitem(__import__("sys").modules, name, None)


def test_the_extras_are_those_of_pyproject():
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    for extra, modules in EXTRAS.items():
        named = {p.split(">")[0].split("=")[0].split("[")[0].lower() for p in extras[extra]}
        assert named == set(modules), extra
    # the README's test command installs the test extra: it must pull in every extra (itself named)
    pulled = [p for p in extras["test"] if p.startswith("tunnel[")]
    assert len(pulled) == 1 and set(EXTRAS) <= set(pulled[0][len("tunnel[") : -1].split(","))


def test_require_names_the_extra(monkeypatch):
    require("sections", "x")  # installed here
    _absent(monkeypatch, "neuralfoil")
    with pytest.raises(MissingExtra) as err:
        require("sections", "a section table from an airfoil")
    assert (err.value.extra, err.value.module) == ("sections", "neuralfoil")
    assert str(err.value) == (
        "a section table from an airfoil needs the optional extra [sections] (neuralfoil is not installed): "
        "pip install 'tunnel[sections]'"
    )


def test_sections_build_without_neuralfoil(tmp_path, monkeypatch):
    recipe = tmp_path / "a.toml"
    recipe.write_text(
        'method = "airfoil"\noutput = "a.csv"\n[inputs]\nairfoil = "2412"\nreynolds = 1e6\n'
        '[sources]\nreynolds = "test"\n'
    )
    _absent(monkeypatch, "neuralfoil", "aerosandbox")
    res = runner.invoke(app, ["sections", "build", str(recipe)])
    lines = res.output.strip().splitlines()
    assert res.exit_code == 2 and len(lines) == 1, res.output
    assert lines[0].startswith(f"error: {recipe}: method: ") and "[sections]" in lines[0]
    assert not list(tmp_path.glob("*.csv")) and not list(tmp_path.glob("*.png"))


def test_import_avl_without_neuralfoil(tmp_path, monkeypatch):
    _absent(monkeypatch, "neuralfoil")
    out = tmp_path / "wing.toml"
    res = runner.invoke(
        app, ["import", "avl", str(ROOT / "tests/data/hand_tapered.avl"), "--out", str(out), "--reynolds", "2e6"]
    )
    lines = res.output.strip().splitlines()
    assert res.exit_code == 2 and len(lines) == 1, res.output
    assert "tunnel import avl" in lines[0] and "pip install 'tunnel[sections]'" in lines[0]
    assert not list(tmp_path.iterdir())


def test_batch_on_a_dask_cluster_without_dask(tmp_path, monkeypatch):
    campaign = tmp_path / "c.toml"
    campaign.write_text(
        f'root = "{ROOT.as_posix()}"\nspecimens = ["specimens/basic_wing.toml"]\n[[runs]]\nkind = "static"\n'
    )
    _absent(monkeypatch, "distributed")
    res = runner.invoke(app, ["batch", str(campaign), "--scheduler", "tcp://127.0.0.1:1", "--out", str(tmp_path / "o")])
    lines = res.output.strip().splitlines()
    assert res.exit_code == 2 and len(lines) == 1, res.output
    assert lines[0] == (
        "error: --scheduler: a campaign on a Dask cluster needs the optional extra [batch] "
        "(distributed is not installed): pip install 'tunnel[batch]'"
    )


def test_the_core_install_runs_without_the_extras(tmp_path):
    """``pip install .`` alone (no extras): a rig runs and writes its result file; the
    extras' libraries are never imported (each made unimportable in a fresh interpreter)."""
    import subprocess
    import sys

    out = tmp_path / "r.h5"
    code = (
        "import sys\n"
        "for m in ('dask', 'distributed', 'neuralfoil', 'aerosandbox'):\n"
        "    sys.modules[m] = None\n"
        "from tunnel.cli import app\n"
        f"app(['roll-osc', {str(ROOT / 'specimens' / 'basic_wing.toml')!r}, '--alpha', '4', '--cycles', '2',"
        f" '--steps-per-cycle', '16', '--no-png', '--out', {str(out)!r}], standalone_mode=False)\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    assert out.is_file()
