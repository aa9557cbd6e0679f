"""Numbers that depend only on the physics: the vortex core, the inviscid limit, the unit system.

References: the singular Biot-Savart law (a straight segment induces nothing on its own
line); mesh convergence of the lifting line to its own converged value (Richardson
extrapolation, first order in the panel width, docs/validation.md section 2b); the
quasi-steady limit of a forced oscillation (its out-of-phase derivative tends to the
steady-rate derivative as k -> 0); and dimensional analysis (coefficients depend on the
Reynolds number and the reduced frequency, not on the unit system).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.conftest import BASIC, ROOT
from tests.wings import rectangular_wing
from tunnel.aero import kernels
from tunnel.aero.induction import ON_LINE_SIN2, ring_velocity, segment_velocity
from tunnel.aero.model import CORE_WIDTH_FRACTION, build_model, default_core_radius
from tunnel.aero.options import SolverOptions
from tunnel.conventions import DYNAMIC_VISCOSITY_SEA_LEVEL, KILOGRAMS_PER_MASS, METRES_PER_LENGTH, convert
from tunnel.frames import attitude_matrix
from tunnel.rigs.runs import OscillationParameters, StaticParameters, run_oscillation, run_static

V_SI, RHO_SI = 30.0, 1.225


# ---------------------------------------------------------------- the kernel on a segment's line


def _rotated_segment_points():
    """A segment, its midpoint and points on its extension, all rotated and moved far from
    the origin, so that the points lie on the line only to round-off (as a wing's bound
    vortex midpoints do in a rolling, pitching, yawing pose)."""
    R = attitude_matrix(0.3, 0.2, -0.4)[0]
    shift = np.array([6.0e3, -2.0e2, 35.0])
    a = R @ np.array([0.1, -0.35, 0.02]) + shift
    b = R @ np.array([0.1, 0.4, 0.05]) + shift
    pts = [R @ np.array([0.1, y, 0.02 + (y + 0.35) * 0.04]) + shift for y in (0.025, -0.2, 1.3, -2.0)]
    return a, b, np.array(pts)


@pytest.mark.parametrize("core", [0.0, 1e-9, 1e-3])
def test_no_segment_induces_on_its_own_line(core):
    a, b, pts = _rotated_segment_points()
    r1, r2 = pts - a, pts - b
    sin2 = np.sum(np.cross(r1, r2) ** 2, -1) / (np.sum(r1 * r1, -1) * np.sum(r2 * r2, -1))
    assert np.any(sin2 > 0) and np.all(sin2 <= ON_LINE_SIN2)  # off the line by round-off only
    v = segment_velocity(pts, a[None], b[None], core)
    assert np.array_equal(v, np.zeros_like(v))  # exactly zero, any core


def test_on_line_rule_leaves_every_other_point_alone():
    """Off the line the kernel is the singular law (core 0), to round-off, down to 1e-6 of the
    segment's length from it: the on-line threshold is far below any physical distance."""
    a, b = np.array([0.0, -0.5, 0.0]), np.array([0.0, 0.5, 0.0])
    h = np.array([1e-6, 1e-4, 1e-2, 1.0])
    pts = np.stack([np.zeros_like(h), 0.1 + 0 * h, h], axis=-1)
    v = segment_velocity(pts, a[None], b[None], 0.0)
    # exact: |v| = (cos t1 - cos t2) / (4 pi h) for the angles t1, t2 seen from the point
    c1 = 0.6 / np.hypot(0.6, h)
    c2 = -0.4 / np.hypot(0.4, h)
    assert np.allclose(np.abs(v[:, 0]), (c1 - c2) / (4 * np.pi * h), rtol=1e-9)


def test_compiled_kernel_takes_the_same_rule_bit_for_bit():
    compiled = kernels.compiled()
    if compiled is None:
        pytest.skip("numba path disabled")
    a, b, pts = _rotated_segment_points()
    corners = np.array([[a, b, b + [0.0, 0.0, -3.0], a + [0.0, 0.0, -3.0]]])
    pts = np.concatenate([pts, pts + 1e-3])
    for core in (0.0, 1e-2):
        want = ring_velocity(pts[None], corners[None], np.array([core]))
        got = compiled.ring_field(
            np.ascontiguousarray(pts[None]), np.ascontiguousarray(corners[None]), np.array([core])
        )
        assert np.array_equal(want, got)


# ---------------------------------------------------------------- the core model


