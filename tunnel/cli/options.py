"""The options the commands share, as typer types, with their defaults and units in the help.

Every default shown is read from its one definition (`tunnel.config.rigs`,
`tunnel.aero.options.SolverOptions`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from tunnel.aero.options import SolverOptions
from tunnel.cli.exits import fail


def default_of(kind: str, key: str) -> Any:
    """A rig default, from its one definition (`tunnel.config.rigs`), for the option help."""
    from tunnel.config.rigs import rig_for

    value = getattr(rig_for(kind), key)
    if key == "alpha_deg":
        a = [float(x) for x in value]
        step = a[1] - a[0] if len(a) > 1 else 0.0
        return f"{a[0]:g}:{a[-1]:g}:{step:g}"
    return value


def control_option(items: list[str] | None) -> dict | None:
    """--control NAME=DEG (repeatable) as the rig's ``controls`` (name -> deg); None when not given.
    A malformed item is one line naming the option (exit 2)."""
    if not items:
        return None
    out: dict = {}
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        try:
            deg = float(value)
        except ValueError:
            deg = None
        if not sep or not name or deg is None:
            fail(f"--control: expected NAME=DEG, a control of the specimen and its deflection in deg (got {item!r})")
        if name in out:
            fail(f"--control: {name!r} given twice")
        out[name] = deg
    return out


def core_option(text: str | None) -> Any:
    """--core-radius as typed: "auto", a number, or the text itself (then refused by the rule)."""
    if text is None or text == "auto":
        return text
    try:
        return float(text)
    except ValueError:
        return text


#: The solver's defaults, for the option help (`tunnel.aero.options.SolverOptions`: written there once).
_SOLVER = SolverOptions()

SpecimenArg = Annotated[Path, typer.Argument(help="Specimen TOML file.")]
RigOpt = Annotated[
    Path | None,
    typer.Option("--rig", help="Rig TOML file (its values are the defaults). Default: none (the defaults below)."),
]
AlphaOpt = Annotated[
    str | None,
    typer.Option(
        "--alpha",
        help="start:stop:step (stop included) or a comma list [deg]. Default: the rig file's, else "
        f"{default_of('static', 'alpha_deg')} (static), {default_of('roll-osc', 'alpha_deg')} (roll-osc), "
        f"{default_of('pitch-osc', 'alpha_deg')} (pitch-osc).",
    ),
]
WakeOpt = Annotated[
    float | None,
    typer.Option(
        "--wake-chords",
        help=f"Retained wake length [reference chords]. Default: the rig file's, else {_SOLVER.wake_chords:g}.",
    ),
]
FarOpt = Annotated[
    str | None,
    typer.Option("--far-wake", help=f"closure or truncate. Default: the rig file's, else {_SOLVER.far_wake}."),
]
StrictOpt = Annotated[
    bool, typer.Option("--strict", help="Exit with code 3 if any solver step did not converge. Default: off.")
]
OutOpt = Annotated[
    Path | None,
    typer.Option(
        "--out",
        help="Result file (HDF5). Default: reports/<specimen-stem>-<command>.h5 "
        "(fly: reports/<specimen-stem>-<maneuver-stem>.h5).",
    ),
]
PngOpt = Annotated[bool, typer.Option("--png/--no-png", help="Write PNG figures beside the result file.")]
VelocityOpt = Annotated[
    float | None, typer.Option("--velocity", help="Speed [specimen units: ft/s or m/s]; default the rig's.")
]
DensityOpt = Annotated[
    float | None,
    typer.Option("--density", help="Air density [specimen units: slug/ft^3 or kg/m^3]; default the rig's."),
]
BranchesOpt = Annotated[
    bool,
    typer.Option(
        "--branches",
        help="Also map the static branches over the angles the run passes through and record, "
        "step by step, which one the solution is nearest (/cases/NNNN/branch, /branch_map).",
    ),
]
StallOpt = Annotated[
    str | None,
    typer.Option(
        "--stall-model",
        help="paper (the seed paper's lifting line), regularised (the circulation "
        "smoothed on the chord above the stall) or spread (the separation past the stall "
        "shared along the span over half a chord; the prediction model with memory); "
        "docs/theory.md section 2. Default: the rig file's stall_model, else the specimen's "
        "[model] stall_model, else paper.",
    ),
]
SepOpt = Annotated[
    str | None,
    typer.Option(
        "--separation",
        help="static (the section table's lift) or memory (the separation point lags "
        "the angle, Goman-Khrabrov with the Hansen-Gaunaa-Madsen time constants, in every "
        "unsteady step; docs/theory.md section 2). "
        "Default: the rig file's separation, else the specimen's [model] separation, else static.",
    ),
]
ControlOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--control",
        help="NAME=DEG: deflect the specimen's control surface NAME (its [[surfaces.controls]]) by DEG "
        "[deg], trailing edge down (against the panel normal) positive, held through the run; "
        "repeatable, |DEG| < 90. Default: the rig file's controls (any --control replaces them all), "
        "else none (every control at 0).",
    ),
]
CoreOpt = Annotated[
    str | None,
    typer.Option(
        "--core-radius",
        help="Vortex core radius [reference chords], 0 allowed; 'auto' (default): the "
        "trailing-edge boundary layer, capped at 0.05 panel widths.",
    ),
]
