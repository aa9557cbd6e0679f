"""The command line: exit codes, files written, one-line errors, rig defaults."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from tests.conftest import BASIC, ROOT, TUNNEL_STATIC_CSV
from tunnel.cli.main import app

runner = CliRunner()


def test_roll_osc_writes_the_reduction(tmp_path):
    out = tmp_path / "r.h5"
    res = runner.invoke(
        app,
        [
            "roll-osc",
            BASIC,
            "--alpha",
            "0,8",
            "--cycles",
            "2",
            "--steps-per-cycle",
            "16",
            "--out",
            str(out),
            "--no-png",
        ],
    )
    assert res.exit_code == 0, res.output
    with h5py.File(out) as f:
        assert f.attrs["format"] == "tunnel-run" and f.attrs["rig"] == "roll-osc"
        clp = f["reduction/Clp_plus_Clbetadot_sin_alpha"][()]
        assert clp.shape == (2,) and np.all(clp < 0)  # damped below the stall
        assert f["cases/0000"].attrs["converged"]
        assert f["cases/0001/panels/gamma"].shape == (33, 8)
    assert "Clp" in res.output


def test_discard_cycles_option_sets_the_reduction_window(tmp_path):
    """--discard-cycles is the rig key discard_cycles: recorded in /rig, and the reduction is
    that of the stored Cl over the cycles after it (2 of 4 here), with its standard error."""
    from tunnel.results.reduction import harmonic_components

    out = tmp_path / "r.h5"
    res = runner.invoke(
        app,
        [
            "roll-osc",
            BASIC,
            "--alpha",
            "4",
            "--cycles",
            "4",
            "--discard-cycles",
            "2",
            "--steps-per-cycle",
            "16",
            "--out",
            str(out),
            "--no-png",
        ],
    )
    assert res.exit_code == 0, res.output
    with h5py.File(out) as f:
        assert f["rig"].attrs["discard_cycles"] == 2 and f["rig"].attrs["cycles"] == 4
        k, amp = f["rig"].attrs["reduced_frequency"], np.radians(f["rig"].attrs["amplitude_deg"])
        h = harmonic_components(
            f["cases/0000/time"][()], f["cases/0000/coefficients/Cl"][()], 2 * np.pi * f["rig"].attrs["frequency_hz"], 2
        )
        assert h["n_cycles_used"] == 2
        assert f["reduction/Clp_plus_Clbetadot_sin_alpha"][0] == h["out_of_phase"] / (k * amp)
        assert f["reduction/Clp_plus_Clbetadot_sin_alpha_sem"][0] == h["out_of_phase_sem"] / (k * amp)


def test_static_sweep_both_directions(tmp_path):
    out = tmp_path / "s.h5"
    res = runner.invoke(
        app, ["static", BASIC, "--alpha", "0:20:4", "--direction", "both", "--out", str(out), "--no-png"]
    )
    assert res.exit_code == 0, res.output
    with h5py.File(out) as f:
        d = f["reduction/direction"][()]
        assert len(d) == 12 and {x.decode() if isinstance(x, bytes) else x for x in d} == {"up", "down"}


@pytest.mark.parametrize(
    "args, key",
    [
        (["static", "missing.toml"], "missing.toml"),
        (["roll-osc", BASIC, "--alpha", "0:x:2"], "--alpha"),
        (["roll-osc", BASIC, "--cycles", "1"], "--cycles"),
        (["roll-osc", BASIC, "--cycles", "3", "--discard-cycles", "3"], "--cycles"),
        (["pitch-osc", BASIC, "--discard-cycles", "0"], "--discard-cycles"),
        (["static", BASIC, "--direction", "sideways"], "--direction"),
        (["static", BASIC, "--rig", str(ROOT / "rigs" / "roll_osc.toml")], "kind"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(args, key, tmp_path):
    res = runner.invoke(app, args + ["--no-png", "--out", str(tmp_path / "x.h5")] if args[0] != "x" else args)
    assert res.exit_code == 2, res.output
    lines = [l for l in res.output.splitlines() if l.strip()]
    assert len(lines) == 1 and key in lines[0] and "Traceback" not in res.output
    assert not (tmp_path / "x.h5").exists()


def test_bad_specimen_key_named(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(Path(BASIC).read_text().replace("chords = [", "chords = [-4.0, ", 1))
    (tmp_path / "sections").symlink_to(ROOT / "specimens" / "sections")
    res = runner.invoke(app, ["validate", str(bad)])
    assert res.exit_code == 2
    assert "surfaces[0].chords" in res.output


def test_existing_result_survives_a_failed_run(tmp_path):
    """A run that fails on input leaves a previous result file untouched."""
    out = tmp_path / "keep.h5"
    out.write_bytes(b"previous result")
    res = runner.invoke(app, ["roll-osc", BASIC, "--alpha", "0:x", "--out", str(out), "--no-png"])
    assert res.exit_code == 2
    assert out.read_bytes() == b"previous result"


def test_main_job_end_to_end(tmp_path):
    """The main job, default settings, as a user runs it from the repository root."""
    proc = subprocess.run(
        [sys.executable, "-m", "tunnel", "roll-osc", "specimens/basic_wing.toml", "--out", str(tmp_path / "main.h5")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    with h5py.File(tmp_path / "main.h5") as f:
        alpha = f["reduction/alpha_deg"][()]
        assert np.allclose(alpha, np.arange(0, 41, 2))
        clp = f["reduction/Clp_plus_Clbetadot_sin_alpha"][()]
        assert np.all(np.isfinite(clp)) and clp[0] < -0.4
    assert list(tmp_path.glob("main-*.png"))


_EXIT_PROBE = """
import atexit, gc, runpy, sys
atexit.register(lambda: print("frozen", gc.get_freeze_count() > 0, "collecting", gc.isenabled(), file=sys.stderr))
sys.argv = ["tunnel", *ARGS]
if ENTRY == "module":
    runpy.run_module("tunnel", run_name="__main__")
