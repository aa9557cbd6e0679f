"""The resource estimate of a run: memory and work, before it starts.

A run's size follows from four numbers: the panel count ``n``, the number of
cases ``C`` marched together, the number of time samples ``S`` (steps + 1)
and the number of wake rows ``R`` retained behind each panel.  From the
arrays the solver holds (docs/theory.md section 10, "Resource estimate"):

* the panel system's change of basis and its inverse, (2n, 2n) each, plus
  the inversion's copy: ``96 n^2`` bytes;
* one step's influence matrices, (C, 2n, n, 3) floats, and the Newton
  Jacobian, (2n, 2n) per thread: ``48 C n^2 + 32 n^2 T`` bytes;
* the wake: its nodes (C, R, n, 2, 3) twice (the old and the new row set
  while a row is shed), its strengths and the compiled step's per-line
  data (about the same size as the nodes): ``160 C R n`` bytes;
* the recorded history: circulation, effective angle and lift coefficient
  (floats) and the stall flag (a byte) per panel, case and sample, held
  three times at the peak (the step lists, the stacked arrays and the
  per-case records): ``75 C S n`` bytes;
* without the compiled kernels (``TUNNEL_NUMBA=0``), the steady start's
  per-row influence, (C, 2n, R, n, 3) floats: ``48 C R n^2`` bytes;
* the interpreter with numpy, numba, h5py and matplotlib loaded: a fixed
  ``BASE_BYTES``.

Work is counted in segment-point evaluations (one Biot-Savart evaluation of
one straight vortex segment at one point, about `SEGMENT_MULTIPLY_ADDS`
multiply-adds in `tunnel.aero.kernels._compiled_induction.segment` with its corner) and has two
terms, per step and case (times ``C S``):

* induction: 2n points (control points and load points) see 4n bound
  segments, 4n segments per wake row and one closure row, ``8 n^2 (R + 2)``;
* the Newton solve of the 2n equations, ``NEWTON_ITERATIONS`` iterations,
  each the change of basis of the (2n, 2n) Jacobian and its LU solve
  (``(2n)^3 / 3 = 8/3 n^3`` multiply-adds).  The compiled Newton changes
  the basis from its nonzeros (two or fewer per row and column:
  ``16 n^2``); the numpy path's two dense products take ``16 n^3``.  Counted
  as multiply-adds / ``SEGMENT_MULTIPLY_ADDS`` evaluations: about
  ``0.067 n^3`` compiled, ``0.47 n^3`` on the numpy path.  It is the larger
  term from about n = 120 (R + 2) / I panels on compiled (17 (R + 2) / I on
  the numpy path): a many-panel steady solve is Newton work.

`check` refuses a run whose memory estimate exceeds what the machine has
available (`available_memory`), naming the option that drives the largest
term, warns above a work threshold (`DEFAULT_MAX_WORK`, raised with
``tunnel --max-work N``) and refuses a run above `REFUSE_FACTOR` times it.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from tunnel.config.validation import furthest

if TYPE_CHECKING:  # pragma: no cover
    from tunnel.aero.options import SolverOptions
    from tunnel.config.maneuver import Maneuver
    from tunnel.config.rigs import PitchOscRig, RollOscRig, RotaryRig, StaticRig
    from tunnel.specimen import Specimen

__all__ = [
    "Estimate",
    "estimate",
    "available_memory",
    "check",
    "ResourceError",
    "format_bytes",
    "DEFAULT_MAX_WORK",
    "MAX_CAMPAIGN_TASKS",
    "BASE_BYTES",
    "NEWTON_ITERATIONS",
    "SEGMENT_MULTIPLY_ADDS",
    "oscillation_estimate",
    "static_estimate",
    "rotary_estimate",
    "branch_map_estimate",
    "with_branch_map",
    "flight_estimate",
]

#: The interpreter with the package's libraries loaded (numpy, numba and its compiled kernels,
#: h5py): peak resident size of `tunnel static specimens/basic_wing.toml --alpha 4 --direction up
#: --no-png`, 193 MiB on the reference machine, rounded up.
BASE_BYTES = 200 * 2**20

#: Multiply-adds of one segment-point evaluation: `tunnel.aero.kernels._compiled_induction.segment` (cross and dot
#: products, norms, core factor, the on-line test: 28 products and a division) and its share of
#: the corner normalisation (one corner per evaluation in a ring: 3 products, a square root and
#: 3 divisions), a division or a square root counted as two: about 40.
SEGMENT_MULTIPLY_ADDS = 40.0

#: Newton iterations per step and case counted: attached-flow steps converge in 2-5 (the
#: ``solver`` column of the run summaries; tolerance 1e-10 from the previous step's solution).
#: Steps at and past the stall take more, so there the count is a lower bound.
NEWTON_ITERATIONS = 4

#: Work above which a run is warned about [segment-point evaluations]: about 200 times the main
#: job's 5.4e7 (which runs in about 3 s); at the 1e8 per second seen on the reference machine
#: with large wakes, a run of a few minutes or more.
DEFAULT_MAX_WORK = 1e10
#: A run above this many times the warning threshold is refused (`check`): with the default,
#: 1e12 evaluations, about three hours at 1e8 per second, and the work is a lower bound (the
#: Newton iterations past the stall are counted at their attached-flow number).
REFUSE_FACTOR = 100.0


#: Tasks a campaign may hold before `tunnel.campaign.plan.load_campaign` refuses it, unless
#: raised (``tunnel batch --max-tasks``).  Planning costs about 0.8 ms and 7 kB a task (10 000
#: tasks: 8 s and 70 MiB on the reference machine), and a task is at least one run of seconds
#: (the main job: about 2 s), so 10 000 tasks are hours on a machine's workers; a grid of a few
#: lists of a few hundred values each (millions of tasks) would spend its first hour and its
#: memory on planning alone.
MAX_CAMPAIGN_TASKS = 10_000


class ResourceError(Exception):
    """A run that would not fit in the machine's memory (one line naming the option)."""


