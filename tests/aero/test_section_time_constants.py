"""The separation memory's time constants as a section input (`[sections.NAME]` keys
``tau_separation``, ``tau_pressure`` in semichords; docs/notes/memory2d.md).

References: the defaults are the published constants bit for bit (Hansen, Gaunaa & Madsen,
Risoe-R-1354, 2004: T_f = 6, T_p = 1.5 semichords), so stating them changes no bit of a run;
tau = 0 stated in the file is the table's run bit for bit (the quasi-static limit,
tests/aero/test_dynamic_stall.py); per-panel constants keep the analytic Jacobian (central
differences) and the exact mirror symmetry of docs/theory.md section 2.
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.conftest import ROOT
from tests.jacobians import central_differences
from tunnel.aero import kernels, lifting_line
from tunnel.aero.dynamic_stall import (
    HGM_TF_SEMICHORDS,
    HGM_TP_SEMICHORDS,
    SeparationLag,
    StepMemory,
    TimeConstants,
    published_time_constants,
    section_time_constants,
)
from tunnel.aero.geometry import discretize
from tunnel.aero.influence import induce_call_by_call
from tunnel.aero.model import build_model
from tunnel.aero.options import SolverOptions
from tunnel.aero.stall_model import SharedSeparation, memory_coefficient
from tunnel.aero.wake import initial_wake
from tunnel.io.toml import InputError, load_specimen
from tunnel.rigs.motions import RollOscillation
from tunnel.rigs.runs import OscillationParameters, run_oscillation
from tunnel.specimen import SectionMemory

MEMORY = SolverOptions(wake_chords=4.0, separation="memory")


def _with_keys(directory, name: str, keys: str, section: str = "naca_64_2_415"):
    """``specimens/NAME.toml`` with ``keys`` added to its table ``[sections.SECTION]``, written
    into ``directory`` beside a link to the specimens' section tables."""
    text = (ROOT / "specimens" / f"{name}.toml").read_text()
    head = f"[sections.{section}]"
    assert text.count(head) == 1
    end = text.index("\n", text.index(head))
    text = text[: end + 1] + keys + "\n" + text[end + 1 :]
    if not (directory / "sections").exists():
        (directory / "sections").symlink_to(ROOT / "specimens" / "sections")
    out = directory / f"{name}.toml"
    out.write_text(text)
    return out


@pytest.fixture
def specimen_file(tmp_path):
    return lambda name, keys, section="naca_64_2_415": _with_keys(tmp_path, name, keys, section)


def test_defaults_are_the_published_constants_bit_for_bit():
    assert section_time_constants() == published_time_constants()
    assert section_time_constants(HGM_TF_SEMICHORDS, HGM_TP_SEMICHORDS) == published_time_constants()
    assert section_time_constants(4.0) == TimeConstants(2.0, published_time_constants().tau2)
    assert section_time_constants(None, 3.0) == TimeConstants(published_time_constants().tau1, 1.5)
    spec = load_specimen(ROOT / "specimens" / "basic_wing.toml")
    assert spec.section_memory == {}
    model = build_model(spec, MEMORY, 103.0, 0.002377)
    assert np.all(model.lag_tau1 == 3.0) and np.all(model.lag_tau2 == 0.75)
    assert model.lag_tau1.shape == (model.lattice.n_panels,)
    assert build_model(spec, SolverOptions(), 103.0, 0.002377).lag_tau1 is None


def test_the_keys_reach_every_panel_of_the_section(specimen_file):
    path = specimen_file("drooped_wing", "tau_separation = 4.0\ntau_pressure = 2.5")
    spec = load_specimen(path)
    assert spec.section_memory == {"naca_64_2_415": SectionMemory(4.0, 2.5)}
    model = build_model(spec, MEMORY, 103.0, 0.002377)
    names = [model.lattice.section_names[k] for k in model.lattice.section]
    basic = np.array([n == "naca_64_2_415" for n in names])
    assert basic.any() and (~basic).any()
    assert np.all(model.lag_tau1[basic] == 2.0) and np.all(model.lag_tau2[basic] == 1.25)
    # the drooped panels' section states nothing: the published constants
    assert np.all(model.lag_tau1[~basic] == 3.0) and np.all(model.lag_tau2[~basic] == 0.75)


def test_reynolds_indexed_tables_share_their_sections_constants(specimen_file):
    # tail and fin panels of different chords take different tables of one section
    path = specimen_file("yankee_re", "tau_separation = 5.0", section="naca_65_1_012")
    model = build_model(load_specimen(path), MEMORY, 103.0, 0.002377)
    surface = np.asarray(model.lattice.surface)
    wing = surface == 0
    assert len(set(np.asarray(model.lattice.section)[~wing].tolist())) > 1  # several tables
    assert np.all(model.lag_tau1[~wing] == 2.5) and np.all(model.lag_tau1[wing] == 3.0)
    assert np.all(model.lag_tau2 == 0.75)


@pytest.mark.parametrize(
    "keys, where",
    [
        ("tau_separation = -1.0", "sections.naca_64_2_415.tau_separation"),
        ('tau_pressure = "fast"', "sections.naca_64_2_415.tau_pressure"),
        ("tau_pressure = nan", "sections.naca_64_2_415.tau_pressure"),
        ("tau_separation = inf", "sections.naca_64_2_415.tau_separation"),
        ("tau_seperation = 4.0", "sections.naca_64_2_415.tau_seperation"),
    ],
)
def test_bad_keys_are_one_line_naming_the_key(specimen_file, keys, where):
    path = specimen_file("basic_wing", keys)
    with pytest.raises(InputError) as err:
        load_specimen(path)
    assert err.value.key == where and "\n" not in str(err.value)


