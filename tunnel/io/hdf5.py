"""The HDF5 result file (docs/formats.md, "Result file"): write, read, check.

Layout, exactly as the contract has it::

    /            attrs format="tunnel-run", schema_version=1, tunnel_version,
                 created_utc (ISO 8601, UTC), command, rig (the rig kind),
                 specimen_name; and unit_system (additive: the reader needs it
                 to rebuild the `RunRecord`)
    /specimen    attrs source_toml (verbatim), sha256 (of its UTF-8 bytes)
    /rig         attrs: every rig parameter
    /cases/0000, 0001, ...  attrs from `CaseRecord.attrs`; datasets time,
                 state/*, controls/*, coefficients/*, solver/*, panels/*
    /reduction   one 1-D dataset per column, all the same length
    /geometry    `RunRecord.panel_geometry` (an extra group the contract allows)
    /branch_map  and /cases/NNNN/branch/*: the static branches and the one each step
                 is nearest (`RunRecord.branch_map`, `CaseRecord.branch`), only in
                 runs that map them (``--branches`` of the oscillation and flight rigs)

Every dataset has a ``units`` attribute and a ``frame`` attribute ("body",
"wind", "earth", "panel" or "none").  ``units`` comes from ``run.units``
(looked up as ``"<group>/<name>"`` first, e.g. ``"state/V"``, then as the bare
name, e.g. ``"V"``), else from the defaults of `default_units`.  Text columns
are variable-length UTF-8 strings with units "none".  The (n_t, n_panels)
datasets are gzip + shuffle compressed.

Attribute values (``/rig``, case attrs): str, bool, int, float, None (stored
as an HDF5 empty attribute), 1-D or small n-D arrays and lists of numbers,
bools or strings.  In ``/rig`` a nested dict becomes a subgroup and a list of
dicts a subgroup of numbered subgroups marked ``sequence = True``; the reader
undoes both.  On reading, numpy scalars come back as Python ``bool``, ``int``,
``float`` and ``str``; sequences come back as numpy arrays (strings as a
``str`` array).

Additive parts: ``panels/separation`` (n_t, n_panels), each panel's
separation point f (1 attached, 0 separated) per step, in the runs with
separation memory only (`tunnel.aero.options.SolverOptions.separation`);
``/specimen/sections/<name>`` (one group per section table the specimen names: attrs ``path`` as the specimen gives it,
``sha256`` of the file's bytes, ``text`` the table verbatim), so a result can
be repeated from its file alone and a changed table is detected; and the root
attribute ``figures``, the names of the PNG files written with this result
(the result's output set, `previous_outputs`).

`tunnel.io.transaction.write_run` writes through a
`tunnel.io.transaction.Transaction` (staged in a hidden directory beside the
target, renamed onto ``path`` only when complete), so an interrupted run
never leaves a file that looks finished, and an existing file is replaced
whole or not at all.  `write_file` here writes the contents to a given path
without that machinery, for the transaction.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
from contextlib import contextmanager
from pathlib import Path

import h5py
import numpy as np

from tunnel.conventions import quantity_unit
from tunnel.results.records import CaseRecord, RunRecord

__all__ = [
    "check_reduction",
    "write_file",
    "previous_outputs",
    "read_run",
    "read_metadata",
    "check_run_file",
    "default_units",
    "default_frame",
    "FORMAT",
    "SCHEMA_VERSION",
]

FORMAT = "tunnel-run"
SCHEMA_VERSION = 1

_CASE_GROUPS = ("state", "controls", "coefficients", "solver", "panels")
_COMPRESSION = {"compression": "gzip", "compression_opts": 4, "shuffle": True}
_SEQUENCE_MARK = "sequence"

_BODY_COEFFICIENTS = ("CX", "CY", "CZ", "Cl", "Cm", "Cn")
_WIND_COEFFICIENTS = ("CL", "CD")


# --------------------------------------------------------------------------- units, frames


def default_units(group: str, name: str, dtype: np.dtype, unit_system: str) -> str:
    """Units attribute of a dataset that ``run.units`` does not name.

    Parameters
    ----------
    group : str
        "" (case-level ``time``), "state", "controls", "coefficients",
        "solver", "panels", "reduction" or "geometry".
    name : str
        Dataset name.
    dtype : numpy.dtype
        Its dtype (bools are flags, text has no unit).
    unit_system : {"ft-slug-s", "m-kg-s"}

    Returns
    -------
    str
        "deg" for ``*_deg``, "Hz" for ``*_hz``, "s" for time, "rad/s" for
        p, q, r, the system's velocity / length / circulation / density label
        for V and velocity / x, y, z, altitude, chord / gamma / density,
        "1/rad" for the combined derivatives in ``/reduction``
        (``*_plus_*``, ``*_minus_*``), "none" for text and "1" otherwise
        (coefficients, flags, counts, ratios).
    """
    if h5py.check_string_dtype(dtype) is not None or np.dtype(dtype).kind in "USO":
        return "none"
    if np.dtype(dtype).kind == "b":
        return "1"
    return quantity_unit(name, unit_system)


def default_frame(group: str, name: str) -> str:
    """Frame attribute of a dataset: "body", "wind", "earth", "panel" or "none".

    CL, CD (and reduction columns built on them) are wind axes; CY, Cl, Cm,
    Cn, p, q, r, alpha, beta and controls body axes; x, y, altitude and the
    Euler angles earth axes; V the wind axis; everything under ``panels/`` is
    per panel; solver diagnostics, time and ratios have none.
    """
    if group == "panels":
        return "panel"
    if group in ("solver", "") or name == "time":
        return "none"
    if name.startswith(_WIND_COEFFICIENTS):
        return "wind"
    if name.startswith(_BODY_COEFFICIENTS):
        return "body"
    if name in ("p", "q", "r", "alpha_deg", "beta_deg"):
        return "body"
    if name in ("x", "y", "altitude", "phi_deg", "theta_deg", "psi_deg") and group == "state":
        return "earth"
    if name in ("V", "velocity"):
        return "wind"
    if group == "controls":
        return "body"
    if group == "geometry":
        return "none" if name == "surface" else "body"
    return "none"


def _units_for(run: RunRecord, group: str, name: str, dtype: np.dtype) -> str:
    key = f"{group}/{name}" if group else name
    if key in run.units:
        return str(run.units[key])
    if name in run.units:
        return str(run.units[name])
    return default_units(group, name, dtype, run.unit_system)


# --------------------------------------------------------------------------- attrs


def _attr_value(key: str, value):
    """A Python / numpy value as something h5py stores as an attribute."""
    if value is None:
        return h5py.Empty("f8")
    if isinstance(value, (bool, np.bool_)):
        return np.bool_(value)
    if isinstance(value, (int, np.integer)):
        return np.int64(value)
    if isinstance(value, (float, np.floating)):
        return np.float64(value)
    if isinstance(value, (str, np.str_)):
        return str(value)
    if isinstance(value, (_dt.date, _dt.time)):
        return value.isoformat()
    if isinstance(value, Path):
        return str(value)
    array = np.asarray(value)
    if array.dtype.kind in "US" or (
        array.dtype.kind == "O" and array.size and all(isinstance(v, str) for v in array.flat)
    ):
        return np.array([str(v) for v in array.flat], dtype=h5py.string_dtype()).reshape(array.shape)
    if array.dtype.kind in "biuf":
        return array
    raise TypeError(f"attribute {key!r}: cannot store {type(value).__name__} {value!r} in HDF5")


def _write_attrs(node: h5py.Group, attrs: dict, nested: bool) -> None:
    for key, value in attrs.items():
        key = str(key)
        if nested and isinstance(value, dict):
            _write_attrs(node.create_group(key), value, nested)
        elif nested and isinstance(value, (list, tuple)) and value and all(isinstance(v, dict) for v in value):
            group = node.create_group(key)
            group.attrs[_SEQUENCE_MARK] = np.bool_(True)
            for i, item in enumerate(value):
                _write_attrs(group.create_group(f"{i:04d}"), item, nested)
        else:
            node.attrs[key] = _attr_value(key, value)


def _read_value(value):
    if isinstance(value, h5py.Empty):
        return None
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    if isinstance(value, (bytes, np.bytes_)):
        return value.decode("utf-8")
    if isinstance(value, str):
        return str(value)
    if isinstance(value, np.ndarray) and value.dtype.kind in "OS":
        return np.array([v.decode("utf-8") if isinstance(v, bytes) else str(v) for v in value.flat], dtype=str).reshape(
            value.shape
        )
    return value


def _read_attrs(node: h5py.Group, nested: bool, where: str = ""):
    """The attributes of ``node`` (its path in the file ``where``), and with ``nested`` its
    subgroups' as dicts (lists for those marked as a sequence); a part that cannot be read
    raises `_Damaged` naming it."""
    with _reading(where or "/"):
        out = {key: _read_value(value) for key, value in node.attrs.items()}
        names = list(node) if nested else []
    for key in names:
        path = f"{where}/{key}"
        child = _member(node, key, path)
        if isinstance(child, h5py.Group):
            with _reading(path):
                members = sorted(child) if child.attrs.get(_SEQUENCE_MARK, False) else None
            if members is not None:
                out[key] = [
                    _read_attrs(_member(child, name, f"{path}/{name}"), nested, f"{path}/{name}") for name in members
                ]
            else:
                out[key] = _read_attrs(child, nested, path)
    return out


# --------------------------------------------------------------------------- damaged files

#: What h5py raises on a damaged file (a bad signature, a heap, B-tree or symbol table that does
#: not decode, a link that does not resolve, a chunk that does not inflate, an attribute or a
#: string that does not decode, a type with no numpy equivalent, a size that cannot be
#: allocated).  A damaged file is refused as a truncated one is: one line, the object named.
_DAMAGE = (OSError, RuntimeError, KeyError, ValueError, TypeError, IndexError, OverflowError, MemoryError)


class _Damaged(Exception):
    """An object of a result file that cannot be read: ``where`` (its path in the file) and
    ``detail`` (what h5py said)."""

    def __init__(self, where: str, detail: str) -> None:
        super().__init__(where, detail)
        self.where = where
        self.detail = detail


def _detail(error: BaseException) -> str:
    """What h5py said, on one line (a KeyError's text without the quotes of its repr)."""
    text = str(error.args[0]) if isinstance(error, KeyError) and error.args else str(error)
    return " ".join(text.split()) or type(error).__name__


@contextmanager
def _reading(where: str):
    """Reading the object at ``where`` (a path in the file): h5py's errors become `_Damaged`
    naming it (the innermost object being read, if nested)."""
    try:
        yield
    except _Damaged:
        raise
    except _DAMAGE as error:
        raise _Damaged(where, _detail(error)) from None


@contextmanager
def _refusing_damage(path):
    """Reading the file ``path``: a damaged part is refused as a truncated file is, one
    ValueError ``<path>: unreadable HDF5 file (<object>: <what h5py said>)``."""
    try:
        yield
    except _Damaged as error:
        raise ValueError(f"{path}: unreadable HDF5 file ({error.where}: {error.detail})") from None
    except _DAMAGE as error:
        raise ValueError(f"{path}: unreadable HDF5 file ({_detail(error)})") from None


def _member(group: h5py.Group, name: str, where: str):
    """``group[name]`` (at ``where`` in the file); `_Damaged` if its link does not resolve (where
    ``group.items()`` gave None, and the reader an AttributeError)."""
    with _reading(where):
        return group[name]


# --------------------------------------------------------------------------- datasets


def _write_dataset(node: h5py.Group, run: RunRecord, group: str, name: str, value) -> None:
    array = np.asarray(value)
    if array.dtype.kind in "USO":
        data = np.array([str(v) for v in array.flat], dtype=object).reshape(array.shape)
        ds = node.create_dataset(name, data=data, dtype=h5py.string_dtype("utf-8")).id
    elif array.dtype.kind in "biuf":
        compress = array.ndim >= 2 and array.size > 0
        if name.isascii():
            ds = _numeric_dataset(node.id, name, array, compress)
        else:  # a UTF-8 link name (a control's, say): h5py's own call sets its encoding
            ds = node.create_dataset(name, data=array, **(_COMPRESSION if compress else {})).id
    else:
        raise TypeError(f"dataset {group}/{name}: cannot store dtype {array.dtype} in HDF5")
    _string_attr(ds, "units", _units_for(run, group, name, array.dtype))
    _string_attr(ds, "frame", default_frame(group, name))


#: `_numeric_dataset`'s file types (by dtype) and creation property lists (by shape, dtype and
#: compression), made once per process: HDF5 copies both into each dataset it creates.
_FILE_TYPES: dict = {}
_CREATION: dict = {}


def _creation_list(shape: tuple, dtype: np.dtype, compress: bool):
    """The dataset creation property list ``create_dataset(name, data=array, **options)``
    makes for such an array (``options`` `_COMPRESSION` if ``compress``, else none): h5py's
    own `h5py.filters.fill_dcpl` (its chunk shape for a compressed one), no time tracking,
    attribute creation order not tracked (h5py's default configuration)."""
    key = (shape, dtype.str, compress)
    dcpl = _CREATION.get(key)
    if dcpl is None:
        options = _COMPRESSION if compress else {}
        dcpl = h5py.filters.fill_dcpl(
            h5py.h5p.create(h5py.h5p.DATASET_CREATE),
            shape,
            dtype,
            chunks=None,
            compression=options.get("compression"),
            compression_opts=options.get("compression_opts"),
            shuffle=options.get("shuffle"),
            fletcher32=None,
            maxshape=None,
            scaleoffset=None,
            external=None,
            allow_unknown_filter=False,
        )
        dcpl.set_obj_track_times(False)
        dcpl.set_attr_creation_order(0)
        _CREATION[key] = dcpl
    return dcpl


def _numeric_dataset(parent, name: str, array: np.ndarray, compress: bool):
    """The dataset ``name`` (ASCII) of the numbers (or bools) ``array`` under the group whose
    identifier is ``parent``, as ``Group.create_dataset(name, data=array, **options)`` makes
    it (the same type, dataspace, layout, filters and values; ``options`` as
    `_creation_list` says), by h5py's low-level calls: its identifier.  The high-level call
    builds the same objects anew for each of the result file's datasets (568 in the main
    job's), and a `h5py.Dataset` each, which the writer does not use."""
    array = np.asarray(array, order="C")  # as h5py makes it (0-d stays 0-d)
    dtype = array.dtype
    file_type = _FILE_TYPES.get(dtype.str)
    if file_type is None:
        file_type = _FILE_TYPES[dtype.str] = h5py.h5t.py_create(dtype, logical=True)
    space = h5py.h5s.create_simple(array.shape)
    dcpl = _creation_list(array.shape, dtype, compress)
    ds = h5py.h5d.create(parent, name.encode("ascii"), file_type, space, dcpl=dcpl)
    ds.write(h5py.h5s.ALL, h5py.h5s.ALL, array)
    return ds


_STRING = h5py.string_dtype("utf-8")
# what ``node.attrs[key] = "text"`` creates: a scalar variable-length UTF-8 string (its file
# type, its memory type and the scalar dataspace, made once here instead of at every call)
_STRING_FILE_TYPE = h5py.h5t.py_create(_STRING, logical=True)
_STRING_MEMORY_TYPE = h5py.h5t.py_create(_STRING)
_SCALAR = h5py.h5s.create(h5py.h5s.SCALAR)


def _string_attr(node_id, key: str, value: str) -> None:
    """``node.attrs[key] = value`` for a str ``value`` on a node (its identifier
    ``node_id``) that has no attribute ``key`` yet: the same attribute (type, dataspace,
    value), by h5py's low-level calls (a third of the high-level call's time, which the result
    file's 1136 units and frame attributes repeat)."""
    attr = h5py.h5a.create(node_id, key.encode("utf-8"), _STRING_FILE_TYPE, _SCALAR)
    try:
        attr.write(np.array(value, dtype=_STRING), mtype=_STRING_MEMORY_TYPE)
    finally:
        attr.close()


def _read_dataset(ds: h5py.Dataset, path: tuple[str, ...], units: list) -> np.ndarray:
    """The values of ``ds``; its ``units`` attribute, if it has one, appended to ``units`` as
    (``path``, value).  `_Damaged` naming it if it cannot be read, or is not a dataset."""
    where = "/" + "/".join(path)
    if not isinstance(ds, h5py.Dataset):
        raise _Damaged(where, f"a {type(ds).__name__.lower()} where a dataset belongs")
    with _reading(where):
        value = ds.attrs.get("units")
        if value is not None:
            units.append((path, str(_read_value(value))))
        if h5py.check_string_dtype(ds.dtype) is not None:
            return np.asarray(ds.asstr()[()], dtype=str)
        return ds[()]


def _write_case(group: h5py.Group, run: RunRecord, case: CaseRecord) -> None:
    _write_attrs(group, case.attrs, nested=False)
    _write_dataset(group, run, "", "time", case.time)
    # "branch" is additive: written only when the run maps its static branches
    for sub in _CASE_GROUPS + (("branch",) if case.branch else ()):
        node = group.create_group(sub)
        for name, value in getattr(case, sub).items():
            _write_dataset(node, run, sub, name, value)


def _read_group(group: h5py.Group, path: tuple[str, ...], units: list) -> dict[str, np.ndarray]:
    """The datasets of ``group`` (its path in the file ``path``) by name; each one's ``units``
    attribute is appended to ``units`` as (path of the dataset, value).  `_Damaged` naming the
    group or the dataset that cannot be read."""
    where = "/" + "/".join(path)
    with _reading(where):
        names = list(group)
    return {name: _read_dataset(_member(group, name, f"{where}/{name}"), path + (name,), units) for name in names}


def _read_case(group: h5py.Group, path: tuple[str, ...], units: list) -> CaseRecord:
    subs = _CASE_GROUPS + ("branch",)
    where = "/" + "/".join(path)
    with _reading(where):
        present = [sub for sub in subs if sub in group]
    parts = {sub: _read_group(_member(group, sub, f"{where}/{sub}"), path + (sub,), units) for sub in present}
    return CaseRecord(
        attrs=_read_attrs(group, nested=False, where=where),
        time=_read_dataset(_member(group, "time", f"{where}/time"), path + ("time",), units),
        **{sub: parts.get(sub, {}) for sub in subs},
    )


def check_reduction(reduction: dict) -> None:
    lengths = {}
    for name, value in reduction.items():
        array = np.asarray(value)
        if array.ndim != 1:
            raise ValueError(f"reduction column {name!r} must be 1-D (one row per case), got shape {array.shape}")
        lengths[name] = array.size
    if len(set(lengths.values())) > 1:
        raise ValueError("reduction columns differ in length: " + ", ".join(f"{k}={v}" for k, v in lengths.items()))


def _write_contents(f: h5py.File, run: RunRecord, tunnel_version: str, figures=()) -> None:
    created = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    f.attrs["format"] = FORMAT
    f.attrs["schema_version"] = np.int64(SCHEMA_VERSION)
    f.attrs["tunnel_version"] = str(tunnel_version)
    f.attrs["created_utc"] = created
    f.attrs["command"] = str(run.command)
    f.attrs["rig"] = str(run.rig_kind)
    f.attrs["specimen_name"] = str(run.specimen_name)
    f.attrs["unit_system"] = str(run.unit_system)
    f.attrs["figures"] = np.array([str(n) for n in figures], dtype=h5py.string_dtype())

    specimen = f.create_group("specimen")
    source = str(run.specimen_source)
    specimen.attrs["source_toml"] = source
    specimen.attrs["sha256"] = hashlib.sha256(source.encode("utf-8")).hexdigest()
    if run.section_tables:
        sections = specimen.create_group("sections")
        for name, table in run.section_tables.items():
            node = sections.create_group(str(name))
            for key in ("path", "sha256", "text"):
                node.attrs[key] = str(table.get(key, ""))

    _write_attrs(f.create_group("rig"), run.rig, nested=True)

    cases = f.create_group("cases")
    for i, case in enumerate(run.cases):
        _write_case(cases.create_group(f"{i:04d}"), run, case)

    reduction = f.create_group("reduction")
    for name, value in run.reduction.items():
        _write_dataset(reduction, run, "reduction", name, value)

    geometry = f.create_group("geometry")
    for name, value in run.panel_geometry.items():
        _write_dataset(geometry, run, "geometry", name, value)

    if run.branch_map:
        node = f.create_group("branch_map")
        for name, value in run.branch_map.items():
            _write_dataset(node, run, "branch_map", name, value)


# --------------------------------------------------------------------------- public API


def write_file(path, run: RunRecord, tunnel_version: str, figures=()) -> Path:
    """Write a run's HDF5 contents to ``path`` as it is (no temporary name, no lock).

    For a `tunnel.io.transaction.Transaction` staging path; `tunnel.io.transaction.write_run` is
    the safe writer for a final path.  ``figures`` are the names of the PNG
    files of the same result (root attribute ``figures``).  Raises as
    `tunnel.io.transaction.write_run`; a failed write leaves a partial file at ``path``.
    """
    path = Path(path)
    check_reduction(run.reduction)
    with h5py.File(path, "w") as f:
        _write_contents(f, run, tunnel_version, figures)
    return path


def previous_outputs(path) -> list[str]:
    """Names of the files of the result now at ``path`` (its PNG figures), for replacing it.

    Read from the file's ``figures`` attribute.  A file written before that
    attribute existed gets ``<stem>-*.png`` in its directory, less any figure
    that belongs to another result file there (``<stem>-x.h5`` owns
    ``<stem>-x-*.png``).  Nothing if there is no readable file.
    """
    path = Path(path)
    if not path.is_file():
        return []
    try:
        with h5py.File(path, "r") as f:
            if "figures" in f.attrs:
                value = _read_value(f.attrs["figures"])
                return [str(v) for v in np.atleast_1d(value)] if value is not None else []
    except _DAMAGE:  # unreadable or damaged: none of its figures are known
        return []
    stem = path.stem
    others = [p.stem for p in path.parent.glob(f"{stem}-*{path.suffix}") if p != path]
    return sorted(
        p.name for p in path.parent.glob(f"{stem}-*.png") if not any(p.name.startswith(o + "-") for o in others)
    )


def check_run_file(path) -> None:
    """Raise ValueError (one line, naming the file) unless ``path`` is a tunnel run file.

    Checks that the file exists, is HDF5 (not truncated, its root readable), has
    ``format = "tunnel-run"`` and ``schema_version = 1``.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    if not h5py.is_hdf5(path):
        raise ValueError(f"{path}: not an HDF5 file")
    with _refusing_damage(path), h5py.File(path, "r") as f:  # truncated or damaged: one line
        with _reading("/"):
            fmt = _read_value(f.attrs["format"]) if "format" in f.attrs else None
            version = _read_value(f.attrs["schema_version"]) if "schema_version" in f.attrs else None
            missing = [g for g in ("specimen", "rig", "cases", "reduction") if g not in f]
    if fmt is None:
        raise ValueError(f"{path}: not a tunnel run file (no 'format' attribute)")
    if fmt != FORMAT:
        raise ValueError(f"{path}: not a tunnel run file (format = {fmt!r}, expected {FORMAT!r})")
    if version is None:
        raise ValueError(f"{path}: tunnel run file without a schema_version attribute")
    if isinstance(version, bool) or version != SCHEMA_VERSION:
        raise ValueError(f"{path}: unsupported schema_version {version!r} (this tunnel reads {SCHEMA_VERSION})")
    if missing:
        raise ValueError(f"{path}: incomplete tunnel run file (missing /{', /'.join(missing)})")


def read_metadata(path) -> dict:
    """Root attributes of a run file (format, schema_version, tunnel_version, created_utc, ...)."""
    check_run_file(path)
    with _refusing_damage(path), h5py.File(path, "r") as f, _reading("/"):
        return {key: _read_value(value) for key, value in f.attrs.items()}


def read_run(path) -> RunRecord:
    """Read a result file written by `tunnel.io.transaction.write_run` (or `write_result`).

    Returns
    -------
    RunRecord
        Cases in group order; ``units`` holds the ``units`` attribute of every
        dataset under ``"<group>/<name>"`` (``"time"`` for time) and, where
        all datasets of that name agree, under the bare name too, so it is a
        superset of the ``units`` that was written.

    Raises
    ------
    ValueError
        If the file is not a tunnel run file (see `check_run_file`), or a part of it cannot
        be read (a damaged file): one line, ``<path>: unreadable HDF5 file (<object>: <what
        HDF5 said>)``, as for a truncated file.
    """
    check_run_file(path)
    with _refusing_damage(path), h5py.File(path, "r") as f:
        fields = _read_contents(f)
    return RunRecord(**fields)


def _read_contents(f: h5py.File) -> dict:
    """`read_run`'s record, its fields by name, from the open file; `_Damaged` naming the object
    that cannot be read."""
    found: list[tuple[tuple[str, ...], str]] = []  # every dataset's units, as its values are read
    group = _member(f, "cases", "/cases")
    with _reading("/cases"):
        names = sorted(group)
    cases = [_read_case(_member(group, name, f"/cases/{name}"), ("cases", name), found) for name in names]
    reduction = _read_group(_member(f, "reduction", "/reduction"), ("reduction",), found)
    with _reading("/"):
        has = {name: name in f for name in ("geometry", "branch_map")}
        root = {key: _read_value(f.attrs[key]) for key in ("command", "rig", "specimen_name")}
        unit_system = _read_value(f.attrs.get("unit_system", "ft-slug-s"))
    geometry = _read_group(_member(f, "geometry", "/geometry"), ("geometry",), found) if has["geometry"] else {}
    branch_map = (
        _read_group(_member(f, "branch_map", "/branch_map"), ("branch_map",), found) if has["branch_map"] else {}
    )
    specimen = _member(f, "specimen", "/specimen")
    with _reading("/specimen"):
        source = _read_value(specimen.attrs["source_toml"])
        section_names = list(_member(specimen, "sections", "/specimen/sections")) if "sections" in specimen else []
    section_tables = {}
    for name in section_names:
        where = f"/specimen/sections/{name}"
        node = _member(f, where, where)
        with _reading(where):
            section_tables[name] = {k: str(_read_value(v)) for k, v in node.attrs.items()}
    rig = _read_attrs(_member(f, "rig", "/rig"), nested=True, where="/rig")
    units: dict[str, str] = {}
    bare: dict[str, set[str]] = {}
    # in the file's order (HDF5's visit: each group's members by name, depth first, which is
    # the order of the paths' names compared in turn)
    for parts, value in sorted(found):
        # cases/0000/state/V -> state/V; cases/0000/time -> time; reduction/x -> reduction/x
        key = "/".join(parts[2:]) if parts[0] == "cases" else "/".join(parts)
        units[key] = value
        bare.setdefault(parts[-1], set()).add(value)
    for name, values in bare.items():
        if len(values) == 1:
            units.setdefault(name, values.pop())
    return dict(
        command=str(root["command"]),
        rig_kind=str(root["rig"]),
        specimen_name=str(root["specimen_name"]),
        specimen_source=str(source),
        rig=rig,
        cases=cases,
        reduction=reduction,
        units=units,
        panel_geometry=geometry,
        branch_map=branch_map,
        unit_system=str(unit_system),
        section_tables=section_tables,
    )
