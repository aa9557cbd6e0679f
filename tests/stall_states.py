"""States past the stall shared by the stall-model tests: a post-stall lifting-line state
of the basic wing in roll, a bitwise comparison of two runs' cases, and a counter of the
branch search's re-solves."""

from __future__ import annotations

import numpy as np

from tests.conftest import ROOT
from tunnel.aero import lifting_line
from tunnel.aero.influence import induce_call_by_call
from tunnel.aero.model import build_model
from tunnel.aero.options import SolverOptions
from tunnel.aero.wake import initial_wake
from tunnel.io.toml import load_specimen
from tunnel.rigs.motions import RollOscillation

#: Post-stall ranges of the random states [deg]: the concave drop after cl_max (15-19 deg,
#: where the tangent slope is the steeper), past the drop (the Viterna-Corrigan deep-stall
#: branch, positive tangent slope: the secant from the stall point acts), and past the
#: negative stall (the secant from the negative stall point).
POST_STALL_RANGES = ((15.5, 18.5), (20.0, 40.0), (-40.0, -21.0))


def post_stall_state(n_half=6, seed=1, band=POST_STALL_RANGES[0]):
    """A 2 n_half panel basic wing in roll at 17-19 deg, its influence and a state with
    every panel's angle in ``band`` [deg] and a random circulation."""
    spec = load_specimen(ROOT / "specimens" / "basic_wing.toml").with_uniform_panels(0, n_half)
    aero = build_model(spec, SolverOptions(stall_model="regularised", wake_chords=2.0), 103.0, 0.002377)
    rig = RollOscillation(np.radians(np.array([17.0, 18.0, 19.0])), np.radians(15.0), 2 * np.pi * 0.3, 103.0)
    pose = rig.pose(0.4)
    dt = spec.reference_chord / (4 * 103.0)
    wake = initial_wake(aero, pose, dt, True)
    speed = np.sqrt(np.sum(pose.velocity**2, axis=1))
    kin, shed, A, v = induce_call_by_call(aero, None, pose, wake, dt, speed, False)
    n = aero.lattice.n_panels
    rng = np.random.default_rng(seed)
    alpha = np.radians(rng.uniform(*band, size=(3, n)))
    g = rng.uniform(0.8, 1.6, size=(3, n))
    ev = lifting_line.Evaluator(aero.system, v[:, :n], A[:, :n], speed)
    return aero, ev, g, alpha


def same_cases(a, b):
    for x, y in zip(a.cases, b.cases):
        for name in x.coefficients:
            assert np.array_equal(x.coefficients[name], y.coefficients[name]), name
        for name in x.panels:
            assert np.array_equal(x.panels[name], y.panels[name]), name
        assert np.array_equal(x.solver["iterations"], y.solver["iterations"])


def count_nearest_branch(monkeypatch):
    """Count the cases that `tunnel.aero.recovery.nearest_branch` is asked to re-solve."""
    from tunnel.aero import recovery

    calls = []
    original = recovery.nearest_branch

    def counted(model, sol, bad, *args):
        calls.append(bad.size)
        return original(model, sol, bad, *args)

    monkeypatch.setattr(recovery, "nearest_branch", counted)
    return calls