@dataclass(frozen=True)
class Estimate:
    """Memory [bytes] and work [segment-point evaluations] of a run, with its inputs.

    ``terms`` holds the memory of each part (bytes); ``drivers`` maps each
    term to the options that scale it, as (option, value, reference value,
    exponent): the option whose value is furthest above its reference (in
    the direction that grows the term) is the one named when the run is
    refused.
    """

    panels: int
    cases: int
    samples: int
    wake_rows: int
    memory: float
    work: float
    terms: dict = field(default_factory=dict)
    drivers: dict = field(default_factory=dict)
    work_terms: dict = field(default_factory=dict)  # "induction", "newton" [evaluations]
    #: what one of the ``cases`` marched together is: a case, or (a steady static sweep,
    #: whose cases are its angles, one per step) a sweep
    lanes: str = "case(s)"

    def summary(self) -> str:
        return (
            f"{self.panels} panels x {self.cases} {self.lanes} x {self.samples} step(s), "
            f"{self.wake_rows} wake row(s): about {format_bytes(self.memory)} of memory, "
            f"{self.work:.2g} segment-point evaluations"
        )

    def work_culprit(self) -> str:
        """The option (or specimen key) furthest above its reference among those that scale the
        work (every term's drivers, in order, each once: the work is the product of cases,
        steps, wake rows and panels)."""
        return furthest(dict.fromkeys(d for drivers in self.drivers.values() for d in drivers))

    def largest_term(self) -> str:
        return max(self.terms, key=lambda term: self.terms[term])

    def culprit(self) -> str:
        """The option (or specimen key) most responsible for the largest memory term."""
        return furthest(self.drivers.get(self.largest_term(), ()))


