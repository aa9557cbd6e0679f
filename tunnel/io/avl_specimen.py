"""An AVL geometry as a specimen TOML: AVL's own strips as the specimen's panels.

`tunnel.io.avl` reads the file; this module maps what it read onto the specimen
(docs/theory.md section 11 states every rule once):

* Lengths: AVL's numbers times a length factor (``--length-unit``, or AVL's ``Lunit`` from a
  ``.mass`` file beside the input) into the specimen's unit system.  Axes: AVL's x aft, y
  right, z up become body axes, origin at Xref: x = Xref - X, y = Y, z = Zref - Z.
* Each surface's strips are AVL's (`tunnel.io.avl_mesh.surface_strips`: count, spacing and
  the snapping to the sections, over the whole surface): one panel per strip, its edges AVL's
  strip edges, its chord AVL's linear chord and its incidence AVL's interpolation (the
  chord-weighted atan2 of its two sections' incidences) at the panel's mid-span, where the
  lifting line has its control point; the airfoil of the nearer of its two sections.
* One specimen surface per straight run of the quarter-chord line: a surface with sweep,
  dihedral or a gap (Nspan 0 in per-section mode) changing at a section becomes one specimen
  surface per straight piece, every panel of a piece in one surface (``chords``,
  ``panel_edges``, ``twist_deg``, ``sections``: one entry per panel).
* YDUPLICATE 0 or iYsym != 0: ``mirrored``; YDUPLICATE Y != 0: the surface and its image about
  y = Y as ``single`` surfaces (the image's section order reversed, as AVL swaps its strip
  edges).  Sections keep AVL's order: a surface defined right to left has its airfoils upside
  down, as in AVL.  AVL turns each section's incidence about the span line projected on the
  y-z plane, the specimen's rule for a single surface; a mirrored surface turns its chords in
  planes parallel to the plane of symmetry, so its incidence is atan(tan(Ainc) / cos(dihedral)),
  the same normal; a mirrored piece within 30 deg of vertical with incidence is two single
  surfaces instead.
* A surface of aspect ratio below `LOW_ASPECT` (a flat-plate fuselage) is a slender body
  (``--low-aspect body``, default), left out (``drop``) or kept (``keep``); NOWAKE surfaces
  are left out.  BODY blocks with a BFILE become ``[[bodies]]``.
* CONTROL lines become ``[[surfaces.controls]]`` over the intervals declared on both their
  sections: chord fraction 1 - Xhinge, AVL's gain times the hinge's component along the span
  line, the mirror image's gain SgnDup times it (`_interval_flaps`, `_piece_controls`).
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from tunnel.io.avl import (
    AvlBody,
    AvlGeometry,
    AvlSection,
    AvlSurface,
    Notices,
    TableRequest,
    line_list,
    parse_coordinates,
    read_coordinate_file,
    read_coordinates,
)
from tunnel.io.avl_mesh import spacer, surface_strips
from tunnel.io.toml import InputError
from tunnel.sections.textfile import UnreadableInput, read_input

__all__ = [
    "LENGTH_UNITS",
    "LOW_ASPECT",
    "ImportOptions",
    "build_table",
    "length_factor",
    "mass_file_length_unit",
    "specimen_toml",
]

#: Length units of ``--length-unit`` and of AVL's Lunit names, in metres.
LENGTH_UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "in": 0.0254, "inch": 0.0254, "ft": 0.3048, "feet": 0.3048}

#: Aspect ratio below which a surface is a slender body rather than a lifting line.  Measured on
#: rectangular flat plates against AVL's converged vortex lattice (docs/notes/avl.md): the lifting
#: line's CL_alpha stays within 2 % down to aspect ratio 0.25, but it puts the lift at the quarter
#: chord, where the lattice's neutral point moves to the leading edge (x_np/c 0.232, 0.167, 0.110,
#: 0.062, 0.026 at AR 4, 1, 0.5, 0.25, 0.1); slender-wing theory (R. T. Jones, NACA TR 835, 1946)
#: puts it at the leading edge.  Below AR 0.5 the slender body's is the nearer.
LOW_ASPECT = 0.5

#: Within this angle of vertical a mirrored piece with incidence is two single surfaces [deg].
STEEP_DEG = 30.0


@dataclass(frozen=True)
class ImportOptions:
    """How to map an AVL geometry: the specimen's unit system, the length factor from AVL's
    numbers to it (and where it comes from), the Reynolds number of the section tables (and
    where it comes from), how airfoils become tables (``"neuralfoil"`` or ``"thin"``), tables
    given by the user (section name -> CSV path), what to do with low-aspect surfaces."""

    units: str = "ft-slug-s"
    length_factor: float = 1.0
    length_source: str = "AVL's numbers taken in the specimen's unit"
    reynolds: float = 1e6
    reynolds_source: str = "--reynolds"
    airfoils: str = "neuralfoil"
    tables: dict = field(default_factory=dict)
    low_aspect: str = "keep"


# --------------------------------------------------------------------------- units


def length_factor(unit: str, units: str) -> float:
    """Factor from a length in ``unit`` (a name of `LENGTH_UNITS`) to the length of the unit
    system ``units`` (ft-slug-s: ft; m-kg-s: m)."""
    return LENGTH_UNITS[unit] / (0.3048 if units == "ft-slug-s" else 1.0)


def mass_file_length_unit(avl_path: Path) -> tuple[Path, float, str] | None:
    """AVL's ``Lunit`` from the ``.mass`` file beside an AVL file, as AVL's MASGET reads it.

    The file is ``<name>.mass`` beside the input (and, as AVL itself looks for it, the name up
    to its first dot with ``.mass``).  A line containing ``=`` whose text before the ``=``
    contains ``Lunit`` gives the factor (the first word after ``=``) and the unit's name (the
    rest).  Returns (the file, the factor in metres, the text of the line) when the name is a
    unit of `LENGTH_UNITS`; None when there is no file or no Lunit line; raises ValueError for
    an Lunit whose unit the import cannot convert.
    """
    candidates = [avl_path.with_suffix(".mass")]
    first = avl_path.parent / (avl_path.name.split(".", 1)[0] + ".mass")
    if first not in candidates:
        candidates.append(first)
    for mass in candidates:
        if not mass.is_file():
            continue
        try:  # bounded, as every input (`tunnel.sections.textfile.read_input`)
            text = read_input(mass).decode("utf-8", errors="replace")
        except UnreadableInput as exc:
            raise ValueError(str(exc)) from None
        except OSError as exc:
            raise ValueError(f"{mass}: cannot be read ({exc.strerror or exc})") from None
        for raw in text.splitlines():
            if raw[:1] in ("#", "!") or "=" not in raw:
                continue
            before, after = raw.split("=", 1)
            if "Lunit" not in before:
                continue
            words = after.split("!", 1)[0].split()
            if not words:
                raise ValueError(f"{mass}: Lunit: no value after '='")
            try:
                value = float(words[0].replace("d", "e").replace("D", "e"))
            except ValueError:
                raise ValueError(f"{mass}: Lunit: expected a number after '=' (got {words[0]!r})") from None
            name = " ".join(words[1:]).strip()
            if name.lower() not in LENGTH_UNITS:
                raise ValueError(
                    f"{mass}: Lunit = {words[0]} {name or '(no unit name)'}: the unit is none of "
                    f"{', '.join(sorted(set(LENGTH_UNITS)))}; give --length-unit"
                )
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{mass}: Lunit: must be a number > 0 (got {words[0]!r})")
            return mass, value * LENGTH_UNITS[name.lower()], raw.strip()
        return None
    return None


# --------------------------------------------------------------------------- numbers for the TOML


def _g(x: float) -> str:
    """A number for the TOML: 12 significant digits, no -0."""
    v = float(f"{x:.12g}") + 0.0
    return repr(v)


def _vec(v) -> str:
    return "[" + ", ".join(_g(x) for x in v) + "]"


def _slug(text: str) -> str:
    s = re.sub(r"[^0-9A-Za-z]+", "_", text).strip("_").lower()
    return s or "airfoil"


# --------------------------------------------------------------------------- airfoils


def _airfoils(geom: AvlGeometry, opts: ImportOptions, notices: Notices) -> tuple[dict, list[TableRequest]]:
    """The section name of every AVL section, and the tables to build (one per distinct airfoil
    and, for thin-airfoil tables, CLAF)."""
    requests: dict[str, TableRequest] = {}
    by_key: dict[tuple, str] = {}
    names: dict[int, str] = {}
    thin = opts.airfoils == "thin"

    def add(key, base, request: TableRequest) -> str:
        if key in by_key:
            return by_key[key]
        name, k = base, 2
        while name in requests:
            name, k = f"{base}_{k}", k + 1
        requests[name] = replace(request, name=name)
        by_key[key] = name
        return name

    for s in geom.surfaces:
        for sec in s.sections:
            a = sec.airfoil
            claf = sec.claf if thin else 1.0
            tag = "" if claf == 1.0 else f"_claf_{_slug(f'{claf:g}')}"
            if a is None or a.kind == "flat":
                why = "a SECTION without an airfoil" if a is None else f"AFILE {a.written!r} not found"
                name = add(
                    ("flat", claf),
                    "flat_plate" + tag,
                    TableRequest("", "flat", f"a flat plate (AVL's camber line for {why})", claf=claf),
                )
                if a is None:
                    notices.add("SECTION", "no airfoil: a flat plate, AVL's default camber line", sec.line)
            elif a.kind == "naca":
                name = add(
                    ("naca", a.naca, claf),
                    f"naca_{a.naca}" + tag,
                    TableRequest("", a.naca, f"NACA {a.naca} (AVL NACA, line {a.line})", claf=claf),
                )
            elif a.kind == "file":
                data = read_coordinate_file(a.path)  # read once: the coordinates parsed are the bytes hashed
                label, pts = parse_coordinates(data)
                if len(pts) < 3:
                    raise InputError(geom.path, f"line {a.line}", f"AFILE: {a.written!r}: no coordinates x z in it")
                name = add(
                    ("coords", hashlib.sha256(data).hexdigest(), claf),
                    _slug(label or a.path.stem) + tag,
                    TableRequest(
                        "",
                        str(a.path),
                        f"coordinate file {a.written} (AVL AFILE, line {a.line})",
                        coordinates=tuple(pts),
                        claf=claf,
                    ),
                )
            else:
                dat = f"{s.name} section at line {sec.line}\n" + "".join(f"{x:.6f} {z:.6f}\n" for x, z in a.coordinates)
                name = add(
                    ("coords", hashlib.sha256(dat.split("\n", 1)[1].encode()).hexdigest(), claf),
                    f"airfoil_line_{a.line}" + tag,
                    TableRequest(
                        "",
                        "",
                        f"inline AIRFOIL coordinates (AVL line {a.line})",
                        dat,
                        coordinates=a.coordinates,
                        claf=claf,
                    ),
                )
            if a is not None and a.x1x2 != (0.0, 1.0):
                notices.add(
                    "airfoil X1 X2",
                    "not mapped: a part of an airfoil's camber line is no airfoil a polar exists for; the whole "
                    "airfoil is taken",
                    a.line,
                )
            names[id(sec)] = name
    return names, list(requests.values())


def _camber(request: TableRequest) -> tuple[float, float, str]:
    """alpha_L0 [deg], cm_c/4 and a one-line source of a request's camber line (thin-airfoil
    theory)."""
    from tunnel.sections.builder.thin import (
        camber_from_coordinates,
        naca4_camber_slope,
        thin_airfoil_coefficients,
    )

    if request.airfoil == "flat":
        return 0.0, 0.0, "flat plate: no camber"
    if request.coordinates:
        x, z = camber_from_coordinates(np.asarray(request.coordinates, dtype=float))
        a0, cm = thin_airfoil_coefficients(x, z)
        return a0, cm, "camber line of the coordinates (mean of the two surfaces), thin-airfoil theory"
    digits = request.airfoil
    if len(digits) == 4 and digits.isdigit():
        a0, cm = thin_airfoil_coefficients(None, slope=lambda x: naca4_camber_slope(digits, x))
        return a0, cm, f"NACA {digits} mean line (Abbott & von Doenhoff 6.4), thin-airfoil theory"
    from tunnel.sections.builder.airfoil import airfoil_coordinates

    coords, where = airfoil_coordinates(digits)
    x, z = camber_from_coordinates(coords)
    a0, cm = thin_airfoil_coefficients(x, z)
    return a0, cm, f"camber line of {where}, thin-airfoil theory"


def build_table(request: TableRequest, opts: ImportOptions, avl_file: str, airfoil: str):
    """The section table of one request, and a notice (or "") when it is not what was asked.

    ``airfoil`` is what the section builder takes (a NACA designation or a coordinate file).
    NeuralFoil tables fall back to the thin-airfoil table (`tunnel.sections.builder.thin`) when
    the polar cannot be used, with a notice naming the remedy; NeuralFoil's floating-point
    warnings are kept off the terminal.
    """
    import warnings

    from tunnel.sections.builder.thin import build_thin_airfoil

    title = f"{request.source}: section table"

    def thin(reason: str = ""):
        a0, cm, src = _camber(request)
        table = build_thin_airfoil(
            a0,
            cm,
            claf=request.claf,
            title=f"{title} from thin-airfoil theory, built by tunnel import avl from {avl_file}",
            sources={"alpha_l0": src + " [T]", "cm_ac": src + " [T]"},
            notes=(f"note: {reason}",) if reason else (),
        )
        return table

    if opts.airfoils == "thin" or request.airfoil == "flat":
        return thin(), ""
    from tunnel.sections.builder.airfoil import build_from_airfoil

    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            table = build_from_airfoil(
                airfoil,
                opts.reynolds,
                title=f"{title} at Re {opts.reynolds:.4g}, built by tunnel import avl from {avl_file} through "
                "NeuralFoil",
                sources={"reynolds": opts.reynolds_source, "airfoil": request.source},
            )
        return table, ""
    except ImportError:
        raise
    except Exception as exc:  # the polar of a section NeuralFoil cannot analyse, or an unreadable airfoil
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        table = thin(f"NeuralFoil's polar not usable ({reason}): thin-airfoil table instead")
        return table, (
            f"section {request.name} ({request.source}): NeuralFoil's polar not usable ({reason}); "
            "the thin-airfoil table (lift slope 2 pi, zero-lift angle and moment of the camber line, an assumed "
            f"stall) is used instead; give --section {request.name}=TABLE.csv for a table of your own"
        )


# --------------------------------------------------------------------------- strips and pieces


@dataclass
class _Strip:
    """One AVL strip, AVL axes and lengths: quarter-chord edge points, chord and incidence [deg]
    at its control station, section name, the interval it lies in, and where its control station
    lies between its edges (a fraction from ``e0``)."""

    e0: np.ndarray
    e1: np.ndarray
    chord: float
    ainc: float
    section: str
    k: int
    control: float
    flaps: tuple[_Flap, ...] = ()


@dataclass(frozen=True)
class _Flap:
    """A CONTROL on one strip: its deflection per unit control on this strip and on the strip's
    mirror image (in the specimen's sign, trailing edge against the panel normal positive), its
    flap chord over the strip's chord (None: a leading-edge flap), and its CONTROL lines."""

    name: str
    gain: float
    image_gain: float
    chord_fraction: float | None
    lines: tuple[int, int]

    def mirrored(self) -> _Flap:
        return replace(self, gain=self.image_gain, image_gain=self.gain)


def _interval_flaps(s: AvlSurface, k: int, placed: list, symmetric_image: bool):
    """The controls of interval ``k`` (declared on both its sections, AVL's rule) as functions
    of the strip's fraction f along the interval: AVL interpolates the gain and the hinge's
    distance from the leading edge (Xhinge x chord) linearly, and takes the hinge vector and
    SgnDup from the section of the lower index.  AVL deflects the normals by a rotation about
    the hinge vector; in the lifting line's section plane that is the deflection times the hinge
    vector's component along the span line (in the y-z plane, in section order): 1 for a hinge
    along the span, cos of the hinge line's sweep otherwise, and its sign (a hinge vector against
    the section order deflects the other way).  On the mirror image AVL deflects by SgnDup times
    the deflection (mirrored); under the header's iYsym the image is the flow's and deflects
    symmetrically."""
    lo, hi = s.sections[k], s.sections[k + 1]
    (p0, ch0, _), (p1, ch1, _) = placed[k], placed[k + 1]
    span = np.array([0.0, p1[1] - p0[1], p1[2] - p0[2]])
    span /= np.linalg.norm(span)
    later = {}
    for c in hi.controls:
        later.setdefault(c.name, c)
    out = []
    seen = set()
    for c0 in lo.controls:
        c1 = later.get(c0.name)
        if c1 is None or c0.name in seen:
            continue
        seen.add(c0.name)
        if c0.hinge == (0.0, 0.0, 0.0):
            h = (p1 + np.array([c1.xhinge * ch1, 0.0, 0.0])) - (p0 + np.array([c0.xhinge * ch0, 0.0, 0.0]))
        else:
            h = np.array(c0.hinge, dtype=float)
        hn = float(np.linalg.norm(h))
        along = float(np.dot(h, span)) / hn if hn > 0 else 0.0
        sgn = 1.0 if symmetric_image else c0.sgndup

        def flap(f: float, chord: float, c0=c0, c1=c1, along=along, sgn=sgn) -> _Flap:
            gain = (c0.gain * (1.0 - f) + c1.gain * f) * along
            if c0.xhinge < 0.0 or c1.xhinge < 0.0:
                fraction = None
            else:
                xh = c0.xhinge * ch0 * (1.0 - f) + c1.xhinge * ch1 * f
                fraction = 1.0 - xh / chord
            return _Flap(c0.name, gain + 0.0, sgn * gain + 0.0, fraction, (c0.line, c1.line))

        out.append(flap)
    return out


def _placed(s: AvlSurface, sec: AvlSection) -> tuple[np.ndarray, float, float]:
    """A section's leading-edge point (after SCALE, then TRANSLATE), chord and Ainc + ANGLE [deg]."""
    sx, sy, sz = s.scale
    tx, ty, tz = s.translate
    return np.array([sec.xle * sx + tx, sec.yle * sy + ty, sec.zle * sz + tz]), sec.chord * sx, sec.ainc + s.angle


def _strips(geom: AvlGeometry, s: AvlSurface, names: dict) -> list[_Strip]:
    secs = [(c.yle, c.zle, c.nspan, c.sspace, c.line) for c in s.sections]
    intervals = surface_strips(geom.path, s.line, s.name, s.nspan, s.sspace, secs)
    placed = [_placed(s, c) for c in s.sections]
    out = []
    for iv in intervals:
        k = iv.k
        (p0, c0, a0), (p1, c1, a1) = placed[k], placed[k + 1]
        if iv.count and (p0[1] == p1[1] and p0[2] == p1[2]):
            raise InputError(
                geom.path,
                f"line {s.sections[k + 1].line}",
                f"SECTION: at the y and z of the SECTION before it (line {s.sections[k].line}) after SCALE: strips "
                "of zero width",
            )
        if iv.count and (c0 <= 0 or c1 <= 0):
            bad = s.sections[k] if c0 <= 0 else s.sections[k + 1]
            raise InputError(
                geom.path,
                f"line {bad.line}",
                f"SECTION: Chord must be > 0 (got {bad.chord * s.scale[0]:g} "
                "after SCALE): a lifting line needs a chord at every strip",
            )
        flaps = _interval_flaps(s, k, placed, geom.iysym != 0) if iv.count else []
        q0, q1 = p0 + np.array([0.25 * c0, 0, 0]), p1 + np.array([0.25 * c1, 0, 0])
        r0, r1 = math.radians(a0), math.radians(a1)
        for j in range(iv.count):
            f0, f1 = float(iv.edges[j]), float(iv.edges[j + 1])
            f = float(iv.controls[j])  # AVL's control station: chord, incidence, camber are taken there
            chord = c0 + f * (c1 - c0)
            if a0 == a1:
                ainc = a0
            else:
                ainc = math.degrees(
                    math.atan2(
                        (1 - f) * c0 * math.sin(r0) + f * c1 * math.sin(r1),
                        (1 - f) * c0 * math.cos(r0) + f * c1 * math.cos(r1),
                    )
                )
            sec = s.sections[k] if f < 0.5 else s.sections[k + 1]
            cf = (f - f0) / (f1 - f0)
            cf = 0.5 if abs(cf - 0.5) < 1e-9 else cf  # equal spacing: mid-span, to round-off
            here = tuple(fl(f, chord) for fl in flaps)
            out.append(_Strip(q0 + f0 * (q1 - q0), q0 + f1 * (q1 - q0), chord, ainc, names[id(sec)], k, cf, here))
    return out


def _reflected(strips: list[_Strip], about: float) -> list[_Strip]:
    """The image about y = ``about``, in reversed order with swapped edges (AVL's YDUPLICATE)."""
    m = np.array([1.0, -1.0, 1.0])
    off = np.array([0.0, 2.0 * about, 0.0])
    return [
        _Strip(
            st.e1 * m + off,
            st.e0 * m + off,
            st.chord,
            st.ainc,
            st.section,
            st.k,
            1.0 - st.control,
            tuple(fl.mirrored() for fl in st.flaps),
        )
        for st in reversed(strips)
    ]


def _runs(strips: list[_Strip]) -> list[list[_Strip]]:
    """Maximal runs of contiguous strips on one straight line."""
    runs: list[list[_Strip]] = []
    for st in strips:
        if runs:
            last = runs[-1]
            d0 = last[-1].e1 - last[0].e0
            d1 = st.e1 - st.e0
            joined = np.allclose(st.e0, last[-1].e1, rtol=0, atol=1e-12 * (1 + np.abs(st.e0).max()))
            cross = np.cross(d0, d1)
            if joined and np.linalg.norm(cross) <= 1e-9 * np.linalg.norm(d0) * np.linalg.norm(d1):
                last.append(st)
                continue
        runs.append([st])
    return runs


def _body_axes(p: np.ndarray, geom: AvlGeometry, scale: float) -> np.ndarray:
    xr, _, zr = geom.ref
    return np.array([scale * (xr - p[0]), scale * p[1], scale * (zr - p[2])])


def _piece(run: list[_Strip], geom: AvlGeometry, scale: float, kind: str) -> dict:
    """The TOML values of one straight run of strips (body axes, the specimen's lengths)."""
    pts = [_body_axes(st.e0, geom, scale) for st in run] + [_body_axes(run[-1].e1, geom, scale)]
    root, tip = pts[0], pts[-1]
    d = tip - root
    length = math.hypot(d[1], d[2])
    u = np.array([0.0, d[1], d[2]]) / length
    stations = [float(np.dot(p - root, u)) / length for p in pts]
    stations[0], stations[-1] = 0.0, 1.0
    dihedral = math.degrees(math.atan2(-d[2], d[1]))
    sweep = math.degrees(math.atan(-d[0] / length))
    chords = [scale * st.chord for st in run]
    incid = [st.ainc for st in run]
    if kind == "mirrored" and dihedral != 0.0:
        cg = math.cos(math.radians(dihedral))
        incid = [math.degrees(math.atan(math.tan(math.radians(a)) / cg)) for a in incid]
    sections = [st.section for st in run]
    fractions = [st.control for st in run]
    if kind == "mirrored":
        chords = chords[::-1] + chords
        incid = incid[::-1] + incid
        sections = sections[::-1] + sections
        fractions = fractions[::-1] + fractions
    piece = dict(
        kind=kind,
        root_quarter_chord=root,
        span=(2.0 if kind == "mirrored" else 1.0) * length,
        dihedral_deg=dihedral,
        sweep_deg=sweep,
        chords=chords,
        panel_edges=stations,
        sections=sections if len(set(sections)) > 1 else sections[0],
    )
    if any(f != 0.5 for f in fractions):
        piece["control_fractions"] = fractions
    piece["controls"], piece["control_notes"] = _piece_controls(run, stations, kind)
    if len(set(incid)) == 1:
        piece["incidence_deg"] = incid[0]
    else:
        piece["twist_deg"] = incid
    return piece


def _piece_controls(run: list[_Strip], stations: list[float], kind: str) -> tuple[list[dict], list[tuple]]:
    """The ``[[surfaces.controls]]`` of one piece from its strips' CONTROLs, and the notices
    (label, message, lines) of what they cannot carry exactly.

    A control covers the strips of the intervals declared on both their sections, so its span
    range runs between panel edges (``panel_edges``).  The specimen's control has one gain and
    one chord fraction: where AVL interpolates different values between sections, the
    width-weighted means over the range are taken, with a notice.
    """
    widths = np.diff(np.asarray(stations, dtype=float))
    names: list[str] = []
    for st in run:
        names += [fl.name for fl in st.flaps if fl.name not in names]
    out: list[dict] = []
    notes: list[tuple] = []
    for name in names:
        idx = [i for i, st in enumerate(run) if any(fl.name == name for fl in st.flaps)]
        flaps = [next(fl for fl in run[i].flaps if fl.name == name) for i in idx]
        lines = sorted({x for fl in flaps for x in fl.lines})
        ranges = np.split(np.array(idx), np.nonzero(np.diff(idx) > 1)[0] + 1)
        if len(ranges) > 1:
            notes.append(
                (
                    "CONTROL",
                    f"{name}: on {len(ranges)} separate span ranges of one straight piece; the specimen holds one "
                    "range per control and surface: only the innermost is mapped",
                    lines,
                )
            )
            idx = [int(i) for i in ranges[0]]
            flaps = flaps[: len(idx)]
        if any(fl.chord_fraction is None for fl in flaps):
            notes.append(("CONTROL", f"{name}: a leading-edge flap (Xhinge < 0): not mapped", lines))
            continue
        w = widths[idx]
        gain = float(np.dot(w, [fl.gain for fl in flaps]) / w.sum())
        image = float(np.dot(w, [fl.image_gain for fl in flaps]) / w.sum())
        frac = float(np.dot(w, [fl.chord_fraction for fl in flaps]) / w.sum())
        spread = [np.ptp([getattr(fl, k) for fl in flaps]) for k in ("gain", "image_gain", "chord_fraction")]
        if max(spread) > 1e-9:
            notes.append(
                (
                    "CONTROL",
                    f"{name}: its gain or hinge chord fraction varies along the span (AVL interpolates them between "
                    f"sections); the specimen's control has one of each: the span-weighted means, gain {gain:.4g}, "
                    f"flap chord {frac:.4g} of the chord",
                    lines,
                )
            )
        if not 0.0 < frac <= 0.5:
            what = "an all-moving surface (Xhinge 0)" if abs(frac - 1.0) < 1e-9 else f"a flap chord of {frac:.3g} c"
            if frac <= 0.0:
                what = "no flap chord (Xhinge >= 1)"
            notes.append(
                (
                    "CONTROL",
                    f"{name}: {what}, outside the flap model's range of flap chords (0, 0.5] c: not mapped"
                    + ("; set its incidence instead" if "all-moving" in what else ""),
                    lines,
                )
            )
            continue
        if gain == 0.0 and image == 0.0:
            notes.append(
                (
                    "CONTROL",
                    f"{name}: its hinge vector has no component along the span line (in the y-z plane): its rotation "
                    "does not turn the strips' normals in their section planes; not mapped",
                    lines,
                )
            )
            continue
        c = dict(
            name=name,
            span_fractions=[float(stations[idx[0]]), float(stations[idx[-1] + 1])],
            chord_fraction=frac,
            gain=gain,
            lines=lines,
        )
        if kind == "mirrored":
            c["left_gain"] = image
        out.append(c)
    return out, notes


def _controls_lost(notices: Notices, s: AvlSurface, why: str) -> None:
    lines = [c.line for sec in s.sections for c in sec.controls]
    if lines:
        notices.add("CONTROL", f"on SURFACE {s.name!r}, {why}: not mapped", lines)


def _low_aspect(run_strips: list[_Strip], duplicated: bool) -> float:
    width = sum(math.hypot(*(st.e1 - st.e0)[1:]) for st in run_strips)
    area = sum(st.chord * math.hypot(*(st.e1 - st.e0)[1:]) for st in run_strips)
    factor = 2.0 if duplicated else 1.0
    return (factor * width) ** 2 / (factor * area) if area > 0 else math.inf


def _plate_body(strips: list[_Strip], geom: AvlGeometry, scale: float, mirrored: bool, name: str) -> dict:
    """A low-aspect surface as a slender body of revolution.

    Slender-wing theory (R. T. Jones, NACA TR 835, 1946): a flat plate of half-width s has the
    apparent mass of a circle of radius s, and a slender wing carries load only where its span
    grows (none behind its greatest span).  So the body's radius at each station is half the
    plate's greatest width from its nose to there, from 0 at the nose: Munk's term of
    `tunnel.aero.bodies` then gives Jones's lift, rho V^2 alpha pi s_max^2, where the plate
    widens.  Its crossflow drag coefficient is the flat plate's normal-force coefficient, 2.01
    (Viterna & Corrigan's 2-D Cd_max, NASA CP-2230; `tunnel.sections.builder.viterna_cd_max`).
    """
    from tunnel.sections.builder.post_stall import viterna_cd_max

    x_le = np.array([0.5 * (st.e0[0] + st.e1[0]) - 0.25 * st.chord for st in strips])
    x_te = x_le + np.array([st.chord for st in strips])
    xs = np.linspace(x_le.min(), x_te.max(), 41)
    widths = np.zeros_like(xs)
    ymid, zmid, wsum = 0.0, 0.0, 0.0
    for st, a, b in zip(strips, x_le, x_te):
        w = math.hypot(*(st.e1 - st.e0)[1:])
        mid = 0.5 * (st.e0 + st.e1)
        widths += np.where((xs >= a - 1e-12) & (xs <= b + 1e-12), w, 0.0)
        ymid, zmid, wsum = ymid + w * st.chord * mid[1], zmid + w * st.chord * mid[2], wsum + w * st.chord
    if mirrored:
        widths, ymid = 2.0 * widths, 0.0
    else:
        ymid /= wsum
    zmid /= wsum
    radius = 0.5 * scale * np.maximum.accumulate(widths)
    radius[0] = 0.0
    return dict(
        name=name,
        stations=list(scale * (geom.ref[0] - xs)),
        radii=list(radius),
        axis=[scale * ymid, scale * (geom.ref[2] - zmid)],
        crossflow_cd=viterna_cd_max(),
    )


def _avl_body(b: AvlBody, geom: AvlGeometry, scale: float, notices: Notices) -> list[dict]:
    """A BODY with its BFILE side view as ``[[bodies]]`` (one per YDUPLICATE copy)."""
    if b.bfile is None:
        notices.add(
            "BODY",
            f"{b.name!r}: no BFILE found{' (' + repr(b.bfile_written) + ')' if b.bfile_written else ''}: AVL has "
            "no shape for it; not mapped",
            b.line,
        )
        return []
    _, pts = read_coordinates(b.bfile)
    c = np.asarray(pts, dtype=float)
    if len(c) < 3:
        notices.add("BODY", f"{b.name!r}: BFILE {b.bfile_written!r} has {len(c)} points: AVL drops it", b.line)
        return []
    i_le = int(np.argmin(c[:, 0]))
    one, two = c[: i_le + 1][::-1], c[i_le:]
    x0, x1 = float(c[:, 0].min()), float(c[:, 0].max())
    xs = x0 + (x1 - x0) * spacer(b.nbody + 1, b.bspace) if b.nbody >= 1 else np.linspace(x0, x1, 21)

    def surface(part):
        order = np.argsort(part[:, 0], kind="stable")
        xp, zp = part[order, 0], part[order, 1]
        keep = np.concatenate([[True], np.diff(xp) > 0])
        return np.interp(xs, xp[keep], zp[keep])

    zu, zl = surface(one), surface(two)
    thick = np.abs(zu - zl)
    camber = 0.5 * (zu + zl)
    sx, sy, sz = b.scale
    tx, ty, tz = b.translate
    x = tx + sx * xs
    radius = math.sqrt(abs(sy * sz)) * 0.5 * thick
    zaxis = tz + sz * camber
    if np.ptp(zaxis) > 0.05 * max(radius.max(), 1e-300):
        notices.add(
            "BODY",
            f"{b.name!r}: its axis bends (camber line of the BFILE from z {zaxis.min():.4g} to {zaxis.max():.4g}); "
            "the specimen's body has a straight axis, at the mean height",
            b.line,
        )
    zmean = float(np.mean(zaxis))
    xb = scale * (geom.ref[0] - x)
    order = np.argsort(-xb)
    out = []
    ys = [ty]
    if b.ydup is not None:
        if 2.0 * b.ydup - ty == ty:
            notices.add("YDUPLICATE", f"BODY {b.name!r} lies on its mirror plane: taken once", b.ydup_line)
        else:
            ys.append(2.0 * b.ydup - ty)
    for k, y in enumerate(ys):
        out.append(
            dict(
                name=b.name + (" (YDUP)" if k else ""),
                stations=list(xb[order]),
                radii=list(scale * radius[order]),
                axis=[scale * y, scale * (geom.ref[2] - zmean)],
                comment=f"AVL BODY {b.name!r} (line {b.line}), BFILE {b.bfile_written}: Nbody {b.nbody}, Bspace "
                f"{_g(b.bspace)}; radius sqrt(sy sz) t/2 of the side view's thickness t",
            )
        )
    return out


def _control_comments(s: AvlSurface) -> list[str]:
    lines = []
    for sec in s.sections:
        for c in sec.controls:
            hv = "(0, 0, 0): the line through the hinge points" if c.hinge == (0.0, 0.0, 0.0) else _vec(c.hinge)
            lines.append(
                f"CONTROL {c.name} at SECTION line {sec.line} (y {_g(sec.yle)}): gain {_g(c.gain)} deg per unit, "
                f"Xhinge {_g(c.xhinge)}, hinge vector {hv}, SgnDup {_g(c.sgndup)} ({c.given} numbers given, "
                f"line {c.line})"
            )
        for d in sec.designs:
            lines.append(f"DESIGN {d.name} at SECTION line {sec.line}: weight {_g(d.weight)} (line {d.line})")
    return lines


# --------------------------------------------------------------------------- the specimen


def specimen_toml(
    geom: AvlGeometry,
    opts: ImportOptions,
    *,
    stem: str,
    sections_dir: str = "sections",
    version: str = "",
) -> tuple[str, list[TableRequest], Notices]:
    """The specimen file's text, the section tables it references
    (``<sections_dir>/<stem>-<name>.csv``) and the notices.

    Parameters
    ----------
    geom : AvlGeometry
        What `tunnel.io.avl.parse_avl` read.
    opts : ImportOptions
        Units, length factor, Reynolds number, airfoil tables, low-aspect policy.
    stem : str
        The specimen file's stem (the tables' prefix).
    sections_dir, version : str
        Directory of the tables relative to the specimen; the product's version for the header.

    Returns
    -------
    text : str
    requests : list of TableRequest
    notices : Notices
        The reader's notices and the mapping's (what is not mapped, and how).

    Raises
    ------
    InputError
        A geometry the specimen cannot hold (a mirrored surface crossing its mirror plane, a
        strip of zero width, an incidence of 90 deg or more).
    """
    notices = geom.notices
    names, requests = _airfoils(geom, opts, notices)
    scale = opts.length_factor
    pieces: list[tuple[str, dict, str]] = []
    bodies: list[dict] = []
    unmapped: dict[str, list[int]] = {}

    def note(kw: str, line: int | None) -> None:
        unmapped.setdefault(kw, [])
        if line is not None:
            unmapped[kw].append(line)

    for s in geom.surfaces:
        note("Nchord", s.numbers_line)
        if s.component is not None:
            note("COMPONENT", s.line)
        for kw in ("noalbe", "noload"):
            if getattr(s, kw) is not None:
                note(kw.upper(), getattr(s, kw))
        if s.cdcl is not None or any(sec.cdcl is not None for sec in s.sections):
            note("CDCL", s.line)
        if opts.airfoils != "thin":
            for sec in s.sections:
                if sec.claf_line is not None and sec.claf != 1.0:
                    note("CLAF", sec.claf_line)
        if geom.iysym != 0:
            odd = [c.line for sec in s.sections for c in sec.controls if c.sgndup != 1.0]
            if odd:
                notices.add(
                    "CONTROL",
                    "SgnDup: under the header's iYsym AVL solves the symmetric flow, whose image deflects "
                    "symmetrically: the left half's gain is the right's",
                    odd,
                )
        lone = [
            c.line
            for k, sec in enumerate(s.sections)
            for c in sec.controls
            if not any(
                c.name in {x.name for x in s.sections[j].controls} for j in (k - 1, k + 1) if 0 <= j < len(s.sections)
            )
        ]
        if lone:
            notices.add(
                "CONTROL",
                "on a SECTION whose neighbours do not declare it: it acts on no interval (AVL deflects a control "
                "only between two sections that both declare it)",
                lone,
            )
        for sec in s.sections:
            for d in sec.designs:
                note("DESIGN", d.line)
        strips = _strips(geom, s, names)

        if not strips:
            notices.add("SURFACE", f"{s.name!r}: no strips (every interval has Nspan 0): nothing to map", s.line)
            _controls_lost(notices, s, "which has no strips")
            continue
        for sec in s.sections:
            if not -90.0 < sec.ainc + s.angle < 90.0:
                raise InputError(
                    geom.path,
                    f"line {sec.line}",
                    f"SECTION: Ainc + ANGLE must be within (-90, 90) deg (got {_g(sec.ainc + s.angle)})",
                )
        mirrored = geom.iysym != 0 or s.ydup == 0.0
        if geom.iysym != 0 and s.ydup is not None:
            if s.ydup == 0.0:
                notices.add(
                    "YDUPLICATE",
                    "0 with iYsym != 0: the image coincides with the header's; taken once (AVL 3.32 warns, 3.40 stops)",
                    s.ydup_line,
                )
        where = f"AVL SURFACE {s.name!r} (line {s.line})"
        if s.nspan > 0:
            where += f": {s.nspan} strips over the surface, Sspace {_g(s.sspace)} (the SECTIONs' Nspan ignored)"
        else:
            where += ": each SECTION's Nspan and Sspace"
        if s.nowake is not None:
            notices.add(
                "NOWAKE",
                f"{s.name!r}: AVL sheds no wake from it (no Kutta condition, no net lift); a lifting line needs one: "
                "left out of the specimen",
                s.nowake,
            )
            _controls_lost(notices, s, "left out (NOWAKE)")
            continue
        ar = _low_aspect(strips, mirrored or (s.ydup is not None))
        if ar < LOW_ASPECT and opts.low_aspect == "keep":
            notices.add(
                "SURFACE",
                f"{s.name!r}: aspect ratio {ar:.3g}, below {LOW_ASPECT:g}: kept a lifting surface (its lift and "
                "carry-over within a few % of a vortex lattice's), but with its lift at its quarter chord, aft "
                "of a lattice's nearer the leading edge: Cm is off (docs/notes/avl.md; --low-aspect body|drop)",
                s.line,
            )
        if ar < LOW_ASPECT and opts.low_aspect != "keep":
            if opts.low_aspect == "drop":
                notices.add(
                    "SURFACE",
                    f"{s.name!r}: aspect ratio {ar:.3g}, below {LOW_ASPECT:g}: left out (--low-aspect drop)",
                    s.line,
                )
                _controls_lost(notices, s, "left out (--low-aspect drop)")
                continue
            copies = [strips] if not (s.ydup not in (None, 0.0)) else [strips, _reflected(strips, s.ydup)]
            for k, cs in enumerate(copies):
                b = _plate_body(cs, geom, scale, mirrored, s.name + (" (YDUP)" if k else ""))
                b["comment"] = (
                    f"{where}; aspect ratio {ar:.3g}: a slender body of radius half the plate's width "
                    "(slender-wing theory, R. T. Jones, NACA TR 835)"
                )
                bodies.append(b)
            notices.add(
                "SURFACE",
                f"{s.name!r}: aspect ratio {ar:.3g}, below {LOW_ASPECT:g}, where a lifting line puts its lift too "
                "far aft: a slender body of radius half its width instead (its lift by slender-wing theory, no "
                "interference with the surfaces; as a body of revolution it also takes a side force; "
                "--low-aspect keep|drop)",
                s.line,
            )
            _controls_lost(notices, s, "made a slender body (--low-aspect body)")
            continue
        copies: list[tuple[list[_Strip], str, str]] = []
        if mirrored:
            ys = [y for st in strips for y in (st.e0[1], st.e1[1])]
            if min(ys) < 0.0 < max(ys):
                raise InputError(
                    geom.path,
                    f"line {s.line}",
                    f"SURFACE: {s.name!r} crosses y = 0, the plane of its mirror image "
                    f"({'iYsym' if geom.iysym else 'YDUPLICATE 0'}): give one side only",
                )
            if max(ys) == 0.0 and min(ys) == 0.0:
                notices.add(
                    "YDUPLICATE",
                    f"{s.name!r} lies in y = 0, where its mirror image coincides with it: taken once",
                    s.ydup_line or s.line,
                )
                copies.append((strips, "single", where))
            elif max(ys) <= 0.0:
                copies.append((_reflected(strips, 0.0), "mirrored", where + " (the left side given: its image)"))
            else:
                copies.append((strips, "mirrored", where))
            if geom.iysym != 0 and s.ydup not in (None, 0.0):
                copies.append((_reflected(strips, s.ydup), "mirrored", where + f", its image about y = {_g(s.ydup)}"))
        else:
            copies.append((strips, "single", where))
            if s.ydup is not None:
                copies.append(
                    (
                        _reflected(strips, s.ydup),
                        "single",
                        where + f", its image about y = {_g(s.ydup)} (YDUPLICATE, line {s.ydup_line})",
                    )
                )
        for c, (cs, kind, text) in enumerate(copies):
            runs = _runs(cs)
            for r, run in enumerate(runs):
                name = s.name if len(copies) == 1 else f"{s.name}{' (YDUP)' if c else ''}"
                if len(runs) > 1:
                    name = f"{name} {r + 1}"
                kind_r = kind
                piece = _piece(run, geom, scale, kind_r)
                if kind_r == "mirrored":
                    steep = abs(math.cos(math.radians(piece["dihedral_deg"]))) < math.sin(math.radians(STEEP_DEG))
                    if steep and any(st.ainc != 0.0 for st in run):
                        a = _piece(run, geom, scale, "single")
                        b = _piece(_reflected(run, 0.0), geom, scale, "single")
                        pieces.append(
                            (
                                name,
                                a,
                                text + f"; within {STEEP_DEG:g} deg of vertical with incidence: two single surfaces",
                            )
                        )
                        pieces.append((name + " (mirror)", b, text + ": the mirror image"))
                        continue
                secs = f"SECTIONs of lines {s.sections[run[0].k].line} to {s.sections[run[-1].k + 1].line}"
                pieces.append((name, piece, f"{text}; {secs}; {len(run)} strips"))
        ctl = _control_comments(s)
        if ctl:
            pieces[-1] = (pieces[-1][0], pieces[-1][1], pieces[-1][2] + "\n# " + "\n# ".join(ctl))
    done = set()
    for _, piece, _ in pieces:
        for label, message, lines in piece["control_notes"]:
            if (label, message) not in done:
                done.add((label, message))
                notices.add(label, message, lines)
    for b in geom.bodies:
        bodies.extend(_avl_body(b, geom, scale, notices))
    if not pieces:
        raise InputError(
            geom.path,
            "",
            "no lifting surface left to import: every SURFACE is NOWAKE, has no strips (Nspan 0), or is a "
            "low-aspect surface made a body or dropped (--low-aspect)",
        )
    used = set()
    for _, piece, _ in pieces:
        used.update([piece["sections"]] if isinstance(piece["sections"], str) else piece["sections"])
    requests = [r for r in requests if r.name in used]
    for name, path in opts.tables.items():
        if name not in used:
            known = ", ".join(r.name for r in requests)
            raise InputError(
                str(path), "", f"--section {name}=...: no section {name!r} in this import (its sections: {known})"
            )
    # what has no counterpart
    reasons = {
        "Nchord": "the lifting line has one bound vortex per strip: AVL's chordwise paneling (Nchord Cspace) is not "
        "used",
        "COMPONENT": "the specimen has no component index (AVL uses it for its vortex core only)",
        "NOALBE": "every surface of the specimen sees the rig's alpha, beta and rates",
        "NOLOAD": "every surface's loads count in the totals",
        "CDCL": "the profile drag comes from the section tables",
        "CLAF": "the lift slope comes from the section table built for the airfoil (--airfoils thin applies CLAF)",
        "DESIGN": "AVL's design variables are 0 unless a run sets them: no change to Ainc",
    }
    for kw, lines in unmapped.items():
        notices.add(kw, f"not mapped: {reasons[kw]}", lines)
    hl = geom.header_lines
    if geom.mach != 0:
        notices.add(
            "Mach",
            f"{_g(geom.mach)}: not mapped: the model is incompressible (AVL applies Prandtl-Glauert)",
            hl.get("Mach"),
        )
    if geom.cdp != 0:
        notices.add("CDp", "not mapped: no profile drag is added to the totals besides the sections'", hl.get("CDp"))
    if geom.izsym != 0:
        notices.add(
            "iZsym",
            f"{geom.izsym}: not mapped: the ground or wall image at Z = {_g(geom.zsym)} is not modelled",
            hl.get("iYsym iZsym Zsym"),
        )
    if geom.iysym != 0:
        notices.add(
            "iYsym",
            f"{geom.iysym}: the surfaces are mirrored as geometry; the flow is not assumed "
            f"{'symmetric' if geom.iysym > 0 else 'antisymmetric'}",
            hl.get("iYsym iZsym Zsym"),
        )
    length_unit = "ft" if opts.units == "ft-slug-s" else "m"
    head = [
        f"# Imported from the AVL geometry file {geom.path} by `tunnel import avl`"
        f"{(' (tunnel ' + version + ')') if version else ''}.",
        f"# AVL title: {geom.title}",
        f"# Lengths: AVL's numbers x {_g(scale)} = {length_unit} ({opts.length_source}; --units {opts.units}).",
        "# Axes: AVL's (X aft, Y right, Z up) -> body axes (x forward, y right, z down) with the origin at",
        f"# AVL's Xref = {_g(geom.ref[0])}, Zref = {_g(geom.ref[2])}: x = Xref - X, y = Y, z = Zref - Z.",
        "# Panels: AVL's own strips (count, spacing and snapping to the sections over each surface), one panel",
        "# per strip, chord and incidence as AVL interpolates them at each panel's mid-span, the airfoil of the",
        "# nearer SECTION; one specimen surface per straight piece of the quarter-chord line",
        '# (docs/theory.md section 11, "Importing AVL geometry").',
    ]
    if opts.airfoils == "thin":
        head.append(
            "# Sections: thin-airfoil tables (lift slope 2 pi x CLAF, the camber line's zero-lift angle and "
            "moment; an assumed stall)."
        )
    else:
        head.append(
            f"# Sections: built by tunnel.sections.builder (NeuralFoil) at Re {opts.reynolds:.4g} "
            f"({opts.reynolds_source});"
        )
        head.append("# a flat plate (AVL's camber line without an airfoil) is a thin-airfoil table.")
    head.append("# No [mass]: AVL keeps it in a separate .mass file; add one for free flight.")
    notice_lines = notices.lines(geom.path)
    if notice_lines:
        head.append("# Notices:")
        head += [f"#   {n.split(': ', 1)[1]}" for n in notice_lines]
    mc = (0.0, scale * geom.ref[1], 0.0)
    out = head + [
        f"name = {json.dumps(geom.title or Path(geom.path).stem)}",
        f"units = {json.dumps(opts.units)}",
        "",
        "[reference]",
        f"area = {_g(geom.sref * scale**2)}                # AVL Sref",
        f"span = {_g(geom.bref * scale)}                # AVL Bref",
        f"chord = {_g(geom.cref * scale)}               # AVL Cref",
        f"moment_center = {_vec(mc)}   # AVL Xref Yref Zref",
        "",
    ]
    for r in requests:
        where = opts.tables.get(r.name)
        src = (
            f"from --section {r.name}"
            if where is not None
            else (
                "thin-airfoil table" if opts.airfoils == "thin" or r.airfoil == "flat" else f"at Re {opts.reynolds:.4g}"
            )
        )
        out += [
            f"[sections.{r.name}]",
            f"table = {json.dumps(f'{sections_dir}/{stem}-{r.name}.csv')}   # {r.source}, {src}",
            "",
        ]
    for name, piece, comment in pieces:
        out += ["[[surfaces]]"] + [f"# {line}" for line in comment.split("\n# ")] + [f"name = {json.dumps(name)}"]
        for key in (
            "kind",
            "root_quarter_chord",
            "span",
            "dihedral_deg",
            "incidence_deg",
            "sweep_deg",
            "chords",
            "panel_edges",
            "twist_deg",
            "control_fractions",
            "sections",
        ):
            if key not in piece:
                continue
            out.append(f"{key} = {_value(piece[key])}")
        out.append("")
        for c in piece["controls"]:
            out += [
                "[[surfaces.controls]]",
                f"# AVL CONTROL {c['name']} ({line_list(c['lines'])}): the strips of the intervals it is declared "
                "on at both ends",
                f"name = {json.dumps(c['name'])}",
                f"span_fractions = {_value(c['span_fractions'])}",
                f"chord_fraction = {_g(c['chord_fraction'])}   # 1 - Xhinge",
                f"gain = {_g(c['gain'])}",
            ]
            if "left_gain" in c:
                out.append(f"left_gain = {_g(c['left_gain'])}   # the mirror image's: SgnDup x gain (iYsym: gain)")
            out.append("")
    for b in bodies:
        out += ["[[bodies]]"]
        if "comment" in b:
            out.append(f"# {b['comment']}")
        out += [
            f"name = {json.dumps(b['name'])}",
            f"stations = {_value(b['stations'])}",
            f"radii = {_value(b['radii'])}",
            f"axis = {_value(b['axis'])}",
        ]
        if "crossflow_cd" in b:
            out.append(f"crossflow_cd = {_g(b['crossflow_cd'])}   # a flat plate's normal force (NASA CP-2230)")
        out += [
            "",
        ]
    return "\n".join(out), requests, notices


def _value(v) -> str:
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(json.dumps(x) if isinstance(x, str) else _g(x) for x in v) + "]"
    if isinstance(v, int):
        return str(v)
    return _g(v)
