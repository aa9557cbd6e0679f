"""Specimen and rig files (TOML): reading, validating, translating.

With its schema (`tunnel.io.specimen_schema`) this is the only module that
knows the file keys of docs/formats.md.  It parses a file with `tomllib`,
validates it with pydantic v2 models (strict types, no unknown keys, finite
numbers), and translates it into the data model of
`tunnel.specimen` (angles in radians) or, for a rig file, into the frozen
configuration of its kind (`tunnel.config.rigs`, whose models hold the rules).

Every problem with a file is raised as one `InputError` whose message is a
single line ``<file>: <key path>: <message>``, e.g.::

    specimens/x.toml: surfaces[1].chords[3]: chord must be > 0 (got -4.0)

The file is shown as the caller gave it; key paths use TOML's own nesting,
with ``[i]`` for array elements.  The command line prints that line and exits
with code 2.

Specimen translation rules
--------------------------
``chords`` (one per panel, equal panel spans unless ``panel_edges`` gives them; left tip ->
right tip for a mirrored surface, root -> tip for a single one) and ``panels`` (with
``spacing``, ``stations``, ``station_chords`` and ``station_sections`` or
``sections``) are mutually exclusive.  For the planform form:

* ``panels`` counts panels per half (mirrored) or in total (single);
* ``spacing = "uniform"`` gives equal panels; ``"cosine"`` (the default)
  gives, for a mirrored surface, the half of a full-span cosine distribution
  (edge fractions ``sin(pi/2 * i/n)``: fine at the tip, coarse at the root),
  and for a single surface a cosine distribution over its own span
  (``(1 - cos(pi i/n)) / 2``: fine at both ends);
* each panel's chord is ``station_chords`` linearly interpolated at the
  panel's mid-span fraction;
* each panel's section is that of the nearest station at or inboard of the
  panel's mid-span fraction.

With ``chords``, ``panel_edges`` (optional) are the panel edges as fractions of the half-span
(mirrored) or span (single), root to tip, strictly increasing from 0 to 1, one more than the
panels per half; ``twist_deg`` (optional) is each panel's incidence added to ``incidence_deg``,
one per panel in the order of ``chords`` (a mirrored surface's left half mirroring its right);
``control_fractions`` (optional) puts each panel's control point at that fraction of the panel
from its edge nearer the root instead of at mid-span (same order and mirroring).

Either form takes ``tip_refinement_chords`` (default 0): each panel whose inner
edge lies within that many tip chords of a tip is then cut into two equal
panels with its chord and section (`tunnel.specimen.Surface.with_tips_refined`).

A ``[sections.NAME]`` table may state the separation memory's time constants of its
section, ``tau_separation`` and ``tau_pressure`` (semichords, >= 0; `tunnel.specimen.SectionMemory`),
else the defaults of `tunnel.aero.dynamic_stall` apply.

A surface may list ``[[surfaces.controls]]``: trailing-edge control surfaces, each
with ``name``, ``span_fractions`` (of the half-span of a mirrored surface, of the span
of a single one, root to tip) or ``span_stations`` (the same as distances from the root
along the span line), ``chord_fraction`` in (0, 0.5], ``gain`` (default 1) and on a
mirrored surface ``left_gain`` (default ``gain``; an aileron: -gain)
(`tunnel.specimen.ControlSurface`).

``dihedral_deg``, ``incidence_deg`` and ``sweep_deg`` default to 0.  A
``notes`` string is allowed at the top level and in ``[reference]``,
``[mass]``, each ``[sections.NAME]`` and each ``[[surfaces]]``.
"""

from __future__ import annotations

import math
import os
import re
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ValidationError

from tunnel.config.rigs import RIGS
from tunnel.config.validation import (
    ConfigError,
    describe,
    error_of,
    key_path,
    number_text,
    one_line,
    parse_angles,
    validate,
)
from tunnel.io.specimen_schema import SpecimenFile, SurfaceTable
from tunnel.sections.textfile import read_input

