"""Hostile input files: what is not a text file, a text file too large, a corrupted result file,
and tunnel data whose sweeps are not monotone.  Each is one line naming the file (and the key or
the object), exit code 2 on the command line, no traceback.

1. A path that never ends (``/dev/zero``, a FIFO) or a file larger than
   `tunnel.sections.textfile.MAX_TEXT_BYTES`, named as a specimen, rig, maneuver, campaign,
   section table, tunnel-data or AVL file: read until the machine ran out of memory (a
   specimen naming ``table = "/dev/zero"``: 24 GB before the OOM killer), or blocked for ever.
   The tests that could exhaust memory or block if the reader were unbounded run in a
   subprocess with an address-space limit and a timeout.
2. A result file with 512 bytes overwritten: ``AttributeError: 'NoneType' object has no
   attribute 'attrs'`` or ``RuntimeError: Unable to get group info (...)``.
3. Tunnel data whose angles go back within a sweep: accepted by ``tunnel compare``.
"""

from __future__ import annotations

import contextlib
import os
import resource
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from tests.conftest import ROOT, TUNNEL, TUNNEL_STATIC_CSV
from tunnel.cli.main import app
from tunnel.io.toml import InputError

B = ROOT / "specimens" / "basic_wing.toml"
Y = ROOT / "specimens" / "yankee.toml"
runner = CliRunner()


def refused(args, name: str) -> str:
    """Run the command line in-process; assert a one-line refusal naming ``name``, exit 2."""
    res = runner.invoke(app, [str(a) for a in args])
    lines = [line for line in res.output.splitlines() if line.strip()]
    assert res.exit_code == 2, res.output
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    assert len(lines) == 1 and name in lines[0] and "Traceback" not in res.output, res.output
    return lines[0]


#: The address space a bounded subprocess may take: `tunnel validate` of the basic wing runs in
#: 1 GiB; an unbounded read of /dev/zero fails at this limit instead of at the machine's memory.
_ADDRESS_SPACE = 2 * 2**30


def _limited() -> None:  # pragma: no cover - runs in the child
    resource.setrlimit(resource.RLIMIT_AS, (_ADDRESS_SPACE, _ADDRESS_SPACE))