elif ENTRY == "script":
    from tunnel.__main__ import main
    main()
else:
    from tunnel.cli import app
    app(sys.argv[1:], prog_name="tunnel")
"""


_HELP = (["--help"], 0)
_BAD = (["roll-osc", BASIC, "--alpha", "0:x", "--no-png"], 2)


@pytest.mark.parametrize(
    "entry, args, code",
    [("module", *_HELP), ("module", *_BAD), ("script", *_HELP), ("app", *_BAD)],
)
def test_the_console_entry_ends_with_the_collector_frozen(entry, args, code):
    """`python -m tunnel` and the `tunnel` script (`tunnel.__main__.main`) freeze the objects
    alive at the command's end, and leave the collector running (`tunnel.cli.collector`).

    The interpreter's finalisation would otherwise walk all of them with the cyclic collector,
    0.4 s of the main job (docs/notes/startup.md 3.10).  The exit code and the one-line error
    are those of the application; a process that calls `app` itself keeps its collector.
    """
    script = _EXIT_PROBE.replace("ARGS", repr(args)).replace("ENTRY", repr(entry))
    proc = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == code, proc.stderr
    assert proc.stderr.splitlines()[-1] == f"frozen {entry != 'app'} collecting True", proc.stderr
    assert "Traceback" not in proc.stderr + proc.stdout
    if code == 2:
        lines = [line for line in proc.stderr.splitlines()[:-1] if line.strip()]
        assert len(lines) == 1 and "--alpha" in lines[0], proc.stderr


_SETTLE_PROBE = """
import gc, sys
import tunnel.cli.setup as setup
seen = []
settle = setup.settle
def recording():
    before = gc.get_freeze_count()
    settle()
    seen.append((gc.get_freeze_count() > before, gc.isenabled()))
setup.settle = recording
sys.argv = ["tunnel", "roll-osc", BASIC, "--alpha", "4", "--cycles", "2", "--steps-per-cycle", "16", "--no-png",
            "--out", OUT]
from tunnel.__main__ import main
try:
    main()
finally:
    print("settled", seen, file=sys.stderr)
"""


def test_a_prepared_run_settles_the_collector_in_the_console_entry(tmp_path):
    """In the entry's process the run's preparation freezes what the start built (numba and the
    kernels among it) and leaves the collector on for the run (`tunnel.cli.collector.settle`)."""
    out = tmp_path / "x.h5"
    script = _SETTLE_PROBE.replace("BASIC", repr(BASIC)).replace("OUT", repr(str(out)))
    proc = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.splitlines()[-1] == "settled [(True, True)]", proc.stderr
    assert out.is_file()


_BLAS_PROBE = """
import atexit, os, sys
from threadpoolctl import threadpool_info

def report():
    counts = sorted({i["num_threads"] for i in threadpool_info() if i["internal_api"] == "openblas"})
    print("openblas", os.environ.get("OPENBLAS_NUM_THREADS"), counts, file=sys.stderr)

