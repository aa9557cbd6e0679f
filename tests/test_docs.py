"""The documentation inside the repository, checked against the code.

- docs/formats.md: every key table (a ``<!-- keys: OBJECT ... -->`` marker above it) lists
  exactly the keys of the configuration object it names, each default is that object's (for
  a rig or maneuver: writing the documented default changes nothing in the configuration the
  run uses), and the result-file tables (``<!-- hdf5: ... -->``) list exactly the datasets,
  units, frames and attributes that small runs of every kind write.
- README.md stays one page: its two set-up commands (the second is .ci/run's, verbatim), a
  synopsis naming every command, at most 130 lines.
- docs/cli.md is what docs/scripts/cli_reference.py writes from the typer application now,
  and every argument and option has a help text (the page is made of them).
- No tracked file names a path outside the repository: a user's clone has nothing beside it.
  The committed campaigns, rigs and specimens resolve every path they name inside the clone.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import math
import re
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import pytest

from tests.conftest import ROOT

sys.path.insert(0, str(ROOT / "docs" / "scripts"))
import cli_reference  # noqa: E402

# --------------------------------------------------------------------------- docs/formats.md

FORMATS = ROOT / "docs" / "formats.md"

MARKER = re.compile(r"^<!-- (keys|columns|hdf5): (.*?) -->$")


@dataclasses.dataclass
class Table:
    kind: str  # "keys", "columns" or "hdf5"
    args: list[str]  # the marker's words
    rows: list[dict[str, str]]  # column name -> cell text
    line: int  # of the marker, for messages

    def objects(self) -> list[str]:
        """The dotted paths of a keys/columns marker (before any ``skip:`` / ``only:``)."""
        out = []
        for word in self.args:
            if word.endswith(":"):
                break
            out.append(word)
        return out

    def words(self, label: str) -> set[str]:
        """The words after ``label:`` in the marker, up to the next label."""
        if f"{label}:" not in self.args:
            return set()
        out = set()
        for word in self.args[self.args.index(f"{label}:") + 1 :]:
            if word.endswith(":"):
                break
            out.add(word)
        return out


def _cells(line: str) -> list[str]:
    return [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]


def formats_tables() -> list[Table]:
    """Every marked table of docs/formats.md."""
    lines = FORMATS.read_text(encoding="utf-8").splitlines()
    tables = []
    for i, line in enumerate(lines):
        m = MARKER.match(line.strip())
        if not m:
            continue
        header = _cells(lines[i + 1])
        assert re.fullmatch(r"\|(-+\|)+", lines[i + 2].replace(" ", "")), f"formats.md:{i + 1}: not a table"
        rows = []
        for row in lines[i + 3 :]:
            if not row.startswith("|"):
                break
            cells = _cells(row)
            assert len(cells) == len(header), f"formats.md: {row}"
            rows.append(dict(zip(header, cells)))
        tables.append(Table(m.group(1), m.group(2).split(), rows, i + 1))
    return tables


def _key(cell: str) -> str:
    """``[sections.NAME]`` -> sections, ``[[surfaces]]`` -> surfaces, `name` -> name."""
    m = re.match(r"`([^`]+)`", cell)
    assert m, f"a key cell must start with the key in backticks: {cell!r}"
    return m.group(1).strip("[]").split(".")[0]


def _literal(cell: str):
    """A default cell: "required", "—" (no default) or a TOML value in backticks."""
    if cell in ("required", "—"):
        return cell
    m = re.fullmatch(r"`([^`]+)`", cell)
    assert m, f"a default must be required, — or a TOML value in backticks: {cell!r}"
    return tomllib.loads(f"v = {m.group(1)}")["v"]


def _resolve(dotted: str):
    parts = dotted.split(".")
    for n in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:n]))
        except ModuleNotFoundError:
            continue
        for name in parts[n:]:
            obj = getattr(obj, name)
        return obj
    raise ImportError(dotted)


_REQUIRED = object()


def _fields(obj) -> dict[str, tuple[Any, Any]]:
    """name -> (default or _REQUIRED, annotation) of a pydantic model, a dataclass or a
    callable's keyword parameters."""
    from pydantic import BaseModel

    if isinstance(obj, type) and issubclass(obj, BaseModel):
        return {
            name: (
                _REQUIRED if f.is_required() else f.get_default(call_default_factory=True),
                Annotated[(f.annotation, *f.metadata)] if f.metadata else f.annotation,
            )
            for name, f in obj.model_fields.items()
        }
    if dataclasses.is_dataclass(obj):
        return {
            f.name: (_REQUIRED if f.default is dataclasses.MISSING else f.default, f.type)
            for f in dataclasses.fields(obj)
        }
    params = inspect.signature(obj).parameters.values()
    return {
        p.name: (_REQUIRED if p.default is inspect.Parameter.empty else p.default, p.annotation)
        for p in params
        if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)
    }


