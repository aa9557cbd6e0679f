"""AVL geometry files read as AVL reads them.

`parse_avl` reads the keyword file of Drela & Youngren's AVL (3.3x-3.4x) by the rules of AVL's
own reader (``ainput.f`` INPUT and RDLINE, ``userio.f`` GETFLT; docs/theory.md section 11
states them with the mapping onto a specimen).  It returns an `AvlGeometry`: the header, the
surfaces with their sections, airfoils, controls and design variables, the bodies, and the
notices AVL itself would print (an ignored line, a misplaced keyword) beside what the
import cannot carry over.  What AVL refuses is one `tunnel.io.toml.InputError` naming the
file, the line and the keyword::

    wing.avl: line 14: SECTION: expected at least 5 numbers Xle Yle Zle Chord Ainc (got 4)

Lexical rules (AVL's)
---------------------
* A line with ``#`` or ``!`` in column 1, and a line of blanks, is skipped.  Leading blanks
  are stripped; an inline ``!`` ends the line.  An indented ``#`` or ``!`` line is not a
  comment: where a keyword is expected it is ignored, where data is expected it is a read
  error.
* A keyword is the first four characters of the stripped line, upper-cased (``sectionXYZ``
  is SECTION; ``SUR`` is no keyword).  An unknown keyword's line is ignored, and a line
  ``EOF`` ends the input.
* Numbers are read in two ways.  *List-directed* lines (the header, YDUPLICATE, SCALE,
  TRANSLATE, ANGLE, COMPONENT, BODY's ``Nbody Bspace``, CLAF, CDCL, the NACA digits) read
  exactly the values needed, separated by blanks, tabs or commas, and ignore the rest of
  the line; a ``/`` ends the values (the rest are 0, as are empty values between commas).
  *Counted* lines (SURFACE's ``Nchord Cspace [Nspan Sspace]``, SECTION, BSEC, CONTROL,
  DESIGN, AIRFOIL coordinates) count the words separated by blanks or commas (a tab does
  not separate) and read as many numbers as there are words, up to the line's maximum: a
  word after fewer numbers than the maximum is a read error.  Counts are ``int(x + 0.001)``.
* Integers (iYsym, iZsym, COMPONENT, Nbody, the NACA digits) must be written as integers.

Where AVL 3.32 and 3.40 differ (an airfoil's X1 X2 on the keyword line or the data line, the
AIRFOIL header line, AFILE names followed by numbers, the 5-digit NACA codes), the reader
takes the 3.40 reading and accepts the 3.32 form, with a notice.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from tunnel.io.toml import InputError
from tunnel.sections.textfile import read_input

__all__ = [
    "AvlAirfoil",
    "AvlBody",
    "AvlControl",
    "AvlDesign",
    "AvlGeometry",
    "AvlSection",
    "AvlSurface",
    "Notices",
    "TableRequest",
    "line_list",
    "parse_avl",
]

#: AVL keywords by their first four letters -> the name used in messages.
KEYWORDS = {
    "SURF": "SURFACE",
    "BODY": "BODY",
    "COMP": "COMPONENT",
    "INDE": "INDEX",
    "YDUP": "YDUPLICATE",
    "SCAL": "SCALE",
    "TRAN": "TRANSLATE",
    "ANGL": "ANGLE",
    "AINC": "ANGLE",
    "NOWA": "NOWAKE",
    "NOAL": "NOALBE",
    "NOLO": "NOLOAD",
    "SECT": "SECTION",
    "BSEC": "BSEC",
    "NACA": "NACA",
    "AIRF": "AIRFOIL",
    "AFIL": "AFILE",
    "BFIL": "BFILE",
    "CDCL": "CDCL",
    "CLAF": "CLAF",
    "CONT": "CONTROL",
    "DESI": "DESIGN",
}

#: AVL's line buffer [3.40] and the part of it its counted-number reader looks at.
LINE_LENGTH = 256
COUNTED_LENGTH = 128


# --------------------------------------------------------------------------- data


@dataclass
class AvlAirfoil:
    """A section's camber line as AVL takes it.

    ``kind``: ``"naca"`` (``naca`` the 4-digit designation as a string, ``"0012"``),
    ``"file"`` (``path`` the coordinate file found, ``written`` the name as the file wrote
    it), ``"inline"`` (``coordinates``, AIRFOIL's x/c z/c pairs) or ``"flat"`` (a flat plate:
    AVL's camber line where the file names none, or an AFILE that is not found).  ``x1x2``
    is the chord range AVL stretches onto the whole chord; ``line`` the keyword's line.
    """

    kind: str
    line: int
    naca: str | None = None
    path: Path | None = None
    written: str = ""
    coordinates: tuple = ()
    x1x2: tuple[float, float] = (0.0, 1.0)


@dataclass
class AvlControl:
    """A CONTROL line: name, gain [deg per unit control], Xhinge [x/c; < 0 a leading-edge
    surface], hinge vector (AVL axes; (0, 0, 0): the line through the hinge points), SgnDup
    (the sign on the YDUPLICATE image), how many numbers the line gave, its line."""

    name: str
    gain: float
    xhinge: float
    hinge: tuple[float, float, float]
    sgndup: float
    given: int
    line: int


@dataclass
class AvlDesign:
    """A DESIGN line: the variable's name and its weight on Ainc [deg per unit]."""

    name: str
    weight: float
    line: int


@dataclass
class AvlSection:
    """A SECTION line and its section keywords.  Lengths as written (before SCALE and
    TRANSLATE), Ainc [deg]; ``nspan``/``sspace`` are 0 where the line gives fewer than 7
    numbers."""

    line: int
    xle: float
    yle: float
    zle: float
    chord: float
    ainc: float
    nspan: int = 0
    sspace: float = 0.0
    given: int = 5
    airfoil: AvlAirfoil | None = None
    claf: float = 1.0
    claf_line: int | None = None
    cdcl: tuple | None = None
    controls: list[AvlControl] = field(default_factory=list)
    designs: list[AvlDesign] = field(default_factory=list)


@dataclass
class AvlSurface:
    """A SURFACE block.  ``nspan`` 0: the sections' own Nspan and Sspace apply (AVL's
    per-section mode); ``nspan`` > 0: the surface's total, distributed by ``sspace``."""

    line: int
    name: str
    nchord: int
    cspace: float
    nspan: int = 0
    sspace: float = 0.0
    given: int = 2
    numbers_line: int = 0
    component: int | None = None
    ydup: float | None = None
    ydup_line: int | None = None
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    translate: tuple[float, float, float] = (0.0, 0.0, 0.0)
    angle: float = 0.0
    nowake: int | None = None
    noalbe: int | None = None
    noload: int | None = None
    cdcl: tuple | None = None
    sections: list[AvlSection] = field(default_factory=list)


@dataclass
class AvlBody:
    """A BODY block: ``nbody`` nodes' worth of spacing ``bspace``, and its side-view file."""

    line: int
    name: str
    nbody: int
    bspace: float
    ydup: float | None = None
    ydup_line: int | None = None
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    translate: tuple[float, float, float] = (0.0, 0.0, 0.0)
    bfile: Path | None = None
    bfile_written: str = ""
    bfile_line: int | None = None


def line_list(lines: list[int], limit: int = 6) -> str:
    """``"line 5"``, ``"lines 3, 5 and 9"``, ``"lines 1, 2, 3, 4, 5, 6 and 4 more"``."""
    lines = sorted(set(lines))
    if len(lines) == 1:
        return f"line {lines[0]}"
    shown = [str(n) for n in lines[:limit]]
    if len(lines) > limit:
        return f"lines {', '.join(shown)} and {len(lines) - limit} more"
    return f"lines {', '.join(shown[:-1])} and {shown[-1]}"


class Notices:
    """One-line notices, each a label and a message with the lines it concerns.

    The same label and message on several lines is one notice listing the lines.
    """

    def __init__(self) -> None:
        self._items: dict[tuple[str, str], list[int]] = {}

    def add(self, label: str, message: str, line: int | list[int] | None = None) -> None:
        """Add a notice; ``line`` one line, several, or None (the whole file)."""
        where = self._items.setdefault((label, message), [])
        if isinstance(line, int):
            where.append(line)
        elif line is not None:
            where.extend(line)

    def __len__(self) -> int:
        return len(self._items)

    def labels(self) -> list[str]:
        return [label for label, _ in self._items]

    def lines(self, file: str) -> list[str]:
        """Every notice as ``<file>: line(s) ...: LABEL: message``."""
        out = []
        for (label, message), where in self._items.items():
            prefix = f"{file}: {line_list(where)}: " if where else f"{file}: "
            out.append(f"{prefix}{label}: {message}")
        return out


@dataclass
class AvlGeometry:
    """Everything an AVL geometry file says, as AVL reads it (lengths as written)."""

    path: str
    title: str
    mach: float
    iysym: int
    izsym: int
    zsym: float
    sref: float
    cref: float
    bref: float
    ref: tuple[float, float, float]
    cdp: float
    surfaces: list[AvlSurface]
    bodies: list[AvlBody]
    notices: Notices
    header_lines: dict[str, int] = field(default_factory=dict)


@dataclass(frozen=True)
class TableRequest:
    """One section table to build: ``name`` in the specimen, the airfoil as the section builder
    takes it (a NACA designation or a coordinate file; ``""`` for inline coordinates, whose
    ``dat_text`` is written beside the table), where it comes from, and the camber line
    (``coordinates``) from which the thin-airfoil table is built."""

    name: str
    airfoil: str
    source: str
    dat_text: str | None = None
    coordinates: tuple = ()
    inverted: bool = False
    claf: float = 1.0


# --------------------------------------------------------------------------- lexical layer

_REAL = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eEdDqQ][+-]?\d+|[+-]\d+)?")
_INT = re.compile(r"[+-]?\d+")


