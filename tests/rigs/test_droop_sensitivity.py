"""The drooped outboard wing's conclusion does not hinge on the assumed droop section.

No data exist for the drooped-leading-edge section (reference/sections.md), so
specimens/sections/naca_64_2-415_drooped.csv rests on stated assumptions
(stall at 23 deg, cl_max 1.85, a 17-deg post-stall drop).  The paper's
conclusion (Fig. 6b) is that the drooped outboard panels keep the roll damped
where the basic wing autorotates.  Checked here over stall angle +-3 deg and
cl_max +-0.1 (the perturbations of specimens/sections/build_tables.py): at
18 deg, 60 steps per cycle (the main job's rig otherwise), where the basic wing
autorotates (+0.154; docs/validation.md section 4: past the stall the branch a
cycle follows depends on the step, and at the main job's 120 steps the basic
wing stays damped there), every variant stays damped (Clp + Clbetadot sin(alpha)
< -0.3).

The free-flight conclusion (Fig. 9: with the droop and the asymmetric seed
the outboard panels never stall and there is no wing drop) is checked in the
same way in the weakening directions (stall angle -3 deg, cl_max -0.1, both),
on the paper's seeded entry (rigs/departure_seeded.toml) flown coarser to
stay cheap: dt 0.02 s, the seed kept at 0.3 s (15 steps), 4 chords of wake,
4 s.  The same flight of the basic wing is the control: it drops its right
wing, past 60 deg (measured 84 deg at 4 s with the legs turning at the
trailing edge, docs/theory.md section 3; 90 deg at 3.56 s before: past the
stall the timing of the drop depends on the step and the discretisation, its
direction does not).  Every droop variant keeps |phi| below 30 deg (measured 6.2 deg committed, 12.3 to
14.5 deg perturbed) and no outboard wing panel stalls (their alpha_eff
peaks near 16 deg against a droop stall angle of 20-23 deg).
"""

from __future__ import annotations

import dataclasses
import importlib.util

import numpy as np
import pytest

from tests.conftest import ROOT
from tunnel.aero.options import SolverOptions
from tunnel.config.maneuver import ControlStep, Maneuver
from tunnel.flight.free_flight import flight_state, fly
from tunnel.io.toml import load_specimen
from tunnel.rigs.runs import OscillationParameters, run_oscillation

_spec = importlib.util.spec_from_file_location("build_tables", ROOT / "specimens" / "sections" / "build_tables.py")
build_tables = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(build_tables)

ALPHA = np.array([18.0])
STEPS_PER_CYCLE = 60


def _perturbed(stem: str, stall_shift: float, cl_max_shift: float):
    """The committed specimen with its droop section rebuilt with the stall angle and cl_max shifted."""
    spec = load_specimen(ROOT / "specimens" / f"{stem}.toml")
    name = next(k for k in spec.sections if "drooped" in k)
    sections = dict(spec.sections)
    sections[name] = build_tables.drooped_section(stall_shift, cl_max_shift, name=name)
    return dataclasses.replace(spec, sections=sections)


def _damping(specimen):
    run = run_oscillation(
        specimen,
        OscillationParameters(kind="roll-osc", alpha_deg=ALPHA, steps_per_cycle=STEPS_PER_CYCLE),
        SolverOptions(),
    )
    return run.reduction["Clp_plus_Clbetadot_sin_alpha"]


def test_basic_wing_autorotates_at_these_angles():
    assert np.all(_damping(load_specimen(ROOT / "specimens" / "basic_wing.toml")) > 0.0)


@pytest.mark.parametrize("stall_shift, cl_max_shift", [(-3.0, 0.0), (3.0, 0.0), (0.0, -0.1), (0.0, 0.1), (-3.0, -0.1)])
def test_drooped_wing_stays_damped_under_perturbed_droop(stall_shift, cl_max_shift):
    assert np.all(_damping(_perturbed("drooped_wing", stall_shift, cl_max_shift)) < -0.3)


SEEDED = Maneuver(
    tail_incidence_deg=-9.0, schedule=(ControlStep(-15.0, event="stall"),), seed_steps=15, duration=4.0, dt=0.02
)


def _flight(specimen):
    res = fly(specimen, SEEDED, SolverOptions(wake_chords=4.0))
    return res, flight_state(res)["phi_deg"]


def _outboard_wing_panels(specimen):
    from tunnel.aero.geometry import discretize

    lat = discretize(specimen)
    wing = np.nonzero(np.asarray(lat.surface) == specimen.surface_index("wing"))[0]
    return np.concatenate([wing[:2], wing[-2:]])  # two panels per half: the drooped ones


def test_basic_airplane_drops_its_right_wing_on_the_coarse_seeded_entry():
    res, phi = _flight(load_specimen(ROOT / "specimens" / "yankee.toml"))
    assert np.max(phi) >= 60.0 and np.max(np.abs(phi)) == np.max(phi)


@pytest.mark.parametrize("stall_shift, cl_max_shift", [(0.0, 0.0), (-3.0, 0.0), (0.0, -0.1), (-3.0, -0.1)])
def test_drooped_airplane_does_not_drop_a_wing_under_perturbed_droop(stall_shift, cl_max_shift):
    perturbed = _perturbed("yankee_drooped", stall_shift, cl_max_shift)
    res, phi = _flight(perturbed)
    assert np.max(np.abs(phi)) < 30.0
    outboard = _outboard_wing_panels(perturbed)
    assert not np.any(res.history.stalled[:, 0, outboard])