def test_core_is_physical_on_a_coarse_lattice_and_capped_on_a_fine_one():
    nu = DYNAMIC_VISCOSITY_SEA_LEVEL["m-kg-s"] / RHO_SI
    chord = 1.0
    physical = 0.37 * (V_SI * chord / nu) ** -0.2 * chord  # Schlichting eq. 21.11
    coarse = default_core_radius(np.array([chord]), np.array([10.0]), V_SI, nu)
    fine = default_core_radius(np.array([chord]), np.array([0.05]), V_SI, nu)
    assert coarse[0] == pytest.approx(physical, rel=1e-15)
    assert fine[0] == CORE_WIDTH_FRACTION * 0.05


def _cl_alpha_and_clp(n_half, core):
    spec = rectangular_wing(6.115, n_half)
    opts = SolverOptions(core_radius=core)
    params = dict(alpha_deg=np.array([2.0]), velocity=V_SI, density=RHO_SI)
    cl_alpha = run_static(spec, StaticParameters(**params), opts).reduction["CL"][0] / math.radians(2.0)
    cl = [run_static(spec, StaticParameters(pb2v=s, **params), opts).reduction["Cl"][0] for s in (0.02, -0.02)]
    return cl_alpha, (cl[0] - cl[1]) / 0.04


@pytest.mark.slow
def test_mesh_convergence_with_the_model_core():
    """The rectangular AR 6.115 wing at 16/32/64 panels per half: the model core stays within
    0.2 % of the vanishing core and its distance shrinks with the mesh (the cap), the changes
    shrink (monotone, first order: each about half the one before), and the Richardson value of
    32 and 64 lies within 0.3 % of the one measured from 64 and 128 panels (4.2067 and -0.4385,
    docs/validation.md section 2b)."""
    model = [_cl_alpha_and_clp(n, None) for n in (16, 32, 64)]
    zero = [_cl_alpha_and_clp(n, 0.0) for n in (16, 32, 64)]
    for k in range(2):
        gaps = [abs(m[k] / z[k] - 1) for m, z in zip(model, zero)]
        assert max(gaps) < 2e-3 and gaps[0] > gaps[1] > gaps[2]
        for values in (model, zero):
            d1, d2 = values[1][k] - values[0][k], values[2][k] - values[1][k]
            assert abs(d2) < abs(d1) and 0.3 < d2 / d1 < 0.7
    assert 2 * model[2][0] - model[1][0] == pytest.approx(4.2067, rel=3e-3)
    assert 2 * model[2][1] - model[1][1] == pytest.approx(-0.4385, rel=3e-3)


# ---------------------------------------------------------------- the inviscid limit


def _forced_roll(spec, opts, frequency, steps, amplitude=5.0):
    run = run_oscillation(
        spec,
        OscillationParameters(
            kind="roll-osc",
            alpha_deg=np.array([2.0]),
            amplitude_deg=amplitude,
            frequency_hz=frequency,
            velocity=V_SI,
            density=RHO_SI,
            cycles=3,
            steps_per_cycle=steps,
        ),
        opts,
    )
    assert run.cases[0].attrs["converged"]
    return run


@pytest.mark.slow
@pytest.mark.parametrize("core", [None, 0.0])
def test_forced_roll_tends_to_the_steady_rate_damping(core):
    """Quasi-steady limit (k = 0.013): the forced roll's Clp equals the steady-rate Clp within
    1.5 %, with the model core and with none, at 12.5 chords per step.  1.5 % is the bound the
    product promises (docs/validation.md section 2b measures 0.01 % on 40 panels per half);
    before the on-line rule core 0 gave +39, before the legs turned at the trailing edge +10 %."""
    spec = rectangular_wing(6.115, 12, span=6.115, spacing="cosine", dihedral=5.0)
    opts = SolverOptions(core_radius=core)
    steady = [
        run_static(
            spec, StaticParameters(alpha_deg=np.array([2.0]), pb2v=s, velocity=V_SI, density=RHO_SI), opts
        ).reduction["Cl"][0]
        for s in (0.02, -0.02)
    ]
    clp_steady = (steady[0] - steady[1]) / 0.04
    run = _forced_roll(spec, opts, 0.02, 120)
    assert run.reduction["reduced_frequency"][0] == pytest.approx(0.0128, abs=1e-4)
    assert run.reduction["Clp_plus_Clbetadot_sin_alpha"][0] == pytest.approx(clp_steady, rel=0.015)


