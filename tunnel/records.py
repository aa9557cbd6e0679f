"""In-memory results of a run: what the HDF5 file holds (formats.md), as arrays.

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
    """

    attrs: dict
    time: np.ndarray
    state: dict[str, np.ndarray]
    controls: dict[str, np.ndarray]
    coefficients: dict[str, np.ndarray]
    solver: dict[str, np.ndarray]
    panels: dict[str, np.ndarray]


@dataclass
class RunRecord:
    """A whole run.

    command : str        the command line that made it
    rig_kind : str       "static" | "pitch-osc" | "roll-osc" | "free-flight"
    specimen_name, specimen_source : str   name and verbatim TOML text
    rig : dict           every rig parameter actually used (scalars, strings, 1-D arrays)
    cases : list of CaseRecord
    reduction : dict of ndarray, one row per case (formats.md /reduction)
    units : dict         unit string per dataset name, for the ``units`` attributes
    panel_geometry : dict of ndarray   panel positions for span-load plots
        (``y`` [length] mid-span of each panel, ``surface`` index, ``chord``)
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