def _normalised(annotation, value):
    """A TOML value as the object's field holds it (arrays as tuples where the field has them)."""
    from pydantic import ConfigDict, TypeAdapter

    for adapter in (lambda: TypeAdapter(annotation, config=ConfigDict(strict=False)), lambda: TypeAdapter(annotation)):
        try:
            return adapter().validate_python(value)
        except Exception:  # a model type takes no config; a value the type refuses stays as it is
            continue
    return value


def _equal(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(a, b)
    if dataclasses.is_dataclass(a) and dataclasses.is_dataclass(b) and type(a) is type(b):
        return all(_equal(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a))
    return a == b


def _rig_kind(obj) -> str | None:
    from tunnel.config.rigs import RIGS

    return next((kind for kind, cls in RIGS.items() if cls is obj), None)


def _rig_default_ok(kind: str, key: str, value) -> str:
    """Writing ``key = value`` into a rig or maneuver changes nothing in the run: "" if so,
    else what differs."""
    from tunnel.config.rigs import rig_for, solver_options

    base, given = rig_for(kind), rig_for(kind, {key: value})
    if _equal(getattr(given, key), getattr(base, key)):
        return ""
    if getattr(base, key) is not None:
        return f"the default is {getattr(base, key)!r}"
    if solver_options(given) != solver_options(base):
        return f"the solver options differ: {solver_options(given)} against {solver_options(base)}"
    if kind == "free-flight" and given.maneuver() != base.maneuver():
        return "the maneuver differs"
    if kind != "free-flight" and key not in ("wake_chords", "far_wake", "core_radius", "stall_model", "separation"):
        return "no default to compare with"
    return ""


def _rig_requires(kind: str, key: str, tmp_path: Path) -> bool:
    """A rig or maneuver file without ``key`` is refused, naming it."""
    from tunnel.io.toml import InputError, load_rig

    table = {"kind": kind, "units": "ft-slug-s"}
    table.pop(key, None)
    path = tmp_path / f"{kind}-{key}.toml"
    path.write_text("".join(f'{k} = "{v}"\n' for k, v in table.items()))
    try:
        load_rig(path)
    except InputError as exc:
        return exc.key == key
    return False


#: Keys whose default is applied where the file is translated, not in the schema: each
#: such row is checked by loading a small specimen with and without the key (the location
#: the key is written to, in the probe specimen below).
SPECIMEN_PROBES = {"tunnel.io.specimen_schema.SurfaceTable": "surfaces"}

PROBE_SPECIMEN = """\
name = "probe"
units = "ft-slug-s"
[reference]
area = 12.0
span = 6.0
chord = 2.0
moment_center = [0.0, 0.0, 0.0]
[sections.s]
table = "{table}"
[[surfaces]]
name = "wing"
kind = "mirrored"
root_quarter_chord = [0.0, 0.0, 0.0]
span = 6.0
panels = 4
stations = [0.0, 1.0]
station_chords = [2.0, 1.0]
sections = "s"
"""


def _specimen_default_ok(where: str, key: str, literal_text: str, tmp_path: Path) -> bool:
    from tunnel.io.toml import load_specimen

    assert where == "surfaces", where  # the probe specimen's only surface is its last table
    table = (ROOT / "specimens" / "sections" / "naca_64_2-415.csv").as_posix()
    plain = tmp_path / "plain.toml"
    plain.write_text(PROBE_SPECIMEN.format(table=table))
    given = tmp_path / f"with-{key}.toml"
    given.write_text(PROBE_SPECIMEN.format(table=table) + f"{key} = {literal_text}\n")
    a, b = load_specimen(plain), load_specimen(given)
    return all(
        _equal(getattr(sa, f.name), getattr(sb, f.name))
        for sa, sb in zip(a.surfaces, b.surfaces)
        for f in dataclasses.fields(sa)
    )


def _key_tables():
    tables = [t for t in formats_tables() if t.kind == "keys"]
    assert tables, "docs/formats.md has no key tables"
    return tables


def test_formats_key_tables_list_exactly_the_keys_of_their_objects():
    documented: dict[str, set[str]] = {}
    for table in _key_tables():
        for dotted in table.objects():
            fields = _fields(_resolve(dotted))
            keys = {_key(row["key"]) for row in table.rows}
            only = table.words("only")
            if only:
                assert only <= keys and only <= set(fields), f"formats.md:{table.line}: only: {only}"
                continue
            unknown = keys - set(fields)
            assert not unknown, f"formats.md:{table.line}: not keys of {dotted}: {sorted(unknown)}"
            documented.setdefault(dotted, set()).update(keys | table.words("skip"))
    for dotted, keys in documented.items():
        missing = set(_fields(_resolve(dotted))) - keys
        assert not missing, f"docs/formats.md does not document these keys of {dotted}: {sorted(missing)}"


def test_formats_defaults_are_the_objects_defaults(tmp_path):
    checked = 0
    for table in _key_tables():
        only = table.words("only")
        for dotted in table.objects():
            obj = _resolve(dotted)
            fields = _fields(obj)
            kind = _rig_kind(obj)
            for row in table.rows:
                key = _key(row["key"])
                if only and key not in only:
                    continue
                default, annotation = fields[key]
                cell = row["default"]
                value = _literal(cell)
                where = f"formats.md:{table.line}: {dotted}.{key}"
                if value == "required":
                    ok = default is _REQUIRED or (kind is not None and _rig_requires(kind, key, tmp_path))
                    assert ok, f"{where}: documented as required, the object has {default!r}"
                elif value == "—":
                    assert default is None, f"{where}: documented without a default, the object has {default!r}"
                elif kind is not None:
                    differs = _rig_default_ok(kind, key, value)
                    assert not differs, f"{where}: documented {cell}: {differs}"
                elif default is None and dotted in SPECIMEN_PROBES:
                    literal_text = re.fullmatch(r"`([^`]+)`", cell).group(1)
                    assert _specimen_default_ok(SPECIMEN_PROBES[dotted], key, literal_text, tmp_path), (
                        f"{where}: writing the documented {cell} changes the specimen"
                    )
                else:
                    assert default is not _REQUIRED, f"{where}: documented {cell}, the key is required"
                    normalised = _normalised(annotation, value)
                    assert _equal(normalised, default), f"{where}: documented {cell}, the object has {default!r}"
                checked += 1
    assert checked > 100


def test_formats_section_table_columns():
    tables = [t for t in formats_tables() if t.kind == "columns"]
    assert tables
    for table in tables:
        (dotted,) = table.objects()
        assert tuple(_key(r["column"]) for r in table.rows) == tuple(_resolve(dotted)), f"formats.md:{table.line}"


# --------------------------------------------------------------------------- the result file

#: Small runs of every kind, between them writing every dataset and attribute of the result
#: file: static (a Reynolds-indexed specimen; an impulsive start; separation memory; the
#: branch map), roll with separation memory and the branches, pitch, a flight, a static sweep
#: and a flight with control deflections, a static sweep with the axial-force drag
#: (``{axial}``: specimens/yankee.toml with ``[loads] axial_force``, written by the fixture),
#: and a short rotary run.
PROBE_RUNS = {
    "static-re": ["static", "specimens/basic_wing_re.toml", "--alpha", "4", "--direction", "up"],
    "static-impulsive": [
        "static",
        "specimens/basic_wing.toml",
        "--alpha",
        "4",
        "--direction",
        "up",
        "--start",
        "impulsive",
    ],
    "static-memory": [
        "static",
        "specimens/basic_wing.toml",
        "--alpha",
        "4",
        "--direction",
        "up",
        "--separation",
        "memory",
    ],
    "static-branches": ["static", "specimens/basic_wing.toml", "--alpha", "4", "--branches"],
    "static-branch-rule": ["static", "specimens/basic_wing.toml", "--alpha", "4", "--direction", "up"],
    "roll": [
        "roll-osc",
        "specimens/basic_wing.toml",
        "--alpha",
        "4",
        "--cycles",
        "2",
        "--steps-per-cycle",
        "8",
        "--separation",
        "memory",
        "--branches",
    ],
    "pitch": ["pitch-osc", "specimens/basic_wing.toml", "--alpha", "4", "--cycles", "2", "--steps-per-cycle", "8"],
    "flight": ["fly", "specimens/yankee.toml", "--maneuver", "rigs/departure_seeded.toml", "--duration", "0.02"],
    "static-controls": [
        "static",
        "specimens/yankee.toml",
        "--alpha",
        "4",
        "--direction",
        "up",
        "--control",
        "aileron=5",
    ],
    "flight-controls": [
        "fly",
        "specimens/yankee.toml",
        "--maneuver",
        "rigs/recovery_seeded.toml",
        "--duration",
        "0.02",
    ],
    "static-axial": ["static", "{axial}", "--alpha", "4", "--direction", "up"],
    "rotary": ["rotary", "specimens/basic_wing.toml", "--alpha", "4", "--omega", "0,0.1", "--wake-lengths", "2"],
}

#: Documented attributes that only `tunnel batch` writes (a campaign is too long a probe; the
#: campaign tests check them: tests/campaign/test_batch.py).
NOT_PROBED = {("/rig", "campaign_task_id"), ("/rig", "campaign_inputs_sha256"), ("/rig", "campaign_run")}


def _node(name: str) -> str:
    name = "/" + name.strip("/")
    name = re.sub(r"^/cases/\d{4}", "/cases/NNNN", name)
    name = re.sub(r"^(/cases/NNNN/controls/)(?!tail_incidence_deg$)[^/]+_deg$", r"\1NAME_deg", name)
    return re.sub(r"^/specimen/sections/[^/]+", "/specimen/sections/NAME", name)


@pytest.fixture(scope="module")
def probe_files(tmp_path_factory):
    """name -> (result file, rig kind) of `PROBE_RUNS`, run in-process from the repository root."""
    from typer.testing import CliRunner

    from tunnel.cli.main import app

    out = tmp_path_factory.mktemp("probe")
    text = (ROOT / "specimens/yankee.toml").read_text().replace('"sections/', f'"{ROOT}/specimens/sections/')
    text = text.replace("section_moment = false ", 'section_moment = false\naxial_force = "axial.csv"  ', 1)
    assert "axial_force" in text
    (out / "axial.csv").write_text("# source: a probe table\nalpha_deg,CA\n-20,0.08\n0,0.03\n25,0.05\n")
    (out / "axial.toml").write_text(text)
    runner = CliRunner()
    files = {}
    for name, args in PROBE_RUNS.items():
        args = [str(ROOT / a) if a.startswith(("specimens/", "rigs/")) else a for a in args]
        args = [str(out / "axial.toml") if a == "{axial}" else a for a in args]
        path = out / f"{name}.h5"
        env = {"TUNNEL_BRANCH_RULE": "transient"} if name == "static-branch-rule" else None  # its /rig branch_rule
        res = runner.invoke(app, [*args, "--no-png", "--out", str(path)], env=env)
        assert res.exit_code == 0, f"{' '.join(args)}: exit {res.exit_code}\n{res.output}"
        files[name] = path
    return files


def _observed(files):
    """(datasets: path -> (units, frame), attributes: {(node, name)}, /rig attributes per file)."""
    import h5py

    datasets, attributes, rig = {}, set(), {}
    for name, path in files.items():
        with h5py.File(path, "r") as f:
            rig[name] = (str(f.attrs["rig"]), set(f["rig"].attrs))

            def visit(key, obj, name=name):
                node = _node(key)
                if isinstance(obj, h5py.Dataset):
                    units, frame = (obj.attrs[a] for a in ("units", "frame"))
                    seen = datasets.setdefault(node, (str(units), str(frame)))
                    assert seen == (str(units), str(frame)), f"{name}: {node} {units} {frame} against {seen}"
                elif node != "/rig":
                    attributes.update((node, a) for a in obj.attrs)

            attributes.update(("/", a) for a in f.attrs)
            f.visititems(visit)
    return datasets, attributes, rig


def _documented():
    datasets, attributes = {}, set()
    for table in formats_tables():
        if table.kind != "hdf5":
            continue
        for row in table.rows:
            if table.args == ["datasets"]:
                path = re.match(r"`([^`]+)`", row["path"]).group(1)
                datasets[path] = (row["units"], row["frame"])
            else:
                node = re.match(r"`([^`]+)`", row["node"]).group(1)
                attributes.add((node, re.match(r"`([^`]+)`", row["attribute"]).group(1)))
    return datasets, attributes


def test_formats_result_file_datasets_are_what_runs_write(probe_files):
    written, _, _ = _observed(probe_files)
    documented, _ = _documented()
    missing = sorted(set(written) - set(documented))
    assert not missing, f"docs/formats.md does not list these datasets of a result file: {missing}"
    stale = sorted(set(documented) - set(written))
    assert not stale, f"docs/formats.md lists datasets no run writes: {stale}"
    wrong = {k: (documented[k], written[k]) for k in written if documented[k] != written[k]}
    assert not wrong, f"units and frame (documented, written): {wrong}"


def test_formats_result_file_attributes_are_what_runs_write(probe_files):
    from tunnel.config.rigs import RIGS

    _, written, rig = _observed(probe_files)
    _, documented = _documented()
    missing = sorted(written - documented)
    assert not missing, f"docs/formats.md does not list these attributes of a result file: {missing}"
    extras = {a for node, a in documented if node == "/rig"}
    for name, (kind, attrs) in rig.items():
        unknown = attrs - set(RIGS[kind].model_fields) - extras
        assert not unknown, f"{name}: /rig attributes neither configuration keys nor listed: {sorted(unknown)}"
    seen_rig = {("/rig", a) for _, attrs in rig.values() for a in attrs}
    stale = sorted(documented - written - seen_rig - NOT_PROBED)
    assert not stale, f"docs/formats.md lists attributes no run writes: {stale}"


# --------------------------------------------------------------------------- docs/cli.md


def test_cli_reference_is_current():
    """docs/cli.md against the page the typer application gives now."""
    page = ROOT / "docs" / "cli.md"
    if not page.is_file() or page.read_text(encoding="utf-8") != cli_reference.render():
        pytest.fail("docs/cli.md is out of date: run python docs/scripts/cli_reference.py", pytrace=False)


def test_every_command_argument_and_option_has_a_help_text():
    missing = []

    def walk(path, command):
        if not (command.help or "").strip():
            missing.append(" ".join(path))
        for param in command.params:
            if not (getattr(param, "help", None) or "").strip():
                missing.append(f"{' '.join(path)} {param.opts[0] if param.opts else param.name}")
        for name, sub in (getattr(command, "commands", None) or {}).items():
            walk([*path, name], sub)

    walk(["tunnel"], cli_reference._cli())
    assert not missing, "without a help text: " + ", ".join(missing)


# --------------------------------------------------------------------------- README.md

README = ROOT / "README.md"
INSTALL_AND_RUN = "pip install . && tunnel roll-osc specimens/basic_wing.toml"
INSTALL_AND_TEST = 'pip install -e ".[test]" && python -m pytest -q'


def test_readme_is_one_page():
    lines = README.read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 130, f"README.md has {len(lines)} lines: details go to docs/ (cli.md, formats.md, ...)"


def test_readme_gives_the_two_commands_and_ci_runs_the_second():
    text = README.read_text(encoding="utf-8")
    assert INSTALL_AND_RUN in text and INSTALL_AND_TEST in text
    assert INSTALL_AND_TEST in (ROOT / ".ci" / "run").read_text().splitlines()


def test_readme_synopsis_names_every_command():
    text = README.read_text(encoding="utf-8")
    synopsis = re.search(r"## Commands\n+```\n(.*?)```", text, re.S).group(1)
    missing = []

    def walk(path, command):
        subcommands = getattr(command, "commands", None)
        if not subcommands:
            if "tunnel " + " ".join(path) not in " ".join(synopsis.split()):
                missing.append(" ".join(path))
            return
        for name, sub in subcommands.items():
            if not sub.hidden:
                walk([*path, name], sub)

    walk([], cli_reference._cli())
    assert not missing, f"README.md's command synopsis lacks: {', '.join(missing)}"


# --------------------------------------------------------------------------- links

LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


def _slug(heading: str) -> str:
    """GitHub's anchor of a Markdown heading."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def test_every_link_of_the_documentation_resolves():
    """Relative links and images of README.md and docs/ point at files that exist, and
    anchors at headings that exist."""
    pages = [README, *sorted((ROOT / "docs").glob("*.md")), *sorted((ROOT / "docs" / "notes").glob("*.md"))]
    broken = []
    for page in pages:
        text = page.read_text(encoding="utf-8")
        for target in LINK.findall(text):
            if re.match(r"^[a-z]+://", target):
                continue
            path, _, anchor = target.partition("#")
            file = (page.parent / path).resolve() if path else page
            if not file.exists():
                broken.append(f"{page.relative_to(ROOT)}: {target}")
            elif anchor and file.suffix == ".md":
                headings = re.findall(r"^#+ (.*)$", file.read_text(encoding="utf-8"), re.M)
                if anchor not in {_slug(h) for h in headings}:
                    broken.append(f"{page.relative_to(ROOT)}: {target} (no such heading)")
    assert not broken, "broken links:\n" + "\n".join(broken)


# --------------------------------------------------------------------------- names

#: The pages that describe the product as it is (docs/notes/ is history: it may name what
#: no longer exists).
CURRENT_PAGES = ("README.md", "docs/*.md", "benchmarks/README.md", "specimens/README.md", "rigs/campaigns/README.md")

REPO_PATH = re.compile(r"(?<![\w/.-])((?:tunnel|tests|docs|benchmarks|specimens|rigs)/[\w./-]*\w)")
DOTTED = re.compile(r"(?<![\w.-])(tunnel(?:\.[A-Za-z_]\w*)+)")


def _exists(dotted: str) -> bool:
    parts = dotted.split(".")
    for n in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:n]))
        except ImportError:
            continue
        for name in parts[n:]:
            if not hasattr(obj, name):
                return False
            obj = getattr(obj, name)
        return True
    return False


def test_the_documentation_names_only_files_and_objects_that_exist():
    """Every repository path (``tunnel/aero/step.py``) and dotted name (``tunnel.aero.step.step``)
    that a current page names exists: after a module moves, its documentation follows."""
    stale = []
    for pattern in CURRENT_PAGES:
        for page in sorted(ROOT.glob(pattern)):
            text = page.read_text(encoding="utf-8")
            for m in REPO_PATH.finditer(text):
                path = m.group(1).rstrip(".")
                if re.search(r"[*<>]|/[A-Z]+[._]|/x\.toml$", path):  # globs and placeholders
                    continue
                if not (ROOT / path).exists() and not path.startswith("benchmarks/results"):
                    stale.append(f"{page.relative_to(ROOT)}: {path}")
            for m in DOTTED.finditer(text):
                name = m.group(1).rstrip(".")
                if "__main__" not in name and not _exists(name):
                    stale.append(f"{page.relative_to(ROOT)}: {name}")
    assert not stale, "names of nothing:\n" + "\n".join(sorted(set(stale)))


# --------------------------------------------------------------------------- paths


def _tracked_files() -> list[Path]:
    try:
        res = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True)
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout: the tracked files are unknown")
    return [ROOT / name for name in res.stdout.decode().split("\0") if name]


#: Paths that lead out of a clone: the sibling directory of the development machine and its
#: absolute root (written in two parts, so that this file does not match itself).
OUTSIDE = re.compile(r"\.\./shared|" + "/wo" + "rk/")


def test_no_tracked_file_names_a_path_outside_the_repository():
    hits = []
    for path in _tracked_files():
        if not path.is_file():
            continue
        data = path.read_bytes()
        if b"\0" in data[:8192]:  # figures, arrays: not text
            continue
        for number, line in enumerate(data.decode("utf-8", "replace").splitlines(), start=1):
            if OUTSIDE.search(line):
                hits.append(f"{path.relative_to(ROOT)}:{number}: {line.strip()[:100]}")
    assert not hits, "paths outside the repository (cite the publication, or vendor the file):\n" + "\n".join(hits)


def _inside(path: Path) -> bool:
    return path.resolve().is_relative_to(ROOT.resolve())


def test_committed_campaigns_resolve_inside_the_repository():
    """Every specimen, rig and data file a committed campaign names exists inside the clone."""
    campaigns = sorted((ROOT / "rigs" / "campaigns").glob("*.toml"))
    assert campaigns
    for file in campaigns:
        table = tomllib.loads(file.read_text())
        root = file.parent / table.get("root", ".")
        named = list(table.get("specimens", []))
        for run in table.get("runs", []):
            named += [run["rig"]] if "rig" in run else []
            named += run.get("specimens", [])
        named += [c["data"] for c in table.get("compare", [])]
        for name in named:
            path = root / name
            assert _inside(path) and path.exists(), f"{file.relative_to(ROOT)}: {name}"


def test_committed_specimens_read_their_tables_inside_the_repository():
    for file in sorted((ROOT / "specimens").glob("*.toml")):
        table = tomllib.loads(file.read_text())
        for name, section in table["sections"].items():
            paths = [section["table"]] if "table" in section else [t["table"] for t in section["tables"]]
            for p in paths:
                path = file.parent / p
                assert _inside(path) and path.is_file(), f"{file.relative_to(ROOT)}: sections.{name}: {p}"
