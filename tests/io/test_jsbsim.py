"""``tunnel export jsbsim``: the AA-1 as a JSBSim aircraft, loaded and flown in the jsbsim package
(the optional extra ``jsbsim``), beside ``tunnel fly``."""

from __future__ import annotations

import math

import numpy as np
import pytest
from typer.testing import CliRunner

from tests.conftest import RIGS, YANKEE
from tunnel.cli.main import app

jsbsim = pytest.importorskip("jsbsim")

runner = CliRunner()

#: The runs of the export: static sweeps at 1-deg steps over 0..24 deg (the departure's range),
#: at beta 0 and 5, at four other tail incidences, with a steady yaw rate, with 10 deg of aileron
#: and -8 deg of rudder; roll and pitch oscillations and a rotary run at four angles.
ALPHA = "0:24:1"
ALPHA_DYNAMIC = "0,8,16,24"


def _invoke(*args):
    res = runner.invoke(app, [str(a) for a in args])
    assert res.exit_code == 0, res.output
    return res


@pytest.fixture(scope="module")
def export(tmp_path_factory):
    d = tmp_path_factory.mktemp("jsbsim")
    files = []

    def static(name, *extra):
        files.append(d / f"{name}.h5")
        _invoke("static", YANKEE, "--alpha", ALPHA, "--direction", "up", *extra, "--out", files[-1], "--no-png")

    static("static")
    static("static-b5", "--beta", "5")
    for it in (-15, -9, -5, 5):
        static(f"static-t{it}", "--tail-incidence", it)
    static("static-r", "--rb2v", "0.05")
    static("static-aileron", "--control", "aileron=10")
    static("static-rudder", "--control", "rudder=-8")
    for kind in ("roll-osc", "pitch-osc"):
        files.append(d / f"{kind}.h5")
        _invoke(kind, YANKEE, "--alpha", ALPHA_DYNAMIC, "--cycles", "2", "--steps-per-cycle", "60",
                "--out", files[-1], "--no-png")  # fmt: skip
    files.append(d / "rotary.h5")
    _invoke("rotary", YANKEE, "--alpha", ALPHA_DYNAMIC, "--omega", "-0.3:0.3:0.15", "--wake-lengths", "3",
            "--out", files[-1], "--no-png")  # fmt: skip
    res = _invoke("export", "jsbsim", YANKEE, *files, "--out", d / "aa1", "--name", "aa1")
    assert "rotary, pitch control, controls aileron, rudder" in res.output
    return d / "aa1" / "aa1.xml", files


@pytest.fixture(scope="module")
def records(export):
    """The export's result files, read once for the module (reading the 12 files is about 6 s:
    h5py's cost per object, 8500 of them); the tests only read them."""
    from tunnel.io.hdf5 import read_run

    return {f.stem: read_run(f) for f in export[1]}


def test_the_tables_are_the_runs(export, records):
    """JSBSim's aerodynamic loads at a state are the tables' (reference: the result files): at
    alpha 8 deg (a grid angle), beta 0, the specimen's tail, with a roll rate alone making
    W = p cos(a) b/2V = 0.15 (a rotary grid rate), the body forces and moments are q S (b, c)
    times the static sweep's coefficients, plus the rotary increment, plus the roll-oscillation
    and steady-yaw-rate derivatives times the rates' oscillatory parts p b/2V - W cos a and
    -W sin a.  Tolerance: the tables' 10 significant digits."""
    from tunnel.results.table_model import body_coefficients

    xml, files = export
    runs = records
    from tunnel.io.jsbsim_flight import load_aircraft

    fdm = load_aircraft(xml, 0.01)
    a, V, W = 8.0, 103.0, 0.15
    b, c = 24.46, 4.0
    p = W * 2 * V / (b * math.cos(math.radians(a)))
    fdm["ic/h-sl-ft"], fdm["ic/vt-fps"], fdm["ic/alpha-deg"], fdm["ic/theta-deg"] = 3000.0, V, a, a
    fdm["ic/p-rad_sec"] = p
    assert fdm.run_ic()
    assert fdm["aero/alpha-deg"] == pytest.approx(a, abs=1e-9) and fdm["aero/tunnel/coning-b2v"] == pytest.approx(W)
    qs = fdm["aero/qbar-area"]

    def at(record, column, k=None):
        red = record.reduction
        i = int(np.nonzero(np.asarray(red["alpha_deg"]) == a)[0][0]) if k is None else k
        return float(red[column][i])

    st = runs["static"]
    i = int(np.nonzero(np.asarray(st.reduction["alpha_deg"]) == a)[0][0])
    cx, cz = body_coefficients(a, 0.0, at(st, "CL"), at(st, "CD"), at(st, "CY"))
    rot = runs["rotary"].reduction
    rows = range(len(rot["alpha_deg"]))
    j0 = [k for k in rows if rot["alpha_deg"][k] == a and rot["omega_b2v"][k] == 0.0][0]
    j = [k for k in rows if rot["alpha_deg"][k] == a and rot["omega_b2v"][k] == W][0]
    ar = math.radians(a)
    p_osc = p * b / (2 * V) - W * math.cos(ar)  # the rates less their coning part W v_hat
    r_osc = -W * math.sin(ar)
    roll = runs["roll-osc"].reduction
    k = int(np.nonzero(np.asarray(roll["alpha_deg"]) == a)[0][0])
    yaw = runs["static-r"].reduction

    def lateral(c, roll_column):
        return rot[c][j] - rot[c][j0] + roll[roll_column][k] * p_osc + (yaw[c][i] - st.reduction[c][i]) / 0.05 * r_osc

    expected = {  # longitudinal: the sweep and the rotary increment (no p or r derivative: symmetric)
        "fbx": cx + rot["CX"][j] - rot["CX"][j0],
        "fbz": cz + rot["CZ"][j] - rot["CZ"][j0],
        "m": at(st, "Cm") + rot["Cm"][j] - rot["Cm"][j0],
        "fby": lateral("CY", "CYp_plus_CYbetadot_sin_alpha"),
        "l": lateral("Cl", "Clp_plus_Clbetadot_sin_alpha"),
        "n": lateral("Cn", "Cnp_plus_Cnbetadot_sin_alpha"),
    }
    scale = {"fbx": qs, "fby": qs, "fbz": qs, "l": qs * b, "m": qs * c, "n": qs * b}
    for key, value in expected.items():
        prop = f"forces/{key}-aero-lbs" if key.startswith("f") else f"moments/{key}-aero-lbsft"
        assert fdm[prop] / scale[key] == pytest.approx(value, rel=1e-8, abs=1e-10), key


