"""Above the stall: several solutions, hysteresis, and exact mirror symmetry.

Reference: theory.md section 8 ("Stall", "Symmetry"); Schairer (1939) for the
existence of unsymmetrical solutions with a rolling moment in symmetric flight.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tunnel.io.toml import load_specimen
from tunnel.runs import OscillationParameters, StaticParameters, run_oscillation, run_static
from tunnel.stepping import SolverOptions

ROOT = Path(__file__).resolve().parents[1]


def _spec(name):
    return load_specimen(ROOT / "specimens" / f"{name}.toml")


def test_basic_wing_has_symmetric_and_asymmetric_solutions_above_stall():
    """At 17-20 deg the symmetric guess gives a symmetric solution (Cl exactly 0:
    the arithmetic is mirror-exact) and the asymmetric guess an asymmetric one
    whose rolling moment is of aileron size (|Cl| > 0.01; Schairer)."""
    run = run_static(_spec("basic_wing"), StaticParameters(alpha_deg=np.arange(8.0, 21.0), direction="up",
                                                           seed="asymmetric"), SolverOptions())
    red = run.reduction
    assert all(c.attrs["converged"] for c in run.cases)
    sym = red["branch"] == 0
    asym = red["branch"] == 1
    assert np.all(red["Cl"][sym] == 0.0) and np.all(red["Cn"][sym] == 0.0) and np.all(red["CY"][sym] == 0.0)
    above = asym & (red["alpha_deg"] >= 17)
    assert np.all(np.abs(red["Cl"][above]) > 0.01)
    below = asym & (red["alpha_deg"] <= 10)
    assert np.all(np.abs(red["Cl"][below]) < 1e-9)        # no asymmetric solution before the stall


def test_sweeping_up_and_down_gives_lift_hysteresis():
    """Continuation along the sweep: the up sweep stays attached past the angle where
    the down sweep is still stalled, so CL differs between directions above stall
    (by more than 0.1), and coincides below (the unique attached solution)."""
    run = run_static(_spec("basic_wing"), StaticParameters(alpha_deg=np.arange(8.0, 25.0), direction="both"),
                     SolverOptions())
    red = run.reduction
    up = {a: cl for a, cl, d in zip(red["alpha_deg"], red["CL"], red["direction"]) if d == "up"}
    down = {a: cl for a, cl, d in zip(red["alpha_deg"], red["CL"], red["direction"]) if d == "down"}
    gap = max(abs(up[a] - down[a]) for a in up)
    assert gap > 0.1
    assert abs(up[8.0] - down[8.0]) < 1e-9


def test_complete_configuration_stays_exactly_symmetric_through_the_stall():
    """Symmetric specimen (wing, tail, fin on the centreline) in symmetric pitch
    oscillation through the stall: roll, yaw and side force stay below 1e-9 at every
    step (they are exactly zero: round-off asymmetry would itself seed a wing drop)."""
    params = OscillationParameters(kind="pitch-osc", alpha_deg=np.array([12.0, 16.0]), amplitude_deg=6.0,
                                   frequency_hz=1.0, cycles=2, steps_per_cycle=24)
    run = run_oscillation(_spec("yankee"), params, SolverOptions(wake_chords=6.0))
    for case in run.cases:
        assert case.attrs["converged"]
        for name in ("Cl", "Cn", "CY"):
            assert np.max(np.abs(case.coefficients[name])) < 1e-9
        stalled = case.panels["stalled"]
        assert stalled.any()                                # the run does go through the stall
        gamma = case.panels["gamma"]
        n_wing = 8
        assert np.array_equal(gamma[:, :n_wing], gamma[:, :n_wing][:, ::-1])   # bitwise mirror
