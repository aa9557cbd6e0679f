"""The table model of the JSBSim export (`tunnel.results.table_model`): body axes from the rigs'
coefficients, the envelope's axes named when the runs do not cover them."""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

from tests.conftest import YANKEE
from tunnel.aero.options import SolverOptions
from tunnel.config.rigs import RotaryRig, StaticRig, override, rig_for
from tunnel.io.toml import load_specimen
from tunnel.results.table_model import EnvelopeError, body_coefficients, build_table_model
from tunnel.rigs.rotary import run_rotary
from tunnel.rigs.runs import run_oscillation, run_static


@pytest.fixture(scope="module")
def yankee():
    return load_specimen(YANKEE)


@pytest.fixture(scope="module")
def runs(yankee):
    def static(**values):
        return run_static(yankee, override(StaticRig(), {"alpha_deg": "0:12:4", "direction": "up", **values}),
                          SolverOptions())  # fmt: skip

    osc = {"alpha_deg": "0:12:4", "cycles": 2, "steps_per_cycle": 16}
    return {
        "static": static(),
        "static-b5": static(beta_deg=5.0),
        "static-r": static(rb2v=0.05),
        "roll": run_oscillation(yankee, override(rig_for("roll-osc"), osc), SolverOptions()),
        "roll-short": run_oscillation(
            yankee, override(rig_for("roll-osc"), {**osc, "alpha_deg": "0,4"}), SolverOptions()
        ),  # fmt: skip
        "pitch": run_oscillation(yankee, override(rig_for("pitch-osc"), osc), SolverOptions()),
    }


def _model(runs, *names):
    return build_table_model([(f"{n}.h5", "0" * 64, runs[n]) for n in names])


def test_body_axes_from_lift_drag_and_side_force(yankee):
    """CL = CX sin a - CZ cos a and CD = -(CX, CY, CZ) . v_hat solved back for CX, CZ: exact
    (round-off) against the rotary rig, which records both, at sideslip."""
    rig = override(RotaryRig(), {"alpha_deg": [10.0, 50.0], "beta_deg": [-6.0, 4.0], "omega_b2v": [0.2]})
    run = run_rotary(yankee, override(rig, {"wake_lengths": 2.0}), SolverOptions())
    red = run.reduction
    cx, cz = body_coefficients(red["alpha_deg"], red["beta_deg"], red["CL"], red["CD"], red["CY"])
    np.testing.assert_allclose(cx, red["CX"], rtol=0, atol=1e-14)
    np.testing.assert_allclose(cz, red["CZ"], rtol=0, atol=1e-14)


def test_the_model_holds_every_axis(runs):
    model = _model(runs, "static", "static-b5", "static-r", "roll", "pitch")
    names = {t.name for t in model.tables}
    assert {f"{c}_{k}" for c in ("CX", "CY", "CZ", "Cl", "Cm", "Cn") for k in ("static", "p", "q", "r")} == names
    assert model.alpha_range == (0.0, 12.0) and model.beta_range == (-5.0, 5.0) and not model.rotary
    static = {t.name: t for t in model.tables}["Cl_static"]
    np.testing.assert_array_equal(static.values[:, 0], -static.values[:, 2])  # mirrored in sideslip
    assert {t.name: t for t in model.tables}["Cm_p"].values.tolist() == [0.0] * 4  # symmetric airplane


@pytest.mark.parametrize(
    "names, axis",
    [
        (("static-b5", "static-r", "roll", "pitch"), "alpha"),
        (("static", "static-r", "roll", "pitch"), "beta"),
        (("static", "static-b5", "static-r", "pitch"), "p"),
        (("static", "static-b5", "static-r", "roll"), "q"),
        (("static", "static-b5", "roll", "pitch"), "r"),
        (("static", "static-b5", "static-r", "roll-short", "pitch"), "p"),
    ],
)
def test_a_missing_axis_is_named(runs, names, axis):
    with pytest.raises(EnvelopeError) as info:
        _model(runs, *names)
    assert info.value.axis == axis and "\n" not in str(info.value)


def test_the_command_names_the_missing_axis_in_one_line(runs, tmp_path):
    """tunnel export jsbsim: exit 2, one line naming the axis, nothing written."""
    from tunnel import __version__
    from tunnel.cli.main import app
    from tunnel.io.transaction import write_result

    files = []
    for name in ("static", "static-b5", "roll", "pitch"):
        files.append(tmp_path / f"{name}.h5")
        write_result(files[-1], runs[name], __version__, png=False)  # the export reads the HDF5 files only
    res = CliRunner().invoke(app, ["export", "jsbsim", YANKEE, *map(str, files), "--out", str(tmp_path / "ac")])
    assert res.exit_code == 2
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and "the runs do not cover the envelope: r: no static sweep with rb2v" in lines[0]
    assert not (tmp_path / "ac").exists()