def test_the_control_tables_are_the_runs(export, records):
    """The control surfaces: with fcs/tunnel/aileron-deg = 10 (or half of it) and the rudder at -8,
    JSBSim's loads at alpha 8 deg are the sweeps' with those deflections (reference: the result
    files; at 5 deg the table's linear interpolation between 0 and 10 deg).  Tolerance: the
    tables' 10 digits."""
    from tunnel.io.jsbsim_flight import load_aircraft

    xml, files = export
    runs = records
    a, b = 8.0, 24.46
    i = int(np.nonzero(np.asarray(runs["static"].reduction["alpha_deg"]) == a)[0][0])
    for name, deg, scale in (("aileron", 10.0, 1.0), ("aileron", 5.0, 0.5), ("rudder", -8.0, 1.0)):
        fdm = load_aircraft(xml, 0.01)
        fdm["ic/h-sl-ft"], fdm["ic/vt-fps"], fdm["ic/alpha-deg"], fdm["ic/theta-deg"] = 3000.0, 103.0, a, a
        fdm[f"fcs/tunnel/{name}-deg"] = deg
        assert fdm.run_ic()
        qs = fdm["aero/qbar-area"]
        swept, plain = runs[f"static-{name}"].reduction, runs["static"].reduction
        for prop, c, length in (("moments/l-aero-lbsft", "Cl", b), ("moments/n-aero-lbsft", "Cn", b)):
            expected = plain[c][i] + scale * (swept[c][i] - plain[c][i])
            assert fdm[prop] / (qs * length) == pytest.approx(expected, rel=1e-8, abs=1e-10), (name, deg, c)


def test_the_mass_balance_is_the_specimens(export, records, tmp_path):
    """Weight, inertia and reference values as JSBSim reads them; the product of inertia with
    JSBSim's sign: with a roll rate of 1 rad/s alone, Euler's equations give a specimen with
    Etkin's Ixz = 100 slug ft^2 the pitch acceleration -Ixz p^2 / Iyy more than the same
    specimen with Ixz = 0 (Etkin: I dw/dt = -w x I w).  JSBSim's difference, at 1 ft/s (the air's
    moments then all but nothing), within 0.1 % (the air's and the Earth's rotation's shares,
    and one step of 0.01 s)."""
    import dataclasses

    from tunnel.io.jsbsim import aircraft_xml, write_aircraft
    from tunnel.io.jsbsim_flight import load_aircraft
    from tunnel.io.toml import load_specimen
    from tunnel.results.table_model import build_table_model

    xml, files = export
    fdm = load_aircraft(xml, 0.01)
    assert fdm.run_ic()
    spec = load_specimen(YANKEE)
    for prop, value in (
        ("metrics/Sw-sqft", spec.reference_area),
        ("metrics/bw-ft", spec.reference_span),
        ("metrics/cbarw-ft", spec.reference_chord),
        ("inertia/weight-lbs", spec.mass.weight),
        ("inertia/ixx-slugs_ft2", spec.mass.Ixx),
        ("inertia/iyy-slugs_ft2", spec.mass.Iyy),
        ("inertia/izz-slugs_ft2", spec.mass.Izz),
    ):
        assert fdm[prop] == pytest.approx(value, rel=1e-12), prop
    tilted = dataclasses.replace(spec, mass=dataclasses.replace(spec.mass, Ixz=100.0))
    model = build_table_model([(str(f), "0", r) for f, r in zip(files, records.values())])
    text = aircraft_xml(model, tilted, "tilted", sources=[], stall_alpha_deg=None)
    write_aircraft(tmp_path / "tilted", "tilted", text)
    qdot = []
    for path in (xml, tmp_path / "tilted" / "tilted.xml"):
        fdm = load_aircraft(path, 0.01)
        fdm["ic/vt-fps"], fdm["ic/h-sl-ft"], fdm["ic/p-rad_sec"] = 1.0, 3000.0, 1.0
        assert fdm.run_ic()
        fdm.run()
        qdot.append(fdm["accelerations/qdot-rad_sec2"])
    assert qdot[1] - qdot[0] == pytest.approx(-100.0 / spec.mass.Iyy, rel=1e-3)


