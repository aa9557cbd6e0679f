"""The regularised stall model (`--stall-model regularised`): its smoothing term,
analytic Jacobian, neighbours, exactness below the stall and mirror symmetry.

References: docs/theory.md section 2 (the term, k = 0.035 and its source);
the second difference is the standard finite-volume one, whose exact action on
sin(kappa y) over a uniform lattice is -(4 / w^2) sin^2(kappa w / 2) sin(kappa y).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from tests.conftest import ROOT
from tests.jacobians import central_differences
from tests.stall_states import POST_STALL_RANGES, post_stall_state, same_cases
from tunnel.aero import kernels, lifting_line, stall_model
from tunnel.aero.geometry import discretize
from tunnel.aero.model import build_model
from tunnel.aero.options import SolverOptions
from tunnel.io.toml import load_specimen
from tunnel.rigs.runs import OscillationParameters, StaticParameters, run_oscillation, run_static

needs_numba = pytest.mark.skipif(not kernels.AVAILABLE, reason="numba not installed")


def _spec(name="basic_wing"):
    return load_specimen(ROOT / "specimens" / f"{name}.toml")


def test_uniform_panels_keep_the_wing_and_refuse_a_tapered_one():
    """The mesh studies' refinement: the basic wing at 16 equal panels keeps its span,
    chord, section and reference data (so the planform area is the same to round-off);
    an elliptic (tapered) wing is refused rather than re-gridded into another planform."""
    from tests.wings import elliptic_wing

    base = _spec()
    fine = base.with_uniform_panels(0, 16)
    s0, s1 = base.surfaces[0], fine.surfaces[0]
    assert s1.n_panels == 32
    np.testing.assert_allclose(np.diff(s1.stations), 1 / 16, rtol=0, atol=1e-15)
    assert set(s1.chords) == {s0.chords[0]} and set(s1.sections) == {s0.sections[0]}
    area = lambda s: s.span * np.sum(np.diff(s.stations) * s.chords[: s.n_half])
    assert area(s1) == pytest.approx(area(s0), rel=1e-14)
    assert (s1.span, s1.dihedral, s1.incidence, fine.reference_area) == (
        s0.span,
        s0.dihedral,
        s0.incidence,
        base.reference_area,
    )
    with pytest.raises(ValueError, match="one chord and one section"):
        elliptic_wing(6.0, 8).with_uniform_panels(0, 16)


def test_neighbours_are_the_lattice_neighbours():
    """Basic wing: each panel's neighbours are the next panels along the span, the two
    root panels are neighbours across the root, the tips have none; mirror images have
    the same coefficients bit for bit (sides swapped).  Yankee: no neighbour on another
    surface (wing, tail and fin are separate)."""
    lat = discretize(_spec())
    nb, cf = stall_model.spanwise_neighbours(lat)
    n = lat.n_panels
    assert nb[0, 0] == -1 and nb[n - 1, 1] == -1 and cf[0, 0] == 0.0 and cf[n - 1, 1] == 0.0
    assert np.array_equal(nb[1:, 0], np.arange(n - 1)) and np.array_equal(nb[:-1, 1], np.arange(1, n))
    assert nb[n // 2 - 1, 1] == n // 2 and nb[n // 2, 0] == n // 2 - 1  # across the root
    w = lat.width[0]
    assert np.allclose(cf[1:-1], 1.0 / w**2, rtol=1e-14, atol=0)
    for left, right in lat.pairs:
        assert np.array_equal(cf[left], cf[right][::-1])
    yank = discretize(_spec("yankee"))
    nb, _ = stall_model.spanwise_neighbours(yank)
    for i in range(yank.n_panels):
        for j in nb[i]:
            assert j < 0 or yank.surface[j] == yank.surface[i]


def test_second_difference_is_exact_on_a_sine():
    """On uniform panels the operator's action on sin(kappa y) is the finite-volume
    eigenvalue -(4/w^2) sin^2(kappa w/2) (interior panels; round-off 1e-12), which tends to
    -kappa^2 (the continuous second derivative) at second order in the width."""
    spec = _spec().with_uniform_panels(0, 16)
    aero = build_model(spec, SolverOptions(stall_model="regularised"), 103.0, 0.002377)
    lat = aero.lattice
    y = np.cumsum(lat.width) - lat.width / 2  # mid-spans, along the span (widths)
    w = lat.width[0]
    kappa = 2 * np.pi / (3 * 4.0)  # a 3-chord wave
    gamma = np.sin(kappa * y)[None, :]
    ev = lifting_line.Evaluator(
        aero.system, np.zeros((1, lat.n_panels, 3)), np.zeros((1, lat.n_panels, lat.n_panels, 3)), np.array([103.0])
    )
    D = ev.second_difference(gamma)[0]
    eig = -(4 / w**2) * np.sin(kappa * w / 2) ** 2
    assert np.max(np.abs(D[1:-1] - eig * gamma[0, 1:-1])) < 1e-12
    assert abs(eig / -(kappa**2) - 1) < (kappa * w) ** 2 / 12 * 1.01


@pytest.mark.parametrize("band", POST_STALL_RANGES)
def test_jacobian_matches_finite_differences(band):
    """The analytic Jacobian with the smoothing term (including d mu / d alpha through the
    section's curvature, or through the secant past the drop) against central
    differences, h = 1e-6: agreement within 1e-6 of
    the largest entry (truncation h^2 |F'''| ~ 1e-11, round-off 1e-16/h ~ 1e-10)."""
    aero, ev, g, alpha = post_stall_state(band=band)
    f1, f2, aux = ev.residual(g, alpha)
    mu, _ = ev.smoothing_coefficient(alpha, aux[4], aux[5])
    assert np.all(mu > 0.0)  # the term is on at every panel
    J = ev.jacobian(aux, slice(None), alpha)
    fd = central_differences(ev, g, alpha, h=1e-6)
    assert fd.shape == J.shape
    assert np.max(np.abs(J - fd)) < 1e-6 * np.max(np.abs(J))
    # and the term matters: the paper model's Jacobian differs from it by more than that
    paper = lifting_line.Evaluator(dataclasses.replace(aero.system, smoothing=0.0), ev.v_fixed, ev.A, ev.v_ref)
    Jp = paper.jacobian(paper.residual(g, alpha)[2], slice(None), alpha)
    assert np.max(np.abs(J - Jp)) > 1e-2 * np.max(np.abs(J))


@needs_numba
@pytest.mark.parametrize("band", POST_STALL_RANGES)
def test_compiled_residual_and_jacobian_equal_numpy(band):
    """The compiled residual and Jacobian carry the same term: equal to the numpy ones within
    1e-13 of the largest entry (the velocity sums are added in another order)."""
    from tests.jacobians import compiled_residual_and_jacobian

    aero, ev, g, alpha = post_stall_state(band=band)
    f1, f2, aux = ev.residual(g, alpha)
    J = ev.jacobian(aux, slice(None), alpha)
    F, Jc = compiled_residual_and_jacobian(ev, g, alpha)
    for c in range(g.shape[0]):
        ref = np.concatenate([f1[c], f2[c]])
        assert np.max(np.abs(F[c] - ref)) <= 1e-13 * np.max(np.abs(ref))
        assert np.max(np.abs(Jc[c] - J[c])) <= 1e-13 * np.max(np.abs(J[c]))


def test_below_the_stall_the_models_are_bitwise_equal():
    """Where every section slope is positive the term is exactly inactive: a static sweep
    0..12 deg and a forced roll at 4 deg give the paper model's bits."""
    spec = _spec().with_uniform_panels(0, 8)
    params = StaticParameters(alpha_deg=np.arange(0.0, 13.0, 2.0), direction="both")
    same_cases(
        run_static(spec, params, SolverOptions()), run_static(spec, params, SolverOptions(stall_model="regularised"))
    )
    osc = OscillationParameters(kind="roll-osc", alpha_deg=np.array([4.0]), cycles=2, steps_per_cycle=24)
    same_cases(
        run_oscillation(spec, osc, SolverOptions(wake_chords=4.0)),
        run_oscillation(spec, osc, SolverOptions(wake_chords=4.0, stall_model="regularised")),
    )


def test_regularised_model_is_mirror_exact_through_the_stall():
    """Symmetric static sweep 14..22 deg, regularised, the paper's 8 panels: the term is on
    (some panel past the section's stall at 15 deg: the tangent slope in the drop, the
    secant past it), converged, Cl = Cn = CY = 0.0 exactly, and the circulation is
    mirror-symmetric bit for bit."""
    spec = _spec()
    run = run_static(
        spec,
        StaticParameters(alpha_deg=np.arange(14.0, 23.0, 1.0), direction="up"),
        SolverOptions(stall_model="regularised"),
    )
    lat = discretize(spec)
    on = False
    for c in run.cases:
        assert c.attrs["converged"]
        for name in ("Cl", "Cn", "CY"):
            assert np.all(c.coefficients[name] == 0.0), name
        gam = c.panels["gamma"][-1]
        assert np.array_equal(gam[lat.pairs[:, 0]], gam[lat.pairs[:, 1]])
        a = c.panels["alpha_eff_deg"][-1]
        on |= bool(np.any(a > 15.0))
    assert on
    assert run.rig["stall_model"] == "regularised"  # recorded with the solver options (/rig)


def test_stall_model_is_checked():
    with pytest.raises(ValueError, match="stall_model"):
        SolverOptions(stall_model="smooth")
    with pytest.raises(ValueError, match="stall_model"):
        lifting_line.PanelSystem.build(discretize(_spec()), None, "smooth")


def test_cli_stall_model_option(tmp_path):
    """`--stall-model` reaches the solver and the file; a bad value is one line, exit 2,
    nothing written."""
    from typer.testing import CliRunner

    from tunnel.cli.main import app
    from tunnel.io.hdf5 import read_run

    spec = str(ROOT / "specimens" / "basic_wing.toml")
    bad = tmp_path / "bad.h5"
    res = CliRunner().invoke(app, ["static", spec, "--alpha", "4", "--stall-model", "smooth", "--out", str(bad)])
    assert res.exit_code == 2 and "Traceback" not in res.output
    assert "--stall-model" in res.output and not bad.exists()
    out = tmp_path / "ok.h5"
    res = CliRunner().invoke(
        app, ["static", spec, "--alpha", "4", "--stall-model", "regularised", "--out", str(out), "--no-png"]
    )
    assert res.exit_code == 0, res.output
    assert read_run(out).rig["stall_model"] == "regularised"


def test_post_stall_slope_is_the_tangent_then_the_secant():
    """`stall_model.stall_slope` on the basic wing's section (NACA 64(2)-415, stalls at
    15 and -20 deg), every 0.01 deg from -60 to 60 deg:
    - exactly 0 between the two stalls (positive slope there): the paper model's bits;
    - -cl' in the concave drop after each stall, where the tangent is the steeper;
    - past the drop, -(cl - cl_stall) / (alpha - alpha_stall), the secant from the stall
      point, positive although the deep-stall tangent slope is positive again;
    - continuous: no jump between neighbouring samples larger than the tangent slope's
      own largest change over 0.01 deg (no jump at the stalls or at the switches between
      tangent and secant);
    - dm/dalpha against central differences of m (h = 1e-7 rad) to 1e-5 relative, away
      from the switches and the table knots, where m is not differentiable."""
    spec = _spec()
    aero = build_model(spec, SolverOptions(stall_model="regularised"), 103.0, 0.002377)
    s = aero.system
    a = np.radians(np.arange(-60.0, 60.0, 0.01))
    idx = np.zeros(a.size, dtype=int)
    stall = np.repeat(s.stall[:1], a.size, axis=0)

    def slope(x):
        cl, dcl, _, _ = s.sections.evaluate(idx[: x.size], x)
        return stall_model.stall_slope(stall[: x.size], x, cl, dcl, s.sections.curvature(idx[: x.size], x))

    m, dm = slope(a)
    a_pos, cl_pos, a_neg, cl_neg = s.stall[0]
    assert np.degrees(a_pos) == pytest.approx(15.0) and np.degrees(a_neg) == pytest.approx(-20.0)
    between = (a >= a_neg) & (a <= a_pos)
    cl, dcl, _, _ = s.sections.evaluate(idx, a)
    assert np.all(m[between & (dcl >= 0.0)] == 0.0)
    deep = np.radians(30.0)
    k = np.argmin(np.abs(a - deep))
    assert dcl[k] > 0.0  # the deep-stall tangent is positive
    assert m[k] == pytest.approx(-(cl[k] - cl_pos) / (a[k] - a_pos), rel=1e-12) and m[k] > 1.0
    drop = (a > a_pos) & (a < np.radians(17.0))
    assert np.allclose(m[drop], -dcl[drop], rtol=0, atol=0)
    assert np.max(np.abs(np.diff(m))) <= np.max(np.abs(np.diff(dcl)))
    h = 1e-7
    mp, _ = slope(a + h)
    mm, _ = slope(a - h)
    fd = (mp - mm) / (2 * h)
    knot = np.abs(np.degrees(a) / 0.25 - np.rint(np.degrees(a) / 0.25)) < 1e-3
    tangent_p = -slope_tangent(s, idx, a + h)
    tangent_m = -slope_tangent(s, idx, a - h)
    same_side = np.sign(mp - tangent_p) == np.sign(mm - tangent_m)
    ok = ~knot & same_side & (m > 0.0)
    assert ok.sum() > 0.5 * np.sum(m > 0.0)
    assert np.max(np.abs(fd[ok] - dm[ok])) < 1e-5 * np.max(np.abs(dm[ok]))


def slope_tangent(system, idx, alpha):
    return system.sections.evaluate(idx[: alpha.size], alpha)[1]


def test_no_one_panel_stall_cells_under_the_regularised_model():
    """The defect the secant removes: at 32 panels across the span the paper model's static
    up-sweep (14-30 deg) has stall cells one panel (0.19 c) wide, panels past the drop
    (above 19 deg, where the tangent slope is positive again) between attached neighbours;
    they were solutions of the tangent-only smoothing too, which is off at every panel of
    such a cell.  Under the regularised model no cell (a run of panels past cl_max) that
    holds a panel past the drop is one panel wide; the narrowest are two panels (0.38 c,
    at 15 deg, where the sweep crosses the fold), of the order of the smoothing
    length c sqrt(k m) ~ 0.3-0.5 c (docs/theory.md section 2).  (Three panels before F2
    took the own induced angle with the term; measured.)"""
    spec = _spec().with_uniform_panels(0, 16)
    params = StaticParameters(alpha_deg=np.arange(14.0, 31.0, 1.0), direction="up")
    widths = {}
    for model in ("paper", "regularised"):
        run = run_static(spec, params, SolverOptions(stall_model=model))
        w = []
        for c in run.cases:
            a = c.panels["alpha_eff_deg"][-1]
            past = np.concatenate([[False], a > 15.0, [False]])
            edges = np.flatnonzero(np.diff(past.astype(int)))
            for lo, hi in zip(edges[::2], edges[1::2]):
                if np.any(a[lo:hi] > 19.0):
                    w.append(hi - lo)
        widths[model] = w
    assert min(widths["paper"]) == 1
    assert min(widths["regularised"]) >= 2
