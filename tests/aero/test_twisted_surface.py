"""A twisted surface (`Surface.twist`, the panels of an imported AVL surface): its panels share
trailing legs, and twist leaves the lift slope alone.

Linear theory: twist adds a load distribution at zero angle of attack and does not change
CL_alpha (the lift slope is the solution's response to a uniform angle).  The lattice keeps it
only if the trailing legs of two panels that share an edge coincide: legs along each panel's
own turned chord would diverge by the panels' difference of twist, a vortex pair half a panel
width from the next control point, whose induced velocity grows as the panels narrow (measured
before the legs were shared: CL_alpha of the wing below fell 4.626, 4.577, 4.544, 4.510 at 16,
32, 64, 128 panels per half, without converging).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from tests.wings import linear_section
from tunnel.aero.geometry import discretize
from tunnel.aero.options import SolverOptions
from tunnel.rigs.runs import StaticParameters, run_static
from tunnel.specimen import Specimen, Surface


def _wing(n_half: int, tip_twist_deg: float) -> Specimen:
    """Rectangular, AR 8, chord 1, linear twist 0 at the root to ``tip_twist_deg`` at the tip."""
    y = (np.arange(n_half) + 0.5) / n_half
    half = np.radians(tip_twist_deg) * y
    surf = Surface(
        name="wing",
        kind="mirrored",
        root_quarter_chord=np.zeros(3),
        span=8.0,
        dihedral=0.0,
        incidence=0.0,
        sweep=0.0,
        stations=np.linspace(0.0, 1.0, n_half + 1),
        chords=np.ones(2 * n_half),
        sections=("linear",) * (2 * n_half),
        twist=np.concatenate([half[::-1], half]) if tip_twist_deg else None,
    )
    sec = linear_section()
    return Specimen("twisted", "ft-slug-s", 8.0, 8.0, 1.0, np.zeros(3), (surf,), {"linear": sec})


def test_neighbours_share_their_trailing_legs():
    """The trailing-edge points behind a shared edge are one point for both panels (equal chords);
    an untwisted surface is the lattice it always was."""
    lat = discretize(_wing(8, -3.0))
    n = lat.n_panels
    np.testing.assert_array_equal(lat.trailing_b[: n - 1], lat.trailing_a[1:])
    plain = discretize(_wing(8, 0.0))
    zero = discretize(replace(_wing(8, 0.0), surfaces=(replace(_wing(8, 0.0).surfaces[0], twist=np.zeros(16)),)))
    for key in ("a", "b", "control", "trailing_a", "trailing_b", "chord_dir", "normal"):
        assert np.array_equal(getattr(plain, key), getattr(zero, key)), key


@pytest.mark.parametrize("n_half", [16, 32])
def test_twist_leaves_the_lift_slope(n_half):
    """CL_alpha of the wing with 3 deg of washout against the untwisted wing on the same mesh,
    linear sections, core 0 (the inviscid verification setting, docs/theory.md section 3): equal
    to 0.2 %, the second-order difference of the turned panel frames (1 - cos 3 deg = 0.14 %)."""
    out = []
    for twist in (0.0, -3.0):
        run = run_static(
            _wing(n_half, twist),
            StaticParameters(alpha_deg=np.array([-1.0, 1.0]), velocity=100.0, density=0.002377, direction="up"),
            SolverOptions(core_radius=0.0),
        )
        assert all(c.attrs["converged"] for c in run.cases)
        cl = run.reduction["CL"]
        out.append((cl[1] - cl[0]) / math.radians(2.0))
    assert out[1] == pytest.approx(out[0], rel=2e-3), out