def _pitch(spec, options=MEMORY):
    osc = OscillationParameters(
        kind="pitch-osc", alpha_deg=np.array([15.0]), amplitude_deg=10.0, frequency_hz=1.0, cycles=2, steps_per_cycle=16
    )
    return run_oscillation(spec, osc, options)


def _same_cases(a, b):
    for x, y in zip(a.cases, b.cases, strict=True):
        for name in x.coefficients:
            assert np.array_equal(x.coefficients[name], y.coefficients[name]), name
        for name in ("gamma", "alpha_eff_deg", "cl"):
            assert np.array_equal(x.panels[name], y.panels[name]), name


def test_stating_the_defaults_changes_no_bit_and_zero_is_the_table(specimen_file, monkeypatch):
    """The basic wing in pitch 15 +- 10 deg through the stall: the file stating T_f = 6 and
    T_p = 1.5 gives the run without the keys bit for bit; T_f = T_p = 0 gives the table's run
    (no memory) bit for bit on the numpy path (the quasi-static limit), and other values move it."""
    base = load_specimen(ROOT / "specimens" / "basic_wing.toml")
    same = load_specimen(specimen_file("basic_wing", "tau_separation = 6.0\ntau_pressure = 1.5"))
    _same_cases(_pitch(base), _pitch(same))
    other = _pitch(load_specimen(specimen_file("basic_wing", "tau_separation = 2.0\ntau_pressure = 0.5")))
    assert np.max(np.abs(other.cases[0].coefficients["CL"] - _pitch(base).cases[0].coefficients["CL"])) > 1e-3
    monkeypatch.setattr(kernels, "_MODULE", False)
    zero = load_specimen(specimen_file("basic_wing", "tau_separation = 0.0\ntau_pressure = 0.0"))
    _same_cases(_pitch(base, SolverOptions(wake_chords=4.0)), _pitch(zero))


def test_per_panel_constants_keep_the_jacobian_and_the_mirror(specimen_file):
    """The drooped wing, its two sections with different constants, under the spread model
    with memory (each panel's lift depends on its neighbours' angles through the shared
    separation point, with their own tau2): the analytic Jacobian against central differences
    (h = 1e-6, within 1e-6 of the largest entry: truncation h^2 |F'''| ~ 1e-11, round-off
    1e-16 / h ~ 1e-10), and a symmetric pitch through the stall stays mirror-exact."""
    spec = load_specimen(specimen_file("drooped_wing", "tau_separation = 3.0\ntau_pressure = 3.0"))
    aero = build_model(
        spec.with_split_panels("wing", 2),
        SolverOptions(stall_model="spread", wake_chords=2.0, separation="memory"),
        103.0,
        0.002377,
    )
    assert len(set(aero.lag_tau2.tolist())) == 2
    rig = RollOscillation(np.radians(np.array([16.0, 18.0])), np.radians(15.0), 2 * np.pi * 0.3, 103.0)
    pose = rig.pose(0.4)
    dt = spec.reference_chord / (4 * 103.0)
    speed = np.sqrt(np.sum(pose.velocity**2, axis=1))
    _, _, A, v = induce_call_by_call(aero, None, pose, initial_wake(aero, pose, dt, True), dt, speed, False)
    n = aero.lattice.n_panels
    rng = np.random.default_rng(5)
    alpha = np.radians(rng.uniform(15.5, 24.0, size=(2, n)))
    g = rng.uniform(0.8, 1.6, size=(2, n))
    alpha_old = alpha - np.radians(rng.uniform(0.2, 1.0, size=(2, n)))
    lag = aero.separation_lag
    f_st = lag.initial_state(aero.section_index, alpha_old)
    ds = np.full((2, n), 0.25)
    memory = StepMemory(
        lag,
        aero.section_index,
        f_st + rng.uniform(0.2, 0.8, size=(2, n)) * (1.0 - f_st),
        alpha_old,
        ds,
        memory_coefficient(aero.system, lag, alpha_old, ds),
        SharedSeparation(aero.system),
    )
    ev = lifting_line.Evaluator(aero.system, v[:, :n], A[:, :n], speed, memory)
    _, _, aux = ev.residual(g, alpha)
    J = ev.jacobian(aux, slice(None), alpha)
    assert np.max(np.abs(J - central_differences(ev, g, alpha, h=1e-6))) < 1e-6 * np.max(np.abs(J))
    run = _pitch(spec, SolverOptions(wake_chords=4.0, stall_model="spread", separation="memory"))
    c = run.cases[0]
    assert c.attrs["converged"] and np.all(c.coefficients["Cl"] == 0.0)
    pairs = discretize(spec).pairs
    assert np.array_equal(c.panels["separation"][:, pairs[:, 0]], c.panels["separation"][:, pairs[:, 1]])


def test_a_lag_needs_one_constant_pair_per_section():
    sections = build_model(load_specimen(ROOT / "specimens" / "drooped_wing.toml"), MEMORY, 103.0, 0.002377).sections
    with pytest.raises(ValueError, match="one TimeConstants per section"):
        SeparationLag(sections, [published_time_constants()])
    lag = SeparationLag(sections, [TimeConstants(1.0, 0.0), TimeConstants(2.0, 0.0)])
    with pytest.raises(ValueError, match="differ"):
        lag.relax(np.zeros(2), np.ones(2), 0.5)
    assert lag.has_memory and not SeparationLag(sections, TimeConstants(0.0, 0.3)).has_memory
    x = lag.relax(np.zeros(2), np.ones(2), 0.5, np.array([0, 1]))
    assert np.array_equal(x, -np.expm1(-0.5 / np.array([1.0, 2.0])))
