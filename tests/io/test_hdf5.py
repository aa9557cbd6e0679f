"""HDF5 result file: the docs/formats.md layout, round trip, attributes, atomic write."""

from __future__ import annotations

import hashlib
import os
import re

import h5py
import numpy as np
import pytest

import tunnel.io.hdf5 as hdf5
from tests import factories
from tunnel.io.hdf5 import check_run_file, read_metadata, read_run
from tunnel.io.transaction import write_run
from tunnel.results.records import RunRecord

SOURCE = factories.ROUND_TRIP_SOURCE
_case = factories.round_trip_case
_run = factories.round_trip_run


def _assert_same(a, b, where=""):
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), where
        for k in a:
            _assert_same(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, (list, tuple)) and a and isinstance(a[0], dict):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            _assert_same(x, y, f"{where}[{i}]")
    elif isinstance(a, (np.ndarray, list, tuple)):
        a, b = np.asarray(a), np.asarray(b)
        assert a.shape == b.shape, where
        if a.dtype.kind in "US":
            assert b.dtype.kind == "U", where
            assert all(isinstance(v, str) for v in b.tolist()), where
            assert a.tolist() == b.tolist(), where
        else:
            assert a.dtype == b.dtype, f"{where}: {a.dtype} != {b.dtype}"
            np.testing.assert_array_equal(a, b, err_msg=where)
    else:
        assert type(a) is type(b), f"{where}: {type(a)} != {type(b)}"
        assert a == b, where


def test_round_trip(tmp_path):
    run = _run()
    path = write_run(tmp_path / "run.h5", run, "0.1.0")
    assert path == tmp_path / "run.h5"
    back = read_run(path)
    for name in ("command", "rig_kind", "specimen_name", "specimen_source", "unit_system"):
        assert getattr(back, name) == getattr(run, name)
        assert type(getattr(back, name)) is str
    _assert_same(run.rig, back.rig, "rig")
    assert len(back.cases) == 2
    for i, (a, b) in enumerate(zip(run.cases, back.cases)):
        _assert_same(a.attrs, b.attrs, f"case{i}.attrs")
        assert type(b.attrs["converged"]) is bool and type(b.attrs["direction"]) is str
        _assert_same(a.time, b.time, f"case{i}.time")
        for group in ("state", "controls", "coefficients", "solver", "panels"):
            _assert_same(getattr(a, group), getattr(b, group), f"case{i}.{group}")
    assert back.cases[0].solver["converged"].dtype == bool
    assert back.cases[0].panels["stalled"].dtype == bool
    _assert_same(run.reduction, back.reduction, "reduction")
    _assert_same(run.panel_geometry, back.panel_geometry, "geometry")
    for key, value in run.units.items():
        assert back.units[key] == value
    assert back.units["state/V"] == "ft/s" and back.units["panels/gamma"] == "ft^2/s"


def test_units_are_those_of_every_dataset_in_the_files_order(tmp_path):
    """`read_run`'s ``units`` (collected as the datasets are read) are those of a visit of every
    dataset of the file, in HDF5's visit order (each group's members by name, depth first),
    with the bare name of a units shared by all datasets of that name: the reference is the
    visit itself, on a file with cases, reduction, geometry and a branch map."""
    run = _run()
    run.branch_map.update({"alpha_deg": np.array([0.0, 5.0]), "CL": np.array([0.1, 0.6])})
    path = write_run(tmp_path / "run.h5", run, "0.1.0")
    units, bare = {}, {}

    def collect(name, node):
        if isinstance(node, h5py.Dataset) and "units" in node.attrs:
            parts = name.split("/")
            value = hdf5._read_value(node.attrs["units"])
            units["/".join(parts[2:]) if parts[0] == "cases" else name] = value
            bare.setdefault(parts[-1], set()).add(value)

    with h5py.File(path, "r") as f:
        assert "branch_map" in f
        f.visititems(collect)
    for name, values in bare.items():
        if len(values) == 1:
            units.setdefault(name, values.pop())
    assert list(read_run(path).units.items()) == list(units.items())


