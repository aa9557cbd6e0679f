"""Span loads of a run: section lift (or circulation) against the signed span station.

Domain code, no drawing (`tunnel.plots.span_loads` draws these).  Span loads
are ``cl c / c_ref`` (or ``gamma``, or ``cl``) against the signed span
station of each panel (``run.panel_geometry["span_station"]``: y for
horizontal surfaces, so the left wing is at negative stations), with the
stalled flag of each panel.  ``c_ref`` is `tunnel.results.plot_data.reference_chord`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from tunnel.results.plot_data import as_case, reference_chord
from tunnel.results.records import CaseRecord, RunRecord

__all__ = ["panel_layout", "wing_surface", "panel_rows", "span_load"]

# --------------------------------------------------------------------------- span loads


def panel_layout(run: RunRecord, n_panels: int) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, list[str]]:
    """Span station (n,) [length] (the panel index if the run stores none), surface index (n,),
    chord (n,) or None, and the surface names of a run's ``n_panels`` panels.

    Raises
    ------
    ValueError
        If the stored panel geometry does not have ``n_panels`` entries.
    """
    geo = run.panel_geometry
    station = geo.get("span_station", geo.get("y"))
    station = np.asarray(station, dtype=float) if station is not None else np.arange(n_panels, dtype=float)
    surface = np.asarray(geo.get("surface", np.zeros(n_panels, dtype=int)), dtype=int)
    chord = geo.get("chord")
    stored = geo.get("surface_names")
    n_surfaces = int(surface.max()) + 1 if surface.size else 1
    names = (
        [str(n) for n in np.atleast_1d(stored)] if stored is not None else [f"surface {k}" for k in range(n_surfaces)]
    )
    names += [f"surface {k}" for k in range(len(names), n_surfaces)]
    if station.shape != (n_panels,) or surface.shape != (n_panels,):
        raise ValueError(
            f"panel_geometry does not match the panels: {n_panels} panels, "
            f"span_station {station.shape}, surface {surface.shape}"
        )
    return station, surface, chord, names


def wing_surface(names: list[str], surface: np.ndarray) -> int:
    """The surface called "wing" (else one whose name contains it, else the largest)."""
    lowered = [n.lower() for n in names]
    if "wing" in lowered:
        return lowered.index("wing")
    for k, name in enumerate(lowered):
        if "wing" in name:
            return k
    counts = np.bincount(surface) if surface.size else np.array([1])
    return int(np.argmax(counts))


def panel_rows(case: CaseRecord, name: str) -> np.ndarray | None:
    """A ``panels/<name>`` history as (n_t, n) rows (a single sample becomes one row), or None."""
    value = case.panels.get(name)
    if value is None:
        return None
    value = np.asarray(value)
    return value[None, :] if value.ndim == 1 else value


def span_load(
    run: RunRecord,
    case: int | CaseRecord,
    index: int = -1,
    *,
    quantity: str = "cl_c",
    surfaces: str | Sequence[str] = "wing",
) -> dict[str, dict[str, np.ndarray]]:
    """Span loading of one sample of a case, per surface.

    Parameters
    ----------
    run : RunRecord
        Supplies ``panel_geometry`` and c_ref (see `reference_chord`).
    case : CaseRecord or int
        The case, or its index in ``run.cases``.
    index : int or array of int, optional
        Time sample (default the last); negative counts from the end.  With
        an array of k samples ``load`` and ``stalled`` are (k, n).
    quantity : {"cl_c", "gamma", "cl", "separation"}
        ``"cl_c"``: section lift times chord over c_ref, ``cl c / c_ref`` [1];
        ``"gamma"``: circulation [length^2/s]; ``"cl"``: section lift [1];
        ``"separation"``: the separation point f [1] (runs with separation memory).
    surfaces : "wing", "all" or sequence of str
        Which surfaces: the wing (`wing_surface`), all, or those named.

    Returns
    -------
    dict
        surface name -> ``span_station`` (n,) [length], ``load`` (n,),
        ``stalled`` (n,) bool, ``panel`` (n,) int, sorted by span station.
    """
    case = as_case(run, case)
    if quantity not in ("cl_c", "gamma", "cl", "separation"):
        raise ValueError(f"quantity must be 'cl_c', 'gamma', 'cl' or 'separation', got {quantity!r}")
    dataset = {"gamma": "gamma", "separation": "separation"}.get(quantity, "cl")
    source = panel_rows(case, dataset)
    if source is None:
        raise ValueError(f"the case has no panels/{dataset}")
    n_panels = source.shape[1]
    station, surface, chord, names = panel_layout(run, n_panels)
    values = np.asarray(source[index], dtype=float)
    if quantity == "cl_c" and chord is not None:
        values = values * (np.asarray(chord, dtype=float) / reference_chord(run))
    stalled_rows = panel_rows(case, "stalled")
    stalled = (
        np.asarray(stalled_rows[index], dtype=bool) if stalled_rows is not None else np.zeros(n_panels, dtype=bool)
    )
    if isinstance(surfaces, str) and surfaces == "wing":
        chosen = [wing_surface(names, surface)]
    elif isinstance(surfaces, str) and surfaces == "all":
        chosen = [k for k in range(len(names)) if np.any(surface == k)]
    else:
        wanted = [surfaces] if isinstance(surfaces, str) else list(surfaces)
        unknown = [s for s in wanted if s not in names]
        if unknown:
            raise ValueError(f"unknown surface(s) {unknown}; the specimen has {names}")
        chosen = [names.index(s) for s in wanted]
    out = {}
    for k in chosen:
        panel = np.flatnonzero(surface == k)
        panel = panel[np.argsort(station[panel], kind="stable")]
        out[names[k]] = {
            "span_station": station[panel],
            "load": values[..., panel],
            "stalled": stalled[..., panel],
            "panel": panel,
        }
    return out
