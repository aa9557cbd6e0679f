"""AVL geometry files: reading one, and converting it into a specimen.

`parse_avl` reads the keyword file of Drela & Youngren's AVL (its documented
format, ``avl_doc.txt``): the header lines (title; Mach; iYsym iZsym Zsym;
Sref Cref Bref; Xref Yref Zref; an optional CDp), then SURFACE and BODY blocks.
Keywords are matched on their first four letters, case-insensitively; ``#``
and ``!`` start a comment anywhere on a line.  Every problem is one
`tunnel.io.toml.InputError` naming the file, the line and the keyword::

    wing.avl: line 14: SECTION: expected 5 or 7 numbers Xle Yle Zle Chord Ainc [Nspan Sspace] (got 4)

`specimen_toml` turns the parsed geometry into the text of a specimen file
(docs/formats.md) and the list of section tables it needs; `tunnel.cli.imports`
builds those tables (`tunnel.sections.builder.build_from_airfoil`, NeuralFoil)
and writes the files.

Mapping (docs/theory.md, "Importing AVL geometry")
----------------------------------------------------
* Axes: AVL's are x aft, y right, z up; the specimen's body axes are x
  forward, y right, z down, origin at the moment reference point.  A point
  (X, Y, Z) of the AVL file is (Xref - X, Y, Zref - Z) in the specimen, and
  the moment centre is (0, Yref, 0).  AVL has no units: the numbers are taken
  in the specimen's unit system (``--units``).
* Each SECTION is placed by ``SCALE`` (Xle, Yle, Zle and Chord scaled by the
  x, y, z factors and x) and then ``TRANSLATE``; ``ANGLE`` adds to every Ainc.
  AVL keeps the chord along x and applies Ainc to the flow-tangency normal
  only, so a section's quarter-chord point is (Xle + Chord/4, Yle, Zle) at any
  incidence; the specimen turns the chord about that point.
* Each pair of consecutive SECTIONs (a segment) becomes a straight specimen
  surface from the inboard quarter-chord point: dihedral, sweep of the
  quarter-chord line and span from the two quarter-chord points, the chord
  linear between the two, ``Nspan`` panels (the section's, else the
  surface's).  AVL's ``Sspace`` 0 or +-3 (equal) gives ``spacing = "uniform"``,
  any other value the specimen's ``"cosine"``.  A segment whose two Ainc
  differ is split into one-panel surfaces, each at the incidence interpolated
  linearly at its mid-span (as AVL interpolates Ainc strip by strip).
* Panels take the airfoil of the nearer of the segment's two SECTIONs (AVL
  interpolates the camber line between them).
* ``YDUPLICATE 0`` (or iYsym = +-1 in the header) makes the surfaces
  ``mirrored``; ``YDUPLICATE Y`` with Y != 0 adds the reflected segments as
  ``single`` surfaces.  Segments run towards +y (a segment defined tip to root
  is reversed); a vertical segment runs as AVL defines it (90 deg dihedral:
  a fin pointing up).
* Airfoils: ``NACA`` (4 digits), ``AFILE`` (a coordinate file, relative to the
  AVL file) and ``AIRFOIL`` (inline coordinates) are sections built at one
  Reynolds number; a SECTION without one is the NACA 0012 (a section with a
  stall, which a flat 2 pi section does not have).  Identical airfoils share
  one table.
* Not mapped, each reported in one notice line and a comment of the specimen:
  Mach, CDp, iZsym (a ground or wall image), COMPONENT/INDEX, NOWAKE, NOALBE,
  NOLOAD, CLAF, CDCL, CONTROL, DESIGN, the X1 X2 range of an airfoil, the
  chordwise paneling and BODY blocks.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from tunnel.io.toml import InputError

__all__ = ["AvlGeometry", "AvlSection", "AvlSurface", "TableRequest", "parse_avl"]

#: AVL keywords by their first four letters -> the name used in messages.
KEYWORDS = {
    "SURF": "SURFACE",
    "COMP": "COMPONENT",
    "INDE": "INDEX",
    "YDUP": "YDUPLICATE",
    "SCAL": "SCALE",
    "TRAN": "TRANSLATE",
    "ANGL": "ANGLE",
    "NOWA": "NOWAKE",
    "NOAL": "NOALBE",
    "NOLO": "NOLOAD",
    "SECT": "SECTION",
    "NACA": "NACA",
    "AIRF": "AIRFOIL",
    "AFIL": "AFILE",
    "CLAF": "CLAF",
    "CDCL": "CDCL",
    "CONT": "CONTROL",
    "DESI": "DESIGN",
    "BODY": "BODY",
    "BFIL": "BFILE",
}

#: Why each keyword that has no counterpart in the specimen is not mapped.
UNMAPPED = {
    "COMPONENT": "the specimen has no component index (it only groups AVL's surfaces)",
    "INDEX": "the specimen has no component index (it only groups AVL's surfaces)",
    "NOWAKE": "every surface of the specimen sheds a wake",
    "NOALBE": "every surface of the specimen sees the sting's alpha and beta",
    "NOLOAD": "every surface's loads count in the totals",
    "CLAF": "the lift slope comes from the section table built for the airfoil",
    "CDCL": "the profile drag comes from the section table built for the airfoil",
    "CONTROL": "control surfaces are not modelled",
    "DESIGN": "design twist variables are not modelled",
    "BODY": "bodies are not imported (a slender-body fuselage can be added by hand: [[bodies]], README)",
    "range": "the X1 X2 chord range of an airfoil is not used: the whole airfoil is taken",
    "Nchord": "the lifting line has one bound vortex per strip: AVL's chordwise paneling is not used",
    "Mach": "the model is incompressible",
    "CDp": "no profile drag is added to the totals besides the sections'",
    "iZsym": "the ground or wall image at Z = Zsym is not modelled",
    "iYsym": "the surfaces are mirrored as geometry; the flow is not assumed symmetric",
}

DEFAULT_AIRFOIL = "0012"


@dataclass
class AvlSection:
    line: int
    xle: float
    yle: float
    zle: float
    chord: float
    ainc: float
    nspan: float | None = None
    sspace: float | None = None
    airfoil: tuple | None = None  # ("naca", digits) | ("file", Path, as written) | ("inline", coords)
    airfoil_line: int | None = None


@dataclass
class AvlSurface:
    line: int
    name: str
    nchord: float
    cspace: float
    nspan: float | None = None
    sspace: float | None = None
    ydup: float | None = None
    ydup_line: int | None = None
    scale: tuple = (1.0, 1.0, 1.0)
    translate: tuple = (0.0, 0.0, 0.0)
    angle: float = 0.0
    sections: list = field(default_factory=list)


@dataclass
class AvlGeometry:
    path: str
    title: str
    mach: float
    iysym: int
    izsym: int
    zsym: float
    sref: float
    cref: float
    bref: float
    ref: tuple
    cdp: float
    surfaces: list
    unmapped: dict  # keyword -> line numbers where it occurs


@dataclass(frozen=True)
class TableRequest:
    """One section table to build: ``name`` in the specimen, the airfoil as the section builder
    takes it (a NACA designation or a coordinate file), where it comes from, and for inline
    coordinates the text of the ``.dat`` file to write beside the table."""

    name: str
    airfoil: str
    source: str
    dat_text: str | None = None


# --------------------------------------------------------------------------- reading


class _Lines:
    """The file's non-blank lines after comment removal, with their numbers."""

    def __init__(self, file: str, text: str):
        self.file = file
        self.items = []
        for n, raw in enumerate(text.splitlines(), start=1):
            body = re.split(r"[#!]", raw, maxsplit=1)[0].strip()
            if body:
                self.items.append((n, body))
        self.i = 0

    def peek(self):
        return self.items[self.i] if self.i < len(self.items) else None

    def next(self, keyword: str, what: str, after: int):
        item = self.peek()
        if item is None:
            raise InputError(self.file, f"line {after}", f"{keyword}: missing {what} (end of file)")
        self.i += 1
        return item


