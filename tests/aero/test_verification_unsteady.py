"""Unsteady verification in the 2-D limit (theory.md section 8).

An elliptic wing of aspect ratio 100 with the whole wake kept behaves, strip
by strip, like a 2-D lumped-vortex element (bound vortex at c/4, control
point at 3c/4) shedding a discrete wake: its impulsive-start lift follows
Wagner's function and its harmonic response Theodorsen's C(k).  The 3-D
trailing-vortex downwash develops over the span (100 chords), so within the
simulated 20 chords the lift sits up to about 1.5 % above the 2-D value and
its normalisation by the wing's own steady (3-D) lift carries that; that and
the discrete wake's start (initial lift about 0.4, not 0.5) set the
tolerances, which are theory.md's.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.special import hankel2

from tests.wings import elliptic_wing
from tunnel.aero.model import build_model
from tunnel.aero.options import SolverOptions
from tunnel.rigs.march import Prescribed, march
from tunnel.rigs.motions import FixedAttitude, PitchOscillation
from tunnel.rigs.runs import StaticParameters, run_static


def wagner(s):
    """R. T. Jones's approximation (NACA Report 681)."""
    return 1 - 0.165 * np.exp(-0.0455 * s) - 0.335 * np.exp(-0.3 * s)


def theodorsen(k):
    return hankel2(1, k) / (hankel2(1, k) + 1j * hankel2(0, k))


def _aero(spec, **kw):
    opts = SolverOptions(core_radius=0.0, **kw)
    return build_model(spec, opts, 1.0, 1.0)


def _steady_cl(spec, alpha):
    run = run_static(
        spec,
        StaticParameters(alpha_deg=np.array([math.degrees(alpha)]), velocity=1.0, density=1.0),
        SolverOptions(core_radius=0.0),
    )
    return run.reduction["CL"][0]


def impulsive_start():
    """The impulsive start of the 2-D-limit wing (4 panels per half, ds = 0.5 semichord, 40
    semichords, whole wake): semichords travelled s, lift / steady lift, and whether every
    step converged (also docs/scripts/verification_tables.py)."""
    spec = elliptic_wing(100.0, 4, span=100.0)
    aero = _aero(spec, keep_whole_wake=True, far_wake="truncate")
    c = spec.reference_chord
    ds = 0.5
    dt = ds * c / 2
    alpha = math.radians(2.0)
    rig = FixedAttitude(np.array([alpha]), np.zeros(1), np.zeros((1, 3)), 1.0)
    hist = march(Prescribed(aero, rig, dt, 1.0, start="impulsive"), np.arange(int(40 / ds) + 1) * dt)
    ratio = hist.coefficients["CL"][:, 0] / _steady_cl(spec, alpha)
    return 2 * hist.time / c, ratio, bool(hist.converged.all())


def pitch_response(k):
    """Circulatory lift of the 2-D-limit wing pitching about the quarter chord at reduced
    frequency ``k`` (40 steps per cycle, 4 cycles, the last kept) over the quasi-steady
    amplitude CL_alpha (alpha + c/2V alpha_dot): a complex ratio, C(k) in the 2-D limit
    (also docs/scripts/verification_tables.py)."""
    spec = elliptic_wing(100.0, 4, span=100.0)
    aero = _aero(spec, keep_whole_wake=True)
    c = spec.reference_chord
    omega = 2 * k / c
    amp = math.radians(1.0)
    rig = PitchOscillation(np.array([0.0]), amp, omega, 1.0)
    spc, cycles = 40, 4
    dt = 2 * math.pi / omega / spc
    hist = march(Prescribed(aero, rig, dt, 1.0), np.arange(cycles * spc + 1) * dt)
    sel = slice((cycles - 1) * spc, cycles * spc)
    t = hist.time[sel]
    cl = hist.coefficients["CL"][sel, 0]
    response = 2 * np.mean(cl * np.sin(omega * t)) + 2j * np.mean(cl * np.cos(omega * t))
    return response / (_steady_cl(spec, amp) * (1 + 1j * k))


def test_impulsive_start_follows_wagner():
    """Lift after an impulsive start / steady lift within 3 % of Wagner for s >= 3
    semichords (4 panels per half, ds = 0.5 semichord, 40 semichords, whole wake)."""
    s, ratio, converged = impulsive_start()
    assert converged
    late = s >= 3
    assert np.max(np.abs(ratio[late] / wagner(s[late]) - 1)) < 0.03
    assert 1 / 3 - 0.01 < ratio[0] < 0.5  # the discrete wake's start


def test_impulsive_start_settles_to_the_steady_solution():
    """With the far-wake closure, the impulsive start of a moderate wing settles on
    the steady flat-wake solution: after 40 chords the lift is within 0.5 % of it
    (Wagner's deficit left at s = 80 is 0.4 %)."""
    from tests.wings import rectangular_wing

    spec = rectangular_wing(6.0, 4)
    aero = _aero(spec, wake_chords=10.0)
    c = spec.reference_chord
    rig = FixedAttitude(np.array([0.05]), np.zeros(1), np.zeros((1, 3)), 1.0)
    hist = march(Prescribed(aero, rig, c / 2, 1.0, start="impulsive"), np.arange(81) * (c / 2))
    steady = _steady_cl(spec, 0.05)
    assert hist.coefficients["CL"][-1, 0] == pytest.approx(steady, rel=5e-3)


@pytest.mark.parametrize("k", [0.05, 0.1, 0.2])
def test_harmonic_pitch_follows_theodorsen(k):
    """Circulatory lift of a pitch oscillation about the quarter chord, normalised by
    the quasi-steady amplitude CL_alpha (alpha + c/2V alpha_dot): amplitude within
    5 % and phase within 3 deg of C(k) (40 steps per cycle, 4 cycles, last kept)."""
    ratio = pitch_response(k)
    ck = theodorsen(k)
    assert abs(ratio) == pytest.approx(abs(ck), rel=0.05)
    assert abs(math.degrees(np.angle(ratio / ck))) < 3.0