def _real(token: str) -> float | None:
    """A Fortran real, or None."""
    if not _REAL.fullmatch(token):
        return None
    t = token.replace("d", "e").replace("D", "e").replace("q", "e").replace("Q", "e")
    if "e" not in t and "E" not in t:
        m = re.fullmatch(r"([+-]?(?:\d+\.?\d*|\.\d+))([+-]\d+)", t)
        if m:
            t = f"{m.group(1)}e{m.group(2)}"
    return float(t)


def _ld_tokens(text: str) -> list[str | None]:
    """The values of a list-directed record: separated by blanks, tabs or a comma; an empty
    value between commas is None; a ``/`` ends the record."""
    tokens: list[str | None] = []
    seen = False  # a value since the last comma
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c in " \t":
            i += 1
        elif c == ",":
            if not seen:
                tokens.append(None)
            seen = False
            i += 1
        elif c == "/":
            tokens.append("/")
            break
        else:
            j = i
            while j < n and text[j] not in " \t,/":
                j += 1
            tokens.append(text[i:j])
            seen = True
            i = j
    return tokens


def _gf_count(text: str) -> int:
    """How many numbers AVL's GETFLT sees on a line: words split on blanks and commas (a comma
    not ending a word counts as one), in the first 128 characters, up to a ``!``."""
    rec = text[:COUNTED_LENGTH].split("!", 1)[0]
    count, k, n = 0, 0, len(rec)
    while k < n:
        c = rec[k]
        if c == " ":
            k += 1
        elif c == ",":
            count += 1
            k += 1
        else:
            count += 1
            j = k
            while j < n and rec[j] not in " ,":
                j += 1
            k = j + 1  # the blank or comma that ends the word is used up
    return count


