"""The measured 2-D pitch loops of tests/data/dynamic_stall/ and the static polars built from them.

Readers for the three formats there (the Glasgow averaged cycles, the digitised NASA TM-84245
frames, the OSU/OpenFAST time records), the cases of the check (`CASES`: each loop with the
static polar it is run with), and the static polar of a set built by the section builder
(`tunnel.sections.builder.build_from_polar`) from the set's own quasi-static data or its given
polar.  Shared by tests/aero/test_memory2d.py and docs/scripts/memory2d.py; the procedure is
docs/notes/memory2d.md, "The static polar".
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import numpy as np

from tests.conftest import ROOT

DATA = ROOT / "tests" / "data" / "dynamic_stall"

#: Width of the bins the quasi-static upstroke is averaged in before the builder's PCHIP [deg]
#: (the averaged cycles carry about three samples a degree; a bin of one keeps the stall's
#: drop, 1-2 deg wide in these runs, and removes the sample-to-sample scatter that would put
#: spurious maxima, i.e. stall angles, into the attached range).
BIN_DEG = 1.0
#: The attached range at the low end of a symmetric section's quasi-static upstroke, from its
#: lowest angle, in which the straight line that gives the zero-lift angle is fitted [deg].
ATTACHED_FIT_DEG = 5.0


@dataclass(frozen=True)
class MeasuredLoop:
    """One measured pitch run: its cycles, motion and conditions.

    cycles : list of (alpha_deg, cl) arrays, one complete cycle each, in time order
    mean_deg, amplitude_deg, k : the motion alpha = mean + amplitude sin(omega t), k = omega c / 2V
    mach, reynolds : the conditions (NaN where the file does not give them)
    """

    name: str
    airfoil: str
    source: str
    cycles: list
    mean_deg: float
    amplitude_deg: float
    k: float
    mach: float = math.nan
    reynolds: float = math.nan
    cd: tuple = field(default=(), repr=False)  # (alpha_deg, cd) of the first cycle, where given
    cm: tuple = field(default=(), repr=False)  # (alpha_deg, cm) of the first cycle, where given


def _header(path: Path) -> str:
    return "\n".join(line for line in path.read_text().splitlines() if line.startswith("#"))


def _number(text: str, pattern: str) -> float:
    m = re.search(pattern, text)
    return float(m.group(1)) if m else math.nan


def _read(path: Path):
    import pandas as pd

    return pd.read_csv(path, comment="#")


def _sinusoid_fit(phase: np.ndarray, alpha: np.ndarray) -> tuple[float, float]:
    """Mean and amplitude of alpha = a0 + a cos(phase) + b sin(phase), least squares."""
    A = np.stack([np.ones_like(phase), np.cos(phase), np.sin(phase)], axis=1)
    a0, a, b = np.linalg.lstsq(A, alpha, rcond=None)[0]
    return float(a0), float(math.hypot(a, b))


def glasgow(path: Path) -> MeasuredLoop:
    """A Glasgow averaged cycle: cl = cn cos(alpha) + cc sin(alpha) (cc positive towards the
    leading edge), cd = cn sin(alpha) - cc cos(alpha); the motion's mean and amplitude fitted
    to the cycle's angles, k, M and Re from the run header."""
    d = _read(path)
    a = d["alpha_deg"].to_numpy(float)
    r = np.radians(a)
    cn, cc = d["cn"].to_numpy(float), d["cc"].to_numpy(float)
    cl = cn * np.cos(r) + cc * np.sin(r)
    cd = cn * np.sin(r) - cc * np.cos(r)
    head = _header(path)
    mean, amp = _sinusoid_fit(d["cycle_angle"].to_numpy(float), a)
    return MeasuredLoop(
        path.stem,
        "NACA 0012",
        "Glasgow",
        [(a, cl)],
        mean,
        amp,
        _number(head, r"\bk ([0-9.eE+-]+)"),
        _number(head, r"\bM ([0-9.eE+-]+)"),
        _number(head, r"\bRe ([0-9.eE+-]+)"),
        (a, cd),
        (a, d["cm"].to_numpy(float)),
    )


def _digitised(d, coef: str):
    c = d[d.coef == coef]
    return c.alpha_deg.to_numpy(float), c.value.to_numpy(float)


