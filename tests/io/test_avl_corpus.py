"""The AVL corpus (tests/data/avl/, README there): every file imported and solved, against AVL.

The corpus files are written for tunnel from AVL's reading rules (every keyword, inches and
feet, Nspan 0, trailing words and comments, Sspace variants, AFILE with X1 X2, CONTROL, a body,
iYsym, YDUPLICATE about y != 0, a gap).  For each, AVL itself (optvl 2.5.0: AVL's Fortran)
gave the reference, tests/data/avl/reference.csv (tests/data/avl/make_data.py): CL_alpha,
Cm_alpha and Clp at alpha 0 on the file refined until they settle.  The tunnel imports the
file with thin-airfoil tables (lift slope 2 pi x CLAF, AVL's own section model, so that the
comparison is of the methods alone) and runs the static rig at alpha -1, +1 deg and pb/2V
-0.02, +0.02 (`tests.avl_corpus.derivatives`).

Tolerances of a lifting line against a vortex lattice, each measured (docs/notes/avl.md):

* CL_alpha within 3 %.  The lifting line has one chordwise element per strip, collocated at
  3/4 chord (Weissinger's method), which tends to lifting-surface theory (docs/theory.md
  section 2: elliptic wings within 0.6 % of a converged lattice).  Converged on both sides the
  rectangular AR 8 wing is 0.8 % below AVL's lattice (core 0: 4.548 against 4.586), the swept
  tapered AR 4.3 wing 1.1 %; the vortex core's cap on graded meshes takes another 0.2-0.6 %
  (docs/notes/avl.md, finding 1); the files' own meshes are within 0.3 % of their converged
  value (the panels' control points at AVL's control stations).  Measured: -0.9 to -1.6 %.
  The flat-plate fuselage (aspect ratio 0.12, kept a lifting surface) 5 %: measured -3.3 %.
* The neutral point, -Cm_alpha / CL_alpha in reference chords, within 0.02: the lifting line
  puts each strip's lift at its quarter chord, a lattice moves it with the chordwise loading
  (forward near a free tip, aft of a kink): measured 0.003-0.013.  The flat-plate fuselage
  0.07: a lattice (and slender-wing theory) put a slender plate's lift near its leading edge,
  the lifting line at its quarter chord, 1.5 ft aft on this 6-ft plate: measured 0.054.
* Clp within 3 %: roll loads sit outboard, where the lifting line's tip resolution matters
  most; measured -0.8 to -2.3 %.

Where optvl is installed (the ``avl`` extra), AVL also reads each file here: its reading is the
import's, its strips are the panels (count, edges, chords: 1e-9 of the reference span), and its
derivatives on the file as written are reference.csv's.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.avl_corpus import (
    avl_derivatives,
    copy_corpus,
    corpus_files,
    derivatives,
    import_thin,
    reference,
    strip_mismatch,
)
from tests.avl_oracle import avl, compare_reading, have_optvl
from tunnel.io.avl import parse_avl

REF = reference()
FILES = corpus_files()

#: Per file: (CL_alpha relative, neutral point [Cref], Clp relative) tolerances (module notes).
TOLERANCE = {name: (0.03, 0.02, 0.03) for name in FILES}
TOLERANCE["flat_fuselage.avl"] = (0.05, 0.07, 0.03)


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    work = tmp_path_factory.mktemp("corpus")
    copy_corpus(work)
    return work


@pytest.fixture(scope="module")
def solved(corpus):
    """Each file imported (thin-airfoil tables) and its derivatives: name -> (toml, spec, lines, d)."""
    out = {}
    for name in FILES:
        toml, spec, lines, _ = import_thin(corpus / name)
        out[name] = (toml, spec, lines, derivatives(spec))
    return out


def test_the_corpus_is_complete():
    """Every file has its reference, and the corpus uses every keyword AVL's reader knows."""
    assert sorted(REF) == FILES
    text = "\n".join(_path(name).read_text(encoding="utf-8").upper() for name in FILES)
    words = {line.split()[0][:4] for line in text.splitlines() if line.split()}
    for key in ("SURF", "BODY", "COMP", "INDE", "YDUP", "SCAL", "TRAN", "ANGL", "SECT", "NACA", "AIRF", "AFIL"):
        assert key in words, key
    for key in ("BFIL", "CDCL", "CLAF", "CONT", "DESI", "EOF", "END"):
        assert key in words, key


