"""AVL geometry files: reading one, and converting it into a specimen.

`parse_avl` reads the keyword file of Drela & Youngren's AVL (its documented
format, ``avl_doc.txt``): the header lines (title; Mach; iYsym iZsym Zsym;
Sref Cref Bref; Xref Yref Zref; an optional CDp), then SURFACE and BODY blocks.
Keywords are matched on their first four letters, case-insensitively; ``#``
and ``!`` start a comment anywhere on a line.  Every problem is one
`tunnel.io.toml.InputError` naming the file, the line and the keyword::

    wing.avl: line 14: SECTION: expected 5 or 7 numbers Xle Yle Zle Chord Ainc [Nspan Sspace] (got 4)

`specimen_toml` turns the parsed geometry into the text of a specimen file
(formats.md) and the list of section tables it needs; `tunnel.cli_import`
builds those tables (`tunnel.section_builder.build_from_airfoil`, NeuralFoil)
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

import hashlib
import json
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from tunnel.io.toml import InputError

__all__ = ["AvlGeometry", "AvlSection", "AvlSurface", "TableRequest", "parse_avl", "specimen_toml"]

#: AVL keywords by their first four letters -> the name used in messages.
KEYWORDS = {
    "SURF": "SURFACE", "COMP": "COMPONENT", "INDE": "INDEX", "YDUP": "YDUPLICATE", "SCAL": "SCALE",
    "TRAN": "TRANSLATE", "ANGL": "ANGLE", "NOWA": "NOWAKE", "NOAL": "NOALBE", "NOLO": "NOLOAD",
    "SECT": "SECTION", "NACA": "NACA", "AIRF": "AIRFOIL", "AFIL": "AFILE", "CLAF": "CLAF",
    "CDCL": "CDCL", "CONT": "CONTROL", "DESI": "DESIGN", "BODY": "BODY", "BFIL": "BFILE",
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
    airfoil: tuple | None = None           # ("naca", digits) | ("file", Path, as written) | ("inline", coords)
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
    unmapped: dict                         # keyword -> line numbers where it occurs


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
                raise InputError(file, f"line {n}", f"{kw}: the header's iYsym = {geom.iysym} already mirrors "
                                                    "every surface about y = 0")
        elif kw in ("SCALE", "TRANSLATE"):
            need_surface(n, kw)
            if surface.sections:
                raise InputError(file, f"line {n}", f"{kw}: must come before the surface's first SECTION")
            m, data = lines.next(kw, "three numbers", n)
            vals = tuple(_numbers(file, m, kw, data, (3,), "x y z"))
            if kw == "SCALE":
                if not all(v > 0 for v in vals):
                    raise InputError(file, f"line {m}", f"{kw}: factors must be > 0 (got {' '.join(f'{v:g}' for v in vals)})")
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
                raise InputError(file, f"line {m}", f"{kw}: Chord must be > 0 (got {section.chord:g}): a lifting "
                                                    "line needs a chord at every section")
            if section.nspan is not None and not (section.nspan >= 1 and section.nspan == int(section.nspan)):
                raise InputError(file, f"line {m}", f"{kw}: Nspan must be a whole number >= 1 (got {section.nspan:g})")
            surface.sections.append(section)
        elif kw in ("NACA", "AIRFOIL", "AFILE"):
            need_section(n, kw)
            if section.airfoil is not None:
                raise InputError(file, f"line {n}", f"{kw}: this SECTION already has an airfoil (line {section.airfoil_line})")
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
                    raise InputError(file, f"line {n}", f"{kw}: expected at least 10 coordinate lines x z "
                                                        f"(got {len(pts)})")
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
            raise InputError(file, f"line {s.line}", f"SURFACE: {s.name!r} needs at least two SECTIONs "
                                                     f"(got {len(s.sections)})")
        for sec in s.sections[:-1]:
            if sec.nspan is None and s.nspan is None:
                raise InputError(file, f"line {sec.line}", "SECTION: no Nspan here and none on the SURFACE line "
                                                           f"(line {s.line})")
    if geom.mach != 0:
        note("Mach", header[0][0])
    if geom.cdp != 0:
        note("CDp", n_ref + 2)
    if geom.izsym != 0:
        note("iZsym", n_sym)
    if geom.iysym != 0:
        note("iYsym", n_sym)
    return geom


# --------------------------------------------------------------------------- converting


def _g(x: float) -> str:
    """A number for the TOML: 12 significant digits, no -0."""
    v = float(f"{x:.12g}") + 0.0
    return repr(v)


def _vec(v) -> str:
    return "[" + ", ".join(_g(x) for x in v) + "]"


def _slug(text: str) -> str:
    s = re.sub(r"[^0-9A-Za-z]+", "_", text).strip("_").lower()
    return s or "airfoil"


def _airfoils(geom: AvlGeometry, stem: str):
    """Section name of every AVL section, and the tables to build (one per distinct airfoil)."""
    requests: dict[str, TableRequest] = {}
    by_key: dict[tuple, str] = {}
    names: dict[int, str] = {}

    def add(key, base, airfoil, source, dat=None):
        if key in by_key:
            return by_key[key]
        name, k = base, 2
        while name in requests:
            name, k = f"{base}_{k}", k + 1
        requests[name] = TableRequest(name, airfoil, source, dat)
        by_key[key] = name
        return name

    for s in geom.surfaces:
        for sec in s.sections:
            a = sec.airfoil
            if a is None:
                name = add(("naca", DEFAULT_AIRFOIL), f"naca_{DEFAULT_AIRFOIL}", DEFAULT_AIRFOIL,
                           "NACA 0012, taken for a SECTION without an airfoil")
            elif a[0] == "naca":
                name = add(("naca", a[1]), f"naca_{a[1]}", a[1], f"NACA {a[1]} (AVL NACA, line {sec.airfoil_line})")
            elif a[0] == "file":
                data = a[1].read_bytes()
                first = data.decode("utf-8", "replace").splitlines()[0].strip() if data else ""
                label = first if first and not re.match(r"^[-+\d.]", first) else a[1].stem
                name = add(("coords", hashlib.sha256(data).hexdigest()), _slug(label), os.fspath(a[1]),
                           f"coordinate file {a[2]} (AVL AFILE, line {sec.airfoil_line})")
            else:
                dat = f"{s.name} section at line {sec.line}\n" + "".join(f"{x:.6f} {z:.6f}\n" for x, z in a[1])
                name = add(("coords", hashlib.sha256(dat.split("\n", 1)[1].encode()).hexdigest()),
                           f"airfoil_line_{sec.airfoil_line}", "", f"inline AIRFOIL coordinates (AVL line "
                                                                   f"{sec.airfoil_line})", dat)
            names[id(sec)] = name
    return names, list(requests.values())


def _placed(s: AvlSurface, sec: AvlSection, geom: AvlGeometry, mirror_about: float | None = None):
    """Quarter-chord point in body axes, chord and incidence [deg] of a section after SCALE,
    TRANSLATE and ANGLE (and a reflection about y = mirror_about)."""
    sx, sy, sz = s.scale
    tx, ty, tz = s.translate
    x, y, z = sec.xle * sx + tx, sec.yle * sy + ty, sec.zle * sz + tz
    chord = sec.chord * sx
    if mirror_about is not None:
        y = 2.0 * mirror_about - y
    xr, _, zr = geom.ref
    return (xr - (x + 0.25 * chord), y, zr - z), chord, sec.ainc + s.angle


def _pieces(geom: AvlGeometry, s: AvlSurface, kind: str, names: dict, mirror_about: float | None):
    """The specimen surfaces (as dicts of TOML values and a comment) of one AVL surface."""
    from tunnel.io.toml import panel_edges

    out = []
    for k in range(len(s.sections) - 1):
        s0, s1 = s.sections[k], s.sections[k + 1]
        (p0, c0, a0), (p1, c1, a1) = _placed(s, s0, geom, mirror_about), _placed(s, s1, geom, mirror_about)
        n0, n1 = names[id(s0)], names[id(s1)]
        if p0[1] == p1[1] and p0[2] == p1[2]:
            raise InputError(geom.path, f"line {s1.line}", "SECTION: at the same y and z as the previous SECTION "
                                                           f"(line {s0.line}): a segment of zero span")
        if kind == "mirrored":
            if p0[1] < 0 < p1[1] or p1[1] < 0 < p0[1]:
                raise InputError(geom.path, f"line {s1.line}", "SECTION: this segment crosses y = 0, the plane "
                                                               f"of its mirror image (YDUPLICATE, line {s.ydup_line})")
            if p0[1] == 0 and p1[1] == 0:
                raise InputError(geom.path, f"line {s1.line}", "SECTION: this segment lies in y = 0, where its "
                                                               "mirror image coincides with it")
            if p0[1] <= 0 and p1[1] <= 0:          # the left half given: its mirror is the right half
                p0, p1 = (p0[0], -p0[1], p0[2]), (p1[0], -p1[1], p1[2])
        if p1[1] < p0[1]:                          # run towards +y
            (p0, c0, a0, n0), (p1, c1, a1, n1) = (p1, c1, a1, n1), (p0, c0, a0, n0)
        dx, dy, dz = (p1[i] - p0[i] for i in range(3))
        length = math.hypot(dy, dz)
        for sec, a in ((s0, a0), (s1, a1)):
            if not -90.0 < a < 90.0:
                raise InputError(geom.path, f"line {sec.line}", f"SECTION: Ainc + ANGLE must be within (-90, 90) "
                                                                f"deg (got {_g(a)})")
        dihedral = math.degrees(math.atan2(-dz, dy))
        sweep = math.degrees(math.atan(-dx / length))
        nspan = int(s0.nspan if s0.nspan is not None else s.nspan)
        sspace = s0.sspace if s0.nspan is not None else s.sspace
        spacing = "uniform" if (sspace is None or abs(sspace) < 0.5 or abs(sspace) > 2.5) else "cosine"
        factor = 2.0 if kind == "mirrored" else 1.0
        where = f"AVL SURFACE {s.name!r} (line {s.line}), SECTIONs of lines {s0.line} and {s1.line}"
        if mirror_about is not None:
            where += f", reflected about y = {_g(mirror_about)} (YDUPLICATE, line {s.ydup_line})"
        base = dict(kind=kind, dihedral_deg=dihedral, sweep_deg=sweep)
        # one planform surface where the specimen's spacing rule gives AVL's distribution (uniform; cosine
        # over a single surface, or over a mirrored one from the plane of symmetry: the full-span cosine)
        # and the segment is untwisted; else panel by panel, cosine at both ends of the segment
        own_rule = spacing == "uniform" or kind == "single" or p0[1] == 0.0
        if a0 == a1 and own_rule:
            piece = dict(base, root_quarter_chord=p0, span=factor * length, incidence_deg=a0, panels=nspan,
                         spacing=spacing)
            if n0 == n1:
                piece.update(stations=[0.0, 1.0], station_chords=[c0, c1], sections=n0)
            else:
                piece.update(stations=[0.0, 0.5, 1.0], station_chords=[c0, 0.5 * (c0 + c1), c1],
                             station_sections=[n0, n1, n1])
            out.append((f"{s.name} {k + 1}", piece, f"{where}: AVL Sspace {_g(sspace) if sspace is not None else 'none'}"))
            continue
        edges = panel_edges(nspan, spacing, kind if p0[1] == 0.0 else "single")
        for j in range(nspan):
            e0, e1 = float(edges[j]), float(edges[j + 1])
            mid = 0.5 * (e0 + e1)
            root = tuple(p0[i] + e0 * (p1[i] - p0[i]) for i in range(3))
            piece = dict(base, root_quarter_chord=root, span=factor * (e1 - e0) * length,
                         incidence_deg=a0 + mid * (a1 - a0), panels=1, spacing="uniform", stations=[0.0, 1.0],
                         station_chords=[c0 + e0 * (c1 - c0), c0 + e1 * (c1 - c0)],
                         sections=n0 if mid < 0.5 else n1)
            out.append((f"{s.name} {k + 1}.{j + 1}", piece,
                        f"{where}: panel {j + 1} of {nspan} ({spacing} spacing, AVL Sspace "
                        f"{_g(sspace) if sspace is not None else 'none'}), Ainc {_g(a0)} -> {_g(a1)} deg "
                        "interpolated at its mid-span" if a0 != a1 else
                        f"{where}: panel {j + 1} of {nspan} (cosine spacing over the segment, AVL Sspace "
                        f"{_g(sspace) if sspace is not None else 'none'})"))
    return out


def specimen_toml(geom: AvlGeometry, *, stem: str, units: str, reynolds: float, reynolds_source: str,
                  sections_dir: str = "sections", version: str = "") -> tuple[str, list[TableRequest], list[str]]:
    """The specimen file's text, the section tables it references
    (``<sections_dir>/<stem>-<name>.csv``) and the notices, one line each."""
    names, requests = _airfoils(geom, stem)
    notices = []
    for kw, where in geom.unmapped.items():
        lines_text = ", ".join(str(n) for n in where[:6]) + (f" and {len(where) - 6} more" if len(where) > 6 else "")
        label = {"range": "airfoil X1 X2", "Nchord": "Nchord Cspace"}.get(kw, kw)
        notices.append(f"{geom.path}: line{'s' if len(where) > 1 else ''} {lines_text}: {label}: not mapped: {UNMAPPED[kw]}")
    if any(sec.airfoil is None for s in geom.surfaces for sec in s.sections):
        missing = [str(sec.line) for s in geom.surfaces for sec in s.sections if sec.airfoil is None]
        notices.append(f"{geom.path}: line{'s' if len(missing) > 1 else ''} {', '.join(missing[:6])}: SECTION: no "
                       "airfoil: taken as the NACA 0012")
    length_unit = "ft" if units == "ft-slug-s" else "m"
    head = [
        f"# Imported from the AVL geometry file {geom.path} by `tunnel import avl`{(' (tunnel ' + version + ')') if version else ''}.",
        f"# AVL title: {geom.title}",
        f"# Units: AVL has none; every length is taken in {length_unit} (--units {units}).",
        "# Axes: AVL's (X aft, Y right, Z up) -> body axes (x forward, y right, z down) with the origin at",
        f"# AVL's Xref Yref Zref = {' '.join(_g(v) for v in geom.ref)}: x = Xref - X, y = Y, z = Zref - Z.",
        "# Each AVL segment (two consecutive SECTIONs) is one straight surface from its inboard",
        "# quarter-chord point; a twisted segment (or one needing a spacing the planform form lacks)",
        "# is split into one-panel surfaces, at the incidence interpolated at each panel's mid-span;",
        "# panels take the airfoil of the nearer SECTION",
        "# (docs/theory.md, \"Importing AVL geometry\").",
        f"# Sections: built by tunnel.section_builder (NeuralFoil) at Re {reynolds:.4g} ({reynolds_source});",
        "# a SECTION without an airfoil is the NACA 0012 (a section that stalls; a flat 2 pi section does not).",
        "# No [mass]: AVL keeps it in a separate .mass file; add one for free flight.",
    ]
    if notices:
        head.append("# Not mapped:")
        head += [f"#   {n.split(': ', 1)[1]}" for n in notices]
    out = head + [
        f"name = {json.dumps(geom.title)}",
        f"units = {json.dumps(units)}",
        "",
        "[reference]",
        f"area = {_g(geom.sref)}                # AVL Sref",
        f"span = {_g(geom.bref)}                # AVL Bref",
        f"chord = {_g(geom.cref)}               # AVL Cref",
        f"moment_center = {_vec((0.0, geom.ref[1], 0.0))}   # AVL Xref Yref Zref",
        "",
    ]
    for r in requests:
        out += [f"[sections.{r.name}]",
                f"table = {json.dumps(f'{sections_dir}/{stem}-{r.name}.csv')}   # {r.source}, at Re {reynolds:.4g}",
                ""]
    pieces = []
    for s in geom.surfaces:
        mirrored = geom.iysym != 0 or s.ydup == 0.0
        pieces += _pieces(geom, s, "mirrored" if mirrored else "single", names, None)
        if s.ydup is not None and s.ydup != 0.0:
            pieces += _pieces(geom, s, "single", names, s.ydup)
    for name, piece, comment in pieces:
        out += ["[[surfaces]]", f"# {comment}", f"name = {json.dumps(name)}"]
        for key in ("kind", "root_quarter_chord", "span", "dihedral_deg", "incidence_deg", "sweep_deg", "panels",
                    "spacing", "stations", "station_chords", "sections", "station_sections"):
            if key not in piece:
                continue
            v = piece[key]
            if isinstance(v, str):
                text = json.dumps(v)
            elif isinstance(v, (list, tuple)):
                text = "[" + ", ".join(json.dumps(x) if isinstance(x, str) else _g(x) for x in v) + "]"
            elif isinstance(v, int):
                text = str(v)
            else:
                text = _g(v)
            out.append(f"{key} = {text}")
        out.append("")
    return "\n".join(out), requests, notices