class _Lines:
    """The significant lines of the file (AVL's RDLINE) with their numbers."""

    def __init__(self, file: str, text: str):
        self.file = file
        self.items: list[tuple[int, str]] = []
        for n, raw in enumerate(text.splitlines(), start=1):
            raw = raw[:LINE_LENGTH]
            if raw[:1] in ("#", "!"):
                continue
            if raw.strip(" ") == "":
                continue
            self.items.append((n, raw.lstrip(" ")))
        self.i = 0

    def peek(self) -> tuple[int, str] | None:
        return self.items[self.i] if self.i < len(self.items) else None

    def take(self, keyword: str, what: str, after: int) -> tuple[int, str]:
        item = self.peek()
        if item is None:
            raise InputError(self.file, f"line {after}", f"{keyword}: missing {what} (end of file)")
        self.i += 1
        return item

    @staticmethod
    def cut(text: str) -> str:
        """The line up to an inline ``!``."""
        return text.split("!", 1)[0]


def _describe(names: tuple[str, ...]) -> str:
    return " ".join(names)


def _ld(file: str, line: int, keyword: str, text: str, kinds: str, names: tuple[str, ...]) -> list[float]:
    """Read ``len(kinds)`` values list-directed (``kinds``: ``r`` real, ``i`` integer)."""
    tokens = _ld_tokens(_Lines.cut(text))
    values: list[float] = []
    for k, kind in enumerate(kinds):
        if k >= len(tokens):
            raise InputError(
                file,
                f"line {line}",
                f"{keyword}: expected {len(kinds)} number{'s' if len(kinds) > 1 else ''} {_describe(names)} "
                f"(got {len(values)})",
            )
        t = tokens[k]
        if t == "/":  # the record ends: the rest keep AVL's initial value, 0
            values += [0.0] * (len(kinds) - k)
            break
        if t is None:
            values.append(0.0)
            continue
        if kind == "i":
            if not _INT.fullmatch(t):
                raise InputError(
                    file, f"line {line}", f"{keyword}: {names[k]}: expected a whole number as AVL reads it (got {t!r})"
                )
            values.append(float(int(t)))
            continue
        v = _real(t)
        if v is None:
            if t.lower().lstrip("+-") in ("nan", "inf", "infinity"):
                raise InputError(file, f"line {line}", f"{keyword}: {names[k]}: finite numbers only (got {t!r})")
            raise InputError(file, f"line {line}", f"{keyword}: {names[k]}: expected a number (got {t!r})")
        if not math.isfinite(v):
            raise InputError(file, f"line {line}", f"{keyword}: {names[k]}: finite numbers only (got {t!r})")
        values.append(v)
    return values


