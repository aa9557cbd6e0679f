"""Section tables inferred from a static sweep measured on the whole specimen.

The inverse of the static rig: given the measured CL (and CD, Cm where present) of the
specimen against alpha, find the section tables of the named sections for which the
model's own static sweep (its stall model, mesh and separation setting) reproduces the
measurements.  docs/theory.md section 13 states the method; in short:

- **Unknowns.**  For each unknown section, the correction ``delta = table - prior`` of its
  cl (and of its cd, cm where the data and the loads determine them) at the 1-deg knots
  from -89 to 89 deg.  The prior is the specimen's own table (2-D data, or thin-airfoil
  theory); from 90 to 180 deg the prior stands unchanged.
- **Regularisation**, a Gaussian prior on ``delta``: a smooth field of unit variance
  (precision ``I + (l^4/4) D2' D2`` on the 1-deg knots, correlation length ``l`` deg:
  smoothness in alpha) scaled by a standard deviation that depends on where the angle lies
  on the prior section: ``sigma_attached`` between its two stall angles (the attached range
  anchored to the 2-D data), ``sigma_stall`` through each stall, and far past it
  ``sigma_deep`` times Viterna & Corrigan's decaying excess over the flat plate,
  ``cos^2 a / sin a``: there the section is bound to the flat-plate shape, exactly at 90 deg.
- **Data misfit** weighted by each coefficient's repeatability ``sigma_data``.
- **Iteration** (Gauss-Newton with the Jacobian of the per-panel effective angles): one
  static sweep gives every panel's effective angle at every data angle; a uniform shift
  of each unknown section's cl, re-solved from the sweep's solution at every data angle
  (one steady batch per section), gives the 3-D response of each coefficient to that
  section's lift (the induced angles' feedback included); the Jacobian distributes that
  response over the knots where the section's panels sit (linear hats weighted by panel
  area).  Drag and moment corrections enter the loads directly (no feedback), with the
  panels' area weights.  The regularised linear least-squares step is taken, halved while
  the objective (misfit plus prior) does not decrease.
- **Band**: the linearised posterior standard deviation at the solution; an angle is
  *not determined by the data* where the posterior standard deviation exceeds half the
  prior's there.

Pure computation: no files, no printing (`tunnel.cli.sections` reads and writes).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from tunnel.aero.model import build_model
from tunnel.aero.options import SolverOptions
from tunnel.config.rigs import rig_for
from tunnel.rigs.march import steady_solve
from tunnel.rigs.motions import FixedAttitude
from tunnel.rigs.runs import run_static
from tunnel.sections.tables import Section

__all__ = [
    "COEFFICIENT_FUNCTION",
    "InferenceError",
    "InferenceSettings",
    "SweepData",
    "Unknown",
    "InferenceResult",
    "infer_sections",
    "prior_sigma",
    "table_grid",
    "unknowns_for",
    "check_sweep_data",
    "slope_band",
]

#: The knots of every inferred table [deg] (the project's 1-deg -180..180 grid).
TABLE_GRID_DEG = np.arange(-180.0, 181.0, 1.0)
#: The knots the inference may change [deg]: from 90 deg on the prior stands.
ACTIVE_DEG = np.arange(-89.0, 90.0, 1.0)
#: `InferenceSettings.step_deg` at least [deg]
MIN_STEP_DEG = 0.01
#: The trust region of a step: the largest change of any knot [coefficient units], at the
#: start and at most (a section's lift moves by tenths past the stall; the Jacobian is local).
TRUST_START = 0.1
TRUST_MAX = 0.3
#: Trial steps (each a re-solve) per inner iteration before it gives up on a sweep's branches.
TRIALS = 8
#: The fractions of the inner iterations' step that the sweeps try, in turn.
LINE_SEARCH = (1.0, 0.5, 0.25, 0.125)
#: Measured coefficients the inference uses, and the section function each one speaks of
#: first (a section's cl moves every coefficient; cd and cm enter the loads directly).
COEFFICIENT_FUNCTION = {"CL": "cl", "CD": "cd", "Cm": "cm"}


class InferenceError(ValueError):
    """Bad input or an inverse that failed; ``key`` names the file key or option."""

    def __init__(self, key: str, message: str):
        super().__init__(message)
        self.key = key
        self.message = message


@dataclass(frozen=True)
class InferenceSettings:
    """Every weight and control of the inference (all recorded in the tables' headers).

    sigma_data : dict
        Repeatability of each measured coefficient (one standard deviation): the weight
        of its misfit.  Default: the resolution of NASA TM-86309 Table III's lift
        coefficient (its last printed digit, 0.01) taken as one standard deviation, and
        the same fraction (0.6 %) of each coefficient's range in that table for CD (range
        1.05) and Cm (range 0.88): 0.01, 0.006, 0.005.
    sigma_attached, sigma_stall : dict
        Prior standard deviation of the correction of cl, cd, cm between the prior
        section's two stall angles (the attached range: how far the 2-D data may be from
        the section in the airframe) and past them.
    sigma_deep : dict
        The same far past the stall (from ``stall_width_deg`` past each stall angle),
        decaying to 0 at 90 deg (`prior_sigma`).
    stall_width_deg : float
        How far past each stall angle of the prior the stall's freedom extends [deg].
    smoothing_deg : float
        Correlation length of the correction [deg].
    step_deg : float
        Step of the model's static sweep between the data angles [deg].
    shift : float
        The uniform cl shift that measures each section's 3-D response.
    max_sweeps : int
        Static sweeps at most (outer iterations).
    max_inner : int
        Steps on one sweep's branches at most (inner iterations).
    tolerance : float
        Converged when the steps from a sweep's branches change no knot of any table by
        more than this.
    """

    sigma_data: dict = field(default_factory=lambda: {"CL": 0.01, "CD": 0.006, "Cm": 0.005})
    sigma_attached: dict = field(default_factory=lambda: {"cl": 0.1, "cd": 0.005, "cm": 0.02})
    sigma_stall: dict = field(default_factory=lambda: {"cl": 0.5, "cd": 0.2, "cm": 0.1})
    sigma_deep: dict = field(default_factory=lambda: {"cl": 0.15, "cd": 0.15, "cm": 0.05})
    stall_width_deg: float = 10.0
    smoothing_deg: float = 3.0
    step_deg: float = 1.0
    shift: float = 0.02
    max_sweeps: int = 16
    max_inner: int = 20
    tolerance: float = 2e-3

    def __post_init__(self):
        for name in ("sigma_data", "sigma_attached", "sigma_stall", "sigma_deep"):
            for k, v in getattr(self, name).items():
                if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                    raise InferenceError(name, f"{name}[{k}]: must be a finite number > 0 (got {v!r})")
        for name in ("stall_width_deg", "smoothing_deg", "step_deg", "shift", "tolerance"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise InferenceError(name, f"{name}: must be a finite number > 0 (got {v!r})")
        for name in ("max_sweeps", "max_inner"):
            if getattr(self, name) < 1:
                raise InferenceError(name, f"{name}: must be >= 1 (got {getattr(self, name)})")
        # a correlation longer than the correction's grid is a constant (and its precision
        # matrix, l^4 / 4 times the second differences', is singular in floating point: 1e9
        # failed); a sweep step below a hundredth of a degree resolves nothing a 1-deg table
        # holds, and 1e-9 asked for 89 GiB
        span = float(ACTIVE_DEG[-1] - ACTIVE_DEG[0])
        if not self.smoothing_deg <= span:
            raise InferenceError(
                "smoothing_deg",
                f"smoothing_deg: must be at most {span:g} deg, the grid's span (got {self.smoothing_deg!r})",
            )
        if not self.step_deg >= MIN_STEP_DEG:
            raise InferenceError("step_deg", f"step_deg: must be at least {MIN_STEP_DEG:g} deg (got {self.step_deg!r})")

    def record(self) -> dict:
        """The settings as plain values (for headers and the summary file)."""
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class SweepData:
    """One measured sweep: its direction, angles [deg] (increasing) and coefficients."""

    direction: str
    alpha_deg: np.ndarray
    values: dict  # coefficient -> ndarray (NaN: not measured at that angle)


@dataclass(frozen=True)
class Unknown:
    """One unknown function: ``section`` (its name in the specimen) and ``function``
    ("cl", "cd" or "cm"), with the surfaces that use the section."""

    section: str
    function: str
    surfaces: tuple[str, ...]


@dataclass
class InferenceResult:
    """What `infer_sections` found.

    tables : dict
        Section name -> dict of ``alpha_deg``, ``cl``, ``cd``, ``cm`` on `TABLE_GRID_DEG`.
    prior : dict
        The same of the prior tables.
    band : dict
        Section name -> function -> dict ``sigma`` (posterior standard deviation on
        `ACTIVE_DEG`), ``covariance`` (the posterior's, knots by knots), ``prior_sigma``
        (the prior's), ``determined`` (bool).
    undetermined : dict
        Section name -> function -> list of (from, to) [deg] where the data do not
        determine the function (posterior sigma above half the prior's).
    reproduction, prior_reproduction : dict
        Coefficient -> dict ``rms``, ``max_abs``, ``alpha_at_max_deg``, ``mean``, and the
        arrays ``alpha_deg``, ``direction``, ``measured``, ``model`` (the final and the
        prior tables' sweeps at the data angles).
    sweep, prior_sweep : RunRecord
        The final tables' and the prior's full static sweeps.
    history : list of dict
        Per sweep: iteration, step factor, accepted, objective, misfit, RMS per coefficient,
        largest table change, seconds.
    converged : bool
    iterations : int
        Sweeps run.
    seconds : float
        Wall time of the whole inference.
    unknowns : list of Unknown
    settings : InferenceSettings
    """

    tables: dict
    prior: dict
    band: dict
    undetermined: dict
    reproduction: dict
    prior_reproduction: dict
    sweep: object
    prior_sweep: object
    history: list
    converged: bool
    iterations: int
    seconds: float
    unknowns: list
    settings: InferenceSettings
    objective: float = math.nan
    solver_unconverged: int = 0


# ------------------------------------------------------------------------------------ inputs


def check_sweep_data(sweeps: Sequence[SweepData], source: str) -> None:
    """Refuse measured sweeps the inference cannot use (InferenceError naming ``source``).

    Each sweep needs a CL column with at least four measured angles, two of them apart
    by at least 10 deg, and strictly monotone angles (the caller sorts a down sweep).
    """
    if not sweeps:
        raise InferenceError("alpha_deg", f"{source}: no measured sweep")
    for sw in sweeps:
        a = np.asarray(sw.alpha_deg, dtype=float)
        if a.size and np.any(np.diff(a) <= 0):
            k = int(np.flatnonzero(np.diff(a) <= 0)[0])
            raise InferenceError(
                "alpha_deg",
                f"{source}: alpha_deg: the {sw.direction} sweep is not monotone ({a[k]:g} then {a[k + 1]:g} deg)",
            )
        if "CL" not in sw.values:
            raise InferenceError("CL", f"{source}: CL: the data has no CL column (the inference needs the lift)")
        present = np.isfinite(np.asarray(sw.values["CL"], dtype=float))
        if np.count_nonzero(present) < 4 or np.ptp(a[present]) < 10.0:
            raise InferenceError(
                "CL",
                f"{source}: CL: the {sw.direction} sweep has {np.count_nonzero(present)} measured angles over "
                f"{np.ptp(a[present]) if present.any() else 0:g} deg; the inference needs at least 4 over 10 deg",
            )


def unknowns_for(specimen, surfaces: Sequence[str], coefficients: Sequence[str], source: str) -> list[Unknown]:
    """The unknown functions of the named surfaces' sections.

    Every named surface must exist and use one section (a surface with several sections
    is refused: name the section's surfaces one at a time).  A section's cl is always
    unknown; its cd where the data has CD; its cm where the data has Cm and the specimen's
    loads include the section moment.  A section shared with other surfaces is inferred for
    all of them (it is one section).
    """
    names = [s.name for s in specimen.surfaces]
    if not surfaces:
        raise InferenceError("--surface", "--surface: name at least one surface whose section is unknown")
    sections: list[str] = []
    for name in surfaces:
        if name not in names:
            raise InferenceError(
                "--surface",
                f"--surface: {source}: surfaces: no surface {name!r} (the specimen has: {', '.join(names)})",
            )
        used = sorted(set(specimen.surfaces[names.index(name)].sections))
        if len(used) != 1:
            raise InferenceError(
                "--surface",
                f"--surface: {source}: surface {name!r} uses sections {', '.join(used)}; the inference takes "
                "surfaces of one section",
            )
        if used[0] not in sections:
            sections.append(used[0])
    out = []
    for sec in sections:
        users = tuple(s.name for s in specimen.surfaces if sec in s.sections)
        out.append(Unknown(sec, "cl", users))
        if "CD" in coefficients:
            out.append(Unknown(sec, "cd", users))
        if "Cm" in coefficients and specimen.section_moment:
            out.append(Unknown(sec, "cm", users))
    return out


def table_grid(section: Section) -> dict:
    """A section's cl, cd, cm on `TABLE_GRID_DEG` (its own knots where they lie on the grid)."""
    alpha = np.radians(TABLE_GRID_DEG)
    cl, _, cd, cm = section.evaluate(alpha)
    cl, cd, cm = (np.asarray(v, dtype=float).copy() for v in (cl, cd, cm))
    for v in (cl, cd, cm):
        v[-1] = v[0]
    return {"alpha_deg": TABLE_GRID_DEG.copy(), "cl": cl, "cd": cd, "cm": cm}


def prior_sigma(section: Section, function: str, settings: InferenceSettings) -> np.ndarray:
    """The prior's standard deviation of ``function``'s correction on `ACTIVE_DEG`.

    ``sigma_attached`` between the prior section's two stall angles; ``sigma_stall``
    through each stall, over ``stall_width_deg`` past it; beyond that ``sigma_deep``
    times ``(cos^2 a / |sin a|) / (cos^2 a_d / |sin a_d|)`` (Viterna & Corrigan's excess
    over the flat plate, NASA CP-2230, 1981, normalised at the start a_d of the deep
    stall): far past the stall a section is a flat plate plus an excess that vanishes at
    90 deg, and so does the freedom the prior leaves it.
    """
    a = ACTIVE_DEG
    lo, hi = math.degrees(section.alpha_stall_neg), math.degrees(section.alpha_stall_pos)
    w = settings.stall_width_deg
    s = np.full(a.shape, float(settings.sigma_attached[function]))
    s[(a >= hi) | (a <= lo)] = settings.sigma_stall[function]

    def excess(x):
        x = np.radians(np.abs(x))
        return np.cos(x) ** 2 / np.maximum(np.sin(x), 1e-12)

    for side, start in ((a > hi + w, hi + w), (a < lo - w, lo - w)):
        ref = excess(min(abs(start), 89.0))
        s[side] = settings.sigma_deep[function] * np.minimum(1.0, excess(a[side]) / ref)
    return s


def _hats(alpha_deg: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Indices into `ACTIVE_DEG` and weights of the linear hats at the angles ``alpha_deg``
    (wrapped to -180..180; angles outside the active knots get weight 0)."""
    a = (np.asarray(alpha_deg, dtype=float) + 180.0) % 360.0 - 180.0
    x = a - ACTIVE_DEG[0]
    k = np.floor(x).astype(int)
    t = x - k
    w0, w1 = 1.0 - t, t
    n = ACTIVE_DEG.size
    ok0 = (k >= 0) & (k < n)
    ok1 = (k + 1 >= 0) & (k + 1 < n)
    return k, np.where(ok0, w0, 0.0), np.where(ok1, w1, 0.0)


def _smoothing_precision(n: int, length_deg: float) -> np.ndarray:
    """I + (l^4 / 4) D2' D2 on the 1-deg grid (D2 the second difference, free ends)."""
    d2 = np.zeros((n - 2, n))
    idx = np.arange(n - 2)
    d2[idx, idx], d2[idx, idx + 1], d2[idx, idx + 2] = 1.0, -2.0, 1.0
    return np.eye(n) + 0.25 * length_deg**4 * (d2.T @ d2)


# ------------------------------------------------------------------------------------ core


def _with_tables(specimen, tables: dict):
    """The specimen with the sections in ``tables`` (name -> grid dict) replaced."""
    sections = dict(specimen.sections)
    for name, t in tables.items():
        old = sections[name]
        sections[name] = Section(
            name=old.name,
            alpha=np.radians(t["alpha_deg"]),
            cl=t["cl"],
            cd=t["cd"],
            cm=t["cm"],
            source=old.source,
        )
    return dataclasses.replace(specimen, sections=sections)


def _tables_from(prior: dict, unknowns: list[Unknown], delta: list[np.ndarray]) -> dict:
    inner = slice(int(ACTIVE_DEG[0] + 180), int(ACTIVE_DEG[-1] + 181))
    out = {name: {k: v.copy() for k, v in t.items()} for name, t in prior.items()}
    for u, d in zip(unknowns, delta):
        out[u.section][u.function][inner] = prior[u.section][u.function][inner] + d
    return out


@dataclass
class _State:
    """The model at the data rows: coefficients, each panel's effective angle [deg] and
    circulation, and whether every solve converged.  ``record``: the sweep it came from
    (None for re-solves)."""

    values: dict  # coefficient -> (m,)
    alpha_eff: np.ndarray  # (m, n) deg
    gamma: np.ndarray  # (m, n)
    converged: np.ndarray  # (m,) bool
    record: object = None


class _Problem:
    """The measured rows, the model runs at them, and the misfit."""

    def __init__(self, specimen, sweeps, coefficients, options, velocity, density, settings):
        self.specimen, self.sweeps, self.coefficients = specimen, sweeps, coefficients
        self.options, self.velocity, self.density, self.settings = options, velocity, density, settings
        self.rows = [(s, j) for s, sw in enumerate(sweeps) for j in range(len(sw.alpha_deg))]
        self.alpha = np.array([sweeps[s].alpha_deg[j] for s, j in self.rows], dtype=float)
        self.direction = np.array([sweeps[s].direction for s, j in self.rows])
        m = len(self.rows)
        self.pose = FixedAttitude(np.radians(self.alpha), np.zeros(m), np.zeros((m, 3)), velocity).pose(0.0)
        self.measured = np.concatenate(
            [np.array([sweeps[s].values[c][j] for s, j in self.rows], dtype=float) for c in coefficients]
        )
        self.weight = np.concatenate([np.full(m, settings.sigma_data[c]) for c in coefficients])
        self.present = np.isfinite(self.measured)
        lo, hi = float(self.alpha.min()), float(self.alpha.max())
        grid = np.arange(lo, hi + 0.5 * settings.step_deg, settings.step_deg)
        self.grid = np.unique(np.round(np.concatenate([grid[grid <= hi + 1e-9], self.alpha]), 9))
        directions = sorted(set(self.direction.tolist()))
        self.sweep_direction = directions[0] if len(directions) == 1 else "both"

    def model(self, tables):
        return build_model(_with_tables(self.specimen, tables), self.options, self.velocity, self.density)

    def sweep(self, tables, progress=None) -> _State:
        """The static rig's sweep (continuation along the angles, each direction)."""
        rig = rig_for(
            "static",
            {
                "alpha_deg": list(self.grid),
                "direction": self.sweep_direction,
                "velocity": self.velocity,
                "density": self.density,
            },
        )
        record = run_static(_with_tables(self.specimen, tables), rig, self.options, command="sections infer")
        red = record.reduction
        where = {
            (d, round(float(a), 9)): c
            for c, (a, d) in enumerate(zip(red["alpha_deg"], np.asarray(red["direction"]).astype(str)))
        }
        cases = [record.cases[where[(d, round(float(a), 9))]] for a, d in zip(self.alpha, self.direction)]
        return _State(
            {k: np.array([cr.coefficients[k][-1] for cr in cases]) for k in ("CL", "CD", "Cm")},
            np.array([cr.panels["alpha_eff_deg"][-1] for cr in cases]),
            np.array([cr.panels["gamma"][-1] for cr in cases]),
            np.array([bool(cr.attrs.get("converged", True)) for cr in cases]),
            record,
        )

    def resolve(self, tables, start: _State, model=None) -> _State:
        """Steady solves at the data rows from the solutions of ``start`` (each row stays on
        its branch while the tables change a little)."""
        model = model or self.model(tables)
        res = steady_solve(model, self.pose, self.density, guess=(np.radians(start.alpha_eff), start.gamma.copy()))
        sol = res.solution
        return _State(
            {k: np.asarray(res.coefficients[k], dtype=float) for k in ("CL", "CD", "Cm")},
            np.degrees(sol.alpha_eff),
            sol.circulation.copy(),
            np.asarray(sol.converged, dtype=bool),
        )

    def residual(self, state: _State) -> np.ndarray:
        model = np.concatenate([state.values[c] for c in self.coefficients])
        return self.measured - model

    def misfit(self, state: _State) -> float:
        r = np.where(self.present, self.residual(state) / self.weight, 0.0)
        return float(r @ r)

    def responses(self, tables, start: _State, unknowns) -> dict:
        """d(CL, CD, Cm) / d(a uniform shift of a section's cl) at each data row: the
        re-solves with the section's cl shifted by +shift, against those without."""
        shift = self.settings.shift
        base = self.resolve(tables, start)
        out = {}
        for u in unknowns:
            if u.function != "cl" or u.section in out:
                continue
            shifted = dict(tables)
            shifted[u.section] = dict(tables[u.section], cl=tables[u.section]["cl"] + shift)
            res = self.resolve(shifted, start)
            ok = res.converged & base.converged
            resp = {}
            for name in ("CL", "CD", "Cm"):
                d = (res.values[name] - base.values[name]) / shift
                resp[name] = np.where(ok, d, float(np.mean(d[ok])) if np.any(ok) else 0.0)
            out[u.section] = resp
        return out


def _jacobian(model, state: _State, unknowns, responses, coefficients, specimen) -> np.ndarray:
    """(misfit rows) x (unknown knots): each section's measured response to a uniform shift,
    spread over the knots where its panels sit (linear hats, area weights); a section's cd
    and cm enter CD and Cm directly with the panels' area (and chord) over the reference."""
    lat = model.lattice
    names = model.sections.names
    panel_section = np.array([names[k] for k in lat.section])
    area = lat.chord * lat.width
    S, c_ref = specimen.reference_area, specimen.reference_chord
    m = state.alpha_eff.shape[0]
    n = ACTIVE_DEG.size
    J = np.zeros((len(coefficients) * m, len(unknowns) * n))
    for ui, u in enumerate(unknowns):
        mine = panel_section == u.section
        k, w0, w1 = _hats(state.alpha_eff[:, mine])
        L = np.zeros((m, n))
        rows = np.repeat(np.arange(m)[:, None], int(mine.sum()), axis=1)
        for kk, ww in ((k, w0), (k + 1, w1)):
            ok = (kk >= 0) & (kk < n)
            np.add.at(L, (rows[ok], kk[ok]), (ww * area[mine])[ok])
        Lc = np.zeros((m, n))
        for kk, ww in ((k, w0), (k + 1, w1)):
            ok = (kk >= 0) & (kk < n)
            np.add.at(Lc, (rows[ok], kk[ok]), (ww * area[mine] * lat.chord[mine])[ok])
        for oi, name in enumerate(coefficients):
            block = J[oi * m : (oi + 1) * m, ui * n : (ui + 1) * n]
            if u.function == "cl":
                block[:] = responses[u.section][name][:, None] * L / area[mine].sum()
            elif u.function == "cd" and name == "CD":
                block[:] = L / S
            elif u.function == "cm" and name == "Cm":
                block[:] = Lc / (S * c_ref)
    return J


def _reproduction(problem: _Problem, state: _State) -> dict:
    out = {}
    m = len(problem.rows)
    for ci, name in enumerate(problem.coefficients):
        measured = problem.measured[ci * m : (ci + 1) * m]
        model = state.values[name]
        ok = np.isfinite(measured)
        d = model[ok] - measured[ok]
        worst = int(np.argmax(np.abs(d))) if d.size else 0
        out[name] = {
            "n": int(ok.sum()),
            "rms": float(np.sqrt(np.mean(d**2))) if d.size else math.nan,
            "max_abs": float(abs(d[worst])) if d.size else math.nan,
            "alpha_at_max_deg": float(problem.alpha[ok][worst]) if d.size else math.nan,
            "mean": float(np.mean(d)) if d.size else math.nan,
            "alpha_deg": problem.alpha.copy(),
            "direction": problem.direction.copy(),
            "measured": measured.copy(),
            "model": model.copy(),
        }
    return out


def _intervals(mask: np.ndarray) -> list[tuple[float, float]]:
    out, start = [], None
    for a, m in zip(ACTIVE_DEG, mask):
        if m and start is None:
            start = a
        if not m and start is not None:
            out.append((float(start), float(a - 1)))
            start = None
    if start is not None:
        out.append((float(start), float(ACTIVE_DEG[-1])))
    return out


def infer_sections(
    specimen,
    sweeps: Sequence[SweepData],
    surfaces: Sequence[str],
    options: SolverOptions,
    *,
    velocity: float,
    density: float,
    settings: InferenceSettings | None = None,
    source: str = "data",
    progress: Callable[[dict], None] | None = None,
) -> InferenceResult:
    """Infer the named surfaces' section tables from measured static sweeps.

    Parameters
    ----------
    specimen : Specimen
        Its tables of the unknown sections are the prior.
    sweeps : sequence of SweepData
        The measured sweeps (angles increasing; an up sweep, a down sweep or both).
    surfaces : sequence of str
        The surfaces whose sections are unknown.
    options : SolverOptions
        The model the sweep runs with (stall model, separation, wake, core).
    velocity, density : float
        The sweep's conditions, in the specimen's units.
    settings : InferenceSettings, optional
    source : str
        The data file's name, for messages.
    progress : callable, optional
        Called with each history entry.

    Returns
    -------
    InferenceResult
        ``converged`` is False when no sweep confirmed a converged inner iteration within
        ``max_sweeps`` (the caller refuses to write then).

    Notes
    -----
    Outer iterations run the static rig's sweep (which picks each angle's branch as a
    tunnel sweep does); inner iterations re-solve the data angles from the sweep's
    solutions (each angle stays on its branch, so the misfit is smooth in the tables)
    and take Levenberg-Marquardt steps within a trust region.  The inference has
    converged when a sweep with the inner iteration's tables lands on its branches (its
    misfit within 1 % of the inner one's, or below the number of data) and the inner
    iteration from it moves no knot by more than the tolerance.
    """
    t0 = time.perf_counter()
    settings = settings or InferenceSettings()
    sweeps = list(sweeps)
    check_sweep_data(sweeps, source)
    coefficients = [c for c in ("CL", "CD", "Cm") if all(c in sw.values for sw in sweeps)]
    for c in coefficients:
        if c not in settings.sigma_data:
            raise InferenceError("sigma_data", f"sigma_data: no repeatability for {c}")
    unknowns = unknowns_for(specimen, surfaces, coefficients, specimen.source_path or "the specimen")
    problem = _Problem(specimen, sweeps, coefficients, options, velocity, density, settings)
    prior = {name: table_grid(specimen.sections[name]) for name in {u.section for u in unknowns}}
    model0 = build_model(specimen, options, velocity, density)

    # the prior: a smooth unit field scaled by each function's sigma profile
    n = ACTIVE_DEG.size
    P = _smoothing_precision(n, settings.smoothing_deg)
    Pinv = np.linalg.inv(P)
    unit = 1.0 / math.sqrt(Pinv[n // 2, n // 2])  # the field's variance 1 away from the ends
    Q = np.zeros((len(unknowns) * n, len(unknowns) * n))
    prior_sd = []
    for ui, u in enumerate(unknowns):
        sd = prior_sigma(specimen.sections[u.section], u.function, settings) * unit
        inv = 1.0 / np.maximum(sd, 1e-9)
        Q[ui * n : (ui + 1) * n, ui * n : (ui + 1) * n] = inv[:, None] * P * inv[None, :]
        prior_sd.append(sd * np.sqrt(np.diag(Pinv)))

    def split(x):
        return [x[i * n : (i + 1) * n] for i in range(len(unknowns))]

    history: list[dict] = []

    def note(kind, it, accepted, state, x, change, t_start, extra=None):
        entry = {
            "kind": kind,
            "iteration": it,
            "accepted": accepted,
            "misfit": problem.misfit(state),
            "prior": float(x @ Q @ x),
            "rms": {k: v["rms"] for k, v in _reproduction(problem, state).items()},
            "change": change,
            "unconverged": int(np.count_nonzero(~state.converged)),
            "seconds": time.perf_counter() - t_start,
            **(extra or {}),
        }
        entry["objective"] = entry["misfit"] + entry["prior"]
        history.append(entry)
        if progress is not None:
            progress(entry)

    x = np.zeros(len(unknowns) * n)
    tables = _tables_from(prior, unknowns, split(x))
    t_s = time.perf_counter()
    swept = problem.sweep(tables)
    prior_state = swept
    note("sweep", 0, True, swept, x, 0.0, t_s)
    converged = False
    sweeps_run, inner_total = 1, 0
    best = (problem.misfit(swept) + float(x @ Q @ x), x.copy(), tables, swept)
    final = None
    while sweeps_run < settings.max_sweeps:
        # inner iterations on the branches of the last sweep
        state = swept
        phi = problem.misfit(state) + float(x @ Q @ x)
        damping, trust, moved = 1e-3, TRUST_START, 0.0
        resp = None
        for _ in range(settings.max_inner):
            t_it = time.perf_counter()
            if resp is None:  # the 3-D responses once per sweep; the panels' angles every step
                resp = problem.responses(tables, state, unknowns)
            J = _jacobian(model0, state, unknowns, resp, coefficients, specimen)
            ok = problem.present
            Jw = J[ok] / problem.weight[ok, None]
            rw = problem.residual(state)[ok] / problem.weight[ok]
            H = Jw.T @ Jw + Q
            g = Jw.T @ rw - Q @ x
            dH = np.diag(H).copy()
            accepted, change = False, 0.0
            for _trial in range(TRIALS):
                step = np.linalg.solve(H + damping * np.diag(dH), g)
                big = float(np.max(np.abs(step)))
                if big > trust:  # a trust region in table units: the Jacobian is local
                    step *= trust / big
                change = float(np.max(np.abs(step)))
                x_try = x + step
                t_try = _tables_from(prior, unknowns, split(x_try))
                try:
                    s_try = problem.resolve(t_try, state)
                except ValueError:  # a table without a stall or a zero-lift angle
                    s_try = None
                inner_total += 1
                if s_try is not None and np.all(s_try.converged):
                    phi_try = problem.misfit(s_try) + float(x_try @ Q @ x_try)
                    if phi_try <= phi:
                        x, tables, state, phi = x_try, t_try, s_try, phi_try
                        damping = max(damping * 0.3, 1e-6)
                        trust = min(2.0 * trust, TRUST_MAX)
                        accepted = True
                        moved = max(moved, change)
                        break
                damping *= 4.0
                trust = max(0.5 * change, 0.1 * settings.tolerance)
            note("inner", inner_total, accepted, state, x, change if accepted else 0.0, t_it)
            if not accepted or change <= settings.tolerance:
                break
        if moved <= settings.tolerance:  # the sweep's own branches are a fixed point
            converged = True
            final = best
            break
        # sweeps with the new tables pick each angle's branch again: along the inner step,
        # halved until a sweep lowers the objective (misfit of the sweep plus prior)
        x_acc = best[1]
        improved = False
        for fraction in LINE_SEARCH:
            if sweeps_run >= settings.max_sweeps:
                break
            x_t = x_acc + fraction * (x - x_acc)
            t_t = _tables_from(prior, unknowns, split(x_t))
            t_s = time.perf_counter()
            try:
                s_t = problem.sweep(t_t)
            except ValueError:
                continue
            sweeps_run += 1
            phi_t = problem.misfit(s_t) + float(x_t @ Q @ x_t)
            note("sweep", sweeps_run - 1, phi_t < best[0], s_t, x_t, moved * fraction, t_s, {"fraction": fraction})
            if phi_t < best[0]:
                best = (phi_t, x_t.copy(), t_t, s_t)
                improved = True
                break
        if not improved:
            break
        phi, x, tables, swept = best
        swept = best[3]

    if final is None:
        final = best
    phi, x, tables, final = final
    # the band: the linearised posterior at the solution
    resp = problem.responses(tables, final, unknowns)
    J = _jacobian(model0, final, unknowns, resp, coefficients, specimen)
    ok = problem.present
    Jw = J[ok] / problem.weight[ok, None]
    cov = np.linalg.inv(Jw.T @ Jw + Q)
    post = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    band: dict = {}
    undetermined: dict = {}
    for ui, u in enumerate(unknowns):
        s_post = post[ui * n : (ui + 1) * n]
        determined = s_post <= 0.5 * np.maximum(prior_sd[ui], 1e-12)
        band.setdefault(u.section, {})[u.function] = {
            "alpha_deg": ACTIVE_DEG.copy(),
            "covariance": cov[ui * n : (ui + 1) * n, ui * n : (ui + 1) * n].copy(),
            "sigma": s_post,
            "prior_sigma": prior_sd[ui],
            "determined": determined,
        }
        undetermined.setdefault(u.section, {})[u.function] = _intervals(~determined)
    return InferenceResult(
        tables=tables,
        prior=prior,
        band=band,
        undetermined=undetermined,
        reproduction=_reproduction(problem, final),
        prior_reproduction=_reproduction(problem, prior_state),
        sweep=final.record,
        prior_sweep=prior_state.record,
        history=history,
        converged=converged,
        iterations=sweeps_run,
        seconds=time.perf_counter() - t0,
        unknowns=unknowns,
        settings=settings,
        objective=phi,
        solver_unconverged=int(np.count_nonzero(~final.converged)),
    )


def slope_band(band: dict, lo_deg: float, hi_deg: float) -> float:
    """Two posterior standard deviations of the mean slope [per deg] of a function's
    correction between ``lo_deg`` and ``hi_deg`` (knots of `ACTIVE_DEG`): the linear
    functional ``(delta(hi) - delta(lo)) / (hi - lo)`` of the posterior ``band["covariance"]``.
    A prediction that hangs on the section's slope (the roll damping below the stall)
    moves by about its response to a tilt of the table by this much."""
    a = band["alpha_deg"]
    g = np.zeros(a.size)
    g[int(np.flatnonzero(a == hi_deg)[0])] = 1.0 / (hi_deg - lo_deg)
    g[int(np.flatnonzero(a == lo_deg)[0])] = -1.0 / (hi_deg - lo_deg)
    return 2.0 * float(np.sqrt(max(g @ band["covariance"] @ g, 0.0)))