def _path(name):
    from tests.avl_corpus import CORPUS

    return CORPUS / name


@pytest.mark.parametrize("name", FILES)
def test_corpus_file_solves_and_agrees_with_avl(solved, name):
    """Imported, solved in attached flow (converged, a bounded number of Newton iterations), and
    CL_alpha, the neutral point and Clp within the module's tolerances of AVL's converged values."""
    _, spec, lines, d = solved[name]
    assert d["converged"] and d["iterations"] <= 20, d
    r = REF[name]
    tol_cl, tol_np, tol_clp = TOLERANCE[name]
    assert d["CL_alpha"] == pytest.approx(r["ref_CL_alpha"], rel=tol_cl), (d, r)
    xnp, xnp_ref = -d["Cm_alpha"] / d["CL_alpha"], -r["ref_Cm_alpha"] / r["ref_CL_alpha"]
    assert abs(xnp - xnp_ref) <= tol_np, (xnp, xnp_ref)
    assert d["Clp"] == pytest.approx(r["ref_Clp"], rel=tol_clp), (d, r)


@pytest.mark.parametrize("name", FILES)
def test_avl_reads_the_file_as_the_import_does(corpus, solved, name):
    """optvl reads the same file: the reading (header, numbers, flags, controls), the strips
    (count, quarter-chord edge points and chords at AVL's control stations: 1e-9 of the span, AVL
    and the import both in double precision), and the derivatives of reference.csv."""
    if not have_optvl():
        pytest.skip("optvl (the avl extra) is not installed")
    path = corpus / name
    geom = parse_avl(path)
    data = avl(path)
    assert "failed" not in data, data["output"][-2000:]
    assert compare_reading(geom, data) == []
    toml, spec, _, _ = solved[name]
    scale = spec.reference_span / geom.bref
    n_avl, n_panels, ends, chords = strip_mismatch(spec, geom, data, scale)
    expected = n_avl * (2 if geom.iysym != 0 else 1)
    assert n_panels == expected
    assert ends <= 1e-9 * spec.reference_span and chords <= 1e-9 * spec.reference_span, (ends, chords)
    own = avl_derivatives(path)
    r = REF[name]
    for q in ("CL_alpha", "Cm_alpha", "Clp"):
        assert own[q] == pytest.approx(r[f"avl_{q}"], rel=1e-5, abs=1e-6), q


def test_inches_and_the_mass_file(solved):
    """tapered_inches.avl is in inches and its .mass file says so (Lunit = 0.0254 m): the
    specimen is in feet (span 180 in = 15 ft) and says where the unit came from."""
    toml, spec, lines, _ = solved["tapered_inches.avl"]
    assert spec.reference_span == pytest.approx(15.0, rel=1e-12)
    assert spec.reference_area == pytest.approx(7560.0 / 144.0, rel=1e-12)
    assert "Lunit = 0.0254 m" in toml.read_text(encoding="utf-8")


