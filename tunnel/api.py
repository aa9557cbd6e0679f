"""The Python interface: load a specimen and a rig, run, read the result.

    import tunnel
    wing = tunnel.load_specimen("specimens/basic_wing.toml")
    result = tunnel.run(wing, "roll-osc", alpha_deg=[0, 10, 20], cycles=2)
    print(result.reduction[["alpha_deg", "Clp_plus_Clbetadot_sin_alpha"]])
    result.save("reports/wing.h5")

The command line is a thin layer over these functions: the same configuration
(`configure`: a rig file or the kind's defaults, overrides applied by
`tunnel.config.rigs.override`, the unit-system rule), the same checks
(`tunnel.config.rigs.assess`, the resource estimate of `tunnel.config.resources`), the same
runners and the same writer (`tunnel.io.transaction.write_result`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from tunnel.config.validation import ConfigError

#: The rig kinds `run` takes by name.
KINDS = ("static", "roll-osc", "pitch-osc", "rotary", "free-flight")


class UnitsMismatch(ConfigError):
    """A rig file in another unit system than the specimen's (`configure`)."""

    def __init__(self, rig_units: str, specimen_units: str):
        self.rig_units, self.specimen_units = rig_units, specimen_units
        super().__init__("units", f"the rig is in {rig_units!r} but the specimen is in {specimen_units!r}")


def load_specimen(path: str | os.PathLike):
    """A specimen TOML file as a `tunnel.specimen.Specimen` (`tunnel.io.toml.load_specimen`;
    raises `tunnel.io.toml.InputError`, one line naming the file and key)."""
    from tunnel.io.toml import load_specimen as load

    return load(path)


def load_rig(path: str | os.PathLike):
    """A rig or maneuver TOML file as its frozen configuration (`tunnel.config.rigs.StaticRig`,
    `RollOscRig`, `PitchOscRig` or `FlightRig`; `tunnel.io.toml.load_rig`)."""
    from tunnel.io.toml import load_rig as load

    return load(path)


def configure(rig, specimen, overrides: dict | None = None):
    """The configuration a run uses, and the quantities converted to the specimen's units.

    ``rig``: a configuration, a rig file path, or a kind of `KINDS` (its defaults).
    ``specimen``: None skips the unit-system rule.  A configuration in another unit
    system is refused (`UnitsMismatch`) unless it is a kind's defaults, whose velocity
    and density are then converted from `tunnel.conventions.RIG_DEFAULT_UNITS` (returned as the second value, the names
    not overridden).  ``overrides``: configuration keys (None values ignored), applied by
    `tunnel.config.rigs.override`; raises `tunnel.config.rigs.ConfigError` naming the key.
    """
    from tunnel.config.rigs import override, rig_for

    overrides = dict(overrides or {})
    if isinstance(rig, str) and rig in KINDS:
        base, defaults = rig_for(rig), True
    elif isinstance(rig, (str, os.PathLike)):
        base, defaults = load_rig(rig), False
    else:
        base, defaults = rig, False
    converted: list[str] = []
    if specimen is not None and base.units != specimen.units:
        if not defaults:
            raise UnitsMismatch(base.units, specimen.units)
        base = override(base, {"units": specimen.units})
        converted = [q for q in ("velocity", "density") if overrides.get(q) is None and hasattr(base, q)]
    return override(base, overrides), converted


def estimate(config, specimen, options):
    """The resource estimate (`tunnel.config.resources.Estimate`) of a run of ``config``."""
    from tunnel.config import resources

    if config.kind == "static":
        return resources.static_estimate(specimen, config, options)
    if config.kind == "free-flight":
        return resources.flight_estimate(specimen, config.maneuver(""), options)
    if config.kind == "rotary":
        return resources.rotary_estimate(specimen, config, options)
    return resources.oscillation_estimate(specimen, config, options)


def run(specimen, rig="roll-osc", *, progress=None, command: str = "", **overrides) -> Result:
    """Run a rig on a specimen.

    Parameters
    ----------
    specimen : Specimen or path
        As `load_specimen` returns it, or its file.
    rig : str, path or configuration
        A kind ("static", "roll-osc", "pitch-osc", "rotary", "free-flight": its defaults), a rig or
        maneuver file, or a configuration (`load_rig`).
    progress : callable, optional
        ``progress(done, total)`` after every step.
    **overrides
        Configuration keys, e.g. ``alpha_deg=[0, 10]``, ``cycles=2``, ``velocity=...``,
        ``wake_chords=...``, ``core_radius=0.0``, ``stall_model="regularised"``, ``separation="memory"``.

    Returns
    -------
    Result
        Raises `tunnel.config.rigs.ConfigError` (a bad value, naming its key),
        `tunnel.config.resources.ResourceError` (a run that does not fit in memory) or
        `tunnel.flight.trim.TrimError`.
    """
    from tunnel.config import resources
    from tunnel.config.rigs import assess, solver_options

    if isinstance(specimen, (str, os.PathLike)):
        specimen = load_specimen(specimen)
    name = Path(rig).stem if isinstance(rig, (str, os.PathLike)) and rig not in KINDS else ""
    config, _ = configure(rig, specimen, overrides)
    options = solver_options(config)
    assess(config, specimen, options.wake_chords)
    resources.check(estimate(config, specimen, options))
    assess(config, specimen, options.wake_chords, distance=True)
    if config.kind == "static":
        from tunnel.rigs.runs import run_static

        record = run_static(specimen, config, options, command=command, progress=progress)
    elif config.kind == "rotary":
        from tunnel.rigs.rotary import run_rotary

        record = run_rotary(specimen, config, options, command=command, progress=progress)
    elif config.kind == "free-flight":
        from tunnel.flight.free_flight import run_flight
        from tunnel.io.maneuver import flight_table

        table = flight_table(config, config.model_dump(exclude_none=True))
        record = run_flight(
            specimen, config.maneuver(name), options, command=command, progress=progress, maneuver_dict=table
        )
    else:
        from tunnel.rigs.runs import run_oscillation

        record = run_oscillation(specimen, config, options, command=command, progress=progress)
    return Result(record)


def open(path: str | os.PathLike) -> Result:  # noqa: A001 - tunnel.open, as the issue names it
    """An existing result file (`tunnel.io.hdf5.read_run`)."""
    from tunnel.io.hdf5 import read_run

    return Result(read_run(path), Path(path))


@dataclass
class Result:
    """A run's result: the `tunnel.results.records.RunRecord` and tables of it.

    ``path``: the file it was read from or last saved to (None: in memory only).
    """

    record: object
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
