"""Tunnel-data CSV (docs/formats.md) and the simulation/data comparison (tunnel.io.tables).

The comparison tests use the synthetic runs of `tests/factories.py`, whose
`/reduction` values are known; where data are the simulation plus a constant
offset at angles where the simulation is piecewise linear between its
samples (or at the samples), linear interpolation is exact and the RMS equals
the offset to round-off (1e-12 on O(1) values).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tests import factories
from tests.conftest import TUNNEL_STATIC_CSV
from tunnel.io.tables import read_tunnel_csv
from tunnel.plots.comparison import plot_compare
from tunnel.results import comparison
from tunnel.results.comparison import COMPARE_TABLE_COLUMNS, compare, format_compare_table

REFERENCE = TUNNEL_STATIC_CSV


def _write(tmp_path, text: str, name: str = "data.csv") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


# --------------------------------------------------------------------------- reading


@pytest.fixture
def reference_csv(tmp_path) -> Path:
    return Path(shutil.copy(REFERENCE, tmp_path / REFERENCE.name))


def test_read_reference_static_data(reference_csv):
    frame = read_tunnel_csv(reference_csv)
    assert list(frame.columns) == ["alpha_deg", "CL", "CD", "Cm"]
    assert len(frame) == 14
    assert frame["alpha_deg"].iloc[0] == -10.0 and frame["alpha_deg"].iloc[-1] == 40.0
    assert frame["CL"].max() == pytest.approx(1.26)
    assert frame.attrs["source"].startswith("NASA TM-86309")
    assert set(frame.attrs["metadata"]) >= {"source", "specimen", "conditions"}
    assert frame.attrs["label"] == "tunnel_static_aa1"
    assert all(frame[c].dtype == float for c in frame.columns)


def test_empty_cells_are_missing_values_and_skipped(tmp_path):
    path = _write(tmp_path, "# source: made up\nalpha_deg,CL,Cm\n0,0.1,\n4,,0.02\n8,0.74,-0.08\n")
    frame = read_tunnel_csv(path)
    assert np.isnan(frame["Cm"][0]) and np.isnan(frame["CL"][1])
    result = compare(factories.static_run(), frame)
    assert result["CL"]["n"] == 2 and result["Cm"]["n"] == 2


@pytest.mark.parametrize(
    "text, message",
    [
        ("alpha_deg,CL\n0,0.1\n", "no '# source:' comment line"),
        ("# source:   \nalpha_deg,CL\n0,0.1\n", "the '# source:' line is empty"),
        ("# source: x\n", "no header line"),
        ("# source: x\nalpha,CL\n0,0.1\n", "line 2: no alpha_deg column (header: alpha,CL)"),
        ("# source: x\nalpha_deg\n0\n", "no data column besides alpha_deg"),
        ("# source: x\nalpha_deg,CL,CL\n0,1,2\n", "duplicate column(s) CL"),
        ("# source: x\nalpha_deg,,CL\n0,1,2\n", "empty column name"),
        ("# source: x\nalpha_deg,CL\n", "no data rows after the header"),
        ("# source: x\n# note\nalpha_deg,CL\n0,0.1\n2,abc\n", "line 5, column CL: not a number ('abc')"),
        ("# source: x\nalpha_deg,CL\n0,0.1,7\n", "line 3: 3 cells, the header has 2"),
        ("# source: x\nalpha_deg,CL\n,0.1\n", "line 3: alpha_deg is empty"),
        ("# source: x\nalpha_deg,CL\ninf,0.1\n", "alpha_deg must be finite"),
    ],
)
def test_bad_csv_one_line_error_naming_file_and_problem(tmp_path, text, message):
    path = _write(tmp_path, text, "bad.csv")
    with pytest.raises(ValueError) as error:
        read_tunnel_csv(path)
    text = str(error.value)
    assert "\n" not in text
    assert text.startswith(f"{path}: ")
    assert message in text


def test_missing_and_undecodable_files(tmp_path):
    with pytest.raises(ValueError, match="no such file"):
        read_tunnel_csv(tmp_path / "absent.csv")
    path = tmp_path / "latin.csv"
    path.write_bytes("# source: Müller\nalpha_deg,CL\n0,1\n".encode("latin-1"))
    with pytest.raises(ValueError, match="not UTF-8"):
        read_tunnel_csv(path)


def test_unknown_column_names_are_accepted_on_reading(tmp_path):
    frame = read_tunnel_csv(_write(tmp_path, "# Source: x\nalpha_deg, CLp\n0, -0.4\n"))
    assert list(frame.columns) == ["alpha_deg", "CLp"]


# --------------------------------------------------------------------------- comparing


def _up_values(run, column, alphas):
    red = run.reduction
    rows = (red["direction"] == "up") & (red["branch"] == 0)
    return np.interp(alphas, red["alpha_deg"][rows], np.asarray(red[column])[rows])


def test_known_offset_gives_rms_equal_to_offset_and_out_of_range_reported():
    run = factories.static_run()  # -4 .. 30 deg, up and down
    inside = np.array([-4.0, 0.0, 3.0, 7.0, 10.0, 12.0, 30.0])
    alphas = np.concatenate([[-10.0], inside, [35.0, 40.0]])
    data = pd.DataFrame(
        {"alpha_deg": alphas, "CL": _up_values(run, "CL", alphas) + 0.05, "Cm": _up_values(run, "Cm", alphas) - 0.02}
    )
    result = compare(run, data)
    for column, offset in (("CL", 0.05), ("Cm", -0.02)):
        entry = result[column]
        assert entry["status"] == "ok"
        assert entry["n"] == inside.size
        assert entry["rms"] == pytest.approx(abs(offset), abs=1e-12)
        assert entry["max_abs"] == pytest.approx(abs(offset), abs=1e-12)
        assert entry["mean_difference"] == pytest.approx(-offset, abs=1e-12)
        assert entry["excluded_alpha_deg"] == [-10.0, 35.0, 40.0]
        assert entry["simulated_range_deg"] == (-4.0, 30.0)
        assert entry["selection"] == {"direction": "up", "branch": 0}
        np.testing.assert_array_equal(entry["alpha_deg"], inside)
        assert entry["alpha_at_max_deg"] in inside


def test_largest_difference_and_its_angle():
    run = factories.static_run()
    alphas = np.array([0.0, 8.0, 20.0])
    values = _up_values(run, "CL", alphas) + np.array([0.01, -0.3, 0.02])
    entry = compare(run, pd.DataFrame({"alpha_deg": alphas, "CL": values}))["CL"]
    assert entry["max_abs"] == pytest.approx(0.3, abs=1e-12)
    assert entry["alpha_at_max_deg"] == 8.0
    assert entry["rms"] == pytest.approx(np.sqrt((0.01**2 + 0.3**2 + 0.02**2) / 3), abs=1e-12)


def test_static_selection_of_direction_and_branch():
    run = factories.static_run(branches=(0, 1))
    alphas = np.array([10.0, 14.0, 20.0])
    data = pd.DataFrame({"alpha_deg": alphas, "CL": factories.static_lift(alphas, "down"), "Cl": np.full(3, 0.0)})
    up = compare(run, data)
    down = compare(run, data, direction="down")
    assert down["CL"]["rms"] == pytest.approx(0.0, abs=1e-12)
    assert up["CL"]["max_abs"] > 0.1 and up["CL"]["alpha_at_max_deg"] == 14.0
    assert down["CL"]["selection"] == {"direction": "down", "branch": 0}
    asym = compare(run, data, direction="up", branch=1)
    assert asym["Cl"]["max_abs"] == pytest.approx(0.02, abs=1e-12)  # asymmetric branch rolls
    with pytest.raises(ValueError, match=r"no 'sideways' sweep in the run \(directions: down, up\)"):
        compare(run, data, direction="sideways")
    with pytest.raises(ValueError, match=r"no branch 3 in the run \(branches: 0, 1\)"):
        compare(run, data, branch=3)
    only_down = factories.static_run(directions=("down",))
    assert compare(only_down, data)["CL"]["selection"] == {"direction": "down", "branch": 0}


def test_roll_damping_comparison():
    run = factories.roll_osc_run(alphas_deg=(0.0, 10.0, 20.0))
    alphas = np.array([0.0, 5.0, 15.0, 20.0, 25.0])
    data = pd.DataFrame({"alpha_deg": alphas, "Clp_plus_Clbetadot_sin_alpha": factories.roll_damping(alphas) + 0.1})
    entry = compare(run, data)["Clp_plus_Clbetadot_sin_alpha"]
    assert entry["n"] == 4 and entry["excluded_alpha_deg"] == [25.0]
    assert entry["rms"] == pytest.approx(0.1, abs=1e-9)  # reduction recovers the truth to ~1e-12
    assert entry["selection"] == {}
    with pytest.raises(ValueError, match="select static sweeps"):
        compare(run, data, direction="up")


def test_columns_not_in_the_run_and_no_overlap():
    run = factories.static_run()
    data = pd.DataFrame({"alpha_deg": [0.0, 50.0], "CL": [0.1, 1.0], "Clp": [-0.4, -0.3]})
    result = compare(run, data)
    assert result["Clp"]["status"] == "not in run" and result["Clp"]["n"] == 0
    assert result["CL"]["status"] == "ok" and result["CL"]["excluded_alpha_deg"] == [50.0]
    far = compare(run, pd.DataFrame({"alpha_deg": [45.0, 50.0], "CL": [1.0, 1.0]}))["CL"]
    assert far["status"] == "no overlap" and far["n"] == 0 and np.isnan(far["rms"])
    with pytest.raises(ValueError, match=r"none of the data columns \(Clp\) is in the run's /reduction"):
        compare(run, data[["alpha_deg", "Clp"]])
    with pytest.raises(ValueError, match="the data has no column"):
        compare(run, data, columns=["CD"])


def test_format_compare_table_rows():
    run = factories.static_run()
    data = pd.DataFrame(
        {"alpha_deg": [0.0, 4.0, 40.0], "CL": [0.14, 0.47, 1.0], "Clp": [0.0, 0.0, 0.0], "CD": [np.nan, np.nan, 1.0]}
    )
    rows = format_compare_table(compare(run, data))
    assert all(len(row) == len(COMPARE_TABLE_COLUMNS) for row in rows)
    assert all(isinstance(cell, str) for row in rows for cell in row)
    cl, clp, cd = rows
    # simulation 0.1 and 0.42: differences -0.04 and -0.05 (simulation - data)
    assert cl == ("CL", "2", "0.04528", "0.05", "4", "-0.045", "40")
    assert clp[0] == "Clp" and clp[-1] == "not in run" and clp[2] == "-"
    assert cd[-1] == "no overlap: 40"


def test_compare_with_reference_data(reference_csv):
    run = factories.static_run()
    result = compare(run, read_tunnel_csv(reference_csv))
    assert list(result) == ["CL", "CD", "Cm"]
    assert result["CL"]["excluded_alpha_deg"] == [-10.0, -5.0, 35.0, 40.0]
    assert result["CL"]["n"] == 10
    assert np.isfinite(result["CL"]["rms"])


def test_plot_compare_overlays_simulation_and_data(tmp_path):
    run = factories.static_run()
    alphas = np.array([-10.0, 0.0, 6.0, 12.0])
    data = pd.DataFrame(
        {
            "alpha_deg": alphas,
            "CL": _up_values(run, "CL", alphas) + 0.05,
            "Cm": _up_values(run, "Cm", alphas),
            "Clp": np.zeros(4),
        }
    )
    data.attrs.update(label="tunnel", source="synthetic offset data")
    result = compare(run, data)
    fig = plot_compare(run, data, result)
    assert len([ax for ax in fig.axes if ax.get_visible()]) == 2  # CL, Cm; Clp not in run
    ax = fig.axes[0]
    sim, markers, excluded = ax.lines[:3]
    red = run.reduction
    rows = red["direction"] == "up"
    np.testing.assert_array_equal(sim.get_xdata(), red["alpha_deg"][rows])
    np.testing.assert_allclose(sim.get_ydata(), red["CL"][rows])
    np.testing.assert_array_equal(markers.get_xdata(), [0.0, 6.0, 12.0])
    assert markers.get_label() == "tunnel" and markers.get_linestyle() == "None"
    np.testing.assert_array_equal(excluded.get_xdata(), [-10.0])
    assert "RMS 0.05" in ax.get_title()
    assert "synthetic offset data" in fig.get_suptitle()
    fig.savefig(tmp_path / "compare.png", dpi=60)
    assert (tmp_path / "compare.png").stat().st_size > 1000
    assert len(plot_compare(run, data).axes) == 2  # computes the result itself


def test_select_rows_for_oscillation_runs_is_every_row():
    run = factories.pitch_osc_run()
    rows, selection = comparison.select_rows(run)
    np.testing.assert_array_equal(rows, [0, 1, 2])
    assert selection == {}
