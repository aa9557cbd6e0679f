"""A table from an airfoil and a Reynolds number through NeuralFoil, with a measured stall
(`build_from_airfoil`): the attached range of NeuralFoil's polar, its stall capped where a
measurement says so (`cap_stall`), extended by `build_from_polar`.  Angles in deg."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from tunnel.sections.builder.polar import POLAR_BLEND_DEG, build_from_polar
from tunnel.sections.builder.table import SectionTable

__all__ = [
    "AIRFOIL_ALPHA_DEG",
    "AIRFOIL_MIN_CONFIDENCE",
    "AIRFOIL_POST_STALL_DEG",
    "airfoil_coordinates",
    "neuralfoil_polar",
    "attached_range",
    "cap_stall",
    "build_from_airfoil",
]

#: NeuralFoil's evaluation grid [deg] and the confidence below which its points are not used.
AIRFOIL_ALPHA_DEG = np.arange(-25.0, 25.01, 0.5)
AIRFOIL_MIN_CONFIDENCE = 0.9
#: Degrees of NeuralFoil's own post-stall kept beyond each cl extreme; 0: Viterna-Corrigan starts at
#: the stall, as Viterna & Corrigan intended (a_s the stall angle), with the polar's zero slope there.
AIRFOIL_POST_STALL_DEG = 0.0


def airfoil_coordinates(airfoil: str) -> tuple[np.ndarray, str]:
    """Coordinates of a named airfoil, or of a coordinate file, and where they come from.

    ``airfoil``: a NACA designation (``"64(2)-415"``, ``"naca642415"``, ``"2412"``), any name
    of the airfoil database shipped with AeroSandbox (UIUC coordinates), or the path of a
    Selig/Lednicer ``.dat`` file.  Returns the (n, 2) coordinates and a one-line source.
    """
    import warnings
    from pathlib import Path

    from tunnel.extras import require

    require("sections", "an airfoil's coordinates (AeroSandbox)")
    import aerosandbox as asb

    path = Path(airfoil)
    if path.suffix.lower() == ".dat" or path.is_file():
        if not path.is_file():
            raise ValueError(f"airfoil: no coordinate file {airfoil!r}")
        af = asb.Airfoil(name=path.stem, coordinates=str(path))
        if af.coordinates is None or len(af.coordinates) < 10:
            raise ValueError(f"airfoil: cannot read coordinates from {airfoil!r}")
        return np.asarray(af.coordinates, dtype=float), f"coordinate file {airfoil}"
    import re

    key = "".join(ch for ch in airfoil.lower() if ch.isalnum())
    digits = key[4:] if key.startswith("naca") else key
    # database files of 6-series sections may drop the subscript: 64(2)-015 is "n64015.dat",
    # accepted only when the file's title line carries the whole designation
    short = "".join(ch for ch in re.sub(r"\(\d\)", "", airfoil.lower()) if ch.isalnum())
    short = short[4:] if short.startswith("naca") else short
    names = ["naca" + digits if digits.isdigit() else key, "n" + digits, key, "n" + short, "naca" + short]
    tried = []
    for name in dict.fromkeys(names):
        tried.append(name)
        db = Path(asb.__file__).parent / "geometry" / "airfoil" / "airfoil_database" / f"{name}.dat"
        title = db.read_text(errors="replace").splitlines()[0].strip() if db.is_file() else ""
        if name.endswith(short) and short != digits and digits not in "".join(ch for ch in title if ch.isdigit()):
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            af = asb.Airfoil(name)
        if af.coordinates is not None and len(af.coordinates) >= 10:
            if db.is_file():
                where = f"AeroSandbox {asb.__version__} airfoil database file {name}.dat ({title!r})"
            else:
                where = f"AeroSandbox {asb.__version__} generated NACA coordinates for {name!r}"
            return np.asarray(af.coordinates, dtype=float), where
    raise ValueError(
        f"airfoil: {airfoil!r} not found (tried {', '.join(tried)} in AeroSandbox's "
        "database and NACA generator); give a .dat coordinate file instead"
    )


def neuralfoil_polar(
    coordinates: np.ndarray,
    reynolds: float,
    *,
    n_crit: float = 9.0,
    xtr_upper: float = 1.0,
    xtr_lower: float = 1.0,
    model_size: str = "xlarge",
    alpha_deg: np.ndarray = AIRFOIL_ALPHA_DEG,
) -> dict:
    """NeuralFoil's cl, cd, cm (c/4) and analysis confidence at ``alpha_deg`` [deg]."""
    from tunnel.extras import require

    require("sections", "a NeuralFoil polar")
    import neuralfoil as nf

    if not reynolds > 0:
        raise ValueError(f"reynolds: must be > 0 (got {reynolds})")
    r = nf.get_aero_from_coordinates(
        np.asarray(coordinates, dtype=float),
        alpha=np.asarray(alpha_deg, float),
        Re=float(reynolds),
        n_crit=float(n_crit),
        xtr_upper=float(xtr_upper),
        xtr_lower=float(xtr_lower),
        model_size=model_size,
    )
    return {
        "alpha_deg": np.asarray(alpha_deg, float),
        "cl": np.asarray(r["CL"], float),
        "cd": np.asarray(r["CD"], float),
        "cm": np.asarray(r["CM"], float),
        "confidence": np.asarray(r["analysis_confidence"], float),
        "version": nf.__version__,
    }