def test_moving_wing_without_core_has_finite_loads_bounded_by_the_steady_ones():
    """Core 0, a flat wing rolling, pitching and yawing: the bound-vortex midpoints lie on their own
    segments only to round-off once the pose mixes y and z.  Steady rates: the loads equal the
    model core's within 3 % (the core's share at 10 panels per half is 0.3 % in Clp, section 2b;
    Cl here is a sum of roll, yaw and sideslip terms of opposite sign, which magnifies it).  Forced roll and
    pitch (quasi-steady, k < 0.03): finite, and within 25 % of the steady loads at the largest
    rate or angle (before the on-line rule, Cl reached 0.6 in such a roll)."""
    spec = rectangular_wing(6.115, 10, spacing="cosine")
    opts = SolverOptions(core_radius=0.0)
    p = dict(alpha_deg=np.array([4.0]), beta_deg=3.0, qc2v=0.01, rb2v=0.01, velocity=V_SI, density=RHO_SI)
    both = [run_static(spec, StaticParameters(pb2v=s, **p), opts).reduction for s in (0.02, -0.02)]
    model = run_static(spec, StaticParameters(pb2v=0.02, **p), SolverOptions()).reduction
    for k in ("CL", "CD", "CY", "Cl", "Cm", "Cn"):
        assert np.isfinite(both[0][k][0]) and both[0][k][0] == pytest.approx(model[k][0], rel=3e-2, abs=1e-6), k
    clp = (both[0]["Cl"][0] - both[1]["Cl"][0]) / 0.04
    roll = _forced_roll(spec, opts, 0.05, 60, amplitude=5.0)
    cl = roll.cases[0].coefficients["Cl"]
    assert np.all(np.isfinite(cl))
    pb2v_max = math.radians(5.0) * 2 * math.pi * 0.05 * spec.reference_span / (2 * V_SI)  # A omega b / 2V
    assert np.max(np.abs(cl)) <= 1.25 * abs(clp) * pb2v_max
    pitch = run_oscillation(
        spec,
        OscillationParameters(
            kind="pitch-osc",
            alpha_deg=np.array([4.0]),
            amplitude_deg=2.0,
            frequency_hz=0.1,
            velocity=V_SI,
            density=RHO_SI,
            cycles=3,
            steps_per_cycle=60,
        ),
        opts,
    )
    c = pitch.cases[0].coefficients
    assert all(np.all(np.isfinite(c[k])) for k in c)
    cl_steady = [
        run_static(spec, StaticParameters(alpha_deg=np.array([a]), velocity=V_SI, density=RHO_SI), opts).reduction[
            "CL"
        ][0]
        for a in (2.0, 6.0)
    ]
    assert np.max(c["CL"]) <= 1.25 * cl_steady[1] and np.min(c["CL"]) >= cl_steady[0] / 1.25
    assert np.max(np.abs(c["Cl"])) < 1e-6


# ---------------------------------------------------------------- the unit system


def test_unit_conversions_are_exact_inverses():
    for q in ("velocity", "density"):
        x = convert(convert(1.2345, q, "m-kg-s", "ft-slug-s"), q, "ft-slug-s", "m-kg-s")
        assert x == pytest.approx(1.2345, rel=1e-15)
    assert convert(1.225, "density", "m-kg-s", "ft-slug-s") == pytest.approx(0.0023769, rel=1e-4)
    assert KILOGRAMS_PER_MASS["ft-slug-s"] == pytest.approx(14.59390294, rel=1e-9)
    # The ISA density uses the same conversion: one definition of the slug per cubic foot
    # (ISA sea level 1.225 kg/m^3 = 0.0023769 slug/ft^3, the rig files' 0.002377).
    from tunnel.flight.atmosphere import density_at

    for h_ft in (0.0, 3000.0):
        assert density_at(h_ft, "ft-slug-s") == convert(
            density_at(h_ft * 0.3048, "m-kg-s"), "density", "m-kg-s", "ft-slug-s"
        )
    assert density_at(0.0, "ft-slug-s") == pytest.approx(0.0023769, rel=1e-4)
    mu = DYNAMIC_VISCOSITY_SEA_LEVEL
    assert mu["ft-slug-s"] * KILOGRAMS_PER_MASS["ft-slug-s"] / METRES_PER_LENGTH["ft-slug-s"] == pytest.approx(
        mu["m-kg-s"], rel=1e-15
    )


def _in_feet(spec_si):
    """The same wing in ft-slug-s (every length divided by 0.3048 m/ft)."""
    import dataclasses

    f = 1.0 / METRES_PER_LENGTH["ft-slug-s"]
    surfaces = tuple(
        dataclasses.replace(
            s, root_quarter_chord=np.asarray(s.root_quarter_chord) * f, span=s.span * f, chords=np.asarray(s.chords) * f
        )
        for s in spec_si.surfaces
    )
    return dataclasses.replace(
        spec_si,
        units="ft-slug-s",
        reference_area=spec_si.reference_area * f * f,
        reference_span=spec_si.reference_span * f,
        reference_chord=spec_si.reference_chord * f,
        moment_center=np.asarray(spec_si.moment_center) * f,
        surfaces=surfaces,
    )


