"""The resource estimate (tunnel.config.resources) and the size guard of the command line.

Regression tests for issue 14, item 7: runs that need more memory than the machine has, or
hours of work, started anyway.  Each case of the issue is refused before anything is computed
or written, in one line naming the option, with exit code 2.  The refused sizes exceed any
machine by orders of magnitude (petabytes), so the tests do not depend on this machine's memory.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from tests.conftest import BASIC, ROOT, YANKEE
from tunnel.cli.main import app
from tunnel.config.resources import BASE_BYTES, ResourceError, check, estimate, oscillation_estimate, static_estimate

SEEDED = str(ROOT / "rigs" / "departure_seeded.toml")
runner = CliRunner()


def test_estimate_terms_follow_the_array_shapes():
    """Each term is the byte count of the arrays named in the module docstring."""
    e = estimate(100, 3, 65, 12, compiled=True)
    n, C, S, R = 100, 3, 65, 12
    assert e.terms["panel system"] == 96 * n * n
    assert e.terms["wake"] == 160 * C * R * n
    assert e.terms["history"] == 75 * C * S * n
    assert e.memory == BASE_BYTES + sum(e.terms.values())
    # work: induction 8 n^2 (R + 2) and the Newton solve, 4 iterations of the LU solve's
    # (2n)^3 / 3 multiply-adds and the change of basis (compiled: 2 x 2 x (2n)^2 from the basis's
    # nonzeros; numpy: two dense products, 2 x (2n)^3) at 40 multiply-adds per evaluation, per
    # step and case
    assert e.work_terms["induction"] == C * S * 8 * n * n * (R + 2)
    assert e.work_terms["newton"] == pytest.approx(C * S * 4 * ((2 * n) ** 3 / 3 + 16 * n**2) / 40, rel=1e-15)
    assert e.work == e.work_terms["induction"] + e.work_terms["newton"]
    numpy_path = estimate(100, 3, 65, 12, compiled=False)
    assert "steady start (numpy path)" in numpy_path.terms
    assert numpy_path.work_terms["newton"] == pytest.approx(C * S * 4 * (56 / 3) * n**3 / 40, rel=1e-15)


def test_main_job_estimate():
    """The main job (8 panels, 21 angles, 3 x 120 steps, 8 chords of wake at 103 ft/s and 0.3 Hz:
    ceil(8 * 4 / (103 / 36)) = 12 rows) fits easily and is not warned about."""
    from tunnel.aero.options import SolverOptions
    from tunnel.io.toml import load_specimen, parse_alpha_list
    from tunnel.rigs.runs import OscillationParameters

    spec = load_specimen(BASIC)
    p = OscillationParameters(kind="roll-osc", alpha_deg=parse_alpha_list("0:40:2"))
    e = oscillation_estimate(spec, p, SolverOptions())
    assert (e.panels, e.cases, e.samples, e.wake_rows) == (8, 21, 361, 12)
    assert check(e, memory=1e9) == []


def test_refusal_names_the_option_and_the_estimate():
    e = estimate(8, 21, 10**9 * 120 + 1, 12, drivers={"history": [("--cycles", 1e9, 3, 1), ("--alpha", 21, 21, 1)]})
    with pytest.raises(ResourceError) as err:
        check(e, memory=16 * 2**30)
    msg = str(err.value)
    assert msg.startswith("--cycles: the run needs an estimated ") and "history" in msg and "\n" not in msg


def test_newton_work_dominates_a_many_panel_steady_solve():
    """One steady solve on 2000 panels (R = 1): the induction is 8 n^2 (R + 2) = 9.6e7 per
    solve, the compiled Newton's algebra 4 x (8/3 n^3 + 16 n^2) / 40 = 2.14e9 evaluation-
    equivalents (1.5e10 on the numpy path, its change of basis two dense products); on the main
    job's 8 panels with 12 wake rows it is a small share (239 against 7168 per step)."""
    big = estimate(2000, 1, 1, 1, compiled=True)
    assert big.work_terms["newton"] > 20 * big.work_terms["induction"]
    assert big.work_terms["newton"] == pytest.approx(2.14e9, rel=1e-3)
    assert estimate(2000, 1, 1, 1, compiled=False).work_terms["newton"] == pytest.approx(1.49e10, rel=3e-3)
    small = estimate(8, 1, 1, 12, compiled=True)
    assert small.work_terms["newton"] == pytest.approx(238.9, rel=1e-3)
    assert small.work_terms["induction"] == 7168


def test_work_threshold_warns_and_can_be_raised():
    e = estimate(400, 21, 361, 12)
    assert e.work > 1e10
    assert len(check(e, 1e10, memory=math.inf)) == 1
    assert check(e, 10 * e.work, memory=math.inf) == []


