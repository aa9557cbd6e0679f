"""``tunnel rotary`` and ``tunnel spin``: files written, the settled report, one-line errors."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
from typer.testing import CliRunner

from tests.conftest import BASIC, YANKEE
from tunnel.cli.main import app

runner = CliRunner()


def test_rotary_writes_the_grid_and_reports_unsettled_cases(tmp_path):
    """Two retained wake lengths at 15 deg and W 0.25 do not settle (tests/rigs/test_rotary.py):
    the run is written, the summary says so, and --strict exits 3 after writing."""
    out = tmp_path / "w.h5"
    args = ["rotary", BASIC, "--alpha", "4,15", "--omega", "-0.25,0,0.25", "--wake-lengths", "2", "--out", str(out)]
    res = runner.invoke(app, [*args, "--no-png"])
    assert res.exit_code == 0, res.output
    assert "did not settle" in res.output and "--wake-lengths" in res.output
    with h5py.File(out) as f:
        assert f.attrs["rig"] == "rotary"
        assert f["reduction/omega_b2v"].shape == (6,) and f["rig"].attrs["wake_lengths"] == 2.0
        assert not np.all(f["reduction/settled"][()])
    res = runner.invoke(app, [*args, "--strict"])
    assert res.exit_code == 3, res.output
    assert (tmp_path / "w-coefficients.png").is_file() and (tmp_path / "w-moments.png").is_file()


def test_rotary_bad_input_is_one_line(tmp_path):
    for option, value, message in (
        ("--beta", "0,100", "--beta: must be within -90 .. 90 deg (got 100.0)"),
        ("--wake-lengths", "1", "--wake-lengths: must be >= 2 (got 1.0)"),
        ("--omega", "0,nan", "--omega"),
        ("--steps-per-chord", "0", "--steps-per-chord: must be >= 1 (got 0)"),
    ):
        res = runner.invoke(app, ["rotary", BASIC, option, value, "--out", str(tmp_path / "x.h5")])
        assert res.exit_code == 2, (option, res.output)
        lines = [ln for ln in res.output.splitlines() if ln.strip()]
        assert len(lines) == 1 and message in lines[0], res.output
        assert not (tmp_path / "x.h5").exists()


def test_spin_refuses_what_it_cannot_analyse(tmp_path):
    """No mass, no sideslip on both sides, not a rotary file, rig options with --rotary: one line, exit 2."""
    rot = tmp_path / "r.h5"
    res = runner.invoke(app, ["rotary", YANKEE, "--alpha", "20,40", "--omega", "0,0.3", "--wake-lengths", "2",
                              "--out", str(rot), "--no-png"])  # fmt: skip
    assert res.exit_code == 0, res.output
    text = Path(BASIC).read_text(encoding="utf-8")
    head, rest = text.split("[mass]", 1)
    massless = tmp_path / "massless.toml"  # the basic wing without its [mass] block, tables where they are
    massless.write_text(
        (head + "[sections" + rest.split("[sections", 1)[1]).replace(
            'table = "sections/', f'table = "{Path(BASIC).parent.as_posix()}/sections/'
        ),
        encoding="utf-8",
    )
    static = tmp_path / "s.h5"
    assert runner.invoke(app, ["static", BASIC, "--alpha", "4", "--out", str(static), "--no-png"]).exit_code == 0
    for args, message in (
        (["spin", str(massless), "--rotary", str(rot)], "mass: the spin analysis needs a [mass] block"),
        (["spin", YANKEE, "--rotary", str(rot)], "need rotary data on both sides of beta = 0"),
        (["spin", YANKEE, "--rotary", str(static)], "not a rotary run"),
        (["spin", YANKEE, "--rotary", str(rot), "--alpha", "5"], "--alpha: a rotary run's option"),
        (["spin", YANKEE, "--rotary", str(rot), "--altitude", "1e9"], "--altitude: must be within"),
        (["spin", YANKEE, "--rotary", str(rot), "--fly", "0.5"], "--fly: must be a number of seconds > 1"),
        (["spin", YANKEE, "--beta", "0,5", "--out", str(tmp_path / "never.h5")], "--beta: the spin analysis balances"),
    ):
        res = runner.invoke(app, args)
        assert res.exit_code == 2, (args, res.output)
        lines = [ln for ln in res.output.splitlines() if ln.strip()]
        assert len(lines) == 1 and message in lines[0], res.output
    assert not (tmp_path / "never.h5").exists()
