"""An AVL geometry as a specimen TOML: surfaces, sections, mirroring, references, and the
section tables to build (`tunnel.io.avl` reads the file; docs/theory.md section 11 states the
mapping)."""

from __future__ import annotations

import hashlib
import json
import math
import os
import re

from tunnel.io.avl import DEFAULT_AIRFOIL, UNMAPPED, AvlGeometry, AvlSection, AvlSurface, TableRequest
from tunnel.io.toml import InputError

__all__ = ["specimen_toml"]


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
                name = add(
                    ("naca", DEFAULT_AIRFOIL),
                    f"naca_{DEFAULT_AIRFOIL}",
                    DEFAULT_AIRFOIL,
                    "NACA 0012, taken for a SECTION without an airfoil",
                )
            elif a[0] == "naca":
                name = add(("naca", a[1]), f"naca_{a[1]}", a[1], f"NACA {a[1]} (AVL NACA, line {sec.airfoil_line})")
            elif a[0] == "file":
                data = a[1].read_bytes()
                first = data.decode("utf-8", "replace").splitlines()[0].strip() if data else ""
                label = first if first and not re.match(r"^[-+\d.]", first) else a[1].stem
                name = add(
                    ("coords", hashlib.sha256(data).hexdigest()),
                    _slug(label),
                    os.fspath(a[1]),
                    f"coordinate file {a[2]} (AVL AFILE, line {sec.airfoil_line})",
                )
            else:
                dat = f"{s.name} section at line {sec.line}\n" + "".join(f"{x:.6f} {z:.6f}\n" for x, z in a[1])
                name = add(
                    ("coords", hashlib.sha256(dat.split("\n", 1)[1].encode()).hexdigest()),
                    f"airfoil_line_{sec.airfoil_line}",
                    "",
                    f"inline AIRFOIL coordinates (AVL line {sec.airfoil_line})",
                    dat,
                )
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
            raise InputError(
                geom.path,
                f"line {s1.line}",
                f"SECTION: at the same y and z as the previous SECTION (line {s0.line}): a segment of zero span",
            )
        if kind == "mirrored":
            if p0[1] < 0 < p1[1] or p1[1] < 0 < p0[1]:
                raise InputError(
                    geom.path,
                    f"line {s1.line}",
                    "SECTION: this segment crosses y = 0, the plane "
                    f"of its mirror image (YDUPLICATE, line {s.ydup_line})",
                )
            if p0[1] == 0 and p1[1] == 0:
                raise InputError(
                    geom.path,
                    f"line {s1.line}",
                    "SECTION: this segment lies in y = 0, where its mirror image coincides with it",
                )
            if p0[1] <= 0 and p1[1] <= 0:  # the left half given: its mirror is the right half
                p0, p1 = (p0[0], -p0[1], p0[2]), (p1[0], -p1[1], p1[2])
        if p1[1] < p0[1]:  # run towards +y
            (p0, c0, a0, n0), (p1, c1, a1, n1) = (p1, c1, a1, n1), (p0, c0, a0, n0)
        dx, dy, dz = (p1[i] - p0[i] for i in range(3))
        length = math.hypot(dy, dz)
        for sec, a in ((s0, a0), (s1, a1)):
            if not -90.0 < a < 90.0:
                raise InputError(
                    geom.path, f"line {sec.line}", f"SECTION: Ainc + ANGLE must be within (-90, 90) deg (got {_g(a)})"
                )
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
            piece = dict(
                base, root_quarter_chord=p0, span=factor * length, incidence_deg=a0, panels=nspan, spacing=spacing
            )
            if n0 == n1:
                piece.update(stations=[0.0, 1.0], station_chords=[c0, c1], sections=n0)
            else:
                piece.update(
                    stations=[0.0, 0.5, 1.0], station_chords=[c0, 0.5 * (c0 + c1), c1], station_sections=[n0, n1, n1]
                )
            out.append(
                (f"{s.name} {k + 1}", piece, f"{where}: AVL Sspace {_g(sspace) if sspace is not None else 'none'}")
            )
            continue
        edges = panel_edges(nspan, spacing, kind if p0[1] == 0.0 else "single")
        for j in range(nspan):
            e0, e1 = float(edges[j]), float(edges[j + 1])
            mid = 0.5 * (e0 + e1)
            root = tuple(p0[i] + e0 * (p1[i] - p0[i]) for i in range(3))
            piece = dict(
                base,
                root_quarter_chord=root,
                span=factor * (e1 - e0) * length,
                incidence_deg=a0 + mid * (a1 - a0),
                panels=1,
                spacing="uniform",
                stations=[0.0, 1.0],
                station_chords=[c0 + e0 * (c1 - c0), c0 + e1 * (c1 - c0)],
                sections=n0 if mid < 0.5 else n1,
            )
            out.append(
                (
                    f"{s.name} {k + 1}.{j + 1}",
                    piece,
                    f"{where}: panel {j + 1} of {nspan} ({spacing} spacing, AVL Sspace "
                    f"{_g(sspace) if sspace is not None else 'none'}), Ainc {_g(a0)} -> {_g(a1)} deg "
                    "interpolated at its mid-span"
                    if a0 != a1
                    else f"{where}: panel {j + 1} of {nspan} (cosine spacing over the segment, AVL Sspace "
                    f"{_g(sspace) if sspace is not None else 'none'})",
                )
            )
    return out