def bounded(args, cwd: Path) -> tuple[int, list[str], str]:
    """The command line in a subprocess with an address-space limit and a 120 s timeout: exit code,
    the non-empty lines of stdout + stderr, and the whole output."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", COLUMNS="200")
    try:
        res = subprocess.run(
            [*TUNNEL, *[str(a) for a in args]],
            cwd=cwd,
            env=env,
            capture_output=True,
            text=True,
            timeout=120,
            preexec_fn=_limited,
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"tunnel {' '.join(map(str, args))}: still reading after 120 s (a blocking read?)")
    output = res.stdout + res.stderr
    return res.returncode, [line for line in output.splitlines() if line.strip()], output


def refused_bounded(args, cwd: Path, *names: str) -> str:
    code, lines, output = bounded(args, cwd)
    assert code == 2, output[-2000:]
    assert "Traceback" not in output and len(lines) == 1, output[-2000:]
    assert all(n in lines[0] for n in names), lines[0]
    return lines[0]


def specimen_naming_table(tmp_path: Path, table: str, name: str = "spec.toml") -> Path:
    """The basic wing with its section table replaced by ``table``."""
    text = B.read_text(encoding="utf-8").replace('table = "sections/naca_64_2-415.csv"', f'table = "{table}"')
    assert f'table = "{table}"' in text
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def oversized(path: Path) -> Path:
    """A sparse file one byte larger than the limit (no disk blocks, instant)."""
    from tunnel.sections.textfile import MAX_TEXT_BYTES

    with open(path, "wb") as f:
        f.truncate(MAX_TEXT_BYTES + 1)
    return path


# =========================================================================== 1. the bounded reader


@contextlib.contextmanager
def in_process_bounds(seconds: float = 30.0, memory: int = 2**30):
    """Bounds for reading a hostile path in this process: an address-space limit ``memory``
    bytes above what the process holds now (an unbounded read of /dev/zero fails with
    MemoryError instead of exhausting the machine) and a deadline (a blocking open of a FIFO
    is interrupted with TimeoutError)."""
    with open("/proc/self/status", encoding="ascii") as f:
        vm = next(int(line.split()[1]) * 1024 for line in f if line.startswith("VmSize:"))
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    limit = vm + memory if hard == resource.RLIM_INFINITY else min(hard, vm + memory)

    def expired(signum, frame):
        raise TimeoutError(f"still reading after {seconds} s (a blocking read?)")

    previous = signal.signal(signal.SIGALRM, expired)
    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def test_the_reader_refuses_what_is_not_a_regular_file(tmp_path):
    from tunnel.sections.textfile import UnreadableInput, read_input

    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)  # no writer: opening it to read would block
    for path, says in (
        ("/dev/zero", "character device"),
        (fifo, "named pipe"),
        (tmp_path, "directory"),
    ):
        with in_process_bounds(), pytest.raises(UnreadableInput) as info:
            read_input(path)
        assert says in str(info.value) and str(path) in str(info.value)
        assert isinstance(info.value, OSError) and isinstance(info.value, ValueError)
        assert info.value.strerror and "\n" not in str(info.value)


def test_the_reader_refuses_a_file_over_the_limit_with_its_size(tmp_path):
    from tunnel.sections.textfile import MAX_TEXT_BYTES, UnreadableInput, read_input

    assert MAX_TEXT_BYTES == 64 * 2**20
    path = oversized(tmp_path / "big.csv")
    with pytest.raises(UnreadableInput) as info:
        read_input(path)
    assert f"{MAX_TEXT_BYTES + 1} bytes" in str(info.value) and "64 MiB" in str(info.value)
    small = tmp_path / "small.csv"
    small.write_bytes(b"x" * 100)
    assert read_input(small, limit=100) == b"x" * 100
    small.write_bytes(b"x" * 101)
    with pytest.raises(UnreadableInput, match="101 bytes"):
        read_input(small, limit=100)
    with pytest.raises(FileNotFoundError):
        read_input(tmp_path / "absent.csv")


def _readers():
    from tunnel.io.avl import parse_avl
    from tunnel.io.maneuver import load_maneuver
    from tunnel.io.section_recipe import build_from_recipe, read_polar_csv
    from tunnel.io.tables import read_sweeps, read_tunnel_csv
    from tunnel.io.toml import load_rig, load_specimen, read_toml
    from tunnel.sections.files import read_section_csv

    return {
        "specimen": load_specimen,
        "rig": load_rig,
        "maneuver": load_maneuver,
        "toml": read_toml,
        "section table": lambda p: read_section_csv(p, "x"),
        "tunnel data": read_tunnel_csv,
        "static data": read_sweeps,
        "avl": parse_avl,
        "recipe": build_from_recipe,
        "polar": read_polar_csv,
    }


@pytest.mark.parametrize(
    "reader",
    ["specimen", "rig", "maneuver", "toml", "section table", "tunnel data", "static data", "avl", "recipe", "polar"],
)
def test_every_text_reader_refuses_an_oversized_file(tmp_path, reader):
    path = oversized(tmp_path / "big.txt")
    with pytest.raises((ValueError, InputError)) as info:
        _readers()[reader](path)
    msg = str(info.value)
    assert "\n" not in msg and f"{path.stat().st_size} bytes" in msg, msg
    if reader not in ("section table", "polar"):  # these leave the path to their caller (with the key)
        assert str(path) in msg


@pytest.mark.parametrize(
    "reader", ["specimen", "rig", "toml", "section table", "tunnel data", "static data", "avl", "recipe", "polar"]
)
def test_every_text_reader_refuses_a_device(reader):
    """/dev/zero never ends: refused before it is opened (in this process, with bounds)."""
    with in_process_bounds(), pytest.raises((ValueError, InputError)) as info:
        _readers()[reader]("/dev/zero")
    assert "character device" in str(info.value) and "\n" not in str(info.value)


def test_a_specimen_naming_dev_zero_as_its_table_is_refused(tmp_path):
    """The reproduction: ``tunnel validate`` of a specimen with ``table = "/dev/zero"`` read until
    the OOM killer struck at 24 GB."""
    spec = specimen_naming_table(tmp_path, "/dev/zero")
    line = refused_bounded(["validate", spec], tmp_path, "spec.toml", "sections.naca_64_2_415.table", "/dev/zero")
    assert "character device" in line


def test_a_specimen_naming_a_fifo_as_its_table_is_refused(tmp_path):
    os.mkfifo(tmp_path / "pipe.csv")
    spec = specimen_naming_table(tmp_path, "pipe.csv")
    line = refused_bounded(["validate", spec], tmp_path, "spec.toml", "sections.naca_64_2_415.table", "pipe.csv")
    assert "named pipe" in line


def test_an_oversized_section_table_is_refused_with_its_size(tmp_path):
    oversized(tmp_path / "big.csv")
    spec = specimen_naming_table(tmp_path, "big.csv")
    line = refused(["validate", spec], "sections.naca_64_2_415.table")
    assert "spec.toml" in line and "big.csv" in line and f"{(tmp_path / 'big.csv').stat().st_size} bytes" in line


@pytest.mark.parametrize("name", ["/dev/zero", "pipe.toml"])
def test_a_specimen_that_is_not_a_regular_file_is_refused(tmp_path, name):
    if name == "pipe.toml":
        os.mkfifo(tmp_path / name)
    refused_bounded(["validate", name], tmp_path, name, "not a regular file")


@pytest.mark.parametrize("name", ["/dev/zero", "pipe.csv"])
def test_compare_data_that_is_not_a_regular_file_is_refused(result, tmp_path, name):
    if name == "pipe.csv":
        os.mkfifo(tmp_path / name)
    refused_bounded(["compare", result, name], tmp_path, name, "not a regular file")


def test_an_avl_file_that_is_not_a_regular_file_is_refused(tmp_path):
    os.mkfifo(tmp_path / "w.avl")
    refused_bounded(["import", "avl", "w.avl", "--airfoils", "thin"], tmp_path, "w.avl", "named pipe")


def test_a_campaign_sections_table_that_never_ends_is_hashed_bounded(tmp_path):
    """`section_files` (the provenance a campaign task's id hashes) reads the tables a specimen
    names: bounded, and "<unreadable: ...>" for one that is not a file."""
    from tunnel.io.toml import section_files

    spec = specimen_naming_table(tmp_path, "/dev/zero")
    with in_process_bounds():
        files = section_files(spec.read_text(encoding="utf-8"), str(spec))
    (entry,) = files.values()
    assert entry["path"] == "/dev/zero" and entry["sha256"].startswith("<unreadable: ") and not entry["text"]
    assert "character device" in entry["sha256"]


# =========================================================================== 2. corrupted result files


@pytest.fixture(scope="module")
def result(tmp_path_factory) -> Path:
    """The brief's result file: a static sweep of the basic wing at 0, 2, 4 deg."""
    out = tmp_path_factory.mktemp("result") / "st.h5"
    res = runner.invoke(app, ["static", str(B), "--alpha", "0:4:2", "--no-png", "--out", str(out)])
    assert res.exit_code == 0, res.output
    return out


@pytest.fixture(scope="module")
def rotary(tmp_path_factory) -> Path:
    """A small rotary result of the Yankee (for ``spin --rotary``)."""
    out = tmp_path_factory.mktemp("rotary") / "rot.h5"
    res = runner.invoke(
        app, ["rotary", str(Y), "--alpha", "0:20:10", "--beta", "0", "--omega", "0,0.1", "--no-png", "--out", str(out)]
    )
    assert res.exit_code == 0, res.output
    return out


def corrupted(source: Path, target: Path, offset: int, length: int = 512) -> Path:
    """``source`` copied to ``target`` with ``length`` bytes of 0xFF written at ``offset``."""
    shutil.copy(source, target)
    with open(target, "r+b") as f:
        f.seek(offset)
        f.write(b"\xff" * length)
    return target


def _offsets(path: Path) -> dict[str, int]:
    """The brief's three places: in the metadata near the start, in the middle, near the end."""
    size = path.stat().st_size
    return {"40000": 40000, "200000": min(200000, size - 2048), "size-5000": size - 5000}


@pytest.mark.parametrize("where", ["40000", "200000", "size-5000"])
@pytest.mark.parametrize("command", ["compare", "report"])
def test_a_corrupted_result_file_is_refused_in_one_line(result, tmp_path, where, command):
    bad = corrupted(result, tmp_path / "bad.h5", _offsets(result)[where])
    if command == "compare":
        args = ["compare", bad, TUNNEL_STATIC_CSV, "--out", tmp_path / "c.png"]
    else:
        args = ["report", bad, "--out", tmp_path / "figs"]
    res = runner.invoke(app, [str(a) for a in args])
    if res.exit_code == 0:  # the bytes fell on numbers, not on the file's structure: nothing to refuse
        from tunnel.io.hdf5 import read_run

        read_run(bad).check()
        return
    line = refused(args, "bad.h5")
    assert "unreadable HDF5 file" in line


def test_every_corruption_is_read_or_refused_in_one_line(result, tmp_path):
    """512 bytes of 0xFF at every kilobyte of the file: `read_run` reads it or raises one
    ValueError naming the file and, where the damage is in an object, the object."""
    from tunnel.io.hdf5 import read_run

    size = result.stat().st_size
    bad = tmp_path / "bad.h5"
    kinds: dict[str, int] = {}
    for offset in range(0, size, 1024):
        corrupted(result, bad, offset, min(512, size - offset))
        try:
            read_run(bad)
            kinds["read"] = kinds.get("read", 0) + 1
        except ValueError as exc:
            msg = str(exc)
            assert msg.startswith(f"{bad}: ") and "\n" not in msg, (offset, msg)
            kinds["refused"] = kinds.get("refused", 0) + 1
            if "unreadable HDF5 file (/" in msg:
                kinds["named"] = kinds.get("named", 0) + 1
    assert kinds.get("refused", 0) > 50 and kinds.get("named", 0) > 20, kinds


def test_a_corrupted_object_is_named(result, tmp_path):
    """The damage at 40000 is in a case's datasets: the message names the object."""
    from tunnel.io.hdf5 import read_run

    bad = corrupted(result, tmp_path / "bad.h5", 40000)
    with pytest.raises(ValueError, match=r"bad\.h5: unreadable HDF5 file \(/cases/\d{4}/"):
        read_run(bad)


def test_spin_and_export_refuse_a_corrupted_result_file(result, rotary, tmp_path):
    from tunnel.io.hdf5 import read_run

    size = rotary.stat().st_size
    damaged = 0
    for k, offset in enumerate((40000, size // 2, size - 5000)):
        bad = corrupted(rotary, tmp_path / f"bad{k}.h5", offset)
        try:
            read_run(bad).check()
        except ValueError:
            damaged += 1
            refused(["spin", Y, "--rotary", bad], bad.name)
            refused(["export", "jsbsim", Y, bad, "--out", tmp_path / "jsb"], bad.name)
    assert damaged >= 2
    bad = corrupted(result, tmp_path / "badstatic.h5", 40000)
    refused(["export", "jsbsim", Y, bad, "--out", tmp_path / "jsb"], "badstatic.h5")
    refused(["spin", Y, "--rotary", bad], "badstatic.h5")


def test_metadata_and_check_of_a_corrupted_file(result, tmp_path):
    from tunnel.io.hdf5 import check_run_file, previous_outputs, read_metadata

    size = result.stat().st_size
    bad = tmp_path / "bad.h5"
    for offset in range(0, min(size, 8192), 512):
        corrupted(result, bad, offset)
        for call in (check_run_file, read_metadata):
            try:
                call(bad)
            except ValueError as exc:
                assert str(exc).startswith(f"{bad}: ") and "\n" not in str(exc)
        assert isinstance(previous_outputs(bad), list)


# =========================================================================== 3. monotone sweeps


NOT_MONOTONE = "# source: me, table 1\nalpha_deg,CL\n0,0.4\n10,0.8\n5,0.6\n"
NOT_MONOTONE_UP = "# source: me, table 1\nalpha_deg,CL,direction\n0,0.4,up\n10,0.8,up\n5,0.6,up\n"


@pytest.mark.parametrize("text", [NOT_MONOTONE, NOT_MONOTONE_UP], ids=["no-direction", "direction-up"])
def test_compare_refuses_a_sweep_that_is_not_monotone(result, tmp_path, text):
    data = tmp_path / "data.csv"
    data.write_text(text, encoding="utf-8")
    line = refused(["compare", result, data, "--out", tmp_path / "c.png"], "data.csv")
    assert "line 5" in line and "alpha_deg" in line and "not monotone" in line
    assert not (tmp_path / "c.png").exists()


@pytest.mark.parametrize("text", [NOT_MONOTONE, NOT_MONOTONE_UP], ids=["no-direction", "direction-up"])
def test_the_reader_refuses_a_sweep_that_is_not_monotone(tmp_path, text):
    from tunnel.io.tables import read_sweeps, read_tunnel_csv

    data = tmp_path / "data.csv"
    data.write_text(text, encoding="utf-8")
    for reader in (read_tunnel_csv, read_sweeps):  # compare and sections infer: the same rule
        with pytest.raises(ValueError) as info:
            reader(data)
        assert str(info.value) == (
            f"{data}: line 5: alpha_deg: the up sweep is not monotone "
            "(10 then 5 deg; a sweep's angles must increase or decrease strictly)"
        )


def test_monotone_sweeps_either_way_are_read(tmp_path):
    from tunnel.io.tables import read_tunnel_csv

    data = tmp_path / "data.csv"
    data.write_text(
        "# source: me\nalpha_deg,CL,direction\n0,0.0,up\n5,0.5,up\n10,0.9,up\n10,0.8,down\n5,0.45,down\n0,0.0,down\n",
        encoding="utf-8",
    )
    assert len(read_tunnel_csv(data)) == 6
    data.write_text("# source: me\nalpha_deg,CL\n10,0.9\n5,0.5\n0,0.0\n", encoding="utf-8")
    assert len(read_tunnel_csv(data)) == 3
    data.write_text("# source: me\nalpha_deg,CL\n0,0.0\n5,0.5\n5,0.6\n", encoding="utf-8")
    with pytest.raises(ValueError, match="line 5: alpha_deg: the up sweep is not monotone"):
        read_tunnel_csv(data)


def test_the_committed_tunnel_data_are_monotone():
    """Every committed CSV whose header starts with ``alpha_deg`` and is not a section table or a
    polar (lower-case ``cl``) is tunnel data, and reads under the rule."""
    import subprocess as sp

    from tunnel.io.tables import read_tunnel_csv

    listed = sp.run(["git", "ls-files", "*.csv"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    found = [ROOT / name for name in listed.split() if _is_tunnel_data(ROOT / name)]
    assert TUNNEL_STATIC_CSV in found
    for path in found:
        read_tunnel_csv(path)


def _is_tunnel_data(path: Path) -> bool:
    lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    header = next((line.replace(" ", "") for line in lines if line.strip() and not line.lstrip().startswith("#")), "")
    return header.startswith("alpha_deg,") and not header.startswith("alpha_deg,cl")


if sys.platform != "linux":  # pragma: no cover
    pytestmark = pytest.mark.skip("FIFOs, /dev/zero and RLIMIT_AS as on Linux")


@pytest.mark.parametrize("per_section", [False, True])
def test_an_avl_surface_with_more_strips_than_avl_takes_is_refused(tmp_path, per_section):
    """A SURFACE with Nspan = 1e8 was meshed until memory ran out; 20002 gave a 40004-panel
    specimen that nothing could run.  AVL 3.40 takes at most 500 spanwise strips on a surface
    (`tunnel.io.avl_mesh.AVL_MAX_STRIPS`): more is refused before the mesh, naming the SURFACE
    line, in surface mode and in per-section mode (the intervals' Nspan summed)."""
    from typer.testing import CliRunner

    from tunnel.cli.main import app

    nspan, section = ("0 1.0", " 300 1.0") if per_section else ("100000000 1.0", "")
    path = tmp_path / "w.avl"
    path.write_text(
        "Wing test\n0.0\n0 0 0.0\n8.0 1.0 8.0\n0.25 0.0 0.0\n0.0\nSURFACE\nWing\n"
        f"8 1.0 {nspan}\nSECTION\n0.0 0.0 0.0 1.0 0.0{section}\nSECTION\n0.0 2.0 0.0 1.0 0.0{section}\n"
        f"SECTION\n0.0 4.0 0.0 1.0 0.0{section}\n"
    )
    out = tmp_path / "w.toml"
    res = CliRunner().invoke(app, ["import", "avl", str(path), "--airfoils", "thin", "--out", str(out)])
    assert res.exit_code == 2 and not out.exists(), res.output
    strips = 600 if per_section else 100000000
    assert res.output.strip().splitlines()[-1] == (
        f"error: {path}: line 7: SURFACE: 'Wing': {strips} spanwise strips, "
        "more than the 500 AVL 3.40 takes on a surface"
    )
