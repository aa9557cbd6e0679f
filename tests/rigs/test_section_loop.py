"""One section in sinusoidal pitch through the lifting line's 2-D limit (`tunnel.rigs.section_loop`).

References: Theodorsen's C(k) for the circulatory lift of a pitch about the quarter chord,
C_L = 2 pi C(k) [alpha + (c / 2V) alpha_dot] (NACA Report 496; unsteady.md's values), with a
linear 2 pi section, and the steady lift of the 2-D-limit wing against thin-aerofoil theory.
The tolerances are the discretisation's: the lumped-vortex element's discrete wake measured in
docs/validation.md section 2 (within 2.6 % and 1.3 deg of C(k) to k = 0.2 at 40 steps per
cycle, the element's own error), so 3 % and 2 deg here at the finer default step; the
trailing vortices 500 chords away take cl / (2 pi AR) = 1.6e-4 rad per unit cl off the angle,
0.1 % of the steady lift (bound 0.2 %).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import hankel2

from tests.wings import linear_section
from tunnel.rigs.section_loop import SPAN_CHORDS, pitch_loop


def _theodorsen(k: float) -> complex:
    return hankel2(1, k) / (hankel2(1, k) + 1j * hankel2(0, k))


@pytest.mark.parametrize("k", [0.05, 0.1, 0.2])
def test_attached_loop_follows_theodorsen(k):
    amp = 1.0
    loop = pitch_loop(linear_section(), 0.0, amp, k)
    assert loop.converged
    w = 2.0 * k
    z = 2.0 * np.mean(loop.cl * np.sin(w * loop.time)) + 2j * np.mean(loop.cl * np.cos(w * loop.time))
    ratio = z / (2.0 * math.pi * math.radians(amp) * (1.0 + 1j * k))
    ck = _theodorsen(k)
    assert abs(ratio) == pytest.approx(abs(ck), rel=0.03)
    assert abs(math.degrees(np.angle(ratio / ck))) < 2.0
    # a linear section never separates: the memory's state stays at 1
    assert np.max(np.abs(loop.separation - 1.0)) < 1e-12  # the lag's weights add to 1 to round-off


def test_steady_lift_is_the_sections():
    loop = pitch_loop(linear_section(), 2.0, 1e-9, 0.1, cycles=2)
    expected = 2.0 * math.pi * math.radians(2.0) / (1.0 + 1.0 / SPAN_CHORDS)
    assert loop.cl[0] == pytest.approx(expected, rel=2e-3)


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"reduced_frequency": 0.0}, "reduced_frequency"),
        ({"reduced_frequency": math.inf}, "reduced_frequency"),
        ({"cycles": 2, "keep_cycles": 2}, "keep_cycles"),
        ({"chords_per_step": 0.0}, "chords_per_step"),
    ],
)
def test_bad_input(kw, match):
    args = {"reduced_frequency": 0.1, **kw}
    with pytest.raises(ValueError, match=match):
        pitch_loop(linear_section(), 0.0, 1.0, args.pop("reduced_frequency"), **args)
