"""The Python interface: load a specimen and a rig, prepare and run, read the result.

    import tunnel
    wing = tunnel.load_specimen("specimens/basic_wing.toml")
    result = tunnel.run(wing, "roll-osc", alpha_deg=[0, 10, 20], cycles=2)
    print(result.reduction[["alpha_deg", "Clp_plus_Clbetadot_sin_alpha"]])
    result.save("reports/wing.h5")

`prepare` is the one way into a run: it takes a specimen, a rig (a kind's defaults, a rig
or maneuver file, or a configuration) and overrides, and returns a `Prepared` run that
holds everything the run needs, checked: the configuration (`tunnel.config.rigs`, every
change applied by `tunnel.config.rigs.override`, the unit-system rule), the solver
options, the range notes (`tunnel.config.rigs.assess`), the resource estimate
(`tunnel.config.resources`) and where each setting came from.  `run` runs a prepared
run (or prepares one first).  The command line (`tunnel.cli`) and the campaigns
(`tunnel.campaign`) call these two functions, with their progress bar and interrupt
check as the ``progress`` callback, and write through `Result.save`'s writer
(`tunnel.io.transaction.write_result`).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tunnel.config.validation import ConfigError

if TYPE_CHECKING:  # pragma: no cover
    from tunnel.aero.options import SolverOptions
    from tunnel.config.maneuver import Maneuver
    from tunnel.config.resources import Estimate
    from tunnel.results.records import RunRecord
    from tunnel.specimen import Specimen

#: The rig kinds `run` takes by name.
KINDS = ("static", "roll-osc", "pitch-osc", "rotary", "free-flight")

#: Where a setting of a prepared run comes from (`Prepared.sources`), lowest precedence first:
#: the configuration's default, the specimen's ``[model]`` table, the rig (or maneuver) file
#: or configuration, an override (a command-line option or keyword argument; a campaign's
#: run keys are ``"campaign"``).
SOURCES = ("default", "specimen", "rig", "option", "campaign")

#: The settings a specimen's ``[model]`` table states (`tunnel.specimen.Specimen.model`).
MODEL_KEYS = ("stall_model", "separation")

#: The keys a flight's ``/rig`` attributes do not take from an override: the solver options,
#: which the runner records itself (`tunnel.rigs.runs.options_dict`).
_FLIGHT_TABLE_SKIP = ("wake_chords", "far_wake", "core_radius", "stall_model", "separation")


class UnitsMismatch(ConfigError):
    """A rig or maneuver file in another unit system than the specimen's (`configure`).

    Attributes ``rig_units``, ``specimen_units`` and ``file`` (the rig file, or None for a
    configuration given as an object) carry what the message says.
    """

    def __init__(self, rig_units: str, specimen_units: str, file: str | None = None) -> None:
        super().__init__("units", f"the rig is in {rig_units!r} but the specimen is in {specimen_units!r}")
        self.rig_units, self.specimen_units = rig_units, specimen_units
        self.file = file


def load_specimen(path: str | os.PathLike) -> Specimen:
    """A specimen TOML file as a `tunnel.specimen.Specimen` (`tunnel.io.toml.load_specimen`;
    raises `tunnel.io.toml.InputError`, one line naming the file and key)."""
    from tunnel.io.toml import load_specimen as load

    return load(path)


def load_rig(path: str | os.PathLike) -> Any:
    """A rig or maneuver TOML file as its frozen configuration (`tunnel.config.rigs.StaticRig`,
    `RollOscRig`, `PitchOscRig` or `FlightRig`; `tunnel.io.toml.load_rig`)."""
    from tunnel.io.toml import load_rig as load

    return load(path)


@dataclass(frozen=True)
class Configuration:
    """A configuration and how it was made (`configure`).

    ``config``: the frozen configuration; ``converted``: the quantities taken from the kind's
    defaults and converted into the specimen's unit system; ``sources``: where each
    configuration key's value came from (`SOURCES`); ``file``: the rig or maneuver file
    (None for a kind's defaults or a configuration object); ``table``: the maneuver file's
    table (every key as in the file; free flight only).
    """

    config: Any
    converted: tuple[str, ...] = ()
    sources: Mapping[str, str] = field(default_factory=dict)
    file: str | None = None
    table: dict | None = None


def _base(rig: Any, kind: str | None) -> tuple[Any, bool, str | None, dict | None]:
    """(configuration, whether it is a kind's defaults, its file, the maneuver table)."""
    if isinstance(rig, str) and rig in KINDS:
        from tunnel.config.rigs import rig_for

        return rig_for(rig), True, None, None
    if isinstance(rig, (str, os.PathLike)):
        from tunnel.io.toml import InputError

        file = os.fspath(rig)
        if kind == "free-flight":
            from tunnel.io.maneuver import load_flight_rig

            base, table = load_flight_rig(file)
            return base, False, file, table
        base = load_rig(file)
        if kind is not None and base.kind != kind:
            raise InputError(file, "kind", f"this command needs a {kind!r} rig (got {base.kind!r})")
        table = None
        if base.kind == "free-flight":
            from tunnel.io.maneuver import load_flight_rig

            base, table = load_flight_rig(file)
        return base, False, file, table
    if kind is not None and getattr(rig, "kind", kind) != kind:
        raise ConfigError("kind", f"this run needs a {kind!r} configuration (got {rig.kind!r})")
    return rig, False, None, None


def _locate(exc: ConfigError, file: str | None, overrides: Mapping[str, Any]) -> ConfigError:
    """``exc`` with its ``file`` and the ``override`` responsible for it (its key or a related one)."""
    for name in (exc.field(), *exc.related):
        if overrides.get(name) is not None:
            exc.override = name
            return exc
    exc.file = exc.file or file
    return exc


def configure(
    rig: Any = "roll-osc",
    specimen: Any = None,
    overrides: Mapping[str, Any] | None = None,
    *,
    kind: str | None = None,
    origin: str = "option",
    model: Mapping[str, Any] | None = None,
) -> Configuration:
    """The configuration a run uses (`Configuration`): the unit-system rule, the specimen's
    ``[model]`` and the overrides applied to a rig.

    Parameters
    ----------
    rig : str, path or configuration
        A kind of `KINDS` (its defaults), a rig or maneuver file, or a configuration.
    specimen : Specimen, str or None
        The specimen, or just its unit system; None skips the unit-system rule.  A
        configuration in another unit system is refused (`UnitsMismatch`) unless it is a
        kind's defaults, whose velocity and density are then converted from
        `tunnel.conventions.RIG_DEFAULT_UNITS` (`Configuration.converted`: those not
        overridden).  A specimen's ``model`` (its ``[model]`` table) sets the `MODEL_KEYS`
        that the rig and the overrides leave unset.
    overrides : mapping, optional
        Configuration keys (None values ignored), applied by `tunnel.config.rigs.override`.
    kind : str, optional
        The kind the caller runs: a rig of another kind is refused.
    origin : str
        The `SOURCES` name of the overrides ("option"; a campaign's: "campaign").
    model : mapping, optional
        The specimen's ``[model]`` settings where ``specimen`` is only a unit system.

    Raises
    ------
    tunnel.io.toml.InputError
        An unreadable or invalid rig file, or one of another kind.
    UnitsMismatch, tunnel.config.rigs.ConfigError
        A bad value: ``key`` names it, ``file`` the file it is in, ``override`` the
        override responsible (if one is).
    """
    from tunnel.config.rigs import override

    changes = {k: v for k, v in (overrides or {}).items() if v is not None}
    base, defaults, file, table = _base(rig, kind)
    units = specimen if isinstance(specimen, str) or specimen is None else specimen.units
    if units is not None and changes.get("units", units) != units:
        # an override cannot move the run out of its specimen's unit system (a rig file in
        # another one is refused below; the kind's defaults are converted into the specimen's)
        raise _locate(
            ConfigError(
                "units",
                f"{changes['units']!r} is not the specimen's unit system ({units!r}): a run is given in "
                "its specimen's units",
            ),
            file,
            changes,
        )
    if model is None:
        model = {} if isinstance(specimen, str) or specimen is None else dict(specimen.model)
    keys = [k for k in type(base).model_fields if k not in ("kind", "units", "notes")]
    sources = {k: "rig" if not defaults and k in base.model_fields_set else "default" for k in keys}
    converted: list[str] = []
    if units is not None and base.units != units:
        if not defaults:
            raise UnitsMismatch(base.units, units, file)
        base = override(base, {"units": units})
        converted = [q for q in ("velocity", "density") if q not in changes and getattr(base, q, None) is not None]
    stated = {k: model[k] for k in MODEL_KEYS if model.get(k) is not None and sources.get(k) == "default"}
    stated = {k: v for k, v in stated.items() if k not in changes}
    try:
        config = override(base, {**stated, **changes})
    except ConfigError as exc:
        raise _locate(exc, file, changes) from None
    sources.update({k: "specimen" for k in stated})
    sources.update({k: origin for k in changes if k in sources})
    if config.kind == "free-flight":
        from tunnel.io.maneuver import flight_table

        if table is None:
            table = flight_table(config, config.model_dump(exclude_none=True))
        elif changes:
            changed = {k: getattr(config, k) for k in changes if k not in _FLIGHT_TABLE_SKIP}
            table = flight_table(config, {**table, **changed})
    return Configuration(config, tuple(converted), sources, file, table)


def estimate(config: Any, specimen: Specimen, options: SolverOptions, branches: bool = False) -> Estimate:
    """The resource estimate (`tunnel.config.resources.Estimate`) of a run of ``config``; with
    ``branches`` (`run`), of its branch map too: a static rig's map over its angles instead of
    the sweep, any other's over the whole degrees its angles of attack span at the least
    (`tunnel.rigs.branches.map_angles` reads them from the run; a pitch oscillation's
    amplitude counted, a roll's not)."""
    from tunnel.config import resources

    if config.kind == "static":
        if branches:
            return resources.branch_map_estimate(specimen, len(set(config.alpha_deg)), options)
        return resources.static_estimate(specimen, config, options)
    if config.kind == "free-flight":
        est = resources.flight_estimate(specimen, config.maneuver(""), options)
    elif config.kind == "rotary":
        est = resources.rotary_estimate(specimen, config, options)
    else:
        est = resources.oscillation_estimate(specimen, config, options)
    if not branches:
        return est
    if config.kind == "free-flight":
        spread = 0.0  # the angles a flight passes through are not known before it flies
        alpha = [0.0]
    else:
        spread = config.amplitude_deg if config.kind == "pitch-osc" else 0.0
        alpha = list(config.alpha_deg)
    lo, hi = math.floor(min(alpha) - spread), math.ceil(max(alpha) + spread)
    return resources.with_branch_map(est, resources.branch_map_estimate(specimen, hi - lo + 1, options))


@dataclass(frozen=True)
class Prepared:
    """A run ready to start (`prepare`): everything it needs, checked.

    Attributes
    ----------
    specimen : Specimen
    config : StaticRig, RollOscRig, PitchOscRig or FlightRig
        The configuration (`tunnel.config.rigs`).
    options : SolverOptions
        The solver's options (`tunnel.config.rigs.solver_options`).
    notes : tuple of str
        Values legal but outside the verified range (`tunnel.config.rigs.assess`), one line
        each; the result file records them (``/rig`` attribute ``outside_verified_range``).
    estimate : Estimate
        The resource estimate (`tunnel.config.resources`): memory and work.
    warnings : tuple of str
        The estimate's warnings (work above the threshold), one line each.
    sources : mapping
        Where each configuration key's value came from (`SOURCES`).
    converted : tuple of str
        The quantities converted from the kind's defaults into the specimen's unit system.
    file : str or None
        The rig or maneuver file (None: a kind's defaults or a configuration object).
    maneuver : Maneuver or None
        A free flight's scenario (`tunnel.config.rigs.FlightRig.maneuver`, named after its file).
    table : dict or None
        A free flight's ``/rig`` attributes from its file (`tunnel.io.maneuver.flight_table`).
    """

    specimen: Specimen
    config: Any
    options: SolverOptions
    notes: tuple[str, ...]
    estimate: Estimate
    warnings: tuple[str, ...] = ()
    sources: Mapping[str, str] = field(default_factory=dict)
    converted: tuple[str, ...] = ()
    file: str | None = None
    maneuver: Maneuver | None = None
    table: dict | None = None

    @property
    def kind(self) -> str:
        """The rig kind (`KINDS`)."""
        return str(self.config.kind)


def check_airplane(specimen: Specimen, use: str | None = None) -> None:
    """Free flight needs mass properties; a trim or a tail setting (``use`` names what asks
    for it) also needs the all-moving surface named 'tail'.  Raises
    `tunnel.io.toml.InputError` naming the specimen file and key."""
    from tunnel.io.toml import InputError

    where = specimen.source_path or "specimen"
    if specimen.mass is None:
        raise InputError(where, "mass", "free flight needs a [mass] block")
    if use is not None and not any(s.name == "tail" for s in specimen.surfaces):
        raise InputError(where, "surfaces", f"no surface named 'tail' (the all-moving tail), which {use} needs")


def prepare(
    specimen: Specimen | str | os.PathLike,
    rig: Any = "roll-osc",
    *,
    kind: str | None = None,
    origin: str = "option",
    max_work: float | None = None,
    branches: bool = False,
    **overrides: Any,
) -> Prepared:
    """Everything a run needs, checked, in one place (the command line, `run` and the
    campaigns all call it).

    In order: the specimen (loaded if a path), the configuration (`configure`: the rig, the
    unit-system rule, the specimen's ``[model]``, the overrides), for a free flight the
    airplane it needs (`check_airplane`), the solver options, the checks of what the model
    can represent (`tunnel.config.rigs.assess`), the resource estimate and its check
    (`tunnel.config.resources.check`), and the distance flown
    (`tunnel.config.rigs.check_distance`).

    Parameters
    ----------
    specimen : Specimen or path
    rig : str, path or configuration
        A kind ("static", "roll-osc", "pitch-osc", "rotary", "free-flight": its defaults), a
        rig or maneuver file, or a configuration (`load_rig`).
    kind : str, optional
        The kind the caller runs: a rig file of another kind is refused.
    origin : str
        The `SOURCES` name of the overrides (default "option").
    max_work : float, optional
        The work threshold of the estimate's warning [segment-point evaluations]
        (default `tunnel.config.resources.DEFAULT_MAX_WORK`).
    branches : bool
        The run maps the static branches (`run`): its estimate counts the map (`estimate`).
    **overrides
        Configuration keys, e.g. ``alpha_deg=[0, 10]``, ``cycles=2``, ``velocity=...``,
        ``wake_chords=...``, ``core_radius=0.0``, ``stall_model="spread"``,
        ``separation="memory"`` (None values are ignored).

    Returns
    -------
    Prepared

    Raises
    ------
    tunnel.io.toml.InputError
        A specimen or rig file that cannot be read or is invalid (its file and key).
    UnitsMismatch, tunnel.config.rigs.ConfigError
        A bad value (``key``; ``file`` or ``override`` say where it came from).
    tunnel.config.resources.ResourceError
        A run that would not fit in memory (naming the option that drives it).
    """
    from tunnel.config import resources
    from tunnel.config.rigs import assess, check_distance, solver_options

    if isinstance(specimen, (str, os.PathLike)):
        specimen = load_specimen(specimen)
    changes = {k: v for k, v in overrides.items() if v is not None}
    made = configure(rig, specimen, changes, kind=kind, origin=origin)
    config, file = made.config, made.file
    maneuver, table = None, made.table
    if config.kind == "free-flight":
        check_airplane(specimen)
        maneuver = config.maneuver(Path(file).stem if file else "")
        uses = [
            k
            for k, v in (
                ("trim", maneuver.trim),
                ("tail_incidence_deg", maneuver.tail_incidence_deg),
                ("tail_schedule", maneuver.schedule),
            )
            if v not in (None, ())
        ]
        if uses:
            check_airplane(specimen, f"{file or 'the maneuver'}: {uses[0]}")
    try:
        options = solver_options(config)
    except ValueError as exc:  # a combination the options refuse (each key alone is validated before)
        raise _locate(ConfigError("stall_model", str(exc), related=("separation",)), file, changes) from None
    try:
        notes = assess(config, specimen, options.wake_chords, distance=False)
    except ConfigError as exc:
        raise _locate(exc, file, changes) from None
    if notes and table is not None:
        table["outside_verified_range"] = "; ".join(notes)
    est = estimate(config, specimen, options, branches)

    def named(option: str) -> str:  # a value from the rig or maneuver file: its file and key
        key = resources.OPTION_KEYS.get(option)
        return f"{file}: {key}" if key is not None and file and made.sources.get(key) == "rig" else option

    warnings = resources.check(est, resources.DEFAULT_MAX_WORK if max_work is None else max_work, name=named)
    try:
        check_distance(config, specimen)
    except ConfigError as exc:
        raise _locate(exc, file, changes) from None
    return Prepared(
        specimen,
        config,
        options,
        tuple(notes),
        est,
        tuple(warnings),
        made.sources,
        made.converted,
        file,
        maneuver,
        table,
    )


def run(
    specimen: Prepared | Specimen | str | os.PathLike,
    rig: Any = "roll-osc",
    *,
    progress: Callable[[int, int], None] | None = None,
    command: str = "",
    branches: bool = False,
    **overrides: Any,
) -> Result:
    """Run a rig on a specimen.

    Parameters
    ----------
    specimen : Prepared, Specimen or path
        A prepared run (`prepare`; then ``rig`` and ``overrides`` must not be given), or the
        specimen as `load_specimen` returns it, or its file.
    rig : str, path or configuration
        A kind ("static", "roll-osc", "pitch-osc", "rotary", "free-flight": its defaults), a rig or
        maneuver file, or a configuration (`load_rig`).
    progress : callable, optional
        ``progress(done, total)`` after every solver step; what it raises stops the run
        (the command line's interrupt check is such a callback).
    command : str
        The command line recorded in the result (``/`` attribute ``command``).
    branches : bool
        A static rig: map every steady branch at each angle with its stability
        (`tunnel.rigs.branches.map_branches`) instead of the sweep.  Any other rig: also map
        the static branches over the angles the run passed through, and record the nearest
        branch of every step (`tunnel.rigs.branches.record_nearest_branches`).
    **overrides
        Configuration keys (`prepare`), e.g. ``alpha_deg=[0, 10]``, ``cycles=2``,
        ``velocity=...``, ``wake_chords=...``, ``core_radius=0.0``,
        ``stall_model="regularised"``, ``separation="memory"``.

    Returns
    -------
    Result
        Raises what `prepare` raises, and `tunnel.flight.trim.TrimError` (a free flight
        whose trim has no solution).
    """
    if isinstance(specimen, Prepared):
        if overrides or rig != "roll-osc":
            raise TypeError("run(prepared): the rig and its overrides are the prepared run's")
        prepared = specimen
    else:
        prepared = prepare(specimen, rig, branches=branches, **overrides)
    return Result(_execute(prepared, progress, command, branches))


def _execute(p: Prepared, progress: Callable[[int, int], None] | None, command: str, branches: bool) -> RunRecord:
    """The runner of the prepared run's kind (`tunnel.rigs.runs`, `tunnel.rigs.rotary`,
    `tunnel.flight.free_flight`, `tunnel.rigs.branches`)."""
    spec, config, options = p.specimen, p.config, p.options
    if config.kind == "static" and branches:
        from tunnel.rigs.branches import map_branches

        branch_map = map_branches(
            spec,
            config.alpha_deg,
            options,
            velocity=config.velocity,
            density=config.density,
            beta_deg=config.beta_deg,
            command=command,
            progress=progress,
        )
        return _with_sources(branch_map, p)
    if config.kind == "static":
        from tunnel.rigs import runs

        record = runs.run_static(
            specimen=spec, params=config, options=options, command=command, progress=progress, notes=p.notes
        )
    elif config.kind == "free-flight":
        from tunnel.flight import free_flight

        record = free_flight.run_flight(
            specimen=spec, man=p.maneuver, options=options, command=command, progress=progress, maneuver_dict=p.table
        )
        velocity, density = p.maneuver.velocity, free_flight.initial_density(p.maneuver, spec.units)
    elif config.kind == "rotary":
        from tunnel.rigs import rotary

        record = rotary.run_rotary(
            specimen=spec, params=config, options=options, command=command, progress=progress, notes=p.notes
        )
    else:
        from tunnel.rigs import runs

        record = runs.run_oscillation(
            specimen=spec, params=config, options=options, command=command, progress=progress, notes=p.notes
        )
    if branches:
        from tunnel.rigs.branches import map_angles, map_branches, record_nearest_branches

        if config.kind != "free-flight":
            velocity, density = config.velocity, config.density
        record = record_nearest_branches(
            record, map_branches(spec, map_angles(record), options, velocity=velocity, density=density)
        )
    return _with_sources(record, p)


def _with_sources(record: RunRecord, p: Prepared) -> RunRecord:
    """``record`` with the source of each `MODEL_KEYS` setting in its ``/rig`` attributes
    (``stall_model_source``, ``separation_source``: one of `SOURCES`)."""
    record.rig.update({f"{k}_source": p.sources.get(k, "default") for k in MODEL_KEYS})
    return record


def open(path: str | os.PathLike) -> Result:  # noqa: A001 - tunnel.open, as the issue names it
    """An existing result file (`tunnel.io.hdf5.read_run`)."""
    from tunnel.io.hdf5 import read_run

    return Result(read_run(path), Path(path))


@dataclass
class Result:
    """A run's result: the `tunnel.results.records.RunRecord` and tables of it.

    ``path``: the file it was read from or last saved to (None: in memory only).
    """

    record: RunRecord
    path: Path | None = None

    @property
    def kind(self) -> str:
        return self.record.rig_kind

    @property
    def reduction(self):
        """The reduction, one row per case, as a pandas DataFrame (units in ``df.attrs["units"]``)."""
        import pandas as pd

        red = self.record.reduction
        df = pd.DataFrame({k: red[k] for k in red})
        df.attrs["units"] = {k: self._unit("reduction", k, red[k]) for k in red}
        return df

    @property
    def cases(self) -> list:
        """The cases' attributes (mean angle, branch, convergence, ...), one dict each."""
        return [dict(c.attrs) for c in self.record.cases]

    def case(self, i: int):
        """Case ``i``'s time history as a DataFrame: time, state, controls and coefficients
        (one column each), solver status; units in ``df.attrs["units"]``, the case's
        attributes in ``df.attrs["case"]``."""
        import pandas as pd

        c = self.record.cases[i]
        columns, units = {"time": c.time}, {"time": "s"}
        for group in ("state", "controls", "coefficients", "solver"):
            for name, value in getattr(c, group).items():
                columns[name] = value
                units[name] = self._unit(group, name, value)
        df = pd.DataFrame(columns)
        df.attrs["units"] = units
        df.attrs["case"] = dict(c.attrs)
        return df

    def panels(self, i: int, name: str = "gamma"):
        """Case ``i``'s panel history ``name`` (gamma, alpha_eff_deg, cl, stalled; with separation
        memory, separation) as a DataFrame: one row per step (index: time), one column per
        panel (its span station)."""
        import pandas as pd

        c = self.record.cases[i]
        stations = self.record.panel_geometry.get("span_station")
        df = pd.DataFrame(c.panels[name], index=pd.Index(c.time, name="time"), columns=stations)
        df.attrs["units"] = self._unit("panels", name, c.panels[name])
        return df

    def save(self, path: str | os.PathLike, *, png: bool = False) -> list[Path]:
        """Write the result file (and its figures with ``png``) as one transaction, as the
        command line does (`tunnel.io.transaction.write_result`); returns the paths."""
        from tunnel import __version__
        from tunnel.io.transaction import write_result

        written = write_result(Path(path), self.record, __version__, png=png)
        self.path = Path(path)
        return written

    def _unit(self, group: str, name: str, value) -> str:
        import numpy as np

        from tunnel.io.hdf5 import default_units

        rec = self.record
        return rec.units.get(name) or default_units(group, name, np.asarray(value).dtype, rec.unit_system)