def format_bytes(n: float) -> str:
    for unit, size in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n / 2**10:.3g} KiB"


def _threads() -> int:
    try:
        import numba

        return int(numba.config.NUMBA_NUM_THREADS)
    except Exception:  # noqa: BLE001 - numba missing: one thread
        return 1


def _newton_multiply_adds(n: float, compiled: bool) -> float:
    """One Newton iteration's linear algebra on n panels: the LU solve of the 2n equations and
    the Jacobian's change of basis (from the basis's nonzeros compiled, two dense products on
    the numpy path)."""
    return (8.0 / 3.0) * n**3 + (16.0 * n * n if compiled else 16.0 * n**3)


def estimate(
    panels: int,
    cases: int,
    samples: float,
    wake_rows: float,
    *,
    drivers: dict | None = None,
    compiled: bool | None = None,
) -> Estimate:
    """The estimate of a run of ``cases`` x ``samples`` steps on ``panels`` panels with
    ``wake_rows`` retained wake rows (see the module docstring for the terms)."""
    n, C, S, R = (float(max(0, x)) for x in (panels, cases, samples, wake_rows))
    if compiled is None:
        from tunnel.aero import kernels

        compiled = kernels.compiled() is not None
    terms = {
        "panel system": 96 * n * n,
        "influence matrices": 48 * C * n * n + 32 * n * n * _threads(),
        "wake": 160 * C * R * n,
        "history": 75 * C * S * n,
    }
    if not compiled:
        terms["steady start (numpy path)"] = 48 * C * R * n * n
    memory = BASE_BYTES + sum(terms.values())
    work_terms = {
        "induction": C * S * 8 * n * n * (R + 2),
        "newton": C * S * NEWTON_ITERATIONS * _newton_multiply_adds(n, compiled) / SEGMENT_MULTIPLY_ADDS,
    }
    work = work_terms["induction"] + work_terms["newton"]
    return Estimate(
        int(panels),
        int(cases),
        int(min(samples, 2**62)),
        int(min(wake_rows, 2**62)),
        memory,
        work,
        terms,
        drivers or {},
        work_terms,
    )


def _rows(wake_chords: float, chord: float, speed: float, dt: float) -> float:
    """Wake rows retained (`tunnel.aero.wake.wake_rows`), as a float (no overflow)."""
    if not (speed > 0 and dt > 0):
        return math.inf
    return max(1.0, math.ceil(min(wake_chords * chord / (speed * dt) - 1e-9, 1e300)))


def _panels(specimen) -> int:
    from tunnel.aero.geometry import discretize

    return int(discretize(specimen).n_panels)


def _defaults(kind: str):
    """The rig kind's defaults and the solver's wake length: the scale each option is measured
    against when the estimate names what makes a run large (their one definitions:
    `tunnel.config.rigs`, `tunnel.aero.options.SolverOptions`)."""
    from tunnel.aero.options import SolverOptions
    from tunnel.config.rigs import rig_for

    return rig_for(kind), SolverOptions().wake_chords


def _panel_drivers(specimen, n):
    key = f"{specimen.source_path or 'specimen'}: surfaces.panels"
    return [(key, n, 200.0, 1.0)]