__all__ = ["InputError", "load_specimen", "load_rig", "panel_edges", "parse_alpha_list", "section_files"]

RIG_KINDS = ("static", "pitch-osc", "roll-osc", "rotary", "free-flight")


# --------------------------------------------------------------------------- errors


class InputError(Exception):
    """A problem with an input file, as one line ``<file>: <key path>: <message>``.

    Parameters
    ----------
    file : str or os.PathLike
        The file as the caller named it (shown verbatim, e.g. a relative path).
    key : str
        Key path inside the file, e.g. ``surfaces[1].chords[3]`` or
        ``reference.area``; for a TOML syntax error the position
        (``line 3, column 8``); empty when the whole file is concerned.
    message : str
        What is wrong; newlines are folded so that the whole is one line.

    Attributes
    ----------
    file, key, message : str
    """

    def __init__(self, file: str | os.PathLike, key: str, message: str) -> None:
        super().__init__(os.fspath(file), key, _one_line(message))
        self.file = os.fspath(file)
        self.key = key
        self.message = _one_line(message)

    def __str__(self) -> str:
        if self.key:
            return f"{self.file}: {self.key}: {self.message}"
        return f"{self.file}: {self.message}"


_one_line = one_line
_num = number_text
_got = describe
_key_path = key_path


def _validate(model: type[BaseModel], data: dict, file: str) -> Any:
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        key, msg = error_of(exc.errors()[0], model)
        raise InputError(file, key or "(top level)", msg) from None