def _gf(file: str, line: int, keyword: str, text: str, maximum: int, names: tuple[str, ...]) -> list[float]:
    """Read up to ``maximum`` numbers as AVL's GETFLT does: as many as the line has words."""
    count = min(_gf_count(text), maximum)
    if count == 0:
        return []
    rec = text[:COUNTED_LENGTH].split("!", 1)[0]
    tokens = _ld_tokens(rec)
    values: list[float] = []
    for k in range(count):
        if k >= len(tokens):
            raise InputError(
                file,
                f"line {line}",
                f"{keyword}: a tab is no separator here, or a comma stands alone: AVL counts {count} numbers "
                f"on this line and finds {len(values)}",
            )
        t = tokens[k]
        if t == "/":
            values += [0.0] * (count - k)
            break
        if t is None:
            values.append(0.0)
            continue
        v = _real(t)
        if v is None:
            name = names[k] if k < len(names) else "a number"
            extra = ""
            if k >= 1 and "\t" not in t:
                extra = (
                    f" (AVL reads as many numbers as the line has words, up to {maximum}: "
                    "words after fewer numbers need a '!' before them)"
                )
            raise InputError(file, f"line {line}", f"{keyword}: {name}: expected a number (got {t!r}){extra}")
        if not math.isfinite(v):
            raise InputError(file, f"line {line}", f"{keyword}: finite numbers only (got {t!r})")
        values.append(v)
    return values


def _pair(text: str) -> tuple[float, float] | None:
    """An AIRFOIL coordinate line as AVL reads it (counted, two numbers), or None."""
    if _gf_count(text) < 2:
        return None
    try:
        v = _gf("", 0, "AIRFOIL", text, 2, ("x/c", "z/c"))
    except InputError:
        return None
    return (v[0], v[1]) if len(v) == 2 else None


def _count(x: float) -> int:
    """AVL's INT(x + 0.001)."""
    return int(math.floor(x + 0.001)) if x >= 0 else -int(math.floor(-x - 0.001))


def _keyword(text: str) -> str:
    """The first four characters, upper-cased and blank-padded (AVL's KEYWD)."""
    return (text[:4] + "    ")[:4].upper()


def _read_text(file: str, p: Path) -> str:
    if p.is_dir():
        raise InputError(file, "", "is a directory, not an AVL file")
    try:  # bounded: not a device, a FIFO or a file over 64 MiB
        data = read_input(p)
    except FileNotFoundError:
        raise InputError(file, "", "no such file") from None
    except OSError as exc:
        raise InputError(file, "", f"cannot read: {exc.strerror or type(exc).__name__}") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        try:
            return data.decode("latin-1") if b"\x00" not in data else ""
        except UnicodeDecodeError:  # pragma: no cover - latin-1 decodes every byte
            return ""


# --------------------------------------------------------------------------- airfoils


def _resolve(name: str, base: Path) -> Path | None:
    """A file named in the AVL file: relative to the AVL file's directory, else to the working
    directory (where AVL itself looks)."""
    p = Path(name)
    if p.is_absolute():
        return p if p.is_file() else None
    for root in (base, Path.cwd()):
        q = root / p
        if q.is_file():
            return q
    return None


def _afile_name(data: str) -> tuple[str, str]:
    """The file name of an AFILE/BFILE data line (3.40: inside double quotes, else the whole
    line) and what follows a closing quote."""
    text = data.strip()
    if text.startswith('"'):
        end = text.find('"', 1)
        if end > 0:
            return text[1:end], text[end + 1 :].strip()
        return text[1:].strip(), ""
    return text, ""


def _x1x2(values: list[float]) -> tuple[float, float]:
    """AVL 3.40's keyword-line X1 X2: two numbers clamped to 0..1, else the whole chord."""
    if len(values) != 2:
        return (0.0, 1.0)
    return (min(max(values[0], 0.0), 1.0), min(max(values[1], 0.0), 1.0))


def _keyword_numbers(text: str) -> list[float]:
    """The numbers after a keyword on its own line (AVL 3.40's X1 X2), or [] if not two numbers."""
    rest = _Lines.cut(text)[4:]
    rest = re.sub(r"^\S*", "", rest, count=1)  # the rest of the keyword word
    words = [w for w in re.split(r"[ ,]+", rest.strip()) if w]
    vals = [_real(w) for w in words[:2]]
    if len(words) >= 2 and all(v is not None and math.isfinite(v) for v in vals):
        return [float(v) for v in vals]  # type: ignore[arg-type]
    return []


