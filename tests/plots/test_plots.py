"""Figures of a run (tunnel.plots): the files render_run writes and the data behind them
(tunnel.results.plot_data, tunnel.results.span_loads).

Following conventions.md we test the data behind the plots, not pixels: the
data functions against the synthetic truth of `tests/factories.py`, and the
line data of the drawn axes against the data functions.  Figures are small
and saved at dpi 60 to keep the suite fast.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from tests import factories
from tunnel import plots
from tunnel.io.hdf5 import read_run
from tunnel.io.transaction import write_run
from tunnel.results import plot_data
from tunnel.results.span_loads import span_load

DPI = 60
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

EXPECTED = {
    "static": ["coefficients", "span-load"],
    "static-impulsive": ["coefficients", "span-load", "impulsive-start"],
    "roll-osc": ["damping", "derivatives", "loops", "time-history", "span-load-cycle"],
    "pitch-osc": ["damping", "derivatives", "loops", "time-history", "span-load-cycle"],
    "free-flight": ["longitudinal", "lateral", "span-load"],
}

BUILDERS = {
    "static": lambda: factories.static_run(branches=(0, 1)),
    "static-impulsive": lambda: factories.static_run(alphas_deg=np.arange(0.0, 25.0, 4.0), impulsive=True),
    "roll-osc": factories.roll_osc_run,
    "pitch-osc": lambda: factories.pitch_osc_run(alphas_deg=(0.0, 12.0)),
    "free-flight": factories.free_flight_run,
}


def _assert_pngs(paths, directory, stem, whats):
    assert [p.name for p in paths] == [f"{stem}-{w}.png" for w in whats]
    for path in paths:
        assert path.parent == directory
        data = path.read_bytes()
        assert data[:8] == PNG_MAGIC and len(data) > 1000, path


# --------------------------------------------------------------------------- render_run


@pytest.mark.parametrize("kind", list(EXPECTED))
def test_render_run_writes_every_figure_of_the_kind(kind, tmp_path):
    out = tmp_path / "figs"
    paths = plots.render_run(BUILDERS[kind](), out, "spec-run", dpi=DPI)
    _assert_pngs(paths, out, "spec-run", EXPECTED[kind])


@pytest.mark.parametrize("kind", ["static", "free-flight"])
def test_render_run_after_hdf5_round_trip(kind, tmp_path):
    """What read_run gives back (str arrays, plain attrs) draws like the original."""
    path = write_run(tmp_path / "run.h5", BUILDERS[kind](), "test")
    run = read_run(path)
    paths = plots.render_run(run, tmp_path, "rt", dpi=DPI)
    _assert_pngs(paths, tmp_path, "rt", EXPECTED[kind])


def test_render_run_skips_span_load_without_panels(tmp_path):
    run = factories.static_run()
    for case in run.cases:
        case.panels = {}
    paths = plots.render_run(run, tmp_path, "np", dpi=DPI)
    assert [p.name for p in paths] == ["np-coefficients.png"]


def test_render_run_rejects_unknown_kind(tmp_path):
    run = factories.static_run()
    run.rig_kind = "yaw-osc"
    with pytest.raises(ValueError, match="unknown rig kind 'yaw-osc'"):
        plots.render_run(run, tmp_path, "x")


def test_importing_plots_loads_no_matplotlib():
    code = (
        "import sys, tunnel.plots, tunnel.results.plot_data, tunnel.results.span_loads, tunnel.io.tables; "
        "print('matplotlib' in sys.modules, 'pandas' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


# --------------------------------------------------------------------------- labels and units


def test_units_and_reference_chord():
    run = factories.free_flight_run()
    assert plots.unit_of(run, "V", "state") == "ft/s"
    assert plots.unit_of(run, "phi_deg", "state") == "deg"
    assert plots.unit_of(run, "Clp_plus_Clbetadot_sin_alpha", "reduction") == "1/rad"
    assert plots.unit_of(run, "Cl", "coefficients") == "1"
    run.units = {"state/V": "kt"}
    assert plots.unit_of(run, "V", "state") == "kt"
    assert plots.quantity_label("V", "kt") == "$V$ [kt]"
    assert plots.quantity_label("Cl", "1") == "$C_l$"
    run.unit_system = "m-kg-s"
    assert plots.unit_of(run, "altitude", "state") == "m"
    # c_ref from the stored specimen TOML, overridden by the rig
    assert plot_data.reference_chord(run) == factories.C_REF
    run.rig["reference_chord"] = 3.5
    assert plot_data.reference_chord(run) == 3.5


def test_figure_labels_carry_units_and_specimen_name():
    run = factories.free_flight_run()
    run.units = {"state/V": "kt"}
    fig = plots.plot_flight_longitudinal(run)
    axes = fig.axes
    assert [ax.get_ylabel() for ax in axes] == [
        "$V$ [kt]",
        r"$\alpha$ [deg]",
        r"$\theta$ [deg]",
        "$q$ [rad/s]",
        "altitude [ft]",
        "$i_t$ [deg]",
    ]
    assert axes[-1].get_xlabel() == "$t$ [s]"
    assert "Synthetic wing" in fig.get_suptitle()
    assert axes[0].get_shared_x_axes().joined(axes[0], axes[-1])


# --------------------------------------------------------------------------- static


def test_static_curves_one_per_branch_and_direction_in_sweep_order():
    run = factories.static_run(branches=(0, 1))
    curves = plot_data.static_curves(run, "CL")
    assert [(c["branch"], c["direction"]) for c in curves] == [(0, "up"), (0, "down"), (1, "up"), (1, "down")]
    up, down = curves[0], curves[1]
    np.testing.assert_array_equal(up["alpha_deg"], np.arange(-4.0, 31.0, 2.0))
    np.testing.assert_array_equal(down["alpha_deg"], np.arange(30.0, -5.0, -2.0))
    np.testing.assert_allclose(up["values"], factories.static_lift(up["alpha_deg"], "up"))
    np.testing.assert_allclose(down["values"], factories.static_lift(down["alpha_deg"], "down"))
    # hysteresis: between reattachment and stall the branches differ
    at14 = lambda c: c["values"][np.flatnonzero(c["alpha_deg"] == 14.0)[0]]
    assert at14(up) > at14(down)

    fig = plots.plot_static_coefficients(run)
    ax = fig.axes[0]
    assert ax.get_ylabel() == "$C_L$"
    lines = [line for line in ax.lines if line.get_label() in {c["label"] for c in curves}]
    assert [line.get_label() for line in lines] == [c["label"] for c in curves]
    np.testing.assert_array_equal(lines[1].get_xdata(), down["alpha_deg"])
    np.testing.assert_array_equal(lines[1].get_ydata(), down["values"])
    # up and down are distinguishable (line style and marker)
    assert lines[0].get_linestyle() != lines[1].get_linestyle()
    assert lines[0].get_marker() != lines[1].get_marker()


def test_static_curves_fall_back_to_the_cases():
    run = factories.static_run()
    run.reduction = {}
    curves = plot_data.static_curves(run, "CL")
    assert [(c["branch"], c["direction"]) for c in curves] == [(0, "up"), (0, "down")]
    np.testing.assert_allclose(curves[0]["values"], factories.static_lift(curves[0]["alpha_deg"]))


def test_static_span_load_angles_default_and_rig_override():
    # max CL of the up sweep at 16 deg; the top is 30: 16 + 14/3 -> 20, 16 + 28/3 -> 26
    assert plot_data.static_span_load_alphas(factories.static_run()) == [16.0, 20.0, 26.0]
    run = factories.static_run(span_load_alpha_deg=[3.1, 10.0])
    assert plot_data.static_span_load_alphas(run) == [4.0, 10.0]


def test_span_load_is_cl_c_over_cref_per_surface():
    run = factories.static_run()
    case = run.cases[plot_data.case_index_at(run, 20.0)]  # up sweep, stalled outboard
    cl = case.panels["cl"][-1]
    wing = span_load(run, case)
    assert list(wing) == ["wing"]
    np.testing.assert_allclose(wing["wing"]["load"], cl[:8] * factories.C_REF / factories.C_REF)
    assert np.all(np.diff(wing["wing"]["span_station"]) > 0)
    np.testing.assert_array_equal(wing["wing"]["stalled"], case.panels["stalled"][-1][:8])
    assert wing["wing"]["stalled"].any() and not wing["wing"]["stalled"].all()
    tail = span_load(run, case, surfaces=["htail"])["htail"]
    np.testing.assert_allclose(tail["load"], cl[8:] * 1.0 / factories.C_REF)
    gamma = span_load(run, case, quantity="gamma", surfaces="all")
    assert list(gamma) == ["wing", "htail"]
    np.testing.assert_allclose(gamma["wing"]["load"], case.panels["gamma"][-1][:8])
    with pytest.raises(ValueError, match="unknown surface"):
        span_load(run, case, surfaces=["fin"])


def test_static_span_load_figure_draws_each_case_at_the_angle():
    run = factories.static_run()
    fig = plots.plot_static_span_loads(run, [14.0])
    ax = fig.axes[0]
    labelled = {line.get_label(): line for line in ax.lines}
    up = run.cases[
        [i for i, c in enumerate(run.cases) if c.attrs["alpha_deg"] == 14.0 and c.attrs["direction"] == "up"][0]
    ]
    np.testing.assert_allclose(labelled["up, symmetric"].get_ydata(), up.panels["cl"][-1][:8])
    assert "down, symmetric" in labelled and "stalled panel" in labelled
    assert ax.get_xlabel() == "span station [ft]"


def test_impulsive_start_against_chords_travelled():
    run = factories.static_run(alphas_deg=[0.0, 8.0], impulsive=True, n_t_impulsive=11)
    np.testing.assert_allclose(plot_data.travelled_chords(run, 0), np.linspace(0.0, 10.0, 11))
    fig = plots.plot_impulsive_start(run)
    line = fig.axes[0].lines[1]
    np.testing.assert_allclose(line.get_xdata(), np.linspace(0.0, 10.0, 11))
    np.testing.assert_allclose(line.get_ydata(), run.cases[1].coefficients["CL"])


# --------------------------------------------------------------------------- oscillations


def test_roll_damping_curve_recovers_the_truth():
    run = factories.roll_osc_run()
    alpha, values = plot_data.reduction_curve(run, "Clp_plus_Clbetadot_sin_alpha")
    np.testing.assert_array_equal(alpha, [0.0, 10.0, 20.0])
    np.testing.assert_allclose(values, factories.roll_damping(alpha), atol=1e-10)


def test_plot_damping_uses_the_given_arrays():
    alpha = np.array([20.0, 0.0, 10.0])
    first = np.array([0.1, -0.45, -0.2])
    second = np.array([0.05, -0.4, -0.25])
    data = {"alpha_deg": np.array([0.0, 5.0]), "Clp_plus_Clbetadot_sin_alpha": np.array([-0.47, -0.4])}
    fig = plots.plot_damping([("run A", alpha, first), ("run B", alpha, second)], data)
    ax = fig.axes[0]
    a, b, markers = ax.lines[:3]
    np.testing.assert_array_equal(a.get_xdata(), [0.0, 10.0, 20.0])  # sorted by angle
    np.testing.assert_array_equal(a.get_ydata(), [-0.45, -0.2, 0.1])
    np.testing.assert_array_equal(b.get_ydata(), [-0.4, -0.25, 0.05])
    assert a.get_marker() == "o" and a.get_linestyle() == "-"
    assert markers.get_linestyle() == "None" and markers.get_label() == "tunnel data"
    np.testing.assert_array_equal(markers.get_ydata(), [-0.47, -0.4])
    zero = [line for line in ax.lines if np.all(np.asarray(line.get_ydata()) == 0.0)]
    assert zero, "no zero line"
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["run A", "run B", "tunnel data"]
    assert ax.get_ylabel().endswith("[1/rad]")


def test_rendered_roll_damping_figure_holds_the_reduction(tmp_path):
    run = factories.roll_osc_run()
    fig = plots.roll_damping_figure(run, None)
    line = fig.axes[0].lines[0]
    np.testing.assert_array_equal(line.get_ydata(), plot_data.reduction_curve(run, "Clp_plus_Clbetadot_sin_alpha")[1])
    assert "Synthetic wing" in fig.axes[0].get_title()


def test_reduction_columns_figure_for_pitch():
    run = factories.pitch_osc_run()
    fig = plots.plot_reduction_columns(run, ("Cmq_plus_Cmalphadot", "CLq_plus_CLalphadot"))
    assert len(fig.axes) == 2
    np.testing.assert_allclose(fig.axes[0].lines[0].get_ydata(), factories.pitch_damping([0.0, 8.0, 16.0]), atol=1e-9)
    assert fig.axes[1].get_ylabel() == r"$C_{L_q} + C_{L_{\dot\alpha}}$ [1/rad]"


def test_default_angles_include_the_least_damped():
    run = factories.roll_osc_run(alphas_deg=(0.0, 4.0, 8.0, 12.0, 16.0, 20.0, 24.0))
    # damping -0.45 + 0.0275 alpha: most positive at 24, last damped (< 0) at 16
    assert plot_data.default_cycle_alphas(run) == [0.0, 16.0, 24.0]
    assert 24.0 in plot_data.default_loop_alphas(run)
    assert plot_data.default_loop_alphas(factories.roll_osc_run()) == [0.0, 10.0, 20.0]


def test_cycle_phase_indices_are_the_last_cycle():
    run = factories.roll_osc_run(cycles=3, steps_per_cycle=16)
    phases = plot_data.cycle_phase_indices(run, 0, n_phases=8)
    period = 1.0 / run.rig["frequency_hz"]
    np.testing.assert_array_equal(phases["indices"], 32 + 2 * np.arange(8))
    assert phases["cycle"] == 2
    assert np.all(phases["time"] >= 2 * period - 1e-12) and np.all(phases["time"] < 3 * period)
    np.testing.assert_allclose(phases["phase_deg"], 45.0 * np.arange(8), atol=1e-9)
    first = plot_data.cycle_phase_indices(run, 0, n_phases=4, cycle=0)
    np.testing.assert_array_equal(first["indices"], [0, 4, 8, 12])
    with pytest.raises(ValueError, match="out of range"):
        plot_data.cycle_phase_indices(run, 0, cycle=3)


def test_span_load_cycle_strip_draws_the_last_cycle():
    """One span-load axes per angle with the phases overlaid, plus the loop axes below."""
    run = factories.roll_osc_run()
    fig = plots.plot_span_load_cycle(run, [20.0], n_phases=4)
    assert len(fig.axes) == 2  # span load, then the Cl-phi loop of the same cycle
    ax, ax_loop = fig.axes
    case = run.cases[2]
    phases = plot_data.cycle_phase_indices(run, case, 4)
    (collection,) = ax.collections  # the phases' lines, in phase order
    segments = collection.get_segments()
    assert len(segments) == 4
    stalled_points = set()
    for segment, index in zip(segments, phases["indices"]):
        load = span_load(run, case, int(index))["wing"]
        np.testing.assert_allclose(segment[:, 0], load["span_station"])
        np.testing.assert_allclose(segment[:, 1], load["load"])
        stalled = load["stalled"]
        stalled_points |= set(zip(load["span_station"][stalled].round(9), load["load"][stalled].round(9)))
    assert stalled_points, "the synthetic 20 deg case stalls"
    # every stalled panel of every phase is a red marker
    (red,) = [line for line in ax.lines if line.get_label() == "stalled panel"]
    assert red.get_color() == "tab:red"
    assert set(zip(np.round(red.get_xdata(), 9), np.round(red.get_ydata(), 9))) == stalled_points
    # the legend names each phase with its displacement; phase 90 deg is the maximum bank
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    phase_texts = [t for t in texts if t.startswith("ωt")]
    assert len(phase_texts) == 4 and all("φ" in t for t in phase_texts)
    assert phase_texts[1] == "ωt = 90°, φ = +15.0°"
    assert "stalled panel" in texts and "cycle mean" in texts
    # the cycle mean is drawn too
    m, k = 16, phases["cycle"]  # factories.roll_osc_run: 16 steps per cycle
    mean = np.mean([span_load(run, case, j)["wing"]["load"] for j in range(k * m, (k + 1) * m)], axis=0)
    (mean_line,) = [line for line in ax.lines if line.get_label() == "cycle mean"]
    np.testing.assert_allclose(mean_line.get_ydata(), mean)
    # the loop axes mark the phases at (phi, Cl)
    points = ax_loop.collections[0].get_offsets()
    np.testing.assert_allclose(points[:, 0], case.state["phi_deg"][phases["indices"]])
    np.testing.assert_allclose(points[:, 1], case.coefficients["Cl"][phases["indices"]])
    assert ax_loop.get_xlabel() == r"$\phi$ [deg]" and ax_loop.get_ylabel() == "$C_l$"


def test_loop_data_area_is_pi_amplitude_out_of_phase():
    run = factories.roll_osc_run()
    k = run.reduction["reduced_frequency"][0]
    for j, alpha in enumerate((0.0, 10.0, 20.0)):
        loop = plot_data.loop_data(run, j, "Cl")
        c_out = math.radians(15.0) * k * float(factories.roll_damping(alpha))
        assert loop["area"] == pytest.approx(math.pi * 15.0 * c_out, rel=1e-9)
        assert loop["name"] == "phi_deg" and loop["n_cycles_used"] == 2
        assert loop["displacement"].size == 2 * 16 + 1
    assert plot_data.loop_data(run, 0, "Cl")["area"] < 0.0  # damped at alpha 0


def test_hysteresis_loop_figures():
    run = factories.roll_osc_run()
    fig = plots.plot_hysteresis_loops(run, [10.0])
    loop = plot_data.loop_data(run, 1, "Cl")
    np.testing.assert_allclose(fig.axes[0].lines[0].get_xdata(), loop["displacement"])
    np.testing.assert_allclose(fig.axes[0].lines[0].get_ydata(), loop["signal"])
    assert fig.axes[0].get_xlabel() == r"$\phi$ [deg]"
    pitch = plots.plot_hysteresis_loops(factories.pitch_osc_run())
    assert [ax.get_ylabel() for ax in pitch.axes[::3]] == ["$C_L$", "$C_m$"]
    assert pitch.axes[-1].get_xlabel() == r"$\alpha$ [deg]"


def test_time_histories_default_to_the_least_damped_case():
    run = factories.roll_osc_run()
    fig = plots.plot_time_histories(run)
    assert "20" in fig.get_suptitle()
    assert [ax.get_ylabel() for ax in fig.axes] == [r"$\phi$ [deg]", "$C_l$", "$C_n$", "$C_Y$"]
    np.testing.assert_array_equal(fig.axes[1].lines[0].get_ydata(), run.cases[2].coefficients["Cl"])
    assert fig.axes[-1].get_xlabel() == "$t$ [s]"


def test_span_load_animation_writes_a_gif(tmp_path):
    from PIL import Image

    run = factories.roll_osc_run(steps_per_cycle=8)
    path = plots.write_span_load_animation(run, 2, tmp_path / "anim" / "cycle.gif", dpi=40)
    assert path.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    with Image.open(path) as image:
        assert image.n_frames == 8


# --------------------------------------------------------------------------- free flight


def test_flight_snapshot_times_default_to_stall_and_peak_roll_rate():
    run = factories.free_flight_run()
    assert plot_data.flight_snapshot_times(run) == [("stall", 2.0), ("peak |p|", factories.FLIGHT_PEAK_P_TIME)]
    no_stall = factories.free_flight_run(t_stall=None)
    assert plot_data.flight_snapshot_times(no_stall) == [("peak |p|", factories.FLIGHT_PEAK_P_TIME)]
    fig = plots.plot_span_load_snapshots(run)
    assert [ax.get_title().splitlines()[0] for ax in fig.axes] == ["t = 2.00 s (stall)", "t = 3.00 s (peak |p|)"]
    index = int(np.argmin(np.abs(run.cases[0].time - 3.0)))
    np.testing.assert_allclose(fig.axes[1].lines[0].get_ydata(), span_load(run, 0, index)["wing"]["load"])
    custom = plots.plot_span_load_snapshots(run, times=[0.5, ("late", 3.9)])
    assert custom.axes[1].get_title().startswith("t = 3.90 s (late)")


def test_flight_events_tolerate_missing_and_malformed_attrs():
    run = factories.free_flight_run(t_stall=None)
    case = run.cases[0]
    assert plot_data.flight_events(case) == {}
    case.attrs.update(t_spin="soon", t_nan=float("nan"), t_flag=True, events={"t_recovery": 3.5, "bad": None})
    assert plot_data.flight_events(case) == {"recovery": 3.5}
    for key in ("p", "V", "altitude"):
        del case.state[key]
    case.controls = {}
    assert plot_data.flight_snapshot_times(run) == [("end", float(case.time[-1]))]
    fig = plots.plot_flight_lateral(run)
    assert [ax.get_ylabel() for ax in fig.axes] == [r"$\beta$ [deg]", r"$\phi$ [deg]", "$r$ [rad/s]", r"$\psi$ [deg]"]
    assert len(plots.plot_flight_longitudinal(run).axes) == 3
