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
    config, converted = configure("roll-osc", si, {"cycles": 2})
    assert config.units == "m-kg-s" and converted == ["velocity", "density"]
    assert config.velocity == pytest.approx(31.3944, rel=1e-12)
    with pytest.raises(UnitsMismatch):
        configure(ROOT / "rigs" / "roll_osc.toml", si)
    with pytest.raises(ConfigError) as err:
        tunnel.run(spec, "roll-osc", amplitude_deg=91.0)
    assert err.value.key == "amplitude_deg"
