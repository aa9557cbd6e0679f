"""AVL CONTROL lines as the specimen's control surfaces (docs/theory.md section 11, "Controls").

References: AVL's reading and meshing rules for CONTROL (a control acts on an interval declared
on both its sections; gain and the hinge's distance from the leading edge interpolated along
it; the hinge vector and SgnDup from the lower section; the image deflected by SgnDup), and
AVL itself (optvl 2.5.0, AVL's Fortran) as the oracle of the control derivatives.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from tests.avl_corpus import import_thin
from tests.avl_oracle import avl, have_optvl

#: An AR 8 tapered wing (span 10, chords 1.5 to 1.0, straight leading edge) with a flap on the
#: inboard 40 % of each half (SgnDup +1) and an aileron on the outboard 40 % (SgnDup -1), and
#: a fin of aspect ratio 1.8 above it with a rudder (Xhinge 0.7, the default hinge vector and
#: SgnDup).  AVL's flap derivatives converge slowly with the chordwise panels (the hinge's
#: slope discontinuity): the test takes Nchord 24 (AVL solves it in about 8 s; 48, near AVL's
#: limit of 50 per surface, takes 50 s).
FILE = """Flap, aileron and rudder
0.0
0  0  0.0
12.5  1.25  10.0
0.3  0.0  0.0
SURFACE
Wing
{nc}  1.0  32  -2.0
YDUPLICATE
0.0
SECTION
0.0  0.0  0.0  1.5  0.0
CONTROL
flap  1.0  0.75  0 0 0  1
SECTION
0.0  2.0  0.0  1.3  0.0
CONTROL
flap  1.0  0.75  0 0 0  1
SECTION
0.0  3.0  0.0  1.2  0.0
CONTROL
aileron  1.0  0.75  0 0 0  -1
SECTION
0.0  5.0  0.0  1.0  0.0
CONTROL
aileron  1.0  0.75  0 0 0  -1
SURFACE
Fin
{nc}  1.0  12  1.0
SECTION
4.0  0.0  0.2  1.0  0.0
CONTROL
rudder  1.0  0.7
SECTION
4.4  0.0  1.7  0.7  0.0
CONTROL
rudder  1.0  0.7
"""


def _import(tmp_path: Path, text: str, name: str = "c.avl"):
    p = tmp_path / name
    p.write_text(text)
    toml, spec, lines, _ = import_thin(p)
    return p, spec, "\n".join(lines), toml.read_text(encoding="utf-8")


def _rate(spec, name: str, q: str) -> float:
    """d q / d delta [per deg] of the control ``name`` at alpha 0: central differences of the
    static rig at -1 and +1 deg (the flap model is linear there: its large-deflection factor K'
    is 1 up to 10 deg, `tunnel.sections.flaps.K_PRIME`)."""
    from tunnel.aero.options import SolverOptions
    from tunnel.rigs.runs import StaticParameters, run_static

    out = []
    for deg in (-1.0, 1.0):
        params = StaticParameters(
            alpha_deg=np.array([0.0]), velocity=100.0, density=0.002377, direction="up", controls={name: deg}
        )
        r = run_static(spec, params, SolverOptions())
        assert all(bool(c.attrs["converged"]) for c in r.cases), name
        out.append(float(r.reduction[q][0]))
    return 0.5 * (out[1] - out[0])


def test_controls_land_on_the_sections_that_carry_them(tmp_path):
    """Span ranges between the sections' panel edges, chord fraction 1 - Xhinge, gain times the
    cosine of the hinge line's sweep (AVL rotates the normals about the hinge line), the image's
    gain SgnDup times it; every panel wholly in or out of its control."""
    _, spec, lines, _ = _import(tmp_path, FILE.format(nc=8))
    assert "CONTROL" not in lines  # everything mapped
    wing, fin = spec.surfaces
    assert wing.kind == "mirrored" and fin.kind == "single"
    flap, aileron = wing.controls
    hinge_cos = 1.0 / math.hypot(1.0, 0.075)  # the hinge at 0.75 c: x from 1.125 to 0.975 over y 0 to 2
    assert (flap.name, flap.span_start, flap.span_end) == ("flap", 0.0, pytest.approx(0.4, abs=1e-12))
    assert (aileron.name, aileron.span_start, aileron.span_end) == ("aileron", pytest.approx(0.6, abs=1e-12), 1.0)
    for c in (flap, aileron):
        assert c.chord_fraction == pytest.approx(0.25, abs=1e-12)
        assert c.gain == pytest.approx(hinge_cos, rel=1e-12)
        w = c.panel_weights(wing.stations)
        assert set(np.unique(w)) <= {0.0, 1.0}
    assert flap.left_gain == flap.gain and aileron.left_gain == -aileron.gain
    (rudder,) = fin.controls
    assert (rudder.span_start, rudder.span_end) == (0.0, 1.0)
    assert rudder.chord_fraction == pytest.approx(0.3, abs=1e-12)
    # hinge points 0.7 c aft of the leading edges: x 4.7 at z 0.2, 4.89 at z 1.7
    assert rudder.gain == pytest.approx(1.5 / math.hypot(0.19, 1.5), rel=1e-12)


HEAD = """Controls
0.0
{iysym}  0  0.0
10.0  1.0  10.0
0.0  0.0  0.0
SURFACE
Wing
1  1.0  10  0.0
{ydup}
SECTION
0.0  {y0}  0.0  1.0  0.0
{c0}
SECTION
0.0  {y1}  0.0  1.0  0.0
{c1}
"""


def _one(tmp_path, c0, c1, *, iysym=0, ydup="YDUPLICATE\n0.0", y0=0.0, y1=5.0):
    return _import(tmp_path, HEAD.format(iysym=iysym, ydup=ydup, c0=c0, c1=c1, y0=y0, y1=y1))


def test_what_cannot_be_mapped_is_said(tmp_path):
    """A leading-edge flap, an all-moving surface, a flap chord above 0.5 c, a hinge vector
    normal to the span line (a rotation about z of a wing's normals leaves them in place): not
    mapped, with a notice each; a control on one section only acts nowhere, as in AVL (noticed)."""
    cases = [
        ("CONTROL\nslat 1.0 -0.2", "a leading-edge flap"),
        ("CONTROL\nstab", "an all-moving surface (Xhinge 0)"),
        ("CONTROL\nbig 1.0 0.3", "a flap chord of 0.7 c"),
        ("CONTROL\nodd 1.0 0.75 0 0 1", "no component along the span line"),
    ]
    for c, said in cases:
        _, spec, lines, _ = _one(tmp_path, c, c)
        assert spec.surfaces[0].controls == () and said in lines and "not mapped" in lines, lines
    _, spec, lines, _ = _one(tmp_path, "CONTROL\nflap 1.0 0.75", "")
    assert spec.surfaces[0].controls == () and "it acts on no interval" in lines


def test_varying_gain_and_hinge_take_the_span_weighted_mean(tmp_path):
    """Xhinge 0.7 at the root and 0.8 at the tip of a rectangular wing: AVL's hinge chord fraction
    runs linearly from 0.3 to 0.2 along the span; the specimen's control takes its mean over the
    strips (AVL's equal spacing here: 0.25) and says so."""
    _, spec, lines, _ = _one(tmp_path, "CONTROL\nflap 1.0 0.7", "CONTROL\nflap 1.0 0.8")
    (c,) = spec.surfaces[0].controls
    assert c.chord_fraction == pytest.approx(0.25, rel=1e-12)
    assert "varies along the span" in lines
    # the hinge line swept by atan(0.1 / 5): its cosine in the gain
    assert c.gain == pytest.approx(5.0 / math.hypot(0.1, 5.0), rel=1e-12)


def test_signs_of_hinge_vector_sgndup_and_images(tmp_path):
    """A hinge vector against the section order deflects the other way; YDUPLICATE about y != 0
    gives two single surfaces, the image's control SgnDup times the gain over the mirrored range;
    under the header's iYsym the image deflects symmetrically whatever SgnDup says (noticed)."""
    _, spec, _, _ = _one(tmp_path, "CONTROL\na 1.0 0.75 0 -1 0 -1", "CONTROL\na 1.0 0.75")
    (c,) = spec.surfaces[0].controls
    assert (c.gain, c.left_gain) == (-1.0, 1.0)
    text = "CONTROL\na 2.0 0.75 0 0 0 -1"
    _, spec, _, _ = _one(tmp_path, text, text, ydup="YDUPLICATE\n-1.0", y0=1.0, y1=3.0, iysym=0)
    right, image = spec.surfaces
    assert right.kind == image.kind == "single"
    (cr,), (ci,) = right.controls, image.controls
    assert (cr.span_start, cr.span_end, cr.gain) == (0.0, 1.0, 2.0)
    assert (ci.span_start, ci.span_end, ci.gain) == (0.0, 1.0, -2.0)
    _, spec, lines, _ = _one(tmp_path, text, text, ydup="", iysym=1)
    (c,) = spec.surfaces[0].controls
    assert c.gain == c.left_gain == 2.0 and "SgnDup: under the header's iYsym" in lines


@pytest.mark.skipif(not have_optvl(), reason="optvl (the avl extra) is not installed")
def test_control_derivatives_against_avl(tmp_path):
    """The flap's CL_delta and Cm_delta, the aileron's Cl_delta and the rudder's Cn_delta per
    degree at alpha 0 (central differences of the static rig at -1 and +1 deg) against AVL's
    on the same file (Nchord 24).  Measured (tunnel / AVL): 1.017, 1.028, 0.939, 0.915; against
    AVL at Nchord 48: 1.004, 1.026, 0.928, 0.907.

    Tolerances of a lifting line against a vortex lattice for a flap: the lifting line puts the
    flap in as thin-airfoil theory's angle offset (exact in two dimensions) at its one control
    point; a lattice loads the flap's chord aft, where the trailing vortices' downwash is weaker,
    so its three-dimensional flap effectiveness is higher, the more so where the downwash varies
    most along the chord: at a tip and at low aspect ratio.  And AVL's own flap derivatives
    still rise with its chordwise panels (CL_delta 0.02262, 0.02324, 0.02354 at Nchord 12, 24,
    48 on this wing: about 2.6 % short of their limit at 24, 1.3 % at 48).  Hence: the flap on
    the inboard AR 8 wing 0.97-1.05 (and its Cm_delta, with the lift at the quarter chord and the section's
    flap moment from thin-airfoil theory, 0.95-1.07); the outboard aileron 0.88-1.0 (as
    tests/aero/test_controls.py finds on the AA-1 planform, 0.934); the rudder on a fin of
    aspect ratio 1.8, 0.85-1.0.  Signs: equal (the same conventions, checked here)."""
    path, spec, _, _ = _import(tmp_path, FILE.format(nc=24))
    ref = avl(path)
    assert "failed" not in ref, ref["output"][-2000:]
    d = ref["control_derivatives"]
    for name, q, lo, hi in (
        ("flap", "CL", 0.97, 1.05),
        ("flap", "Cm", 0.95, 1.07),
        ("aileron", "Cl", 0.88, 1.0),
        ("rudder", "Cn", 0.85, 1.0),
    ):
        ours, theirs = _rate(spec, name, q), d[f"d{q}/d{name}"]
        assert lo < ours / theirs < hi, (name, q, ours, theirs)


#: Twin fins at y = +-2 (one fin and YDUPLICATE 0), each with a rudder: SgnDup -1 deflects the
#: image's trailing edge to the same side (a mirrored rotation of the opposite sign), +1 to the
#: opposite side (the yawing moments cancel).
TWIN = """Twin fins
0.0
0  0  0.0
3.0  0.85  3.0
0.0  0.0  0.0
SURFACE
Fin
24  1.0  12  1.0
YDUPLICATE
0.0
SECTION
4.0  2.0  0.2  1.0  0.0
CONTROL
rudder  1.0  0.7  0 0 0  {sgn}
SECTION
4.4  2.0  1.7  0.7  0.0
CONTROL
rudder  1.0  0.7  0 0 0  {sgn}
"""


@pytest.mark.skipif(not have_optvl(), reason="optvl (the avl extra) is not installed")
def test_twin_rudders_follow_sgndup_as_avl(tmp_path):
    """Twin fins as one mirrored surface: with SgnDup -1 the rudders yaw together, the tunnel's
    Cn_delta within 0.85-1.0 of AVL's (the fins of aspect ratio 1.8 of the test above; measured
    0.913, AVL at Nchord 24); with SgnDup +1 they cancel, in AVL and here (Cn_delta 0 to
    round-off)."""
    got = {}
    for sgn in (-1, 1):
        path, spec, _, _ = _import(tmp_path, TWIN.format(sgn=sgn), name=f"twin{sgn}.avl")
        got[sgn] = (_rate(spec, "rudder", "Cn"), avl(path)["control_derivatives"]["dCn/drudder"])
    ours, theirs = got[-1]
    assert 0.85 < ours / theirs < 1.0, got
    assert abs(got[1][0]) < 1e-9 * abs(ours) and abs(got[1][1]) < 1e-9 * abs(theirs), got