def read_coordinate_file(path: Path) -> bytes:
    """The bytes of an airfoil-format coordinate file (an AFILE, a BFILE).  Raises `InputError`
    (the file, no key) for a file that cannot be read: `tunnel.sections.textfile.read_input`'s
    refusals (not a regular file, over its limit) and the system's."""
    try:
        return read_input(path)
    except OSError as exc:
        raise InputError(os.fspath(path), "", f"cannot read: {exc.strerror or type(exc).__name__}") from None


def read_coordinates(path: Path) -> tuple[str, list[tuple[float, float]]]:
    """`parse_coordinates` of the file ``path`` (`read_coordinate_file`)."""
    return parse_coordinates(read_coordinate_file(path))


def parse_coordinates(data: bytes) -> tuple[str, list[tuple[float, float]]]:
    """An airfoil-format coordinate file's bytes as AVL reads them: a first line with any
    non-numeric character is the name; then x z pairs (blank, comma or tab separated) until a
    line that is not a pair.  Returns the name ("" without one) and the pairs."""
    text = data.decode("utf-8", errors="replace")
    rows = [r for r in text.splitlines() if r.strip()]
    name = ""
    pts: list[tuple[float, float]] = []
    for k, row in enumerate(rows):
        words = [w for w in re.split(r"[ ,\t]+", row.strip()) if w]
        vals = [_real(w) for w in words[:2]]
        if len(words) >= 2 and all(v is not None for v in vals):
            x, z = float(vals[0]), float(vals[1])  # type: ignore[arg-type]
            if math.isfinite(x) and math.isfinite(z):
                pts.append((x, z))
                continue
        if k == 0:
            name = row.strip()
            continue
        if pts:
            break
    return name, pts


# --------------------------------------------------------------------------- the reader


