"""The drooped outboard wing's conclusion does not hinge on the assumed droop section.

No data exist for the drooped-leading-edge section (reference/sections.md), so
specimens/sections/naca_64_2-415_drooped.csv rests on stated assumptions
(stall at 23 deg, cl_max 1.85, a 17-deg post-stall drop).  The paper's
conclusion (Fig. 6b) is that the drooped outboard panels keep the roll damped
where the basic wing autorotates.  Checked here over stall angle +-3 deg and
cl_max +-0.1 (the perturbations of specimens/sections/build_tables.py): at
16 and 18 deg, where the basic wing autorotates (+0.10, +0.12), every variant
stays damped (Clp + Clbetadot sin(alpha) < -0.3; measured -0.39 to -0.46,
against -0.45 / -0.43 with the committed table).
"""

from __future__ import annotations

import dataclasses
import importlib.util
from pathlib import Path

import numpy as np
import pytest

from tunnel.io.toml import load_specimen
from tunnel.runs import OscillationParameters, run_oscillation
from tunnel.stepping import SolverOptions

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("build_tables", ROOT / "specimens" / "sections" / "build_tables.py")
build_tables = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(build_tables)

ALPHA = np.array([16.0, 18.0])


def _damping(specimen):
    run = run_oscillation(specimen, OscillationParameters(kind="roll-osc", alpha_deg=ALPHA), SolverOptions())
    return run.reduction["Clp_plus_Clbetadot_sin_alpha"]


def test_basic_wing_autorotates_at_these_angles():
    assert np.all(_damping(load_specimen(ROOT / "specimens" / "basic_wing.toml")) > 0.0)


@pytest.mark.parametrize("stall_shift, cl_max_shift", [(-3.0, 0.0), (3.0, 0.0), (0.0, -0.1), (0.0, 0.1),
                                                       (-3.0, -0.1)])
def test_drooped_wing_stays_damped_under_perturbed_droop(stall_shift, cl_max_shift):
    spec = load_specimen(ROOT / "specimens" / "drooped_wing.toml")
    name = next(k for k in spec.sections if "drooped" in k)
    sections = dict(spec.sections)
    sections[name] = build_tables.drooped_section(stall_shift, cl_max_shift, name=name)
    perturbed = dataclasses.replace(spec, sections=sections)
    assert np.all(_damping(perturbed) < -0.3)