def test_the_corpus_notices(solved):
    """What the corpus has that the tunnel does not model is said, one line per kind, in the
    import's output: the all-moving rudder and the design variables, CDCL, the nacelle bodies mapped, the
    kept low-aspect plate, the 3.32-style X1 X2 of a quoted AFILE name being the whole chord (no
    notice), END skipped."""
    lines = {name: "\n".join(v[2]) for name, v in solved.items()}
    assert "CONTROL: rudder: an all-moving surface (Xhinge 0)" in lines["tail_fin.avl"]
    assert "DESIGN: not mapped" in lines["tail_fin.avl"]
    assert "CDCL: not mapped" in lines["dihedral_break.avl"]
    assert "airfoil X1 X2" not in lines["dihedral_break.avl"]
    assert "aspect ratio 0.117" in lines["flat_fuselage.avl"] and "kept a lifting surface" in lines["flat_fuselage.avl"]
    assert "ignored" in lines["inline_symmetric.avl"]
    _, spec, _, _ = solved["flat_fuselage.avl"]
    assert [b.name for b in spec.bodies] == ["Nacelle", "Nacelle (YDUP)"]
    assert spec.bodies[0].y == -spec.bodies[1].y == pytest.approx(1.8)
    text = solved["tail_fin.avl"][0].read_text(encoding="utf-8")
    assert "# CONTROL aileron" in text and "SgnDup -1" in text and "# CONTROL rudder" in text
    _, spec, _, _ = solved["tail_fin.avl"]
    assert spec.control_names == ("flap", "aileron", "elevator")


def test_a_corpus_file_with_neuralfoil_tables(corpus):
    """The default import (NeuralFoil's tables at the Reynolds number of 100 ft/s over Cref, in
    the feet the .mass file gives: Re 2.36e6): two NACA tables built, the wing solved in attached
    flow, its CL_alpha that of the thin-airfoil import within 3 % (the tables' lift slopes,
    0.1105 and 0.1107 /deg for the 0012 and 2412 fitted over -2..2 deg, are 0.8-0.9 % above
    thin-airfoil theory's 2 pi = 0.1097 /deg; their zero-lift angles do not enter the slope)."""
    from tunnel.cli.imports import run_import_avl
    from tunnel.io.toml import load_specimen

    assert run_import_avl(corpus / "tapered_inches.avl", corpus / "nf.toml", None, 100.0) == 0
    spec = load_specimen(corpus / "nf.toml")
    assert sorted(spec.sections) == ["naca_0012", "naca_2412"]
    d = derivatives(spec)
    thin = derivatives(import_thin(corpus / "tapered_inches.avl")[1])
    assert d["converged"]
    assert d["CL_alpha"] == pytest.approx(thin["CL_alpha"], rel=0.03), (d, thin)


@pytest.mark.xfail(
    reason="a tail in the wing's wake plane: the static rig lays the flat wake along the flight path, so at "
    "alpha +-1 deg the discrete trailing legs pass within 0.08 ft of the tail's control points (the core cap, "
    "0.05 panel widths, is too small to smear them into a sheet there) and the tail panels' angles change "
    "unevenly along the span (0 to 0.4 deg per deg of alpha); AVL lays its wake along x and stays linear "
    "(docs/notes/avl.md, finding 2)",
    strict=False,
)
def test_a_tail_in_the_wake_plane(corpus):
    """tail_fin.avl with its tail moved into the wing's plane (z 0): Cm_alpha against AVL's on the
    same file, within the corpus's neutral-point tolerance (0.02 Cref)."""
    text = (corpus / "tail_fin.avl").read_text(encoding="utf-8")
    text = text.replace("4.3   0.0   0.3   0.8", "4.3   0.0   0.0   0.8").replace("4.45  1.6   0.3", "4.45  1.6   0.0")
    path = corpus / "coplanar.avl"
    path.write_text(text, encoding="utf-8")
    _, spec, _, _ = import_thin(path)
    d = derivatives(spec)
    # AVL (optvl) on this file: CL_alpha 5.0878, Cm_alpha -1.0281 (its neutral point 0.202 Cref); measured
    # here CL_alpha 4.970, Cm_alpha -0.861: the neutral point 0.029 Cref forward of AVL's
    xnp = -d["Cm_alpha"] / d["CL_alpha"]
    assert abs(xnp - 1.0281 / 5.0878) <= 0.02, (xnp, d)
    assert math.isfinite(xnp)
    np.testing.assert_allclose(d["CL_alpha"], 5.0878, rtol=0.03)