def oscillation_estimate(
    specimen: Specimen, params: RollOscRig | PitchOscRig, options: SolverOptions, panels: int | None = None
) -> Estimate:
    """A forced oscillation (`tunnel.rigs.runs.OscillationParameters`, `SolverOptions`)."""
    n = _panels(specimen) if panels is None else panels
    C = len(params.alpha_deg)
    f, spc, cycles, V = params.frequency_hz, params.steps_per_cycle, params.cycles, params.velocity
    dt = 1.0 / (f * spc) if f > 0 and spc > 0 else 0.0
    S = cycles * spc + 1
    R = _rows(options.wake_chords, specimen.reference_chord, V, dt)
    d, w = _defaults(params.kind)
    steps = [
        ("--cycles", cycles, d.cycles, 1),
        ("--steps-per-cycle", spc, d.steps_per_cycle, 1),
        ("--alpha", C, len(d.alpha_deg), 1),
    ]
    wake = [
        ("--wake-chords", options.wake_chords, w, 1),
        ("--frequency", f, d.frequency_hz, 1),
        ("--velocity", V, d.velocity, -1),
        ("--steps-per-cycle", spc, d.steps_per_cycle, 1),
        ("--alpha", C, len(d.alpha_deg), 1),
    ]
    pd = _panel_drivers(specimen, n)
    drivers = {
        "history": steps + pd,
        "wake": wake + pd,
        "panel system": pd,
        "influence matrices": pd + steps[2:],
        "steady start (numpy path)": wake + pd,
    }
    return estimate(n, C, S, R, drivers=drivers)


def static_estimate(
    specimen: Specimen, params: StaticRig, options: SolverOptions, panels: int | None = None
) -> Estimate:
    """A static sweep (`tunnel.rigs.runs.StaticParameters`): steady solves, or impulsive starts."""
    n = _panels(specimen) if panels is None else panels
    A = len(params.alpha_deg)
    pd = _panel_drivers(specimen, n)
    if params.start == "impulsive":
        C = A
        S = int(math.ceil(params.impulsive_chords * params.steps_per_chord)) + 1
        dt = specimen.reference_chord / (params.steps_per_chord * params.velocity)
        R = _rows(options.wake_chords, specimen.reference_chord, params.velocity, dt)
    else:
        C = (2 if params.direction == "both" else 1) * (2 if params.seed == "asymmetric" else 1)
        S = A
        R = 1 if options.far_wake == "closure" else _rows(options.wake_chords, specimen.reference_chord, 1.0, 0.25)
    d, w = _defaults("static")
    alpha = [("--alpha", A, len(d.alpha_deg), 1)]
    drivers = {
        "history": alpha + pd,
        "wake": [("--wake-chords", options.wake_chords, w, 1)] + alpha + pd,
        "panel system": pd,
        "influence matrices": pd + alpha,
        "steady start (numpy path)": [("--wake-chords", options.wake_chords, w, 1)] + pd,
    }
    est = estimate(n, C, S, R, drivers=drivers)
    return est if params.start == "impulsive" else dataclasses.replace(est, lanes="sweep(s)")


def branch_map_estimate(specimen: Specimen, angles: int, options: SolverOptions, panels: int | None = None) -> Estimate:
    """The branch map (`tunnel.rigs.branches.map_branches`) over ``angles`` angles, a lower
    bound: at each angle a steady solve of the seed family (attached, stalled, each half
    stalled, and a stalled patch at `BRANCH_SEED_CELLS` stations of every surface), then at
    least one branch solved on the way down and once more at the end, and marched
    `BRANCH_MARCH_CHORDS` chords twice (the perturbation and its mirror image) for its
    stability; the branches found add to every count but the seeds'.  The work is the sum of
    the three, the memory the largest."""
    from tunnel.config.rigs import BRANCH_SEED_CELLS, BRANCH_STEPS_PER_CHORD, branch_march_steps

    n = _panels(specimen) if panels is None else panels
    A = max(1, int(angles))
    c = specimen.reference_chord
    seeds = 4 + BRANCH_SEED_CELLS * len(specimen.surfaces)
    steady_rows = 1 if options.far_wake == "closure" else _rows(options.wake_chords, c, 1.0, 0.25)
    march_rows = _rows(options.wake_chords, c, 1.0, c / BRANCH_STEPS_PER_CHORD)  # steps of c / 4V
    march_steps = branch_march_steps()
    d, w = _defaults("static")
    pd = _panel_drivers(specimen, n)
    alpha = [("--alpha", A, len(d.alpha_deg), 1)]
    drivers = {
        "history": alpha + pd,
        "wake": [("--wake-chords", options.wake_chords, w, 1)] + alpha + pd,
        "panel system": pd,
        "influence matrices": pd,
        "steady start (numpy path)": [("--wake-chords", options.wake_chords, w, 1)] + pd,
    }
    parts = [
        estimate(n, seeds, A, steady_rows, drivers=drivers),  # the seeds, angle by angle
        estimate(n, 1, 2 * A, steady_rows, drivers=drivers),  # down, and the final solve
        estimate(n, 2, A * march_steps, march_rows, drivers=drivers),  # the stability marches
    ]
    return dataclasses.replace(_in_turn(parts), cases=seeds, samples=A * (3 + march_steps), lanes="case(s)")