def attached_range(
    polar: Mapping[str, np.ndarray],
    post_stall_deg: float = AIRFOIL_POST_STALL_DEG,
    min_confidence: float = AIRFOIL_MIN_CONFIDENCE,
) -> np.ndarray:
    """Boolean mask of the polar points kept: the contiguous run around zero incidence where the
    confidence is at least ``min_confidence``, cut ``post_stall_deg`` beyond each cl extreme."""
    a, cl, conf = (np.asarray(polar[k], float) for k in ("alpha_deg", "cl", "confidence"))
    i0 = int(np.argmin(np.abs(a)))
    if conf[i0] < min_confidence:
        raise ValueError(f"polar: confidence {conf[i0]:.2f} at zero incidence is below {min_confidence}")
    lo = i0
    while lo > 0 and conf[lo - 1] >= min_confidence:
        lo -= 1
    hi = i0
    while hi < a.size - 1 and conf[hi + 1] >= min_confidence:
        hi += 1
    keep = np.zeros(a.size, bool)
    keep[lo : hi + 1] = True
    i_max = lo + int(np.argmax(cl[lo : hi + 1]))
    i_min = lo + int(np.argmin(cl[lo : hi + 1]))
    keep &= (a <= a[i_max] + post_stall_deg) & (a >= a[i_min] - post_stall_deg)
    return keep


def cap_stall(
    alpha_deg, cl, *, cl_max: float | None = None, alpha_cl_max: float | None = None, side: float = 1.0
) -> tuple[np.ndarray, np.ndarray, dict]:
    """Move one side's stall of a polar to measured values, C1 and monotone.

    ``cl_max`` (a cap, or a raise): cl values c above ``c_b = c_p - 3 |c_p - cl_max|`` on the
    side (c_p the polar's extreme) are remapped by ``c_b + (cl_max - c_b) phi(x)``,
    ``x = (c - c_b)/(c_p - c_b)``, ``phi = a x + (1 - a) x^2``, ``a = (c_p - c_b)/(cl_max - c_b)``
    (1.5 for a cap, 0.75 for a raise): slope 1 at c_b (C1), increasing (a <= 2), so the stall
    stays at its angle and no new extremum appears.  ``alpha_cl_max``: angles above
    ``a_b = (alpha_l0 + a_p)/2`` are remapped by the cubic Hermite with unit slopes from
    (a_b, a_b) to (a_p, alpha_cl_max), shifted by ``alpha_cl_max - a_p`` beyond (C1, monotone
    while the Fritsch-Carlson condition holds).  ``side`` -1 acts on the negative stall (cl_min,
    alpha_cl_min).  Returns the new alpha, cl and a dict of what was done.
    """
    a = side * np.asarray(alpha_deg, float)
    c = side * np.asarray(cl, float)
    order = np.argsort(a)
    a, c = a[order], c[order]
    up = np.flatnonzero((c[:-1] < 0.0) & (c[1:] >= 0.0))
    if not up.size:
        raise ValueError("polar: no zero-lift angle")
    k = up[np.argmin(np.abs(a[up]))]
    a_l0 = a[k] - c[k] * (a[k + 1] - a[k]) / (c[k + 1] - c[k])
    on = a > a_l0
    i_p = int(np.flatnonzero(on)[np.argmax(c[on])])
    c_p, a_p = float(c[i_p]), float(a[i_p])
    done = {"polar_cl_extreme": side * c_p, "polar_alpha_extreme": side * a_p}
    if cl_max is not None:
        t = side * float(cl_max)
        d = c_p - t
        if not t > 0:
            raise ValueError(f"cl_max: must be of the side's sign (got {cl_max})")
        if d != 0.0:
            c_b = c_p - 3.0 * abs(d)
            if not c_b > 0:
                raise ValueError(
                    f"cl_max: {cl_max:g} too far from the polar's {side * c_p:g} for a "
                    "monotone remap (needs |change| < a third of it)"
                )
            aa = (c_p - c_b) / (t - c_b)
            sel = on & (c > c_b)
            x = (c[sel] - c_b) / (c_p - c_b)
            c = c.copy()
            c[sel] = c_b + (t - c_b) * (aa * x + (1.0 - aa) * x * x)
            done.update(cl_remap_from=side * c_b, cl_extreme=side * t)
    if alpha_cl_max is not None:
        t_a = side * float(alpha_cl_max)
        a_b = 0.5 * (a_l0 + a_p)
        h = a_p - a_b
        m = (t_a - a_b) / h
        if not (m > 0 and 1.0 / m <= 3.0 and m <= 3.0):
            raise ValueError(
                f"alpha_cl_max: {alpha_cl_max:g} deg too far from the polar's {side * a_p:g} deg for a monotone remap"
            )
        mid = (a > a_b) & (a <= a_p)
        beyond = a > a_p
        a = a.copy()
        s = (a[mid] - a_b) / h
        a[mid] = (
            (2 * s**3 - 3 * s**2 + 1) * a_b
            + (s**3 - 2 * s**2 + s) * h
            + (-2 * s**3 + 3 * s**2) * t_a
            + (s**3 - s**2) * h
        )
        a[beyond] += t_a - a_p
        done.update(alpha_remap_from=side * a_b, alpha_extreme=side * t_a)
    back = np.empty_like(order)
    back[order] = np.arange(order.size)
    return side * a[back], side * c[back], done