def test_layout_and_root_attrs(tmp_path):
    path = write_run(tmp_path / "run.h5", _run(), "0.1.0")
    with h5py.File(path, "r") as f:
        assert f.attrs["format"] == "tunnel-run"
        assert f.attrs["schema_version"] == 1
        assert f.attrs["tunnel_version"] == "0.1.0"
        assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", f.attrs["created_utc"])
        assert f.attrs["command"].startswith("tunnel static")
        assert f.attrs["rig"] == "static"
        assert f.attrs["specimen_name"] == "AA-1 Yankee, basic wing"
        assert set(f) == {"specimen", "rig", "cases", "reduction", "geometry"}
        assert list(f["cases"]) == ["0000", "0001"]
        case = f["cases/0000"]
        for key in ("alpha_deg", "beta_deg", "converged", "max_residual", "iterations_max"):
            assert key in case.attrs
        assert set(case) == {"time", "state", "controls", "coefficients", "solver", "panels"}
        assert case["panels/gamma"].compression == "gzip" and case["panels/gamma"].shuffle
        assert f["rig"].attrs["velocity"] == 103.0
        assert h5py.check_string_dtype(f["reduction/direction"].dtype).encoding == "utf-8"
        assert f["reduction/direction"].asstr()[()].tolist() == ["up", "down"]
        lengths = {ds.shape for ds in f["reduction"].values()}
        assert lengths == {(2,)}


def test_specimen_text_and_sha256(tmp_path):
    path = write_run(tmp_path / "run.h5", _run(), "0.1.0")
    with h5py.File(path, "r") as f:
        text = f["specimen"].attrs["source_toml"]
        assert text == SOURCE
        assert f["specimen"].attrs["sha256"] == hashlib.sha256(SOURCE.encode("utf-8")).hexdigest()


def test_every_dataset_has_units_and_frame(tmp_path):
    path = write_run(tmp_path / "run.h5", _run(), "0.1.0")
    seen = {}

    def visit(name, node):
        if isinstance(node, h5py.Dataset):
            assert "units" in node.attrs, name
            assert node.attrs["frame"] in ("body", "wind", "earth", "panel", "none"), name
            seen[name] = (node.attrs["units"], node.attrs["frame"])

    with h5py.File(path, "r") as f:
        f.visititems(visit)
    c = "cases/0000/"
    expected = {
        c + "time": ("s", "none"),
        c + "state/phi_deg": ("deg", "earth"),
        c + "state/alpha_deg": ("deg", "body"),
        c + "state/p": ("rad/s", "body"),
        c + "state/V": ("ft/s", "wind"),
        c + "state/x": ("ft", "earth"),
        c + "state/altitude": ("ft", "earth"),
        c + "controls/tail_incidence_deg": ("deg", "body"),
        c + "coefficients/CL": ("1", "wind"),
        c + "coefficients/CD": ("1", "wind"),
        c + "coefficients/CY": ("1", "body"),
        c + "coefficients/Cl": ("1", "body"),
        c + "coefficients/Cm": ("1", "body"),
        c + "coefficients/Cn": ("1", "body"),
        c + "solver/converged": ("1", "none"),
        c + "solver/residual": ("ft^2/s", "none"),
        c + "solver/iterations": ("1", "none"),
        c + "panels/gamma": ("ft^2/s", "panel"),
        c + "panels/alpha_eff_deg": ("deg", "panel"),
        c + "panels/stalled": ("1", "panel"),
        "reduction/CL": ("1", "wind"),
        "reduction/Cm": ("1", "body"),
        "reduction/alpha_deg": ("deg", "body"),
        "reduction/direction": ("none", "none"),
        "reduction/branch": ("1", "none"),
        "geometry/y": ("ft", "body"),
        "geometry/surface": ("1", "none"),
    }
    for name, value in expected.items():
        assert seen[name] == value, name
    assert len(seen) == 2 * (1 + 12 + 1 + 6 + 3 + 4) + 9 + 3


def test_default_units_for_oscillation_columns():
    du = hdf5.default_units
    assert du("reduction", "Clp_plus_Clbetadot_sin_alpha", np.dtype(float), "m-kg-s") == "1/rad"
    assert du("reduction", "Cmalpha_minus_k2_Cmqdot", np.dtype(float), "m-kg-s") == "1/rad"
    assert du("reduction", "velocity", np.dtype(float), "m-kg-s") == "m/s"
    assert du("reduction", "frequency_hz", np.dtype(float), "m-kg-s") == "Hz"
    assert du("reduction", "harmonic_share", np.dtype(float), "m-kg-s") == "1"
    # A derivative's standard error carries the derivative's units and frame.
    assert du("reduction", "Cmq_plus_Cmalphadot_sem", np.dtype(float), "ft-slug-s") == "1/rad"
    assert hdf5.default_frame("reduction", "Clp_plus_Clbetadot_sin_alpha_sem") == "body"
    assert hdf5.default_frame("reduction", "CLq_plus_CLalphadot") == "wind"
    assert hdf5.default_frame("reduction", "Clp_plus_Clbetadot_sin_alpha") == "body"
    assert hdf5.default_frame("reduction", "Cl_mean") == "body"