def _panels_specimen(tmp_path, panels: int) -> str:
    text = Path(BASIC).read_text()
    text = re.sub(
        r"chords = \[[^\]]*\].*\n", f"panels = {panels}\nstations = [0.0, 1.0]\nstation_chords = [4.0, 4.0]\n", text
    )
    text = text.replace('sections = "naca_64_2_415"', 'station_sections = ["naca_64_2_415", "naca_64_2_415"]')
    text = text.replace('table = "sections/', f'table = "{ROOT}/specimens/sections/')
    path = tmp_path / f"wing{panels}.toml"
    path.write_text(text)
    return str(path)


S = ["--alpha", "4", "--cycles", "2", "--steps-per-cycle", "16", "--no-png"]


def test_frequency_too_high_refused_before_it_starts(tmp_path):
    """--frequency 1e6 took 5.7 GB in 30 s (issue 14, item 7): now refused by the reduced-frequency
    rule (omega c / 2V = 1.2e5 > pi) before the resource estimate is needed."""
    out = tmp_path / "o.h5"
    res = runner.invoke(app, ["roll-osc", BASIC, "--no-png", "--frequency", "1e6", "--out", str(out)])
    lines = [l for l in res.output.splitlines() if l.strip()]
    assert res.exit_code == 2 and len(lines) == 1 and lines[0].startswith("error: --frequency: "), res.output
    assert not out.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "args, option",
    [
        (["roll-osc", BASIC, "--alpha", "4", "--no-png", "--cycles", "1000000000"], "--cycles"),
        (["roll-osc", BASIC, *S, "--wake-chords", "1e9"], "--wake-chords"),
        (["roll-osc", BASIC, *S, "--velocity", "1e-6"], "--velocity"),
        (["pitch-osc", BASIC, *S, "--velocity", "1e-6"], "--velocity"),
        (["fly", YANKEE, "--maneuver", SEEDED, "--dt", "1e-9", "--no-png"], "--dt"),
        (["fly", YANKEE, "--maneuver", SEEDED, "--duration", "1e9", "--no-png"], "--duration"),
    ],
)
def test_oversized_run_refused_before_it_starts(args, option, tmp_path):
    out = tmp_path / "o.h5"
    res = runner.invoke(app, [*args, "--out", str(out)])
    assert res.exit_code == 2, res.output
    lines = [l for l in res.output.splitlines() if l.strip()]
    # --velocity 1e-6 is refused by the reduced-frequency rule (omega c / 2V = 3.8e6), which runs first
    want = "reduced frequency" if option == "--velocity" else "the run needs an estimated"
    assert len(lines) == 1 and lines[0].startswith(f"error: {option}: ") and want in lines[0], res.output
    assert not out.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("panels", [5000, 10000])
def test_many_panels_refused_naming_the_specimen(panels, tmp_path):
    """Issue 14, item 7: panels = 5000 reached 11 GB in 60 s; panels = 10000 passed validate."""
    spec = _panels_specimen(tmp_path, panels)
    out = tmp_path / "o.h5"
    res = runner.invoke(app, ["roll-osc", spec, "--out", str(out), "--no-png"])
    assert res.exit_code == 2, res.output
    assert res.output.startswith(f"error: {spec}: surfaces.panels: the run needs an estimated")
    assert len(res.output.strip().splitlines()) == 1 and not out.exists()


def test_validate_shows_the_estimate(tmp_path):
    res = runner.invoke(app, ["validate", BASIC], terminal_width=200)
    assert res.exit_code == 0, res.output
    assert "resources of the default rigs" in res.output and "roll-osc" in res.output
    # the rotary rig's defaults: 19 alphas x 11 rates, 4 wake lengths of 8 chords at 4 steps per chord
    assert any(line.split()[:3] == ["rotary", "209", "129"] for line in res.output.splitlines()), res.output
    # the static rig's up and down sweeps of its 29 angles
    assert any(line.split()[:4] == ["static", "2", "sweeps", "29"] for line in res.output.splitlines()), res.output


def test_validate_refuses_a_specimen_too_large_for_any_run(tmp_path, monkeypatch):
    """panels = 10000 (20000 panels): one steady solve needs about 78 GiB; on a 16 GiB machine
    validate refuses it (issue 14, item 7: it said "valid")."""
    import tunnel.config.resources

    monkeypatch.setattr(tunnel.config.resources, "available_memory", lambda: 16 * 2**30)
    spec = _panels_specimen(tmp_path, 10000)
    res = runner.invoke(app, ["validate", spec])
    assert res.exit_code == 2
    assert res.output.startswith(f"error: {spec}: surfaces: 20000 panels need an estimated")
    assert len(res.output.strip().splitlines()) == 1