def test_a_trimmed_start_holds(export):
    """JSBSim's trim needs an engine (jsbsim 1.3.3, FGTrim): the start takes alpha, tail incidence
    and thrust from tunnel.flight.trim at 130 ft/s and 3000 ft.  Over 5 s alpha stays within
    0.05 deg, theta within 0.5 deg and the speed within 0.5 ft/s: the tables' linear
    interpolation (1-deg alpha steps, the tail incidence between the sweeps at -5 and 0 deg) and
    their 103-ft/s vortex core leave a pitching moment of order 1e-4 (measured: 0.008 deg, 0.12
    deg, 0.17 ft/s; docs/notes/jsbsim.md)."""
    from tunnel.config.maneuver import Maneuver
    from tunnel.flight.trim import trim
    from tunnel.io.jsbsim_flight import fly_jsbsim
    from tunnel.io.toml import load_specimen

    xml, _ = export
    tr = trim(load_specimen(YANKEE), 130.0, 3000.0, mode="level")
    man = Maneuver(velocity=130.0, altitude=3000.0, alpha_deg=math.degrees(tr.alpha),
                   tail_incidence_deg=tr.tail_incidence_deg, duration=5.0, dt=0.01)  # fmt: skip
    f = fly_jsbsim(xml, man, thrust=tr.thrust)
    st = f.state
    assert np.max(np.abs(st["alpha_deg"] - math.degrees(tr.alpha))) < 0.05
    assert np.max(np.abs(st["theta_deg"] - math.degrees(tr.alpha))) < 0.5
    assert np.max(np.abs(st["V"] - 130.0)) < 0.5


def test_the_departure_beside_tunnel_fly(export):
    """The paper's seeded departure (rigs/departure_seeded.toml) in JSBSim and in tunnel fly.

    Reference: tunnel fly itself.  Until the tunnel's stall (0.49 s) both fly the same pitch-up
    from the same state: alpha within 0.3 deg (the table model has no wake memory: the lift
    lags the pitch rate in the tunnel only; measured 0.19 deg).  JSBSim's stall event (alpha
    past the static sweep's first stalled angle, 15 deg) comes within 0.15 s of the tunnel's
    (which is the first stalled wing panel, with the pitch rate's and the wake's share).  Then
    the tunnel drops the right wing (|phi| past 90 deg, the paper's departure) and JSBSim does
    not: a table has one value per state, no branch for a seed to choose, so phi stays within
    0.1 deg (JSBSim's Earth rotation: 0.02 deg)."""
    from tunnel.flight.free_flight import flight_state, fly
    from tunnel.io.jsbsim_flight import fly_jsbsim
    from tunnel.io.maneuver import load_flight_rig
    from tunnel.io.toml import load_specimen

    xml, _ = export
    rig, _ = load_flight_rig(RIGS / "departure_seeded.toml")
    man = rig.maneuver("departure_seeded")
    import dataclasses

    man = dataclasses.replace(man, duration=4.0)
    tunnel_flight = fly(load_specimen(YANKEE), man)
    ts = flight_state(tunnel_flight)
    js = fly_jsbsim(xml, man)
    t = js.time
    np.testing.assert_allclose(t, tunnel_flight.history.time, atol=1e-12)
    before = t < tunnel_flight.t_stall - 0.04
    assert np.max(np.abs(js.state["alpha_deg"][before] - ts["alpha_deg"][before])) < 0.3
    assert abs(js.t_stall - tunnel_flight.t_stall) < 0.15
    assert np.max(np.abs(ts["phi_deg"])) > 90.0
    assert np.max(np.abs(js.state["phi_deg"])) < 0.1