def build_from_airfoil(
    airfoil: str,
    reynolds: float,
    *,
    n_crit: float = 9.0,
    xtr_upper: float = 1.0,
    xtr_lower: float = 1.0,
    model_size: str = "xlarge",
    cl_max: float | None = None,
    alpha_cl_max: float | None = None,
    cl_min: float | None = None,
    alpha_cl_min: float | None = None,
    reference_cl_max: float | None = None,
    post_stall_deg: float = AIRFOIL_POST_STALL_DEG,
    aspect_ratio: float = math.inf,
    blend_deg: float = POLAR_BLEND_DEG,
    title: str | None = None,
    sources: Mapping[str, str] | None = None,
    notes: Sequence[str] = (),
) -> SectionTable:
    """Build a full table from an airfoil at a Reynolds number through NeuralFoil.

    NeuralFoil (trained on XFOIL) gives cl, cd, cm over -25..25 deg (0.5-deg steps); the points
    kept are those of `attached_range`.  Optionally the stall is moved to measured values
    (`cap_stall`: ``cl_max``/``alpha_cl_max`` on the positive side, ``cl_min``/``alpha_cl_min``
    on the negative), then the polar is extended by `build_from_polar`.

    Parameters
    ----------
    airfoil : str
        See `airfoil_coordinates`.
    reynolds : float
        Chord Reynolds number.
    n_crit, xtr_upper, xtr_lower, model_size
        NeuralFoil's (XFOIL's) e^n amplification ratio (9: a clean tunnel), forced transition
        locations (1: free transition), network size.
    cl_max, alpha_cl_max, cl_min, alpha_cl_min : float, optional
        Measured stall values to impose [-, deg]; their sources go in ``sources``.
    reference_cl_max : float, optional
        A measured cl_max the table is compared with (header only: the distance is recorded).
    sources : mapping, optional
        Input name -> source, for ``reynolds``, ``n_crit``, ``cl_max``, ``alpha_cl_max``,
        ``cl_min``, ``alpha_cl_min``, ``reference_cl_max``, ``airfoil``, ``aspect_ratio``,
        ``blend_deg``.
    """
    from tunnel.extras import require

    require("sections", "a section table from an airfoil")
    coords, where = airfoil_coordinates(airfoil)
    polar = neuralfoil_polar(
        coords, reynolds, n_crit=n_crit, xtr_upper=xtr_upper, xtr_lower=xtr_lower, model_size=model_size
    )
    keep = attached_range(polar, post_stall_deg)
    a, cl, cd, cm = (polar[k][keep] for k in ("alpha_deg", "cl", "cd", "cm"))
    raw_max = float(cl.max()), float(a[np.argmax(cl)])
    raw_min = float(cl.min()), float(a[np.argmin(cl)])
    done_pos = done_neg = {}
    if cl_max is not None or alpha_cl_max is not None:
        a, cl, done_pos = cap_stall(a, cl, cl_max=cl_max, alpha_cl_max=alpha_cl_max, side=1.0)
    if cl_min is not None or alpha_cl_min is not None:
        a, cl, done_neg = cap_stall(a, cl, cl_max=cl_min, alpha_cl_max=alpha_cl_min, side=-1.0)
    sources = dict(sources or {})
    given = {
        "reynolds": reynolds,
        "n_crit": n_crit,
        "xtr_upper": xtr_upper,
        "xtr_lower": xtr_lower,
        "cl_max": cl_max,
        "alpha_cl_max": alpha_cl_max,
        "cl_min": cl_min,
        "alpha_cl_min": alpha_cl_min,
        "reference_cl_max": reference_cl_max,
        "post_stall_deg": post_stall_deg,
    }
    unknown = set(sources) - set(given) - {"airfoil", "aspect_ratio", "blend_deg"}
    if unknown:
        raise ValueError(f"sources: unknown input name(s) {', '.join(sorted(unknown))}")
    method = [
        f"method: polar from NeuralFoil {polar['version']} (model {model_size!r}, trained on XFOIL) for airfoil "
        f"{airfoil!r} [{sources.get('airfoil') or where}], at -25..25 deg step 0.5; kept: the contiguous "
        f"points around 0 deg with analysis confidence >= {AIRFOIL_MIN_CONFIDENCE:g}, up to "
        f"{post_stall_deg:g} deg past each cl extreme;",
        f"method:   NeuralFoil's polar: cl_max {raw_max[0]:.4g} at {raw_max[1]:g} deg, cl_min {raw_min[0]:.4g} at "
        f"{raw_min[1]:g} deg, kept {a.size} points from {a.min():g} to {a.max():g} deg;",
    ]
    for name, done in (("positive", done_pos), ("negative", done_neg)):
        if "cl_extreme" in done:
            method.append(
                f"method:   {name} stall CAPPED/SHIFTED from measured data (tunnel.sections.builder.cap_stall): "
                f"cl extreme {done['polar_cl_extreme']:.4g} -> {done['cl_extreme']:.4g}, remapped C1 "
                f"and monotone above cl {done['cl_remap_from']:.4g};"
            )
        if "alpha_extreme" in done:
            method.append(
                f"method:   {name} stall angle SHIFTED from measured data: {done['polar_alpha_extreme']:g} -> "
                f"{done['alpha_extreme']:g} deg (cubic Hermite remap of alpha above "
                f"{done['alpha_remap_from']:.4g} deg, unit end slopes);"
            )
    inputs_lines = []
    for key, v in given.items():
        if v is None:
            continue
        default = {
            "n_crit": "default: e^9, a clean wind tunnel (XFOIL's standard)",
            "xtr_upper": "default: free transition",
            "xtr_lower": "default: free transition",
            "post_stall_deg": "default [D]: Viterna-Corrigan from the stall (NASA CP-2230); "
            "XFOIL-trained post-stall not used",
        }.get(key)
        inputs_lines.append(f"input {key} = {float(v):.6g}  [{sources.get(key) or default or '(source not stated)'}]")
    t = build_from_polar(
        a,
        cl,
        cd,
        cm,
        aspect_ratio=aspect_ratio,
        blend_deg=blend_deg,
        title=title
        or f"NACA/airfoil {airfoil} at Re {reynolds:.3g}: -180..180 deg table built by tunnel sections "
        "build from NeuralFoil",
        polar_source=f"NeuralFoil {polar['version']} at Re {reynolds:.4g}",
        sources={k: v for k, v in sources.items() if k in ("aspect_ratio", "blend_deg")},
        method_lines=(*method, *inputs_lines),
        notes=notes,
    )
    extra = []
    if reference_cl_max is not None:
        extra.append(
            f"derived: table cl_max {t.inputs['cl_max']:.4g} stands {t.inputs['cl_max'] - reference_cl_max:+.4g} "
            f"from the reference cl_max {reference_cl_max:.4g} "
            f"[{sources.get('reference_cl_max') or '(source not stated)'}]"
        )
    inputs = dict(t.inputs)
    inputs.update({k: v for k, v in given.items() if v is not None})
    inputs.update(
        neuralfoil_cl_max=raw_max[0],
        neuralfoil_alpha_cl_max=raw_max[1],
        neuralfoil_cl_min=raw_min[0],
        neuralfoil_alpha_cl_min=raw_min[1],
    )
    return SectionTable(
        alpha_deg=t.alpha_deg,
        cl=t.cl,
        cd=t.cd,
        cm=t.cm,
        header_lines=t.header_lines[: len(t.header_lines) - len(notes)] + tuple(extra) + tuple(notes),
        inputs=inputs,
        ranges=t.ranges,
    )