def test_work_warning_on_the_command_line_and_its_option(tmp_path, monkeypatch):
    """20000 steps a cycle, two cycles, one angle fits in memory (1865 wake rows) but is 3.8e10
    evaluations: warned about; ``tunnel --max-work`` raises the threshold.  (``--frequency 1e6``,
    the issue's case, is refused now by the reduced-frequency rule.)  The run itself is replaced
    by a stub here: only the warning is under test."""
    import tunnel.rigs.runs

    def stop(**kwargs):
        raise SystemExit(0)

    monkeypatch.setattr(tunnel.rigs.runs, "run_oscillation", stop)
    args = [
        "roll-osc",
        BASIC,
        "--alpha",
        "4",
        "--cycles",
        "2",
        "--steps-per-cycle",
        "20000",
        "--no-png",
        "--out",
        str(tmp_path / "o.h5"),
    ]
    res = runner.invoke(app, args, terminal_width=300)
    assert "warning: this run needs about 3.8e+10 segment-point evaluations" in " ".join(res.output.split())
    res = runner.invoke(app, ["--max-work", "1e12", *args], terminal_width=300)
    assert "warning" not in res.output
    assert not (tmp_path / "o.h5").exists()


def test_summary_reports_the_estimate(tmp_path):
    out = tmp_path / "o.h5"
    res = runner.invoke(app, ["roll-osc", BASIC, *S, "--out", str(out)], terminal_width=200)
    assert res.exit_code == 0, res.output
    assert "resources: 8 panels x 1 case(s) x 33 step(s)" in res.output


def test_static_estimate_counts_directions_and_branches():
    from tunnel.aero.options import SolverOptions
    from tunnel.io.toml import load_specimen
    from tunnel.rigs.runs import StaticParameters

    spec = load_specimen(BASIC)
    e = static_estimate(
        spec, StaticParameters(alpha_deg=np.arange(5.0), direction="both", seed="asymmetric"), SolverOptions()
    )
    assert (e.cases, e.samples, e.wake_rows) == (4, 5, 1)
    # its cases marched together are sweeps (up and down, each seed), its steps the angles: the
    # summary says so, since the result file has one case per angle and sweep (20 here)
    assert e.summary().startswith("8 panels x 4 sweep(s) x 5 step(s)")
    impulsive = static_estimate(spec, StaticParameters(alpha_deg=np.arange(5.0), start="impulsive"), SolverOptions())
    assert impulsive.summary().startswith("8 panels x 5 case(s) x ")


def test_branch_map_estimate_counts_the_search():
    """``--branches`` maps every angle's branches (`tunnel.rigs.branches.map_branches`): at
    least the seed family solved at each angle (4 + 5 stations x 3 surfaces = 19 guesses for
    yankee.toml), one branch solved on the way down and at the end, and marched 10 chords (40
    steps of c / 4V, 8 chords of wake: 32 rows) twice for its stability.  The estimate was the
    sweep's: 2 cases x 21 steps, 4.6e5 evaluations where the map needs 1.7e8."""
    from tunnel.aero.options import SolverOptions
    from tunnel.api import estimate as run_estimate
    from tunnel.config.resources import branch_map_estimate
    from tunnel.config.rigs import override, rig_for
    from tunnel.io.toml import load_specimen

    spec, options = load_specimen(YANKEE), SolverOptions()
    n = 19  # yankee.toml's panels
    e = branch_map_estimate(spec, 21, options)
    parts = [estimate(n, 19, 21, 1), estimate(n, 1, 42, 1), estimate(n, 2, 21 * 40, 32)]
    assert e.work == pytest.approx(sum(p.work for p in parts), rel=1e-15)
    assert e.memory == max(p.memory for p in parts)
    assert e.summary().startswith("19 panels x 19 case(s) x 903 step(s), 32 wake row(s)")
    static = override(rig_for("static"), {"alpha_deg": "0:40:2"})
    assert run_estimate(static, spec, options, branches=True).work == e.work
    assert run_estimate(static, spec, options).work < e.work / 300
    # another rig: its own run plus the map over the whole degrees its angles span (a pitch
    # oscillation's amplitude included: 10 +- 15 deg is -5 .. 25, 31 angles)
    pitch = override(rig_for("pitch-osc"), {"alpha_deg": "10", "amplitude_deg": 15.0})
    alone = run_estimate(pitch, spec, options)
    mapped = run_estimate(pitch, spec, options, branches=True)
    assert mapped.work == pytest.approx(alone.work + branch_map_estimate(spec, 31, options).work, rel=1e-15)