atexit.register(report)
sys.argv = ["tunnel", "--help"]
from tunnel.__main__ import main
main()
"""


@pytest.mark.parametrize(
    "stated, expected",
    [
        ({}, "openblas 1 [1]"),
        ({"OMP_NUM_THREADS": "2"}, "openblas None [2]"),
        ({"OPENBLAS_NUM_THREADS": "2"}, "openblas 2 [2]"),
    ],
)
def test_the_console_entry_starts_openblas_on_one_thread_unless_told(stated, expected):
    """The entry sets ``OPENBLAS_NUM_THREADS=1`` before numpy loads, so that numpy's and scipy's
    OpenBLAS start no threads to spin (docs/notes/startup.md 3.11); a count the environment
    states in any variable OpenBLAS reads is kept (two threads here, whatever the processors)."""
    from tunnel.__main__ import BLAS_THREAD_VARIABLES

    env = {k: v for k, v in os.environ.items() if k not in BLAS_THREAD_VARIABLES} | stated
    proc = subprocess.run(
        [sys.executable, "-c", _BLAS_PROBE], cwd=ROOT, env=env, capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.splitlines()[-1] == expected, proc.stderr


def test_the_collector_is_left_alone_outside_the_console_entry():
    """`tunnel.cli.collector.settle` (called when a run is prepared) and `finish` freeze nothing
    in a process that imports the command line itself, as this one does."""
    import gc

    from tunnel.cli.collector import finish, settle

    frozen, collecting = gc.get_freeze_count(), gc.isenabled()
    settle()
    finish()
    assert (gc.get_freeze_count(), gc.isenabled()) == (frozen, collecting)


def test_the_installed_script_is_the_console_entry():
    """The `tunnel` script runs `tunnel.__main__.main`, as `python -m tunnel` does."""
    from importlib.metadata import entry_points

    import tunnel.__main__

    (script,) = entry_points(group="console_scripts", name="tunnel")
    assert script.value == "tunnel.__main__:main"
    assert script.load() is tunnel.__main__.main


def test_show_and_validate(tmp_path):
    out = tmp_path / "lattice.png"
    res = runner.invoke(app, ["show", str(ROOT / "specimens" / "yankee.toml"), "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert out.stat().st_size > 10_000
    res = runner.invoke(app, ["validate", str(ROOT / "specimens" / "yankee.toml")])
    assert res.exit_code == 0 and "valid (19 panels)" in res.output
    assert "[loads] section_moment = false" in " ".join(res.output.split())


def test_compare_prints_rms_table(tmp_path):
    """`tunnel compare` against the tabulated static tunnel data (docs/formats.md CSV)."""
    data = TUNNEL_STATIC_CSV
    run = tmp_path / "s.h5"
    assert (
        runner.invoke(
            app,
            [
                "static",
                str(ROOT / "specimens" / "yankee.toml"),
                "--alpha",
                "-10:20:5",
                "--direction",
                "up",
                "--out",
                str(run),
                "--no-png",
            ],
        ).exit_code
        == 0
    )
    out = tmp_path / "cmp.png"
    res = runner.invoke(app, ["compare", str(run), str(data), "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "RMS" in res.output and "CL" in res.output and out.stat().st_size > 10_000


def test_strict_exits_3_on_unconverged_steps_and_keeps_the_file(tmp_path, monkeypatch):
    """A solver failure at one step (injected: the committed cases all converge) is flagged
    in the summary; with --strict the run exits with code 3 after writing the evidence."""
    import dataclasses

    from tunnel.aero import step

    original = step.solve_step
    calls = []

    def failing_once(*args, **kwargs):
        sol = original(*args, **kwargs)
        calls.append(1)
        if len(calls) == 20:
            sol = dataclasses.replace(
                sol, converged=np.zeros_like(sol.converged), residual=np.full_like(sol.residual, 3e-3)
            )
        return sol

    monkeypatch.setattr(step, "solve_step", failing_once)
    out = tmp_path / "d.h5"
    args = ["roll-osc", BASIC, "--alpha", "4", "--out", str(out), "--no-png"]
    res = runner.invoke(app, args)
    assert res.exit_code == 0 and "NOT CONVERGED" in res.output
    calls.clear()
    res = runner.invoke(app, args + ["--strict"])
    assert res.exit_code == 3, res.output
    with h5py.File(out) as f:
        assert not f["cases/0000"].attrs["converged"]
        solver = f["cases/0000/solver"]
        assert np.sum(~solver["converged"][()].astype(bool)) == 1
        assert np.max(solver["residual"][()]) == 3e-3


@pytest.mark.parametrize(
    "command, unit", [("fly", "Flight time [s]."), ("roll-osc", "Frequency [Hz]."), ("static", "Sideslip [deg].")]
)
def test_help_keeps_the_units_in_brackets(command, unit):
    """Units are written in brackets in the option help; markup parsing would swallow them."""
    res = runner.invoke(app, [command, "--help"], terminal_width=200)
    assert res.exit_code == 0
    assert unit in " ".join(res.output.split())


def test_an_oscillation_run_does_not_import_the_flight_package(tmp_path):
    """The command line's run path catches a flight that leaves the atmosphere
    (`tunnel.config.rigs.OutsideAtmosphere`) without importing `tunnel.flight`, whose package
    import (free flight, trim, modes: 70 ms) the main job had not paid before."""
    code = (
        "import sys; from typer.testing import CliRunner; from tunnel.cli.main import app; "
        f"r = CliRunner().invoke(app, ['roll-osc', {BASIC!r}, '--alpha', '5', '--cycles', '2', "
        f"'--steps-per-cycle', '8', '--no-png', '--out', {str(tmp_path / 'r.h5')!r}]); "
        "print(r.exit_code, sorted(m for m in sys.modules if m.startswith('tunnel.flight')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip().splitlines()[-1] == "0 []", out.stdout + out.stderr