@pytest.mark.parametrize("core", [None, 0.0])
def test_si_and_imperial_copies_give_the_same_coefficients(core):
    """At matched Reynolds number and reduced frequency the coefficients agree to 1e-10."""
    si = rectangular_wing(6.115, 8, spacing="cosine", dihedral=5.0)
    ft = _in_feet(si)
    v_ft = convert(V_SI, "velocity", "m-kg-s", "ft-slug-s")
    rho_ft = convert(RHO_SI, "density", "m-kg-s", "ft-slug-s")
    opts = SolverOptions(core_radius=core)
    core_si = build_model(si, opts, V_SI, RHO_SI).core
    core_ft = build_model(ft, opts, v_ft, rho_ft).core
    assert np.allclose(core_ft * METRES_PER_LENGTH["ft-slug-s"], core_si, rtol=1e-12, atol=0)
    runs = []
    for spec, v, rho in ((si, V_SI, RHO_SI), (ft, v_ft, rho_ft)):
        runs.append(
            run_oscillation(
                spec,
                OscillationParameters(
                    kind="roll-osc",
                    alpha_deg=np.array([4.0]),
                    amplitude_deg=10.0,
                    frequency_hz=0.5,
                    velocity=v,
                    density=rho,
                    cycles=2,
                    steps_per_cycle=24,
                ),
                opts,
            )
        )
    a, b = (r.cases[0].coefficients for r in runs)
    for k in a:
        assert np.allclose(a[k], b[k], rtol=0, atol=1e-10), k
    assert runs[0].reduction["reduced_frequency"][0] == pytest.approx(
        runs[1].reduction["reduced_frequency"][0], rel=1e-14
    )


# ---------------------------------------------------------------- the command line and campaigns


def _si_wing(tmp_path):
    """The basic wing's geometry in metres (an SI specimen of the same section table)."""

    root = ROOT
    text = (root / "specimens" / "basic_wing.toml").read_text()
    text = text.replace('units = "ft-slug-s"', 'units = "m-kg-s"')
    text = text.replace(
        'table = "sections/naca_64_2-415.csv"',
        f'table = "{(root / "specimens" / "sections" / "naca_64_2-415.csv").as_posix()}"',
    )
    path = tmp_path / "si_wing.toml"
    path.write_text(text)
    return path


def test_si_specimen_without_rig_runs_at_si_conditions(tmp_path):
    import h5py
    from typer.testing import CliRunner

    from tunnel.cli.main import app

    out = tmp_path / "s.h5"
    res = CliRunner().invoke(
        app, ["static", str(_si_wing(tmp_path)), "--alpha", "2", "--direction", "up", "--out", str(out), "--no-png"]
    )
    assert res.exit_code == 0, res.output
    assert "rig defaults converted from ft-slug-s to m-kg-s" in res.output
    with h5py.File(out) as f:
        assert f["rig"].attrs["velocity"] == pytest.approx(31.3944, rel=1e-12)
        assert f["rig"].attrs["density"] == pytest.approx(1.225055, rel=1e-6)
        assert f["rig"].attrs["core_radius_setting"] == "auto"


def test_density_and_core_radius_options_are_recorded(tmp_path):
    import h5py
    from typer.testing import CliRunner

    from tunnel.cli.main import app

    out = tmp_path / "s.h5"
    res = CliRunner().invoke(
        app,
        [
            "static",
            str(_si_wing(tmp_path)),
            "--alpha",
            "2",
            "--direction",
            "up",
            "--velocity",
            "40",
            "--density",
            "1.0",
            "--core-radius",
            "0",
            "--out",
            str(out),
            "--no-png",
        ],
    )
    assert res.exit_code == 0, res.output
    assert "converted" not in res.output
    with h5py.File(out) as f:
        assert f["rig"].attrs["velocity"] == 40.0 and f["rig"].attrs["density"] == 1.0
        assert f["rig"].attrs["core_radius_setting"] == 0.0
        assert np.all(f["rig"].attrs["core_radius"] == 0.0)