def _in_turn(parts: list[Estimate]) -> Estimate:
    """Estimates of computations run one after another: the one of the largest memory (the
    first of equals), with the work and its terms summed."""
    largest = max(parts, key=lambda e: e.memory)
    work_terms = {k: sum(e.work_terms[k] for e in parts) for k in largest.work_terms}
    return dataclasses.replace(largest, work=sum(e.work for e in parts), work_terms=work_terms)


def with_branch_map(est: Estimate, branch_map: Estimate) -> Estimate:
    """A run's estimate with the branch map of the angles it passes through added
    (`tunnel.api.run` with ``branches``): the work summed, the memory the larger."""
    return _in_turn([est, branch_map])


def rotary_estimate(
    specimen: Specimen, params: RotaryRig, options: SolverOptions, panels: int | None = None
) -> Estimate:
    """A rotary-balance run (`tunnel.config.rigs.RotaryRig`): every (alpha, beta, Omega b/2V)
    one case, ``wake_lengths`` retained wake lengths at ``steps_per_chord`` steps per chord."""
    n = _panels(specimen) if panels is None else panels
    C = len(params.alpha_deg) * len(params.beta_deg) * len(params.omega_b2v)
    spc = params.steps_per_chord
    S = math.ceil(params.wake_lengths * max(1, round(options.wake_chords * spc))) + 1
    R = _rows(
        options.wake_chords,
        specimen.reference_chord,
        params.velocity,
        specimen.reference_chord / (spc * params.velocity),
    )
    d, w = _defaults("rotary")
    cases = [
        ("--alpha", len(params.alpha_deg), len(d.alpha_deg), 1),
        ("--omega", len(params.omega_b2v), len(d.omega_b2v), 1),
        ("--beta", len(params.beta_deg), len(d.beta_deg), 1),
    ]
    steps = [
        ("--wake-lengths", params.wake_lengths, d.wake_lengths, 1),
        ("--wake-chords", options.wake_chords, w, 1),
        ("--steps-per-chord", spc, d.steps_per_chord, 1),
    ]
    wake = [("--wake-chords", options.wake_chords, w, 1), ("--steps-per-chord", spc, d.steps_per_chord, 1)]
    pd = _panel_drivers(specimen, n)
    drivers = {
        "history": steps + cases + pd,
        "wake": wake + cases + pd,
        "panel system": pd,
        "influence matrices": pd + cases,
        "steady start (numpy path)": wake + cases + pd,
    }
    return estimate(n, C, S, R, drivers=drivers)


def flight_estimate(specimen: Specimen, man: Maneuver, options: SolverOptions, panels: int | None = None) -> Estimate:
    """A free flight (`tunnel.config.maneuver.Maneuver`): one case, ``duration / dt`` steps."""
    n = _panels(specimen) if panels is None else panels
    dt, duration, V = man.dt, man.duration, man.velocity
    S = (duration / dt if dt > 0 else math.inf) + 1
    R = _rows(options.wake_chords, specimen.reference_chord, V, dt)
    pd = _panel_drivers(specimen, n)
    steps = [("--duration", duration, 10.0, 1), ("--dt", dt, 0.01, -1)]
    wake = [("--wake-chords", options.wake_chords, 8.0, 1), ("--dt", dt, 0.01, -1), ("maneuver velocity", V, 100.0, -1)]
    drivers = {
        "history": steps + pd,
        "wake": wake + pd,
        "panel system": pd,
        "influence matrices": pd,
        "steady start (numpy path)": wake + pd,
    }
    return estimate(n, 1, S, R, drivers=drivers)


