"""The Python interface (`tunnel.api`, re-exported from `tunnel`).

References: the command line itself.  The interface must give the command line's
result bit for bit (same configuration, runner and writer), read it back unchanged,
and the README's example must run as printed.
"""

from __future__ import annotations

import re
import subprocess
import sys

import h5py
import numpy as np
import pytest

import tunnel
from tests.conftest import BASIC, ROOT
from tunnel.config.validation import ConfigError

CHEAP = dict(alpha_deg=[4.0], cycles=2, steps_per_cycle=16)


def _datasets(path):
    out = {}
    with h5py.File(path) as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None)
    return out


def test_readme_example_runs_as_printed(tmp_path):
    """The README's Python block, run in a directory holding the specimens: it prints the
    damping column and writes the file it names."""
    text = (ROOT / "README.md").read_text()
    block = re.search(r"## Python\n.*?```python\n(.*?)```", text, re.S).group(1)
    assert "tunnel.run(" in block and len(block.strip().splitlines()) <= 6
    (tmp_path / "specimens").symlink_to(ROOT / "specimens")
    res = subprocess.run([sys.executable, "-c", block], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    assert "Clp_plus_Clbetadot_sin_alpha" in res.stdout
    with h5py.File(tmp_path / "reports" / "wing-roll.h5") as f:
        assert list(f["reduction/alpha_deg"][()]) == [0.0, 10.0, 20.0]


def test_run_gives_the_command_lines_file_bit_for_bit(tmp_path):
    """`tunnel.run(...).save` and `tunnel roll-osc` with the same values: every dataset equal."""
    cli = tmp_path / "cli.h5"
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "tunnel",
            "roll-osc",
            str(BASIC),
            "--alpha",
            "4",
            "--cycles",
            "2",
            "--steps-per-cycle",
            "16",
            "--no-png",
            "--out",
            str(cli),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert res.returncode == 0, res.stderr
    api = tmp_path / "api.h5"
    tunnel.run(BASIC, "roll-osc", **CHEAP).save(api)
    a, b = _datasets(cli), _datasets(api)
    assert a.keys() == b.keys()
    for name in a:
        nan = a[name].dtype.kind == "f"
        assert np.array_equal(a[name], b[name], equal_nan=nan), name


def test_result_tables_and_round_trip(tmp_path):
    """reduction and case(i) as DataFrames with units; tunnel.open reads the same numbers."""
    result = tunnel.run(tunnel.load_specimen(BASIC), "roll-osc", **CHEAP)
    red = result.reduction
    assert list(red["alpha_deg"]) == [4.0] and np.isfinite(red["Clp_plus_Clbetadot_sin_alpha"][0])
    case = result.case(0)
    assert len(case) == 2 * 16 + 1 and case.attrs["units"]["time"] == "s"
    assert case.attrs["units"]["phi_deg"] == "deg" and case.attrs["units"]["V"] == "ft/s"
    assert case.attrs["case"]["converged"]
    gamma = result.panels(0)
    n_panels = len(result.record.panel_geometry["span_station"])
    assert gamma.shape == (33, n_panels) and list(gamma.columns) == list(result.record.panel_geometry["span_station"])
    path = tmp_path / "r.h5"
    result.save(path)
    again = tunnel.open(path)
    assert again.kind == "roll-osc" and again.path == path
    for column in red:
        assert np.array_equal(again.reduction[column], red[column], equal_nan=red[column].dtype.kind == "f"), column
    assert np.array_equal(again.case(0)["Cl"], case["Cl"])


def test_configure_applies_the_unit_rule():
    """Defaults are converted to an SI specimen's units; a rig file in other units is refused."""
    import dataclasses

    from tunnel.api import UnitsMismatch, configure

    spec = tunnel.load_specimen(BASIC)
    si = dataclasses.replace(spec, units="m-kg-s")
    made = configure("roll-osc", si, {"cycles": 2})
    config = made.config
    assert config.units == "m-kg-s" and made.converted == ("velocity", "density")
    assert config.velocity == pytest.approx(31.3944, rel=1e-12)
    assert made.sources["cycles"] == "option" and made.sources["amplitude_deg"] == "default"
    with pytest.raises(UnitsMismatch):
        configure(ROOT / "rigs" / "roll_osc.toml", si)
    with pytest.raises(ConfigError) as err:
        tunnel.run(spec, "roll-osc", amplitude_deg=91.0)
    assert err.value.key == "amplitude_deg"


def test_prepare_holds_everything_a_run_needs():
    """`tunnel.prepare`: the configuration, the solver options, the notes, the estimate and
    where each setting came from (default, rig file, option), checked before any solve."""
    p = tunnel.prepare(BASIC, ROOT / "rigs" / "roll_osc.toml", cycles=2, wake_chords=6.0)
    assert p.kind == "roll-osc" and p.config.cycles == 2 and p.options.wake_chords == 6.0
    assert p.notes == () and p.estimate.panels == 8 and p.estimate.cases == 21
    assert p.file == str(ROOT / "rigs" / "roll_osc.toml")
    assert p.sources["cycles"] == "option" and p.sources["amplitude_deg"] == "rig"
    assert p.sources["stall_model"] == "default"
    # outside the verified range: noted, not refused (omega c/2V = 2 pi 10 Hz 4 ft / (2 103 ft/s) = 1.22)
    fast = tunnel.prepare(BASIC, "roll-osc", alpha_deg=[4.0], frequency_hz=10.0)
    assert fast.notes == ("frequency_hz: reduced frequency omega c/2V = 1.22 is above the verified 0.2",)


def test_assess_runs_once_per_run(monkeypatch):
    """A run is checked once (`prepare`), not again by its runner."""
    import tunnel.config.rigs
    import tunnel.rigs.runs

    calls = []
    real = tunnel.config.rigs.assess

    def counted(*args, **kwargs):
        calls.append(kwargs.get("distance", True))
        return real(*args, **kwargs)

    monkeypatch.setattr(tunnel.config.rigs, "assess", counted)
    monkeypatch.setattr(tunnel.rigs.runs, "assess", counted)
    tunnel.run(BASIC, "roll-osc", **CHEAP)
    assert calls == [False]


def test_errors_carry_their_file_key_and_option(tmp_path):
    """A bad value names its key as data, with the file it is in or the override responsible."""
    rig = tmp_path / "fast.toml"
    rig.write_text((ROOT / "rigs" / "roll_osc.toml").read_text().replace("frequency_hz = 0.3", "frequency_hz = 500.0"))
    with pytest.raises(ConfigError) as err:
        tunnel.api.prepare(BASIC, rig)
    assert (err.value.key, err.value.file, err.value.override) == ("frequency_hz", str(rig), None)
    with pytest.raises(ConfigError) as err:
        tunnel.api.prepare(BASIC, "roll-osc", velocity=0.01)  # the same rule, caused by the override
    assert (err.value.key, err.value.file, err.value.override) == ("frequency_hz", None, "velocity")
    with pytest.raises(ConfigError) as err:
        tunnel.api.prepare(BASIC, rig, cycles=0)
    assert (err.value.key, err.value.override) == ("cycles", "cycles")