def _keyword(text: str) -> str | None:
    token = text.split()[0]
    if not token[:1].isalpha():
        return None
    return KEYWORDS.get(token[:4].upper(), "?")


def _numbers(file: str, line: int, keyword: str, text: str, counts: tuple, what: str) -> list[float]:
    tokens = text.split()
    values = []
    for t in tokens:
        try:
            v = float(t.replace("d", "e").replace("D", "e"))
        except ValueError:
            raise InputError(file, f"line {line}", f"{keyword}: expected {what}, got {t!r}") from None
        if not math.isfinite(v):
            raise InputError(file, f"line {line}", f"{keyword}: {what}: finite numbers only (got {t!r})")
        values.append(v)
    if len(values) not in counts:
        n = " or ".join(str(c) for c in counts)
        raise InputError(file, f"line {line}", f"{keyword}: expected {n} numbers {what} (got {len(values)})")
    return values


def _read_coordinates(lines: _Lines, file: str) -> list[tuple[float, float]]:
    pts = []
    while (item := lines.peek()) is not None:
        tokens = item[1].split()
        if len(tokens) != 2:
            break
        try:
            x, z = float(tokens[0]), float(tokens[1])
        except ValueError:
            break
        if not (math.isfinite(x) and math.isfinite(z)):
            raise InputError(file, f"line {item[0]}", "AIRFOIL: finite coordinates only")
        pts.append((x, z))
        lines.i += 1
    return pts


