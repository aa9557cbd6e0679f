"""Campaign files: which specimens, rigs and grids a batch runs, and what it compares against.

Validated by the same mechanism as the rigs (`tunnel.config.validation.validate`); planned
and run by `tunnel.campaign.plan` and `tunnel.campaign.batch`.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, model_validator

from tunnel.config.rigs import ConfigModel, override
from tunnel.config.validation import ConfigError

# --------------------------------------------------------------------------- campaigns

Name = Annotated[str, Field(min_length=1)]
Names = Name | Annotated[list[Name], Field(min_length=1)]

#: Rig parameters a campaign run may give as a list: one task per combination.
GRID = ("frequency_hz", "amplitude_deg", "velocity")


def _label(value: str) -> str:
    if any(c in value for c in "/\\ "):
        raise ValueError(f"must not contain '/', '\\' or spaces (got {value!r})")
    return value


class CampaignRun(BaseModel):
    """One ``[[runs]]`` table of a campaign file.  Keys other than these are rig parameters
    (overrides of the rig file or of the kind's defaults, applied by `override`)."""

    model_config = ConfigDict(strict=True, extra="allow", allow_inf_nan=False, frozen=True)

    label: Annotated[Name, AfterValidator(_label)] | None = None
    rig: Name | None = None
    kind: Literal["static", "roll-osc", "pitch-osc", "rotary"] | None = None
    specimens: Names | None = None
    strict: bool | None = None
    png: bool | None = None
    notes: str | None = None

    @model_validator(mode="after")
    def _rig_or_kind(self):
        if self.rig is None and self.kind is None:
            raise ValueError("needs 'rig' (a rig file) or 'kind'")
        return self


class CampaignCompare(ConfigModel):
    """One ``[[compare]]`` table: tunnel data against runs (specimen stem and run label, or "*")."""

    data: Name
    specimen: Name = "*"
    run: Name = "*"
    notes: str | None = None


class CampaignFile(ConfigModel):
    """A campaign file (``rigs/campaigns/README.md``): paths resolve against ``root``."""

    name: Name | None = None
    root: Name = "."
    out: Name | None = None
    specimens: Names | None = None
    png: bool = True
    strict: bool = False
    runs: Annotated[
        tuple[CampaignRun, ...], BeforeValidator(lambda v: tuple(v) if isinstance(v, list) else v), Field(min_length=1)
    ]
    compare: Annotated[
        tuple[CampaignCompare, ...], BeforeValidator(lambda v: tuple(v) if isinstance(v, list) else v)
    ] = ()
    notes: str | None = None


def grid_axes(values: dict) -> list[tuple[str, int]]:
    """The grid axes of a campaign run's parameters, (key, number of values) in `grid_points`'
    order, counted without expanding them: the `GRID` keys and the controls given a list."""
    axes = [(k, len(v)) for k in GRID if isinstance(v := values.get(k), list)]
    controls = values.get("controls")
    if isinstance(controls, dict):
        axes += [(f"controls.{name}", len(v)) for name, v in controls.items() if isinstance(v, list)]
    return axes


def grid_points(config, values: dict) -> list[dict]:
    """Expand a campaign run's parameters into its grid points and validate each against ``config``.

    ``values`` maps rig keys to values; a `GRID` key may hold a list, and so may each
    control of ``controls`` (one point per deflection).  Returns
    one dict of changes per point (grid keys in `GRID` order, the last
    varying fastest).  Raises `ConfigError` with the key path of the first bad
    value (``frequency_hz[1]`` for a list element).
    """
    from itertools import product

    allowed = set(type(config).model_fields) - {"kind", "notes"}
    for k in values:
        if k not in allowed:
            raise ConfigError(k, f"not a parameter of a {config.kind} run (allowed: {', '.join(sorted(allowed))})")
    axes = []
    for k in GRID:
        v = values.get(k)
        if isinstance(v, list):
            if not v:
                raise ConfigError(k, "expected at least 1 value (got 0)")
            axes.append([(k, i, x) for i, x in enumerate(v)])
    controls = values.get("controls")
    held: dict = {}
    if isinstance(controls, dict):  # a control given a list of deflections is an axis too
        for name, v in controls.items():
            if isinstance(v, list):
                if not v:
                    raise ConfigError(f"controls.{name}", "expected at least 1 value (got 0)")
                axes.append([(f"controls.{name}", i, x) for i, x in enumerate(v)])
            else:
                held[name] = v
    scalars = {k: v for k, v in values.items() if not (k in GRID and isinstance(v, list))}
    if isinstance(controls, dict):
        scalars["controls"] = held
    try:
        override(config, scalars)
    except ConfigError as exc:
        raise exc from None
    points = []
    for combo in product(*axes):
        changes = dict(scalars)
        changes.update({k: x for k, _, x in combo if not k.startswith("controls.")})
        if isinstance(controls, dict):  # the axes' values in the file's order of the controls
            point = {k[len("controls.") :]: x for k, _, x in combo if k.startswith("controls.")}
            changes["controls"] = {name: point.get(name, held.get(name)) for name in controls}
        try:
            override(config, changes)
        except ConfigError as exc:
            field = exc.key.split("[")[0]
            field = field if field.startswith("controls.") else field.split(".")[0]
            where = {k: i for k, i, _ in combo}
            if field in where:
                raise ConfigError(f"{exc.key}[{where[field]}]", exc.message) from None
            raise
        points.append(changes)
    return points