def _listing(directory):
    return sorted(p.name for p in directory.iterdir())


def test_failed_write_leaves_existing_file_untouched(tmp_path, monkeypatch):
    path = write_run(tmp_path / "run.h5", _run(), "0.1.0")
    before = path.read_bytes()
    real_write_case = hdf5._write_case
    calls = []

    def failing(group, run, case):
        calls.append(1)
        real_write_case(group, run, case)
        if len(calls) == 2:  # midway: one case complete, the second written, then boom
            raise RuntimeError("disk on fire")

    monkeypatch.setattr(hdf5, "_write_case", failing)
    with pytest.raises(RuntimeError, match="disk on fire"):
        write_run(path, _run(), "9.9.9")
    assert len(calls) == 2
    assert path.read_bytes() == before
    assert _listing(tmp_path) == ["run.h5"]


def test_failed_first_write_leaves_nothing(tmp_path, monkeypatch):
    def boom(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(hdf5, "_write_case", boom)
    with pytest.raises(KeyboardInterrupt):
        write_run(tmp_path / "new.h5", _run(), "0.1.0")
    assert _listing(tmp_path) == []


def test_temporary_name_is_in_the_same_directory(tmp_path, monkeypatch):
    """The file is staged in a hidden directory beside the target (same file system:
    the final step is a rename), after its commit record."""
    from tunnel.io import transaction

    seen = []
    real_replace = os.replace

    def spy(src, dst):
        seen.append((os.fspath(src), os.fspath(dst)))
        assert os.path.exists(src)
        real_replace(src, dst)

    monkeypatch.setattr(transaction.os, "replace", spy)
    write_run(tmp_path / "sub" / "run.h5", _run(), "0.1.0")
    (record_src, record_dst), (src, dst) = seen
    assert os.path.basename(record_dst) == transaction.COMMIT_RECORD
    staging = os.path.dirname(src)
    assert os.path.dirname(staging) == os.path.dirname(dst) == str(tmp_path / "sub")
    assert re.fullmatch(rf"\.run\.h5\.txn-{os.getpid()}-[0-9a-f]+", os.path.basename(staging))
    assert h5py.is_hdf5(dst)
    assert _listing(tmp_path / "sub") == ["run.h5"]


def test_bad_reduction_refused_before_writing(tmp_path):
    run = _run()
    run.reduction["CL"] = np.array([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="differ in length"):
        write_run(tmp_path / "run.h5", run, "0.1.0")
    assert _listing(tmp_path) == []


def test_unstorable_value_raises_and_cleans_up(tmp_path):
    run = _run()
    run.rig["weird"] = object()
    with pytest.raises(TypeError, match="weird"):
        write_run(tmp_path / "run.h5", run, "0.1.0")
    assert _listing(tmp_path) == []


def test_check_run_file(tmp_path):
    good = write_run(tmp_path / "run.h5", _run(), "0.1.0")
    check_run_file(good)
    assert read_metadata(good)["schema_version"] == 1

    with pytest.raises(ValueError, match="no such file"):
        check_run_file(tmp_path / "missing.h5")
    text = tmp_path / "notes.h5"
    text.write_text("hello")
    with pytest.raises(ValueError, match="not an HDF5 file"):
        check_run_file(text)
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f.create_dataset("x", data=[1, 2])
    with pytest.raises(ValueError, match="no 'format' attribute"):
        check_run_file(other)
    with h5py.File(other, "a") as f:
        f.attrs["format"] = "something-else"
    with pytest.raises(ValueError, match="format = 'something-else'"):
        check_run_file(other)
    with pytest.raises(ValueError, match="not a tunnel run file"):
        read_run(other)
    future = tmp_path / "future.h5"
    future.write_bytes(good.read_bytes())
    with h5py.File(future, "a") as f:
        f.attrs["schema_version"] = 2
    with pytest.raises(ValueError, match="unsupported schema_version 2") as info:
        check_run_file(future)
    assert "\n" not in str(info.value)


def test_empty_run(tmp_path):
    run = RunRecord(
        command="tunnel fly x.toml",
        rig_kind="free-flight",
        specimen_name="x",
        specimen_source="",
        rig={},
        cases=[],
        unit_system="m-kg-s",
    )
    back = read_run(write_run(tmp_path / "empty.h5", run, "0.1.0"))
    assert back.cases == [] and back.reduction == {} and back.panel_geometry == {}
    assert back.rig == {} and back.unit_system == "m-kg-s"


@pytest.mark.parametrize("value", ["1/rad", "", "ft/s", "bödy ∮ α₀"])
def test_string_attributes_are_those_of_the_high_level_call(tmp_path, value):
    """The units and frame attributes are written by h5py's low-level calls (`_string_attr`);
    the reference is h5py's own ``attrs[key] = value``: the same HDF5 type (H5Tequal), the
    same scalar dataspace and the same value read back."""
    with h5py.File(tmp_path / "a.h5", "w") as f:
        low, high = f.create_dataset("low", data=np.arange(3.0)), f.create_dataset("high", data=np.arange(3.0))
        hdf5._string_attr(low.id, "units", value)
        high.attrs["units"] = value
    with h5py.File(tmp_path / "a.h5", "r") as f:
        a, b = f["low"].attrs.get_id("units"), f["high"].attrs.get_id("units")
        assert a.get_type() == b.get_type()
        assert a.get_space().get_simple_extent_type() == b.get_space().get_simple_extent_type() == h5py.h5s.SCALAR
        assert f["low"].attrs["units"] == f["high"].attrs["units"] == value


#: arrays of every kind the result file holds: flags, counts, numbers (1-D, per panel, empty, 0-d)
_DATASET_CASES = {
    "time": np.linspace(0.0, 1.0, 361),
    "stalled": np.arange(361 * 8).reshape(361, 8) % 3 == 0,
    "iterations": np.arange(361, dtype=np.int64),
    "cl": np.sin(np.arange(361 * 8.0)).reshape(361, 8),
    "gamma": np.cos(np.arange(16 * 3.0)).reshape(16, 3)[:, ::2],  # not contiguous
    "empty": np.zeros(0),
    "empty_panels": np.zeros((0, 8)),
    "scalar": np.array(2.5),
    "small": np.float32([1.0, 2.0]),
}


def test_numeric_datasets_are_those_of_the_high_level_call(tmp_path):
    """The numeric datasets are written by h5py's low-level calls (`_numeric_dataset`); the
    reference is h5py's own ``create_dataset(name, data=array, **options)`` with the
    writer's options (gzip and shuffle for 2-D, none otherwise).  The same calls in the same
    order leave the same file, byte for byte: the type, dataspace, layout, chunk shape,
    filters and values of every dataset, and HDF5's own bookkeeping of them."""

    def write(path, low):
        with h5py.File(path, "w") as f:
            for name, array in _DATASET_CASES.items():
                compress = array.ndim >= 2 and array.size > 0
                if low:
                    hdf5._numeric_dataset(f.id, name, array, compress)
                else:
                    f.create_dataset(name, data=array, **(hdf5._COMPRESSION if compress else {}))

    write(tmp_path / "low.h5", True)
    write(tmp_path / "high.h5", False)
    assert (tmp_path / "low.h5").read_bytes() == (tmp_path / "high.h5").read_bytes()
    with h5py.File(tmp_path / "low.h5", "r") as f:
        for name, array in _DATASET_CASES.items():
            back = f[name][()]
            assert back.dtype == array.dtype and np.array_equal(back, array)
        assert f["cl"].compression == "gzip" and f["cl"].shuffle and f["cl"].chunks is not None
        assert f["time"].compression is None and f["time"].chunks is None


def test_a_dataset_with_a_name_beyond_ascii(tmp_path):
    """A control named by its user in any language: its dataset keeps its name (a UTF-8 link,
    h5py's own call) and its values."""
    run = _run()
    run.cases[0].controls["höhenruder_deg"] = np.linspace(0.0, 2.0, run.cases[0].time.size)
    back = read_run(write_run(tmp_path / "utf8.h5", run, "0.1.0"))
    assert np.array_equal(back.cases[0].controls["höhenruder_deg"], run.cases[0].controls["höhenruder_deg"])
