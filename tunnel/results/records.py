"""In-memory results of a run: what the HDF5 file holds (docs/formats.md), as arrays.

The rigs fill these; `tunnel.io.hdf5` writes and reads them; plots and the
reduction read them.  Plain containers: no file access, no printing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class CaseRecord:
    """One case of a run (one mean angle, one branch, one flight).

    attrs : dict
        ``alpha_deg``, ``beta_deg``, ``converged`` (bool, every step),
        ``max_residual``, ``iterations_max`` and any rig-specific scalars
        (``direction``, ``branch``, ...).
    time : ndarray, shape (n_t,) [s]
    state : dict of ndarray (n_t,)
        phi_deg, theta_deg, psi_deg, alpha_deg, beta_deg [deg]; p, q, r
        [rad/s] body axes; V [velocity]; x, y, altitude [length].
    controls : dict of ndarray (n_t,)
        e.g. ``tail_incidence_deg``.
    coefficients : dict of ndarray (n_t,)
        CL, CD (wind axes), CY, Cl, Cm, Cn (body axes, moment reference).
    solver : dict of ndarray (n_t,)
        converged (bool), residual (max-norm), iterations (int).
    panels : dict of ndarray (n_t, n_panels)
        gamma [circulation], alpha_eff_deg [deg], cl, stalled (bool).
    branch : dict of ndarray (n_t,), optional
        The static branch each step is nearest (`tunnel.rigs.branches.nearest_branches`):
        map_alpha_deg, branch, stable, mismatch, CL, Cl; empty unless asked for.
    """

    attrs: dict
    time: np.ndarray
    state: dict[str, np.ndarray]
    controls: dict[str, np.ndarray]
    coefficients: dict[str, np.ndarray]
    solver: dict[str, np.ndarray]
    panels: dict[str, np.ndarray]
    branch: dict[str, np.ndarray] = field(default_factory=dict)


@dataclass
class RunRecord:
    """A whole run.

    command : str        the command line that made it
    rig_kind : str       "static" | "pitch-osc" | "roll-osc" | "free-flight"
    specimen_name, specimen_source : str   name and verbatim TOML text
    rig : dict           every rig parameter actually used (scalars, strings, 1-D arrays)
    cases : list of CaseRecord
    reduction : dict of ndarray, one row per case (docs/formats.md /reduction)
    units : dict         unit string per dataset name, for the ``units`` attributes
    panel_geometry : dict of ndarray   panel positions for span-load plots
        (``span_station`` [length] of each panel's mid-span, ``surface`` index, ``chord``,
        ``surface_names``; ``reynolds`` and ``section_table`` for Reynolds-indexed sections)
    branch_map : dict of ndarray   the static branches the cases' ``branch`` data refer to,
        one row per branch (alpha_deg, branch, CL, Cl, stable, stalled_panels); empty
        unless asked for
    section_tables : dict   per section name used: ``path`` (as the specimen
        gives it), ``sha256`` (of the file's bytes) and ``text`` (the table
        itself), so that the run can be repeated from its result file alone
    """

    command: str
    rig_kind: str
    specimen_name: str
    specimen_source: str
    rig: dict
    cases: list[CaseRecord]
    reduction: dict[str, np.ndarray] = field(default_factory=dict)
    units: dict[str, str] = field(default_factory=dict)
    panel_geometry: dict[str, np.ndarray] = field(default_factory=dict)
    unit_system: str = "ft-slug-s"
    section_tables: dict[str, dict[str, str]] = field(default_factory=dict)
    branch_map: dict[str, np.ndarray] = field(default_factory=dict)

    def check(self) -> None:
        """Raise ValueError (one line) unless the record is consistent in itself.

        A record read from a file may have lost or changed datasets; the
        figures and comparisons assume: a known rig kind, at least one case,
        every time history of a case as long as its ``time``, the panel
        histories (n_t, n_panels) with one panel count throughout and in
        ``panel_geometry``, one ``reduction`` row per case (static and
        oscillation runs, with ``alpha_deg``), and for an oscillation the
        ``cycles x steps_per_cycle + 1`` samples its rig states.
        """
        kinds = ("static", "pitch-osc", "roll-osc", "free-flight")
        if self.rig_kind not in kinds:
            raise ValueError(f"unknown rig kind {self.rig_kind!r} (expected one of {', '.join(kinds)})")
        if self.rig.get("kind", self.rig_kind) != self.rig_kind:
            raise ValueError(f"/rig kind {self.rig.get('kind')!r} disagrees with the file's rig {self.rig_kind!r}")
        if not self.cases:
            raise ValueError("no cases")
        n_panels = {
            np.size(v) for v in self.panel_geometry.values() if np.ndim(v) == 1 and np.asarray(v).dtype.kind in "fiub"
        }
        for i, case in enumerate(self.cases):
            where = f"case {i:04d}"
            n_t = np.size(case.time)
            if np.ndim(case.time) != 1 or n_t == 0:
                raise ValueError(f"{where}: time must be a non-empty 1-D array")
            for group in ("state", "controls", "coefficients", "solver"):
                for name, values in getattr(case, group).items():
                    if np.shape(values)[:1] != (n_t,):
                        raise ValueError(
                            f"{where}: {group}/{name} has shape {np.shape(values)}, time has {n_t} samples"
                        )
            for name in ("CL", "CD", "CY", "Cl", "Cm", "Cn"):
                if name not in case.coefficients:
                    raise ValueError(f"{where}: coefficients/{name} is missing")
            for name, values in case.panels.items():
                shape = np.shape(values)
                if len(shape) != 2 or shape[0] != n_t:
                    raise ValueError(f"{where}: panels/{name} has shape {shape}, expected ({n_t}, panels)")
                n_panels.add(shape[1])
            if self.rig_kind in ("pitch-osc", "roll-osc") and "cycles" in self.rig and "steps_per_cycle" in self.rig:
                expected = int(self.rig["cycles"]) * int(self.rig["steps_per_cycle"]) + 1
                if n_t != expected:
                    raise ValueError(f"{where}: {n_t} samples, the rig's cycles x steps_per_cycle + 1 is {expected}")
        if len(n_panels) > 1:
            raise ValueError(f"the panel counts disagree ({', '.join(str(n) for n in sorted(n_panels))})")
        if self.rig_kind != "free-flight":
            if "alpha_deg" not in self.reduction:
                raise ValueError("reduction/alpha_deg is missing")
            for name, values in self.reduction.items():
                if np.shape(values)[:1] != (len(self.cases),):
                    raise ValueError(
                        f"reduction/{name} has {np.shape(values)[0] if np.ndim(values) else 0} "
                        f"rows for {len(self.cases)} cases"
                    )