def _closed_nasa_loop(a: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A digitised curve (from its lowest angle up the upstroke, then down the downstroke) as
    one cycle: where the downstroke stops above the lowest angle (the digitiser stopped where
    the two strokes merge) it is continued by the upstroke's points below its last angle."""
    top = int(np.argmax(a))
    up_a, up_v = a[: top + 1], v[: top + 1]
    end = a[-1]
    below = up_a < end - 1e-9
    if top < a.size - 1 and below.any() and end - a[0] > 0.5:
        a = np.concatenate([a, up_a[below][::-1][:-1]])
        v = np.concatenate([v, up_v[below][::-1][:-1]])
    return a, v


def nasa(path: Path) -> MeasuredLoop:
    """A digitised NASA TM-84245 frame: the cl curve as one cycle (`_closed_nasa_loop`), the
    motion, M and k as the frame stores them."""
    d = _read(path)
    head = _header(path)
    a, cl = _closed_nasa_loop(*_digitised(d, "cl"))
    return MeasuredLoop(
        path.stem,
        "NACA 0012",
        "NASA TM-84245",
        [(a, cl)],
        _number(head, r"alpha_0 ([0-9.eE+-]+) deg"),
        _number(head, r"delta_alpha ([0-9.eE+-]+) deg"),
        _number(head, r"\bk ([0-9.eE+-]+)"),
        _number(head, r"\bM ([0-9.eE+-]+)"),
        math.nan,
        _digitised(d, "cd"),
        _digitised(d, "cm"),
    )


def _cycles(a: np.ndarray, v: np.ndarray, mean: float) -> list:
    """The complete cycles of a record in time order: from one upward crossing of the mean
    angle to the next; a record of one cycle (a single crossing) is that cycle."""
    up = np.flatnonzero((a[:-1] < mean) & (a[1:] >= mean)) + 1
    if up.size < 2:
        return [(a, v)]
    return [(a[i:j], v[i:j]) for i, j in zip(up[:-1], up[1:])]


def openfast(path: Path, airfoil: str) -> MeasuredLoop:
    """An OSU or NACA 0015 record of the OpenFAST set: its complete cycles (`_cycles`), the
    driver file's fitted mean and amplitude, k and Re from the header."""
    d = _read(path)
    head = _header(path)
    mean = _number(head, r"mean ([0-9.eE+-]+) deg")
    amp = _number(head, r"amplitude ([0-9.eE+-]+) deg")
    a, cl = d["alpha_deg"].to_numpy(float), d["cl"].to_numpy(float)
    return MeasuredLoop(
        path.stem,
        airfoil,
        "OSU" if "Ohio State" in head else "OpenFAST set",
        _cycles(a, cl, mean),
        mean,
        amp,
        _number(head, r"\bk = (?:omega c / 2V = )?([0-9.]+)"),
        _number(head, r"M ~ ([0-9.]+)"),
        _number(head, r"Re = ([0-9.eE+-]+)"),
    )


# ------------------------------------------------------------------------------- static polars


@dataclass(frozen=True)
class StaticPolar:
    """A set's static polar: the points given to the builder, the built section, where from.

    alpha_deg, cl, cd, cm : the polar passed to `build_from_polar`
    section : the `tunnel.sections.tables.Section` of the built table
    how : one line on how the polar was made
    """

    name: str
    alpha_deg: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    section: object
    how: str

    def static_curve(self, lo: float = -30.0, hi: float = 40.0, step: float = 0.05):
        """(alpha_deg, cl) of the built section on a fine grid, for `tunnel.results.reduction.stall_loop`."""
        a = np.arange(lo, hi + 0.5 * step, step)
        return a, np.asarray(self.section.evaluate(np.radians(a))[0])


def _upstroke(a: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The samples from the lowest angle to the highest, in time order (cyclically)."""
    n = a.size
    i0, i1 = int(np.argmin(a)), int(np.argmax(a))
    idx = (i0 + np.arange((i1 - i0) % n + 1)) % n
    return a[idx], v[idx]


def _bins(a: np.ndarray, v: np.ndarray, width: float = BIN_DEG) -> tuple[np.ndarray, np.ndarray]:
    """Means of the angles and values in bins of ``width`` degrees on whole multiples of it."""
    k = np.floor(a / width).astype(int)
    keys = np.unique(k)
    return np.array([a[k == j].mean() for j in keys]), np.array([v[k == j].mean() for j in keys])


def _at(curve, alpha: np.ndarray, default: float) -> np.ndarray:
    """A measured (alpha, value) curve's upstroke interpolated at ``alpha`` (``default``
    where there is none)."""
    if not curve or len(curve[0]) < 2:
        return np.full(alpha.shape, default)
    a, v = _upstroke(np.asarray(curve[0], float), np.asarray(curve[1], float))
    order = np.argsort(a)
    return np.interp(alpha, a[order], v[order])


def _mirrored(a, cl, cd, cm):
    """A symmetric section's polar from one side: the zero-lift angle a0 (and cm there) of a
    straight line through the attached low end (`ATTACHED_FIT_DEG`), then cl and cm odd and cd
    even about it."""
    low = a <= a.min() + ATTACHED_FIT_DEG
    slope, icpt = np.polyfit(a[low], cl[low], 1)
    a0 = -icpt / slope
    cm0 = float(np.polyval(np.polyfit(a[low], cm[low], 1), a0))
    keep = a > a0 + 0.25  # the mirrored points must not cross each other
    a, cl, cd, cm = a[keep], cl[keep], cd[keep], cm[keep]
    return (
        np.concatenate([2 * a0 - a[::-1], a]),
        np.concatenate([-cl[::-1], cl]),
        np.concatenate([cd[::-1], cd]),
        np.concatenate([2 * cm0 - cm[::-1], cm]),
        float(a0),
    )


def _build(name: str, a, cl, cd, cm, how: str) -> StaticPolar:
    from tunnel.sections.builder import build_from_polar
    from tunnel.sections.files import section_from_table

    cd = np.maximum(cd, 0.0)  # a pressure drag a little below zero is the data's scatter
    table = build_from_polar(a, cl, cd, cm, title=f"static polar of {name}", polar_source=how)
    return StaticPolar(name, a, cl, cd, cm, section_from_table(table, table.header_lines, name), how)


def quasi_static_polar(name: str, loops: list, symmetric: bool = True) -> StaticPolar:
    """The static polar of a set from its quasi-static run(s) (`MeasuredLoop` s, lowest angles
    first): each run's upstroke (from its lowest angle to its highest, the branch a static
    sweep up through the stall follows), the runs joined where the next one passes the highest
    angle of those before it, averaged in `BIN_DEG` bins, cd and cm of the same upstroke where
    the file gives them; a symmetric section's polar mirrored about its measured zero-lift
    angle (`_mirrored`).  Then `build_from_polar`."""
    parts_a, parts = [], []
    top = -math.inf
    for loop in loops:
        a, cl = _upstroke(*loop.cycles[0])
        keep = a > top
        cd = _at(loop.cd, a, 0.01)
        cm = _at(loop.cm, a, 0.0)
        parts_a.append(a[keep])
        parts.append((cl[keep], cd[keep], cm[keep]))
        top = max(top, float(a.max()))
    a = np.concatenate(parts_a)
    cols = [np.concatenate([p[i] for p in parts]) for i in range(3)]
    ba, bcl = _bins(a, cols[0])
    bcd, bcm = _bins(a, cols[1])[1], _bins(a, cols[2])[1]
    runs = " + ".join(lp.name for lp in loops)
    how = f"upstroke of {runs}, {BIN_DEG:g}-deg bin means"
    if symmetric:
        ba, bcl, bcd, bcm, a0 = _mirrored(ba, bcl, bcd, bcm)
        how += f", mirrored about the measured zero-lift angle {a0:.3f} deg (symmetric section)"
    return _build(name, ba, bcl, bcd, bcm, how)


def given_polar(path: Path, lo: float, hi: float) -> StaticPolar:
    """A set's given static polar (an AeroDyn table of the OpenFAST set), its rows in
    ``lo``..``hi`` deg (where the table holds data rather than its extension)."""
    d = _read(path)
    a = d["alpha_deg"].to_numpy(float)
    keep = (a >= lo) & (a <= hi)
    cols = [d[k].to_numpy(float)[keep] for k in ("cl", "cd", "cm")]
    return _build(path.stem, a[keep], *cols, f"{path.name}, rows {lo:g}..{hi:g} deg")


# ------------------------------------------------------------------------------------ the cases


@dataclass(frozen=True)
class Case:
    """One measured loop and the static polar it is run with."""

    set: str
    loop: MeasuredLoop
    polar: StaticPolar
    note: str = ""


def _files(pattern: str) -> list[Path]:
    return sorted(DATA.glob(pattern))


GLASGOW_SETS = {"Glasgow NACA 0012, 10 +- 10 deg": "m10", "Glasgow NACA 0012, 15 +- 10 deg": "m15"}
NASA_SETS = {
    "NASA TM-84245 NACA 0012, 15 +- 10 deg, M 0.29": ((9210, 9213, 9214, 9217, 9218), (9210,)),
    "NASA TM-84245 NACA 0012, 10 +- 10 deg, M 0.30": ((9221, 9222, 9223, 9302, 9307), (9221,)),
    "NASA TM-84245 NACA 0012, 15 +- 10 deg, M 0.07-0.18": ((8114, 8116, 8118, 8214, 8220, 8222), (13021, 13107)),
}
#: name -> (loop files, polar file, its rows lo..hi [deg], airfoil)
OPENFAST_SETS = {
    "OSU S809, 20 +- 10 deg, Re 1e6": ("s809_m20_a10_k*_re1e6", "s809_static_re1e6.csv", -20.1, 40.0, "S809"),
    "OSU LS(1)-0417MOD, 14 +- 10 deg, Re 1e6": (
        "ls0417mod_m14_a10_k053_re1e6",
        "ls0417mod_static_re1e6.csv",
        -20.1,
        40.0,
        "LS(1)-0417MOD",
    ),
    "OSU LS(1)-0417MOD, 14 +- 10 deg, Re 1.5e6": (
        "ls0417mod_m14_a10_k036_re15e5",
        "ls0417mod_static_re15e5.csv",
        -20.1,
        40.0,
        "LS(1)-0417MOD",
    ),
    "NACA 0015, k 0.077": ("naca0015_m*_a10_k077", "naca0015_static_used.csv", -30.0, 40.0, "NACA 0015"),
}
SET_NAMES = (*GLASGOW_SETS, *NASA_SETS, *OPENFAST_SETS)


def _nasa_frame(frame: int) -> MeasuredLoop:
    return nasa(DATA / f"nasa_tm84245_naca0012_frame{frame}.csv")


@cache
def load_set(name: str) -> list:
    """The `Case` s of set ``name`` (one of `SET_NAMES`), k increasing (the quasi-static run
    first where it is one of the set's runs)."""
    if name in GLASGOW_SETS:
        series = GLASGOW_SETS[name]
        loops = sorted((glasgow(p) for p in _files(f"glasgow_naca0012_{series}_a10_k*.csv")), key=lambda lp: lp.k)
        polar = quasi_static_polar(f"glasgow_{series}", [loops[0]])
        return [Case(name, lp, polar) for lp in loops]
    if name in NASA_SETS:
        frames, qs = NASA_SETS[name]
        loops = [_nasa_frame(f) for f in frames]
        polar = quasi_static_polar(f"nasa_{'_'.join(map(str, qs))}", [_nasa_frame(f) for f in qs])
        loops.sort(key=lambda lp: (lp.mach, lp.k) if len(qs) > 1 else lp.k)
        out = []
        for lp in loops:
            note = ""
            if len(qs) > 1 and abs(lp.mach - 0.11) > 0.01:
                note = f"polar at M 0.11, loop at M {lp.mach:g}"
            out.append(Case(name, lp, polar, note))
        return out
    stem, polar_file, lo, hi, airfoil = OPENFAST_SETS[name]
    polar = given_polar(DATA / polar_file, lo, hi)
    loops = sorted((openfast(p, airfoil) for p in _files(stem + ".csv")), key=lambda lp: (round(lp.mean_deg), lp.k))
    note = "polar at Re 0.3e6 (a model input), loops at 1.48e6" if airfoil == "NACA 0015" else ""
    return [Case(name, lp, polar, note) for lp in loops]


def sets() -> dict:
    """set name -> list of `Case` (`load_set` of every one of `SET_NAMES`)."""
    return {name: load_set(name) for name in SET_NAMES}