def parse_avl(path: str | os.PathLike) -> AvlGeometry:
    """Read an AVL geometry file (see the module notes); raises `InputError` (one line)."""
    file = os.fspath(path)
    p = Path(path)
    if p.is_dir():
        raise InputError(file, "", "is a directory, not an AVL file")
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(file, "", "no such file") from None
    except OSError as exc:
        raise InputError(file, "", f"cannot read: {exc.strerror or type(exc).__name__}") from None
    except UnicodeDecodeError:
        raise InputError(file, "", "not a text file (not UTF-8)") from None
    lines = _Lines(file, text)
    if lines.peek() is None:
        raise InputError(file, "line 1", "header: empty file (no title line)")
    _, title = lines.next("header", "the title", 1)
    header = []
    for what, count in (("Mach", 1), ("iYsym iZsym Zsym", 3), ("Sref Cref Bref", 3), ("Xref Yref Zref", 3)):
        n, body = lines.next("header", f"the line {what}", lines.items[lines.i - 1][0])
        if _keyword(body) not in (None, "?"):
            raise InputError(file, f"line {n}", f"header: expected {what}, found the keyword {body.split()[0]!r}")
        header.append((n, _numbers(file, n, "header", body, (count,), what)))
    (_, (mach,)), (n_sym, (iysym, izsym, zsym)), (n_ref, (sref, cref, bref)), (_, ref) = header
    for v, name in ((iysym, "iYsym"), (izsym, "iZsym")):
        if v not in (-1.0, 0.0, 1.0):
            raise InputError(file, f"line {n_sym}", f"header: {name} must be -1, 0 or 1 (got {v:g})")
    for v, name in ((sref, "Sref"), (cref, "Cref"), (bref, "Bref")):
        if not v > 0:
            raise InputError(file, f"line {n_ref}", f"header: {name} must be > 0 (got {v:g})")
    cdp = 0.0
    item = lines.peek()
    if item is not None and _keyword(item[1]) is None:
        lines.i += 1
        cdp = _numbers(file, item[0], "header", item[1], (1,), "CDp")[0]
    geom = AvlGeometry(file, title, mach, int(iysym), int(izsym), zsym, sref, cref, bref, tuple(ref), cdp, [], {})
    surface: AvlSurface | None = None
    section: AvlSection | None = None
    in_body = False

    def need_surface(n, kw):
        if surface is None or in_body:
            where = "a BODY" if in_body else "no SURFACE"
            raise InputError(file, f"line {n}", f"{kw}: belongs to a SURFACE (found in {where})")

    def need_section(n, kw):
        need_surface(n, kw)
        if section is None:
            raise InputError(file, f"line {n}", f"{kw}: belongs to a SECTION (none yet in SURFACE {surface.name!r})")

    def note(kw, n):
        geom.unmapped.setdefault(kw, []).append(n)

    while (item := lines.peek()) is not None:
        n, body = item
        lines.i += 1
        kw = _keyword(body)
        if kw is None:
            raise InputError(file, f"line {n}", f"expected a keyword (SURFACE, SECTION, ...), got {body.split()[0]!r}")
        if kw == "?":
            raise InputError(file, f"line {n}", f"{body.split()[0]}: unknown keyword")
        args = body.split()[1:]
        if kw == "SURFACE":
            _, name = lines.next(kw, "the surface name", n)
            m, spacing = lines.next(kw, "the line Nchord Cspace [Nspan Sspace]", n)
            vals = _numbers(file, m, kw, spacing, (2, 4), "Nchord Cspace [Nspan Sspace]")
            surface = AvlSurface(n, name, vals[0], vals[1], *(vals[2:4] if len(vals) == 4 else (None, None)))
            if surface.nspan is not None and not (surface.nspan >= 1 and surface.nspan == int(surface.nspan)):
                raise InputError(file, f"line {m}", f"{kw}: Nspan must be a whole number >= 1 (got {surface.nspan:g})")
            geom.surfaces.append(surface)
            section, in_body = None, False
            note("Nchord", m)
        elif kw == "BODY":
            lines.next(kw, "the body name", n)
            m, spacing = lines.next(kw, "the line Nbody Bspace", n)
            _numbers(file, m, kw, spacing, (2,), "Nbody Bspace")
            surface, section, in_body = None, None, True
            note(kw, n)
        elif kw == "BFILE":
            if not in_body:
                raise InputError(file, f"line {n}", f"{kw}: belongs to a BODY")
            lines.next(kw, "the body file name", n)
        elif kw in ("YDUPLICATE", "SCALE", "TRANSLATE") and in_body:
            m, data = lines.next(kw, "its data line", n)
            _numbers(file, m, kw, data, (1,) if kw == "YDUPLICATE" else (3,), "of the BODY")
        elif kw in ("COMPONENT", "INDEX"):
            need_surface(n, kw)
            m, data = lines.next(kw, "the component index", n)
            _numbers(file, m, kw, data, (1,), "Lcomp")
            note(kw, n)
        elif kw == "YDUPLICATE":
            need_surface(n, kw)
            m, data = lines.next(kw, "Ydupl", n)
            surface.ydup = _numbers(file, m, kw, data, (1,), "Ydupl")[0]
            surface.ydup_line = n
            if geom.iysym != 0:
                raise InputError(
                    file,
                    f"line {n}",
                    f"{kw}: the header's iYsym = {geom.iysym} already mirrors every surface about y = 0",
                )
        elif kw in ("SCALE", "TRANSLATE"):
            need_surface(n, kw)
            if surface.sections:
                raise InputError(file, f"line {n}", f"{kw}: must come before the surface's first SECTION")
            m, data = lines.next(kw, "three numbers", n)
            vals = tuple(_numbers(file, m, kw, data, (3,), "x y z"))
            if kw == "SCALE":
                if not all(v > 0 for v in vals):
                    raise InputError(
                        file, f"line {m}", f"{kw}: factors must be > 0 (got {' '.join(f'{v:g}' for v in vals)})"
                    )
                surface.scale = vals
            else:
                surface.translate = vals
        elif kw == "ANGLE":
            need_surface(n, kw)
            m, data = lines.next(kw, "dAinc", n)
            surface.angle = _numbers(file, m, kw, data, (1,), "dAinc")[0]
        elif kw in ("NOWAKE", "NOALBE", "NOLOAD"):
            need_surface(n, kw)
            note(kw, n)
        elif kw == "SECTION":
            need_surface(n, kw)
            m, data = lines.next(kw, "the line Xle Yle Zle Chord Ainc [Nspan Sspace]", n)
            vals = _numbers(file, m, kw, data, (5, 7), "Xle Yle Zle Chord Ainc [Nspan Sspace]")
            section = AvlSection(m, *vals[:5], *(vals[5:7] if len(vals) == 7 else (None, None)))
            if not section.chord > 0:
                raise InputError(
                    file,
                    f"line {m}",
                    f"{kw}: Chord must be > 0 (got {section.chord:g}): a lifting line needs a chord at every section",
                )
            if section.nspan is not None and not (section.nspan >= 1 and section.nspan == int(section.nspan)):
                raise InputError(file, f"line {m}", f"{kw}: Nspan must be a whole number >= 1 (got {section.nspan:g})")
            surface.sections.append(section)
        elif kw in ("NACA", "AIRFOIL", "AFILE"):
            need_section(n, kw)
            if section.airfoil is not None:
                raise InputError(
                    file, f"line {n}", f"{kw}: this SECTION already has an airfoil (line {section.airfoil_line})"
                )
            if args:
                _numbers(file, n, kw, " ".join(args), (2,), "X1 X2")
                note("range", n)
            if kw == "NACA":
                m, data = lines.next(kw, "the 4-digit designation", n)
                if not re.fullmatch(r"\d{4}", data):
                    raise InputError(file, f"line {m}", f"{kw}: expected a 4-digit designation (got {data!r})")
                section.airfoil = ("naca", data)
            elif kw == "AFILE":
                m, name = lines.next(kw, "the airfoil file name", n)
                target = Path(name) if Path(name).is_absolute() else Path(file).parent / name
                if not target.is_file():
                    raise InputError(file, f"line {m}", f"{kw}: no airfoil file {name!r} (relative to the AVL file)")
                section.airfoil = ("file", target, name)
            else:
                pts = _read_coordinates(lines, file)
                if len(pts) < 10:
                    raise InputError(
                        file, f"line {n}", f"{kw}: expected at least 10 coordinate lines x z (got {len(pts)})"
                    )
                section.airfoil = ("inline", tuple(pts))
            section.airfoil_line = n
        elif kw == "CLAF":
            need_section(n, kw)
            m, data = lines.next(kw, "CLaf", n)
            _numbers(file, m, kw, data, (1,), "CLaf")
            note(kw, n)
        elif kw == "CDCL":
            need_surface(n, kw)
            m, data = lines.next(kw, "CL1 CD1 CL2 CD2 CL3 CD3", n)
            _numbers(file, m, kw, data, (6,), "CL1 CD1 CL2 CD2 CL3 CD3")
            note(kw, n)
        elif kw in ("CONTROL", "DESIGN"):
            need_section(n, kw)
            m, data = lines.next(kw, "its data line", n)
            tokens = data.split()
            counts, what = ((6,), "gain Xhinge XYZhvec SgnDup") if kw == "CONTROL" else ((1,), "Wdes")
            _numbers(file, m, kw, " ".join(tokens[1:]), counts, f"{what} after the name")
            note(kw, n)
    if not geom.surfaces:
        raise InputError(file, "", "no SURFACE: nothing to import")
    for s in geom.surfaces:
        if len(s.sections) < 2:
            raise InputError(
                file, f"line {s.line}", f"SURFACE: {s.name!r} needs at least two SECTIONs (got {len(s.sections)})"
            )
        for sec in s.sections[:-1]:
            if sec.nspan is None and s.nspan is None:
                raise InputError(
                    file, f"line {sec.line}", f"SECTION: no Nspan here and none on the SURFACE line (line {s.line})"
                )
    if geom.mach != 0:
        note("Mach", header[0][0])
    if geom.cdp != 0:
        note("CDp", n_ref + 2)
    if geom.izsym != 0:
        note("iZsym", n_sym)
    if geom.iysym != 0:
        note("iYsym", n_sym)
    return geom
