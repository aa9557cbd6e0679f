"""The static rig's tail incidence (``tail_incidence_deg``, ``tunnel static --tail-incidence``)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from tests.conftest import BASIC, YANKEE
from tunnel.aero.options import SolverOptions
from tunnel.config.rigs import ConfigError, StaticRig, assess, override
from tunnel.io.toml import load_specimen
from tunnel.rigs.runs import run_static


def test_the_tail_incidence_is_the_specimens_tail_turned():
    """Reference: the same sweep of a specimen whose tail is set to -9 deg in the file itself
    (the geometry `tunnel.flight.trim.AeroCache` gives free flight): identical bit for bit."""
    yankee = load_specimen(YANKEE)
    k = yankee.surface_index("tail")
    turned = yankee.with_surface(k, dataclasses.replace(yankee.surfaces[k], incidence=math.radians(-9.0)))
    rig = StaticRig(alpha_deg=(0.0, 8.0, 16.0), direction="up")
    a = run_static(yankee, override(rig, {"tail_incidence_deg": -9.0}), SolverOptions())
    b = run_static(turned, rig, SolverOptions())
    for name in ("CL", "CD", "Cm"):
        np.testing.assert_array_equal(a.reduction[name], b.reduction[name])
    assert a.rig["tail_incidence_deg"] == -9.0 and "tail_incidence_deg" not in b.rig
    assert not np.array_equal(a.reduction["Cm"], run_static(yankee, rig, SolverOptions()).reduction["Cm"])


def test_a_specimen_without_a_tail_is_refused():
    with pytest.raises(ConfigError) as info:
        assess(StaticRig(tail_incidence_deg=-5.0), load_specimen(BASIC), 8.0)
    assert info.value.key == "tail_incidence_deg"