def available_memory() -> float:
    """Bytes this process can still take: the lesser of the system's available memory
    (``MemAvailable`` in /proc/meminfo, else the physical memory) and the cgroup's
    remaining limit (``memory.max`` less ``memory.current``), where they exist."""
    limits = []
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    limits.append(float(line.split()[1]) * 1024)
                    break
    except OSError:
        pass
    if not limits:
        try:
            limits.append(float(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")))
        except (ValueError, OSError, AttributeError):
            pass
    try:
        with open("/sys/fs/cgroup/memory.max", encoding="ascii") as f:
            text = f.read().strip()
        if text != "max":
            with open("/sys/fs/cgroup/memory.current", encoding="ascii") as f:
                used = float(f.read().strip())
            limits.append(float(text) - used)
    except (OSError, ValueError):
        pass
    return min(limits) if limits else math.inf


#: The configuration key of each option the estimate's drivers name (`check`'s ``name``: a value
#: that came from a rig or maneuver file is named by its file and key, not by the option).
OPTION_KEYS = {
    "--alpha": "alpha_deg",
    "--beta": "beta_deg",
    "--cycles": "cycles",
    "--dt": "dt",
    "--duration": "duration",
    "--frequency": "frequency_hz",
    "--omega": "omega_b2v",
    "--steps-per-chord": "steps_per_chord",
    "--steps-per-cycle": "steps_per_cycle",
    "--velocity": "velocity",
    "--wake-chords": "wake_chords",
    "--wake-lengths": "wake_lengths",
}


def check(
    est: Estimate,
    max_work: float = DEFAULT_MAX_WORK,
    memory: float | None = None,
    name: Callable[[str], str] | None = None,
) -> list[str]:
    """Refuse (`ResourceError`) a run that needs more memory than ``memory`` (default:
    `available_memory`) or more work than `REFUSE_FACTOR` x ``max_work``; return warnings (one
    line each) for work above ``max_work``.  ``name(option)``: how the refusal names the option
    that drives the run (an option of the drivers, `OPTION_KEYS`), by default as it is."""
    rename = name or (lambda option: option)
    memory = available_memory() if memory is None else memory
    if not est.memory <= memory:
        term = est.largest_term()
        who = rename(culprit) if (culprit := est.culprit()) else "the run"
        raise ResourceError(
            f"{who}: the run needs an estimated {format_bytes(est.memory)} of memory "
            f"({term} {format_bytes(est.terms[term])}; {est.panels} panels, {est.cases} {est.lanes}, "
            f"{est.samples:.3g} steps, {est.wake_rows:.3g} wake rows), more than the "
            f"{format_bytes(memory)} available"
        )
    if not est.work <= REFUSE_FACTOR * max_work:
        who = rename(culprit) if (culprit := est.work_culprit()) else "the run"
        raise ResourceError(
            f"{who}: the run needs about {est.work:.2g} segment-point evaluations ({est.panels} panels, "
            f"{est.cases} {est.lanes}, {est.samples:.3g} steps, {est.wake_rows:.3g} wake rows), more than "
            f"{REFUSE_FACTOR:g} x the {max_work:.2g} threshold: hours at the least "
            "(tunnel --max-work N raises the threshold)"
        )
    warnings = []
    if est.work > max_work:
        warnings.append(
            f"this run needs about {est.work:.2g} segment-point evaluations, above the "
            f"{max_work:.2g} threshold (it may take long; tunnel --max-work N raises the threshold)"
        )
    return warnings