def parse_avl(path: str | os.PathLike) -> AvlGeometry:
    """Read an AVL geometry file by AVL's rules (see the module notes).

    Parameters
    ----------
    path : str or os.PathLike
        The ``.avl`` file; the files it names (AFILE, BFILE) are looked for beside it, then in
        the working directory.

    Returns
    -------
    AvlGeometry
        The header, surfaces, bodies and notices.

    Raises
    ------
    InputError
        What AVL refuses: a read error, a surface with fewer than two sections, a CONTROL
        without a name (one line naming the file, the line and the keyword).
    """
    file = os.fspath(path)
    p = Path(path)
    text = _read_text(file, p)
    base = p.parent
    lines = _Lines(file, text)
    notices = Notices()
    if lines.peek() is None:
        raise InputError(file, "line 1", "header: empty file (no title line)")
    n_title, title = lines.take("header", "the title", 1)
    title = _Lines.cut(title).strip()
    header: dict[str, int] = {"title": n_title}

    def header_line(what: str, kinds: str, names: tuple[str, ...]) -> list[float]:
        prev = lines.items[lines.i - 1][0]
        n, body = lines.take("header", f"the line {what}", prev)
        header[what] = n
        if _keyword(body) in KEYWORDS and _real(body.split()[0]) is None:
            raise InputError(file, f"line {n}", f"header: expected {what}, found the keyword {body.split()[0]!r}")
        return _ld(file, n, "header", body, kinds, names)

    (mach,) = header_line("Mach", "r", ("Mach",))
    iysym, izsym, zsym = header_line("iYsym iZsym Zsym", "iir", ("iYsym", "iZsym", "Zsym"))
    sref, cref, bref = header_line("Sref Cref Bref", "rrr", ("Sref", "Cref", "Bref"))
    ref = tuple(header_line("Xref Yref Zref", "rrr", ("Xref", "Yref", "Zref")))
    n_refs = header["Sref Cref Bref"]
    fixed = []
    for name, v in (("Sref", sref), ("Cref", cref), ("Bref", bref)):
        if not v > 0:
            fixed.append(f"{name} {v:g}")
    if fixed:
        notices.add("header", f"{', '.join(fixed)} taken as 1.0 (AVL takes any value <= 0 as 1)", n_refs)
    sref, cref, bref = (v if v > 0 else 1.0 for v in (sref, cref, bref))
    iysym_i = int(math.copysign(1, iysym)) if iysym != 0 else 0
    izsym_i = int(math.copysign(1, izsym)) if izsym != 0 else 0
    cdp = 0.0
    item = lines.peek()
    if item is not None:
        tokens = _ld_tokens(_Lines.cut(item[1]))
        v = _real(tokens[0]) if tokens and tokens[0] not in (None, "/") else None
        if v is not None and math.isfinite(v):
            cdp = v
            header["CDp"] = item[0]
            lines.i += 1
    geom = AvlGeometry(
        file,
        title,
        mach,
        iysym_i,
        izsym_i,
        zsym,
        sref,
        cref,
        bref,
        (float(ref[0]), float(ref[1]), float(ref[2])),
        cdp,
        [],
        [],
        notices,
        header,
    )
    surface: AvlSurface | None = None
    body: AvlBody | None = None
    section: AvlSection | None = None

    def ignored(n: int, why: str) -> None:
        notices.add("ignored", why, n)

    def misplaced(n: int, kw: str, owner: str) -> None:
        notices.add(
            kw, f"outside a {owner}: ignored, with the lines after it up to the next keyword (AVL: 'Misplaced line')", n
        )

    while (item := lines.peek()) is not None:
        n, body_text = item
        lines.i += 1
        key = _keyword(body_text)
        if key == "EOF ":
            break
        kw = KEYWORDS.get(key)
        if kw is None:
            ignored(n, "not a keyword AVL knows: the line is skipped (AVL: 'Line N ignored')")
            continue
        if kw == "SURFACE":
            m, name = lines.take(kw, "the surface name", n)
            k, data = lines.take(kw, "the line Nchord Cspace [Nspan Sspace]", m)
            vals = _gf(file, k, kw, data, 4, ("Nchord", "Cspace", "Nspan", "Sspace"))
            if len(vals) < 2:
                raise InputError(
                    file,
                    f"line {k}",
                    f"{kw}: expected at least 2 numbers Nchord Cspace [Nspan Sspace] (got {len(vals)})",
                )
            surface = AvlSurface(n, _Lines.cut(name).strip(), _count(vals[0]), vals[1], given=len(vals), numbers_line=k)
            if len(vals) == 4:
                surface.nspan, surface.sspace = _count(vals[2]), vals[3]
                if surface.nspan < 0:
                    raise InputError(file, f"line {k}", f"{kw}: Nspan must be >= 0 (got {vals[2]:g})")
            elif len(vals) == 3:
                notices.add(kw, "3 numbers: AVL drops Nspan without Sspace (give all 4, or 2)", k)
            if surface.nchord < 1:
                raise InputError(file, f"line {k}", f"{kw}: Nchord must be >= 1 (got {vals[0]:g})")
            geom.surfaces.append(surface)
            body, section = None, None
            continue
        if kw == "BODY":
            m, name = lines.take(kw, "the body name", n)
            k, data = lines.take(kw, "the line Nbody Bspace", m)
            nb, bs = _ld(file, k, kw, data, "ir", ("Nbody", "Bspace"))
            body = AvlBody(n, _Lines.cut(name).strip(), int(nb), bs)
            geom.bodies.append(body)
            surface, section = None, None
            continue
        if kw in ("YDUPLICATE", "SCALE", "TRANSLATE", "ANGLE", "COMPONENT", "INDEX"):
            owner = body if body is not None else surface
            if owner is None:
                misplaced(n, kw, "SURFACE or BODY")
                continue
            if kw == "YDUPLICATE":
                m, data = lines.take(kw, "Ydupl", n)
                (ydup,) = _ld(file, m, kw, data, "r", ("Ydupl",))
                owner.ydup, owner.ydup_line = ydup, n
            elif kw in ("SCALE", "TRANSLATE"):
                m, data = lines.take(kw, "three numbers", n)
                names = ("Xscale", "Yscale", "Zscale") if kw == "SCALE" else ("dX", "dY", "dZ")
                vals = _ld(file, m, kw, data, "rrr", names)
                setattr(owner, kw.lower(), (vals[0], vals[1], vals[2]))
            elif kw == "ANGLE":
                m, data = lines.take(kw, "dAinc", n)
                (dainc,) = _ld(file, m, kw, data, "r", ("dAinc",))
                if surface is not None:
                    surface.angle = dainc
                else:
                    notices.add(kw, "in a BODY: AVL reads it and does nothing with it", n)
            else:
                m, data = lines.take(kw, "the component index", n)
                (lcomp,) = _ld(file, m, kw, data, "i", ("Lcomp",))
                if surface is not None:
                    surface.component = int(lcomp)
            continue
        if kw in ("BFILE", "BSEC"):
            if body is None:
                misplaced(n, kw, "BODY")
                continue
            if kw == "BFILE":
                m, data = lines.take(kw, "the body file name", n)
                name, _ = _afile_name(_Lines.cut(data))
                body.bfile_written, body.bfile_line = name, n
                body.bfile = _resolve(name, base)
            else:
                m, data = lines.take(kw, "the line Xsec Ysec Zsec Rsec", n)
                _gf(file, m, kw, data, 5, ("Xsec", "Ysec", "Zsec", "Rsec", "Nsec"))
                notices.add(kw, "AVL reads it and does not use it", n)
            continue
        if surface is None:
            misplaced(n, kw, "SURFACE")
            continue
        # surface keywords
        if kw in ("NOWAKE", "NOALBE", "NOLOAD"):
            setattr(surface, kw.lower(), n)
            continue
        if kw == "SECTION":
            m, data = lines.take(kw, "the line Xle Yle Zle Chord Ainc [Nspan Sspace]", n)
            vals = _gf(file, m, kw, data, 7, ("Xle", "Yle", "Zle", "Chord", "Ainc", "Nspan", "Sspace"))
            if len(vals) < 5:
                raise InputError(
                    file,
                    f"line {m}",
                    f"{kw}: expected at least 5 numbers Xle Yle Zle Chord Ainc [Nspan Sspace] (got {len(vals)})",
                )
            section = AvlSection(m, *vals[:5], given=len(vals), cdcl=surface.cdcl)
            if len(vals) == 7:
                section.nspan, section.sspace = _count(vals[5]), vals[6]
                if section.nspan < 0:
                    raise InputError(file, f"line {m}", f"{kw}: Nspan must be >= 0 (got {vals[5]:g})")
            elif len(vals) == 6:
                notices.add(kw, "6 numbers: AVL drops Nspan without Sspace (give all 7, or 5)", m)
            surface.sections.append(section)
            continue
        if kw == "CDCL" and section is None:  # AVL 3.40: the surface's default polar for its later sections
            m, data = lines.take(kw, "CL1 CD1 CL2 CD2 CL3 CD3", n)
            surface.cdcl = tuple(_ld(file, m, kw, data, "rrrrrr", ("CL1", "CD1", "CL2", "CD2", "CL3", "CD3")))
            continue
        if section is None:
            misplaced(n, kw, "SECTION")
            continue
        # section keywords
        if kw == "NACA":
            x12 = _x1x2(_keyword_numbers(body_text))
            m, data = lines.take(kw, "the 4-digit designation", n)
            tokens = _ld_tokens(_Lines.cut(data))
            digits = tokens[0] if tokens and tokens[0] not in (None, "/") else ""
            if not _INT.fullmatch(digits or ""):
                hint = ""
                if _keyword_numbers(body_text) == [] and re.search(r"\d{4}", body_text):
                    hint = " (the designation goes on the line after NACA; AVL read this line as the digits)"
                raise InputError(
                    file, f"line {m}", f"{kw}: expected the designation's digits (got {data.strip()!r}){hint}"
                )
            code = int(digits)
            if not 0 <= code <= 9999:
                notices.add(
                    kw,
                    f"NACA {digits}: AVL decodes only 4 digits (it reads {code} as a 4-digit code of garbage); "
                    "this import builds the section named",
                    m,
                )
                naca = digits.lstrip("+")
            else:
                naca = f"{code:04d}"
            rest = [t for t in tokens[1:] if t not in (None, "/")]
            if len(rest) >= 2 and all(_real(t) is not None for t in rest[:2]):
                old = (float(_real(rest[0])), float(_real(rest[1])))  # type: ignore[arg-type]
                if old != (0.0, 1.0):
                    notices.add(
                        kw,
                        "numbers after the digits are AVL 3.32's X1 X2; AVL 3.40 reads them on the keyword line "
                        "(NACA X1 X2) and ignores these: taken as 3.32 reads them",
                        m,
                    )
                    x12 = _x1x2(list(old))
            section.airfoil = AvlAirfoil("naca", n, naca=naca, written=digits, x1x2=x12)
            continue
        if kw == "AFILE":
            x12 = _x1x2(_keyword_numbers(body_text))
            m, data = lines.take(kw, "the airfoil file name", n)
            raw = _Lines.cut(data).strip()
            name, after = _afile_name(raw)
            found = _resolve(name, base)
            if found is None and not raw.startswith('"'):
                # AVL 3.32: the first word is the name, the rest X1 X2
                words = raw.split()
                if len(words) == 3 and all(_real(w) is not None for w in words[1:]):
                    q = _resolve(words[0], base)
                    if q is not None:
                        found, name, after = q, words[0], " ".join(words[1:])
            if after:
                ws = after.split()
                if len(ws) >= 2 and all(_real(w) is not None for w in ws[:2]):
                    old = (float(_real(ws[0])), float(_real(ws[1])))  # type: ignore[arg-type]
                    if old != (0.0, 1.0):
                        notices.add(
                            kw,
                            "numbers after the file name are AVL 3.32's X1 X2 (3.40 ignores them, reading X1 X2 on "
                            "the keyword line): taken as 3.32 reads them",
                            m,
                        )
                        x12 = _x1x2(list(old))
            if found is None:
                notices.add(
                    kw,
                    f"no airfoil file {name!r} (beside the AVL file or in the working directory): a flat plate, as "
                    "AVL takes it",
                    m,
                )
                section.airfoil = AvlAirfoil("flat", n, written=name, x1x2=x12)
            else:
                section.airfoil = AvlAirfoil("file", n, path=found, written=name, x1x2=x12)
            continue
        if kw == "AIRFOIL":
            x12 = _x1x2(_keyword_numbers(body_text))
            pts: list[tuple[float, float]] = []
            first = lines.peek()

            if first is not None and _pair(first[1]) is None:
                nxt = lines.items[lines.i + 1] if lines.i + 1 < len(lines.items) else None
                if nxt is not None and _pair(nxt[1]) is not None and _keyword(first[1]) not in KEYWORDS:
                    # AVL 3.32: a header line first (its 2nd and 3rd words X1 X2)
                    words = first[1].split()
                    if len(words) >= 3 and all(_real(w) is not None for w in words[1:3]):
                        x12 = _x1x2([float(_real(words[1])), float(_real(words[2]))])  # type: ignore[arg-type]
                    notices.add(
                        kw,
                        "a header line before the coordinates is AVL 3.32's form (AVL 3.40 would end the list "
                        "there): taken as 3.32 reads it",
                        first[0],
                    )
                    lines.i += 1
            while (it := lines.peek()) is not None:
                pr = _pair(it[1])
                if pr is None:
                    break
                pts.append(pr)
                lines.i += 1
            if len(pts) < 3:
                raise InputError(
                    file,
                    f"line {n}",
                    f"{kw}: expected coordinate lines x/c z/c after the keyword (got {len(pts)}); AVL's spline "
                    "needs a whole airfoil",
                )
            if len(pts) > 300:
                notices.add(kw, f"{len(pts)} points: AVL stops above 300; all are used here", n)
            section.airfoil = AvlAirfoil("inline", n, coordinates=tuple(pts), x1x2=x12)
            continue
        if kw == "CLAF":
            m, data = lines.take(kw, "CLaf", n)
            (claf,) = _ld(file, m, kw, data, "r", ("CLaf",))
            if not 0.0 < claf < 2.0:
                notices.add(kw, f"CLaf {claf:g} outside (0, 2): AVL resets it to 1", m)
                claf = 1.0
            section.claf, section.claf_line = claf, n
            continue
        if kw == "CDCL":
            m, data = lines.take(kw, "CL1 CD1 CL2 CD2 CL3 CD3", n)
            section.cdcl = tuple(_ld(file, m, kw, data, "rrrrrr", ("CL1", "CD1", "CL2", "CD2", "CL3", "CD3")))
            continue
        if kw == "CONTROL":
            m, data = lines.take(kw, "the line name gain Xhinge XYZhvec SgnDup", n)
            text_c = _Lines.cut(data)
            stop = text_c.find(" ")
            name = text_c if stop < 0 else text_c[:stop]
            if not name:
                raise InputError(file, f"line {m}", f"{kw}: no control name (AVL stops)")
            vals = _gf(file, m, kw, text_c[len(name) :], 6, ("gain", "Xhinge", "hx", "hy", "hz", "SgnDup"))
            gain = vals[0] if len(vals) >= 1 else 1.0
            xh = vals[1] if len(vals) >= 2 else 0.0
            hv = (vals[2], vals[3], vals[4]) if len(vals) >= 5 else (0.0, 0.0, 0.0)
            sgn = vals[5] if len(vals) >= 6 else 1.0
            section.controls.append(AvlControl(name, gain, xh, hv, sgn, len(vals), m))
            continue
        if kw == "DESIGN":
            m, data = lines.take(kw, "the line name weight", n)
            text_d = _Lines.cut(data)
            stop = text_d.find(" ")
            name = text_d if stop < 0 else text_d[:stop]
            if not name:
                raise InputError(file, f"line {m}", f"{kw}: no design variable name")
            vals = _gf(file, m, kw, text_d[len(name) :], 1, ("weight",))
            section.designs.append(AvlDesign(name, vals[0] if vals else 1.0, m))
            continue
        misplaced(n, kw, "SURFACE")  # pragma: no cover - every keyword is handled above
    if not geom.surfaces and not geom.bodies:
        raise InputError(file, "", "no SURFACE: nothing to import")
    for s in geom.surfaces:
        if len(s.sections) < 2:
            raise InputError(
                file,
                f"line {s.line}",
                f"SURFACE: {s.name!r} needs at least two SECTIONs (got {len(s.sections)}; AVL stops)",
            )
    return geom