def read_toml(path: str | os.PathLike) -> tuple[str, str, dict]:
    """Read and parse a TOML file; returns (file as given, text, table).

    The file is read by `tunnel.sections.textfile.read_input`: a path that is not a regular
    file, or a file over its limit, is refused (``<file>: cannot read file: <why>``)."""
    file = os.fspath(path)
    try:
        data = read_input(file)  # bounded: not a device, a FIFO, a directory or over 64 MiB
    except OSError as exc:
        raise InputError(file, "", f"cannot read file: {exc.strerror or exc}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(file, "", f"not UTF-8 text (byte {exc.start})") from None
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = re.match(r"^(.*) \(at line (\d+), column (\d+)\)$", msg)
        if m:
            line_no = int(m.group(2))
            lines = text.splitlines()
            shown = lines[line_no - 1].strip() if 0 < line_no <= len(lines) else ""
            if len(shown) > 60:
                shown = shown[:57] + "..."
            detail = f" in {shown!r}" if shown else ""
            raise InputError(
                file, f"line {line_no}, column {m.group(3)}", f"invalid TOML: {m.group(1)}{detail}"
            ) from None
        m = re.match(r"^(.*) \(at end of document\)$", msg)
        if m:
            raise InputError(file, "end of file", f"invalid TOML: {m.group(1)}") from None
        raise InputError(file, "", f"invalid TOML: {msg}") from None
    return file, text, table


# --------------------------------------------------------------------------- angle lists


def parse_alpha_list(text: str) -> np.ndarray:
    """Parse an angle list as given on the command line: `tunnel.config.rigs.parse_angles` as an array.

    ``start:stop:step`` (stop included, robust to float round-off; a negative
    step gives a downward list, e.g. ``20:0:-2``) or a comma list ``0,5,10.5``
    (a single number is a list of one).  Raises ValueError on empty or
    malformed text, a zero step, a step of the wrong sign, a non-finite
    number, or more than `tunnel.config.rigs.MAX_ANGLES` values.

    Examples
    --------
    >>> parse_alpha_list("0:40:2").size
    21
    >>> parse_alpha_list("10, 0,-5").tolist()
    [10.0, 0.0, -5.0]
    """
    return np.array(parse_angles(text), dtype=float)


# --------------------------------------------------------------------------- rigs


def load_rig(path: str | os.PathLike):
    """Read a rig file (docs/formats.md, "Rig files"; maneuver files too, ``kind = "free-flight"``).

    Parameters
    ----------
    path : str or path-like
        The rig TOML; shown as given in error messages.

    Returns
    -------
    StaticRig, RollOscRig, PitchOscRig or FlightRig
        The frozen configuration of the file's ``kind`` (`tunnel.config.rigs`);
        keys the file does not set take the configuration's defaults.
        Angles in degrees (``alpha_deg`` expanded to a tuple: a number, an
        array, ``{start, stop, step}`` with stop included, or
        ``"start:stop:step"``).

    Raises
    ------
    InputError
        Unreadable file, bad TOML, unknown ``kind``, unknown key, wrong type
        or a value that breaks a rule of `tunnel.config.rigs` (one line naming
        the file and the key).
    """
    file, _text, raw = read_toml(path)
    if "kind" not in raw:
        raise InputError(file, "kind", "missing key")
    kind = raw["kind"]
    if kind not in RIG_KINDS:
        expected = ", ".join(repr(k) for k in RIG_KINDS[:-1]) + f" or {RIG_KINDS[-1]!r}"
        raise InputError(file, "kind", f"expected {expected} (got {_got(kind)})")
    if "units" not in raw:
        raise InputError(file, "units", "missing key")
    try:
        return validate(RIGS[kind], raw)
    except ConfigError as exc:
        raise InputError(file, exc.key, exc.message) from None


# --------------------------------------------------------------------------- specimens


def section_files(source_text: str, source_path: str, used=None) -> dict:
    """The section tables a specimen file names, with their provenance.

    Per ``[sections.NAME]`` with a ``table`` (restricted to the names in ``used``, if
    given): ``path`` as the specimen gives it, ``sha256`` of the file's bytes and ``text``
    (the table verbatim), read relative to the specimen file's directory (bounded, by
    `tunnel.sections.textfile.read_input`).  A table that cannot be read (or is not a regular
    file, or is over the limit) gets ``sha256 = "<unreadable: ...>"`` and no text (a run would
    have refused it).  `load_specimen` records it on the specimen (`Specimen.section_files`),
    every result file holds it, and a campaign task's id hashes it
    (`tunnel.campaign.plan.task_id`).
    """
    import hashlib

    try:
        declared = tomllib.loads(source_text).get("sections") or {}
    except (tomllib.TOMLDecodeError, AttributeError):
        return {}
    base = Path(source_path).parent if source_path else Path(".")
    out = {}
    for name, sec in declared.items() if isinstance(declared, dict) else ():
        table = sec.get("table") if isinstance(sec, dict) else None
        if not isinstance(table, str) or (used is not None and name not in used):
            continue
        try:
            data = read_input(base / table)
            out[name] = {
                "path": table,
                "sha256": hashlib.sha256(data).hexdigest(),
                "text": data.decode("utf-8", errors="replace"),
            }
        except OSError as exc:
            out[name] = {"path": table, "sha256": f"<unreadable: {exc.strerror or exc}>", "text": ""}
    return out


def panel_edges(n: int, spacing: str, kind: str) -> np.ndarray:
    """Panel-edge fractions root -> tip (see the module notes on spacing)."""
    t = np.arange(n + 1, dtype=float) / n
    if spacing == "uniform":
        edges = t
    elif kind == "mirrored":
        edges = np.sin(0.5 * math.pi * t)
    else:
        edges = 0.5 * (1.0 - np.cos(math.pi * t))
    edges[0], edges[-1] = 0.0, 1.0
    return edges


def _section_names(value: Any, n: int, file: str, key: str) -> list[str]:
    """``sections`` of a surface: one name or a list of ``n`` names."""
    if isinstance(value, str):
        if not value:
            raise InputError(file, key, "must not be empty")
        return [value] * n
    if isinstance(value, list):
        for i, v in enumerate(value):
            if not isinstance(v, str) or not v:
                raise InputError(file, f"{key}[{i}]", f"expected a section name (got {_got(v)})")
        if len(value) != n:
            raise InputError(file, key, f"{n} panels need {n} section names (got {len(value)})")
        return list(value)
    raise InputError(file, key, f"expected a section name or an array of names (got {_got(value)})")


def _check_known(names: list[str], known: dict, file: str, key: str, indexed: bool) -> None:
    for i, name in enumerate(names):
        if name not in known:
            raise InputError(
                file, f"{key}[{i}]" if indexed else key, f"unknown section {name!r} (known: {', '.join(known)})"
            )


def _surface(s: SurfaceTable, i: int, known: dict, file: str):
    """Translate one validated ``[[surfaces]]`` table into a `Surface`."""
    from tunnel.specimen import FieldError, Surface

    p = f"surfaces[{i}]"
    planform_keys = ("spacing", "stations", "station_chords", "station_sections")
    if s.chords is not None and s.panels is not None:
        raise InputError(file, p, "give either 'chords' or 'panels' (with 'stations' and 'station_chords'), not both")
    if s.chords is None and s.panels is None:
        raise InputError(
            file,
            f"{p}.chords",
            "missing key (give 'chords', one per panel, or 'panels' with 'stations' and 'station_chords')",
        )
    twist = None
    control_fractions = None
    if s.chords is not None:
        for k in planform_keys:
            if getattr(s, k) is not None:
                raise InputError(file, f"{p}.{k}", "only with 'panels' (this surface gives 'chords')")
        n = len(s.chords)
        if s.kind == "mirrored" and n % 2:
            raise InputError(
                file,
                f"{p}.chords",
                f"a mirrored surface needs an even number of chords, left tip to right tip (got {n})",
            )
        n_half = n // 2 if s.kind == "mirrored" else n
        if s.panel_edges is None:
            stations = np.linspace(0.0, 1.0, n_half + 1)
        else:
            stations = np.array(s.panel_edges, dtype=float)
            if len(stations) != n_half + 1:
                raise InputError(
                    file,
                    f"{p}.panel_edges",
                    f"{n_half} panels{' per half' if s.kind == 'mirrored' else ''} need {n_half + 1} edges "
                    f"(got {len(stations)})",
                )
            if stations[0] != 0.0 or stations[-1] != 1.0 or np.any(np.diff(stations) <= 0):
                raise InputError(
                    file, f"{p}.panel_edges", f"must increase strictly from 0 to 1 (got {list(s.panel_edges)})"
                )
        if s.twist_deg is not None:
            if len(s.twist_deg) != n:
                raise InputError(file, f"{p}.twist_deg", f"{n} panels need {n} angles (got {len(s.twist_deg)})")
            twist = np.radians(np.array(s.twist_deg, dtype=float))
            if s.kind == "mirrored" and list(s.twist_deg[: n // 2][::-1]) != list(s.twist_deg[n // 2 :]):
                raise InputError(
                    file, f"{p}.twist_deg", "a mirrored surface's left half (the first half) must mirror its right"
                )
        if s.control_fractions is not None:
            if len(s.control_fractions) != n:
                raise InputError(
                    file, f"{p}.control_fractions", f"{n} panels need {n} fractions (got {len(s.control_fractions)})"
                )
            fractions = s.control_fractions
            if s.kind == "mirrored" and list(fractions[: n // 2][::-1]) != list(fractions[n // 2 :]):
                raise InputError(
                    file,
                    f"{p}.control_fractions",
                    "a mirrored surface's left half (the first half) must mirror its right",
                )
            control_fractions = np.array(fractions, dtype=float)
        chords = np.array(s.chords, dtype=float)
        if s.sections is None:
            raise InputError(file, f"{p}.sections", "missing key")
        sections = _section_names(s.sections, n, file, f"{p}.sections")
        _check_known(sections, known, file, f"{p}.sections", isinstance(s.sections, list))
        chord_key = f"{p}.chords"
    else:
        for k in ("panel_edges", "twist_deg", "control_fractions"):
            if getattr(s, k) is not None:
                raise InputError(file, f"{p}.{k}", "only with 'chords' (this surface gives 'panels')")
        for k in ("stations", "station_chords"):
            if getattr(s, k) is None:
                raise InputError(file, f"{p}.{k}", "missing key (required with 'panels')")
        st = np.array(s.stations, dtype=float)
        if st[0] != 0.0 or st[-1] != 1.0 or np.any(np.diff(st) <= 0):
            raise InputError(file, f"{p}.stations", f"must increase strictly from 0 to 1 (got {list(s.stations)})")
        m = len(st)
        if len(s.station_chords) != m:
            raise InputError(
                file, f"{p}.station_chords", f"expected {m} chords, one per station (got {len(s.station_chords)})"
            )
        stations = panel_edges(s.panels, s.spacing or "cosine", s.kind)
        mid = 0.5 * (stations[:-1] + stations[1:])
        half_chords = np.interp(mid, st, np.array(s.station_chords, dtype=float))
        n_total = 2 * s.panels if s.kind == "mirrored" else s.panels
        if s.station_sections is not None and s.sections is not None:
            raise InputError(file, f"{p}.sections", "give either 'sections' or 'station_sections', not both")
        if s.station_sections is not None:
            if len(s.station_sections) != m:
                raise InputError(
                    file,
                    f"{p}.station_sections",
                    f"expected {m} names, one per station (got {len(s.station_sections)})",
                )
            _check_known(list(s.station_sections), known, file, f"{p}.station_sections", True)
            idx = np.searchsorted(st, mid, side="right") - 1
            half_sections = [s.station_sections[k] for k in idx]
            sections = half_sections[::-1] + half_sections if s.kind == "mirrored" else half_sections
        elif s.sections is not None:
            sections = _section_names(s.sections, n_total, file, f"{p}.sections")
            _check_known(sections, known, file, f"{p}.sections", isinstance(s.sections, list))
        else:
            raise InputError(file, f"{p}.station_sections", "missing key (or give 'sections')")
        chords = np.concatenate([half_chords[::-1], half_chords]) if s.kind == "mirrored" else half_chords
        chord_key = f"{p}.station_chords"
    controls = _controls(s, p, file)
    try:
        surface = Surface(
            name=s.name,
            kind=s.kind,
            root_quarter_chord=np.array(s.root_quarter_chord, dtype=float),
            span=float(s.span),
            dihedral=math.radians(s.dihedral_deg),
            incidence=math.radians(s.incidence_deg),
            sweep=math.radians(s.sweep_deg),
            stations=stations,
            chords=chords,
            sections=tuple(sections),
            twist=twist,
            control_fractions=control_fractions,
            controls=controls,
        )
        return surface.with_tips_refined(s.tip_refinement_chords)
    except FieldError as exc:  # the field as data (`tunnel.specimen.FieldError`): its key in the file
        keymap = {
            "kind": f"{p}.kind",
            "span": f"{p}.span",
            "stations": f"{p}.stations" if s.panels is not None else f"{p}.chords",
            "chords": chord_key,
            "sections": f"{p}.sections" if s.station_sections is None else f"{p}.station_sections",
            "twist": f"{p}.twist_deg",
            "control_fractions": f"{p}.control_fractions",
        }
        base = keymap.get(exc.field, p)
        if exc.index is not None and base == f"{p}.chords":
            base += f"[{exc.index}]"
        raise InputError(file, base, exc.message) from None
    except ValueError as exc:  # a rule without a field of its own: the surface
        raise InputError(file, p, str(exc)) from None


def _controls(s: SurfaceTable, p: str, file: str) -> tuple:
    """The surface's ``controls`` as `tunnel.specimen.ControlSurface` (span fractions root ->
    tip); a range outside the surface, or given both ways or neither, is refused."""
    from tunnel.specimen import ControlSurface

    if s.kind == "single" and any(c.left_gain is not None for c in s.controls):
        k = next(i for i, c in enumerate(s.controls) if c.left_gain is not None)
        raise InputError(file, f"{p}.controls[{k}].left_gain", "only on a mirrored surface (this one is single)")
    length = 0.5 * s.span if s.kind == "mirrored" else s.span
    out = []
    for k, c in enumerate(s.controls):
        q = f"{p}.controls[{k}]"
        if (c.span_fractions is None) == (c.span_stations is None):
            raise InputError(
                file,
                q,
                "give the span range as either 'span_fractions' (of the "
                + ("half-span" if s.kind == "mirrored" else "span")
                + ") or 'span_stations' (distances from the root), not both or neither",
            )
        if c.span_fractions is not None:
            lo, hi = c.span_fractions
            key, scale, unit = f"{q}.span_fractions", 1.0, ""
        else:
            lo, hi = (x / length for x in c.span_stations)
            key, scale, unit = f"{q}.span_stations", length, " (length)"
        if not (0.0 <= lo < hi <= 1.0 + 1e-12):
            raise InputError(
                file,
                key,
                f"the control lies outside its surface: from {lo * scale:g} to {hi * scale:g}{unit} "
                f"(the surface runs from 0 to {scale:g}{unit}, and from must be below to)",
            )
        try:
            out.append(
                ControlSurface(
                    c.name,
                    float(lo),
                    float(min(hi, 1.0)),
                    float(c.chord_fraction),
                    float(c.gain),
                    float(c.gain if c.left_gain is None else c.left_gain),
                )
            )
        except ValueError as exc:
            raise InputError(file, q, str(exc)) from None
    names = [c.name for c in out]
    for k, name in enumerate(names):
        if name in names[:k]:
            raise InputError(file, f"{p}.controls[{k}].name", f"the control {name!r} is given twice on this surface")
    return tuple(out)


def _read_table(base: Path, table: str, name: str, file: str, key: str):
    from tunnel.sections.files import read_section_csv

    try:
        return read_section_csv(base / table, name)
    except ValueError as exc:
        msg = _one_line(str(exc))
        if table not in msg and Path(table).name not in msg:
            msg = f"{table}: {msg}"
        raise InputError(file, key, msg) from None
    except OSError as exc:
        raise InputError(file, key, f"cannot read {table!r}: {exc.strerror or exc}") from None


def _load_sections(model: SpecimenFile, base: Path, file: str) -> dict:
    """Each ``[sections.NAME]``: one ``table``, or ``tables`` (each with its ``reynolds``
    and ``roughness``) of which those of the section's ``roughness`` are used."""
    from tunnel.sections.reynolds import ReynoldsSection

    out = {}
    for name, sec in model.sections.items():
        if (sec.table is None) == (sec.tables is None):
            raise InputError(file, f"sections.{name}", "give either 'table' or 'tables', not both or neither")
        if sec.table is not None:
            out[name] = _read_table(base, sec.table, name, file, f"sections.{name}.table")
            continue
        chosen = [(i, t) for i, t in enumerate(sec.tables) if t.roughness == sec.roughness]
        if not chosen:
            have = ", ".join(sorted({t.roughness for t in sec.tables}))
            raise InputError(
                file,
                f"sections.{name}.roughness",
                f"no table with roughness {sec.roughness!r} (the tables have: {have})",
            )
        chosen.sort(key=lambda it: it[1].reynolds)
        for (i, a), (j, b) in zip(chosen, chosen[1:]):
            if a.reynolds == b.reynolds:
                raise InputError(
                    file,
                    f"sections.{name}.tables[{j}].reynolds",
                    f"two {sec.roughness!r} tables at Re {a.reynolds:g} (also tables[{i}])",
                )
        tables = [
            _read_table(base, t.table, f"{name}@Re={t.reynolds:.6g}", file, f"sections.{name}.tables[{i}].table")
            for i, t in chosen
        ]
        try:
            out[name] = ReynoldsSection(
                name=name,
                reynolds=[t.reynolds for _, t in chosen],
                tables=tables,
                labels=[t.table for _, t in chosen],
                roughness=sec.roughness,
            )
        except ValueError as exc:
            raise InputError(file, f"sections.{name}.tables", str(exc)) from None
    return out


def load_specimen(path: str | os.PathLike):
    """Read a specimen file (docs/formats.md, "Specimen file").

    Parameters
    ----------
    path : str or path-like
        The specimen TOML; shown as given in error messages.  Section tables
        are read relative to its directory with
        `tunnel.sections.files.read_section_csv`.

    Returns
    -------
    Specimen
        Angles in radians; ``source_text`` is the file text verbatim and
        ``source_path`` the path as given.  Per surface, ``stations`` are the
        panel-edge fractions root -> tip of one half (mirrored) or of the
        span (single); ``chords`` and ``sections`` list every panel, left tip
        -> right tip (mirrored) or root -> tip (single).  See the module
        notes for the planform (``panels``) form.

    Raises
    ------
    InputError
        Any problem, as one line naming the file and the key path:
        unreadable file or bad TOML, missing or unknown key, wrong type,
        out-of-range value, unknown section, ``chords`` together with
        ``panels`` (or neither), counts that do not add up, or a section
        table that `read_section_csv` refuses (key ``sections.NAME.table``).
    """
    from tunnel.specimen import FieldError, MassProperties, SectionMemory, Specimen

    file, text, raw = read_toml(path)
    model = _validate(SpecimenFile, raw, file)
    sections = _load_sections(model, Path(file).parent, file)
    surfaces = []
    seen: dict[str, int] = {}
    for i, s in enumerate(model.surfaces):
        if s.name in seen:
            raise InputError(
                file, f"surfaces[{i}].name", f"duplicate surface name {s.name!r} (also surfaces[{seen[s.name]}])"
            )
        seen[s.name] = i
        surfaces.append(_surface(s, i, sections, file))
    mass = None
    if model.mass is not None:
        m = model.mass
        try:
            mass = MassProperties(weight=m.weight, Ixx=m.Ixx, Iyy=m.Iyy, Izz=m.Izz, Ixz=m.Ixz)
        except FieldError as exc:
            raise InputError(file, f"mass.{exc.field}", exc.message) from None
    from tunnel.aero.bodies import Body

    bodies = []
    for i, b in enumerate(model.bodies):
        try:
            bodies.append(
                Body(
                    name=b.name,
                    x=np.array(b.stations, float),
                    radius=np.array(b.radii, float),
                    y=float(b.axis[0]),
                    z=float(b.axis[1]),
                    cd_c=float(b.crossflow_cd),
                    eta=float(b.crossflow_eta),
                )
            )
        except FieldError as exc:
            key = {"cd_c": "crossflow_cd", "eta": "crossflow_eta"}.get(exc.field, exc.field)
            raise InputError(file, f"bodies[{i}].{key}", exc.message) from None
    axial = _axial_force(model.loads.axial_force, file) if model.loads.axial_force else None
    section_memory = {}
    for name, sec in model.sections.items():
        if sec.tau_separation is None and sec.tau_pressure is None:
            continue
        try:
            section_memory[name] = SectionMemory(sec.tau_separation, sec.tau_pressure)
        except FieldError as exc:
            raise InputError(file, f"sections.{name}.{exc.field}", exc.message) from None
    ref = model.reference
    try:
        specimen = Specimen(
            name=model.name,
            units=model.units,
            reference_area=float(ref.area),
            reference_span=float(ref.span),
            reference_chord=float(ref.chord),
            moment_center=np.array(ref.moment_center, dtype=float),
            surfaces=tuple(surfaces),
            sections=sections,
            mass=mass,
            section_moment=model.loads.section_moment,
            source_text=text,
            source_path=file,
            bodies=tuple(bodies),
            section_memory=section_memory,
            axial_force=axial,
            section_files=section_files(text, file, {name for s in surfaces for name in s.sections}),
            model=model.model.model_dump(exclude_none=True, exclude={"notes"}),
        )
    except FieldError as exc:
        keymap = {
            "units": "units",
            "reference_area": "reference.area",
            "reference_span": "reference.span",
            "reference_chord": "reference.chord",
        }
        if exc.surface in seen:
            raise InputError(file, f"surfaces[{seen[exc.surface]}].sections", exc.message) from None
        if exc.surface is not None:
            raise InputError(file, "", str(exc)) from None
        raise InputError(file, keymap.get(exc.field, ""), exc.message) from None
    _check_no_coincident_panels(specimen, file)
    return specimen


def _axial_force(name: str, file: str):
    """The ``[loads] axial_force`` table: a tunnel-data CSV (`tunnel.io.tables.read_tunnel_csv`)
    with ``alpha_deg`` strictly increasing and ``CA``, read relative to the specimen file."""
    from tunnel.io.tables import read_tunnel_csv
    from tunnel.specimen import AxialForceTable

    path = Path(file).parent / name
    try:
        frame = read_tunnel_csv(path)  # its read's refusals are ValueErrors, naming the file
    except ValueError as exc:
        raise InputError(file, "loads.axial_force", str(exc)) from None
    digest = frame.attrs["sha256"]  # of the bytes read
    if "CA" not in frame:
        raise InputError(file, "loads.axial_force", f"{path}: no CA column (the axial force coefficient)")
    keep = np.isfinite(np.asarray(frame["CA"], dtype=float))
    try:
        return AxialForceTable(
            np.asarray(frame["alpha_deg"], dtype=float)[keep],
            np.asarray(frame["CA"], dtype=float)[keep],
            name,
            digest,
            frame.attrs.get("source", ""),
        )
    except ValueError as exc:
        raise InputError(file, "loads.axial_force", f"{path}: {exc}") from None


# `_close_pairs`: above this many points the pairs are found by a k-d tree (scipy), below it
# by comparing every pair (no scipy import for the usual lattice of tens to hundreds of panels).
_CLOSE_PAIRS_BRUTE_MAX = 4096


def _close_pairs(points: np.ndarray, tolerance: float) -> np.ndarray:
    """The pairs (i, j), i < j, of ``points`` (n, 3) no farther apart than ``tolerance``, in
    lexicographic order, as an (m, 2) int array (`scipy.spatial.cKDTree.query_pairs`'s pairs,
    sorted)."""
    points = np.asarray(points, dtype=float)
    n = len(points)
    if n > _CLOSE_PAIRS_BRUTE_MAX:
        from scipy.spatial import cKDTree

        pairs = cKDTree(points).query_pairs(tolerance, output_type="ndarray").astype(np.int64)
        pairs = np.sort(pairs, axis=1)
        return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))] if len(pairs) else np.zeros((0, 2), np.int64)
    found = []
    for i in range(n - 1):  # row by row: memory O(n)
        d = points[i + 1 :] - points[i]
        near = np.flatnonzero(np.sqrt(np.sum(d * d, axis=1)) <= tolerance)
        if near.size:
            found.append(np.stack([np.full(near.size, i), near + i + 1], axis=1))
    return np.concatenate(found).astype(np.int64) if found else np.zeros((0, 2), np.int64)


def _check_no_coincident_panels(specimen, file: str) -> None:
    """Refuse two panels whose control points coincide (e.g. a surface given twice): their
    influence coefficients are equal rows and the circulation system is singular."""
    from tunnel.aero.geometry import discretize

    lat = discretize(specimen)
    tolerance = 1e-9 * max(specimen.reference_span, specimen.reference_chord)
    pairs = _close_pairs(lat.control, tolerance)
    if len(pairs):
        i, j = (int(k) for k in pairs[0])
        si, sj = int(lat.surface[i]), int(lat.surface[j])
        other = f"surfaces[{si}] ({lat.surface_names[si]!r})" if si != sj else "another panel of the same surface"
        raise InputError(
            file,
            f"surfaces[{sj}]",
            f"a panel's control point coincides with one of {other}: the surfaces overlap (is a surface given twice?)",
        )