def specimen_toml(
    geom: AvlGeometry,
    *,
    stem: str,
    units: str,
    reynolds: float,
    reynolds_source: str,
    sections_dir: str = "sections",
    version: str = "",
) -> tuple[str, list[TableRequest], list[str]]:
    """The specimen file's text, the section tables it references
    (``<sections_dir>/<stem>-<name>.csv``) and the notices, one line each."""
    names, requests = _airfoils(geom, stem)
    notices = []
    for kw, where in geom.unmapped.items():
        lines_text = ", ".join(str(n) for n in where[:6]) + (f" and {len(where) - 6} more" if len(where) > 6 else "")
        label = {"range": "airfoil X1 X2", "Nchord": "Nchord Cspace"}.get(kw, kw)
        notices.append(
            f"{geom.path}: line{'s' if len(where) > 1 else ''} {lines_text}: {label}: not mapped: {UNMAPPED[kw]}"
        )
    if any(sec.airfoil is None for s in geom.surfaces for sec in s.sections):
        missing = [str(sec.line) for s in geom.surfaces for sec in s.sections if sec.airfoil is None]
        notices.append(
            f"{geom.path}: line{'s' if len(missing) > 1 else ''} {', '.join(missing[:6])}: SECTION: no "
            "airfoil: taken as the NACA 0012"
        )
    length_unit = "ft" if units == "ft-slug-s" else "m"
    head = [
        f"# Imported from the AVL geometry file {geom.path} by `tunnel import avl`"
        f"{(' (tunnel ' + version + ')') if version else ''}.",
        f"# AVL title: {geom.title}",
        f"# Units: AVL has none; every length is taken in {length_unit} (--units {units}).",
        "# Axes: AVL's (X aft, Y right, Z up) -> body axes (x forward, y right, z down) with the origin at",
        f"# AVL's Xref Yref Zref = {' '.join(_g(v) for v in geom.ref)}: x = Xref - X, y = Y, z = Zref - Z.",
        "# Each AVL segment (two consecutive SECTIONs) is one straight surface from its inboard",
        "# quarter-chord point; a twisted segment (or one needing a spacing the planform form lacks)",
        "# is split into one-panel surfaces, at the incidence interpolated at each panel's mid-span;",
        "# panels take the airfoil of the nearer SECTION",
        '# (docs/theory.md, "Importing AVL geometry").',
        f"# Sections: built by tunnel.sections.builder (NeuralFoil) at Re {reynolds:.4g} ({reynolds_source});",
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
        out += [
            f"[sections.{r.name}]",
            f"table = {json.dumps(f'{sections_dir}/{stem}-{r.name}.csv')}   # {r.source}, at Re {reynolds:.4g}",
            "",
        ]
    pieces = []
    for s in geom.surfaces:
        mirrored = geom.iysym != 0 or s.ydup == 0.0
        pieces += _pieces(geom, s, "mirrored" if mirrored else "single", names, None)
        if s.ydup is not None and s.ydup != 0.0:
            pieces += _pieces(geom, s, "single", names, s.ydup)
    for name, piece, comment in pieces:
        out += ["[[surfaces]]", f"# {comment}", f"name = {json.dumps(name)}"]
        for key in (
            "kind",
            "root_quarter_chord",
            "span",
            "dihedral_deg",
            "incidence_deg",
            "sweep_deg",
            "panels",
            "spacing",
            "stations",
            "station_chords",
            "sections",
            "station_sections",
        ):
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