def test_the_branch_map_is_warned_about(tmp_path, monkeypatch):
    """The command line checks the map's estimate: a threshold the sweep passes under warns
    with ``--branches`` (the run replaced by a stub: only the warning is under test)."""
    import tunnel.rigs.branches

    def stop(*args, **kwargs):
        raise SystemExit(0)

    monkeypatch.setattr(tunnel.rigs.branches, "map_branches", stop)
    args = ["static", YANKEE, "--alpha", "0:40:2", "--no-png", "--out", str(tmp_path / "o.h5")]
    res = runner.invoke(app, ["--max-work", "1e7", *args, "--branches"], terminal_width=300)
    assert "warning: this run needs about 1.7e+08 segment-point evaluations" in " ".join(res.output.split())
    monkeypatch.setattr(tunnel.rigs.runs, "run_static", stop)
    res = runner.invoke(app, ["--max-work", "1e7", *args], terminal_width=300)
    assert "warning" not in res.output


def test_a_run_of_hours_is_refused_naming_the_option_that_drives_it(tmp_path, monkeypatch):
    """A run above `REFUSE_FACTOR` x the work threshold (1e12 segment-point evaluations by
    default: hours at the 1e8 per second of the reference machine, and the estimate is a lower
    bound) is refused before it starts, with its size and the option furthest above its
    default; `tunnel --max-work` raises both the warning and the refusal.  Before, such a run
    (a 1e7-chord wake: 1.7e12 evaluations, about four hours) was only warned about, and held
    13.7 GB after 24 s."""
    from tunnel.config.resources import REFUSE_FACTOR

    e = estimate(8, 1, 241, 1.4e7)
    assert 1e12 < e.work < 1e13
    with pytest.raises(ResourceError, match=r"needs about 1\.\de\+12 segment-point evaluations"):
        check(e, memory=math.inf)
    assert check(e, e.work / REFUSE_FACTOR, memory=math.inf) != []  # warned, not refused
    out = tmp_path / "o.h5"
    monkeypatch.setattr("tunnel.config.resources.available_memory", lambda: math.inf)  # its 17 GiB: not the point
    args = ["roll-osc", BASIC, "--alpha", "5", "--cycles", "2", "--wake-chords", "1e7", "--no-png", "--out", str(out)]
    res = runner.invoke(app, args, terminal_width=300)
    assert res.exit_code == 2, res.output
    (line,) = res.output.strip().splitlines()
    assert line.startswith("error: --wake-chords: the run needs about 1.7e+12 segment-point evaluations"), line
    assert "tunnel --max-work N" in line and not out.exists()


@pytest.mark.parametrize("value", ["nan", "-1", "0", "inf"])
def test_max_work_must_be_a_positive_number(value, tmp_path):
    """``--max-work nan`` turned the warning off (every comparison with NaN is false), and a
    negative one was taken as it is: refused now, in one line."""
    res = runner.invoke(app, ["--max-work", value, "roll-osc", BASIC, *S, "--out", str(tmp_path / "o.h5")])
    assert res.exit_code == 2
    assert res.output.strip().splitlines() == [
        f"error: --max-work: expected a positive number of segment-point evaluations (got {float(value)!r})"
    ]


def test_show_refuses_a_wake_it_cannot_draw(tmp_path):
    """`tunnel show` draws a row of the initial wake per chord: ``--wake-chords 1e12`` asked numpy
    for 7 TiB (a traceback); refused now in one line, nothing written."""
    out = tmp_path / "s.png"
    res = runner.invoke(app, ["show", BASIC, "--wake-chords", "1e12", "--out", str(out)])
    assert res.exit_code == 2 and not out.exists()
    assert res.output.strip().splitlines() == [
        "error: --wake-chords: the figure would draw 1e+12 wake rows, one per chord (at most 1000); give a shorter wake"
    ]


def test_a_refusal_names_the_rig_files_key_when_the_value_is_the_files(tmp_path):
    """A rig file's ``cycles = 100000000`` was refused as ``--cycles: ...``, an option the user
    never gave: the refusal names the file and key now, and the option when it is the option's."""
    rig = tmp_path / "huge.toml"
    rig.write_text('kind = "roll-osc"\nunits = "ft-slug-s"\nalpha_deg = 5.0\ncycles = 100000000\n')
    out = str(tmp_path / "o.h5")
    res = runner.invoke(app, ["roll-osc", BASIC, "--rig", str(rig), "--no-png", "--out", out])
    assert res.exit_code == 2
    assert res.output.startswith(f"error: {rig}: cycles: the run needs an estimated "), res.output
    res = runner.invoke(app, ["roll-osc", BASIC, "--rig", str(rig), "--cycles", "100000000", "--no-png", "--out", out])
    assert res.exit_code == 2 and res.output.startswith("error: --cycles: the run needs an estimated "), res.output