@pytest.mark.parametrize("value", ["-1", "nan", "inf", "big"])
def test_bad_core_radius_is_one_line(tmp_path, value):
    from typer.testing import CliRunner

    from tunnel.cli.main import app

    res = CliRunner().invoke(
        app,
        [
            "static",
            str(_si_wing(tmp_path)),
            "--alpha",
            "2",
            "--core-radius",
            value,
            "--out",
            str(tmp_path / "x.h5"),
            "--no-png",
        ],
    )
    assert res.exit_code == 2 and "--core-radius" in res.output and len(res.output.strip().splitlines()) == 1
    assert not (tmp_path / "x.h5").exists()


def test_rig_in_other_units_is_refused_naming_both_files(tmp_path):

    from typer.testing import CliRunner

    from tunnel.cli.main import app

    rig = ROOT / "rigs" / "static.toml"
    spec = _si_wing(tmp_path)
    res = CliRunner().invoke(app, ["static", str(spec), "--rig", str(rig), "--out", str(tmp_path / "x.h5"), "--no-png"])
    assert res.exit_code == 2
    line = res.output.strip()
    assert len(line.splitlines()) == 1
    assert str(rig) in line and str(spec) in line and "'ft-slug-s'" in line and "'m-kg-s'" in line
    assert not (tmp_path / "x.h5").exists()


def test_campaign_converts_defaults_and_refuses_a_rig_in_other_units(tmp_path):

    from tunnel.campaign.plan import load_campaign, plan
    from tunnel.io.toml import InputError

    root = ROOT
    spec = _si_wing(tmp_path)
    good = tmp_path / "good.toml"
    good.write_text(
        f'specimens = ["{spec.as_posix()}"]\n[[runs]]\nkind = "static"\nalpha_deg = [2.0]\ncore_radius = 0.0\n'
    )
    (task,) = plan(load_campaign(good))
    assert task.params["velocity"] == pytest.approx(31.3944, rel=1e-12)
    assert task.params["density"] == pytest.approx(1.225055, rel=1e-6)
    assert task.options["core_radius"] == 0.0
    bad = tmp_path / "bad.toml"
    bad.write_text(
        f'specimens = ["{spec.as_posix()}"]\n[[runs]]\nrig = "{(root / "rigs" / "static.toml").as_posix()}"\n'
    )
    with pytest.raises(InputError, match="runs\\[0\\].rig.*'ft-slug-s'.*'m-kg-s'"):
        plan(load_campaign(bad))


def test_a_units_override_cannot_move_a_run_out_of_its_specimens_units(tmp_path):
    """A campaign's ``units = "m-kg-s"`` on a ft-slug-s specimen ran with the metric defaults'
    velocity and density (31.39 and 1.225, read as ft/s and slug/ft^3) under the specimen's
    ft-slug-s: refused now, naming the campaign's key, as a rig file in other units is; the
    same through `tunnel.run`.  An override equal to the specimen's units changes nothing."""
    import tunnel
    from tunnel.campaign.plan import load_campaign, plan
    from tunnel.config.validation import ConfigError
    from tunnel.io.toml import InputError

    campaign = tmp_path / "c.toml"
    campaign.write_text(
        f'specimens = ["{BASIC.replace(chr(92), "/")}"]\n'
        '[[runs]]\nkind = "static"\nalpha_deg = [2.0]\nunits = "m-kg-s"\n'
    )
    with pytest.raises(
        InputError, match=r"runs\[0\]\.units: 'm-kg-s' is not the specimen's unit system \('ft-slug-s'\)"
    ):
        plan(load_campaign(campaign))
    wing = tunnel.load_specimen(BASIC)
    with pytest.raises(ConfigError, match="'m-kg-s' is not the specimen's unit system"):
        tunnel.run(wing, "static", alpha_deg=[2.0], units="m-kg-s")
    same = tunnel.api.configure("static", wing, {"units": "ft-slug-s"}).config
    assert same == tunnel.api.configure("static", wing, {}).config


def test_a_steady_wake_with_the_closure_builds_one_row_whatever_its_length():
    """With the far-wake closure one row stands for the steady wake (`tunnel.aero.wake.steady_wake`):
    a static sweep gives the same bits at 8 chords of retained wake and at 1e12, and the second
    no longer builds the 1e12 chords' rows first (29 TiB) to keep one."""
    import tunnel

    wing = tunnel.load_specimen(BASIC)
    short = tunnel.run(wing, "static", alpha_deg=[5.0, 15.0], direction="up").reduction
    long = tunnel.run(wing, "static", alpha_deg=[5.0, 15.0], direction="up", wake_chords=1e12).reduction
    for key in ("CL", "CD", "Cm"):
        assert np.array_equal(short[key].to_numpy(), long[key].to_numpy()), key
