"""The separation memory against measured 2-D pitch loops (docs/notes/memory2d.md).

Reference: the University of Glasgow dynamic stall database, NACA 0012, alpha = 15 +- 10 and
10 +- 10 deg, k 0.025-0.075 (Green & Giuni 2017; tests/data/dynamic_stall/), each run through
the lifting line's 2-D limit (`tunnel.rigs.section_loop.pitch_loop`) with the static polar the
section builder makes of its set's own quasi-static run (k 0.01, tests/dynamic_stall_data.py),
and measured and computed loops reduced alike (`tunnel.results.reduction.stall_loop`).

What is checked is what a one-state separation lag must share with the measured loops, with
no tolerance on the numbers: the dynamic-stall signature (a clockwise loop, lift above the
static maximum past the static stall angle, a separated downstroke that reattaches below the
static stall angle) and its trend with k (the loop widens and the reattachment moves to lower
angles as k rises).  One bound is one-sided, from the physics the model leaves out: with no
leading-edge vortex, the lag's overshoot and loop area stay below the measured ones (the
measured loops' are also larger than anything a lag can make at k = 0.01, where they carry the
section's static hysteresis).  The numbers themselves are the note's table, not a test.

CI cost: one chord per step (inside the verified wake-row spacing, 1.57 chords, docs/validation.md
section 2; the table uses 0.25) and two cycles (the table three): at k >= 0.025 a cycle is 125
chords or less and the lag's tau1 is 3 chords, so the second cycle is periodic.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

from tests.dynamic_stall_data import load_set
from tunnel.results.reduction import stall_loop
from tunnel.rigs.section_loop import pitch_loop

GLASGOW = ("Glasgow NACA 0012, 15 +- 10 deg", "Glasgow NACA 0012, 10 +- 10 deg")


@cache
def _metrics(set_name: str, k: float):
    """(measured, computed, polar): the stall_loop numbers of the set's run nearest ``k``."""
    case = min(load_set(set_name), key=lambda c: abs(c.loop.k - k))
    static = case.polar.static_curve()
    loop = pitch_loop(
        case.polar.section,
        case.loop.mean_deg,
        case.loop.amplitude_deg,
        case.loop.k,
        cycles=2,
        chords_per_step=1.0,
    )
    assert loop.converged
    measured = stall_loop(*case.loop.cycles[0], *static)
    computed = stall_loop(*loop.cycle(-1), *static)
    return measured, computed, case.polar


def test_glasgow_loop_has_the_measured_dynamic_stall_signature():
    """15 +- 10 deg at k = 0.05 (run 11012432), deep dynamic stall."""
    measured, computed, polar = _metrics(GLASGOW[0], 0.05)
    stall_deg = np.degrees(polar.section.alpha_stall_pos)
    for m in (measured, computed):
        assert m["area"] > 0.0  # clockwise: the upstroke above the downstroke
        assert m["overshoot"] > 0.0 and m["alpha_cl_max"] > stall_deg  # the stall delayed
        assert m["max_deficit"] >= 0.1 and m["alpha_reattach"] < stall_deg  # separated, reattaching late
    # no leading-edge vortex in the model: less lift overshoot and a narrower loop than measured
    assert computed["overshoot"] < measured["overshoot"]
    assert computed["area"] < measured["area"]


@pytest.mark.parametrize("set_name", GLASGOW)
def test_glasgow_k_sweep_trend(set_name):
    """k = 0.025, 0.05, 0.075: the loop area grows and the reattachment angle falls with k, in
    the measured sweep and in the computed one."""
    rows = [_metrics(set_name, k)[:2] for k in (0.025, 0.05, 0.075)]
    for which in (0, 1):
        area = [r[which]["area"] for r in rows]
        reattach = [r[which]["alpha_reattach"] for r in rows]
        assert np.all(np.diff(area) > 0.0), (which, area)
        assert np.all(np.diff(reattach) < 0.0), (which, reattach)
