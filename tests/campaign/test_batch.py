"""tunnel batch: campaign files, planning, local and Dask execution, retries, skip/rerun."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from tests.conftest import ROOT, TUNNEL_STATIC_CSV
from tunnel.campaign.batch import execute, stored_task_id
from tunnel.campaign.index_page import write_index
from tunnel.campaign.plan import load_campaign, plan
from tunnel.io.toml import InputError

TINY = """
name = "tiny"
root = "{root}"
out = "{out}"
specimens = [{specimens}]
png = false

[[runs]]
rig = "rigs/roll_osc.toml"
alpha_deg = [0, 10]
cycles = {cycles}
steps_per_cycle = {steps}
"""


def _campaign(tmp_path: Path, specimens: list[str], *, cycles=2, steps=16, extra="", name="c.toml") -> Path:
    path = tmp_path / name
    text = (
        TINY.format(
            root=ROOT.as_posix(),
            out=(tmp_path / "out").as_posix(),
            cycles=cycles,
            steps=steps,
            specimens=", ".join(f'"{s}"' for s in specimens),
        )
        + extra
    )
    path.write_text(text, encoding="utf-8")
    return path


def _bad_specimen(tmp_path: Path) -> str:
    bad = tmp_path / "bad_wing.toml"
    text = (ROOT / "specimens" / "basic_wing.toml").read_text(encoding="utf-8")
    text = text.replace('table = "sections/', f'table = "{(ROOT / "specimens" / "sections").as_posix()}/')
    bad.write_text(text.replace("chords = [4.0", "chords = [-4.0", 1), encoding="utf-8")
    return bad.as_posix()


def _copy_specimen(tmp_path: Path, stem: str) -> Path:
    """A specimen copied into tmp_path (section tables referenced absolutely) that a test may edit."""
    text = (ROOT / "specimens" / "basic_wing.toml").read_text(encoding="utf-8")
    text = text.replace('table = "sections/', f'table = "{(ROOT / "specimens" / "sections").as_posix()}/')
    p = tmp_path / f"{stem}.toml"
    p.write_text(text, encoding="utf-8")
    return p


def _by_name(results):
    return {r.name: r for r in results}


# --------------------------------------------------------------------------- file format


def test_committed_campaigns_load_and_plan():
    c = load_campaign(ROOT / "rigs" / "campaigns" / "paper.toml")
    tasks = plan(c)
    names = [t.name for t in tasks]
    assert names == ["basic_wing-roll-osc", "drooped_wing-roll-osc", "yankee-roll-osc", "yankee-static"]
    roll = tasks[0]
    assert roll.params["alpha_deg"] == [float(a) for a in range(0, 41, 2)]  # one task, 21 cases
    assert (
        roll.params["amplitude_deg"],
        roll.params["frequency_hz"],
        roll.params["cycles"],
        roll.params["steps_per_cycle"],
    ) == (15.0, 0.3, 3, 120)
    assert c.out == ROOT / "reports" / "paper"
    assert c.compare[0].data == TUNNEL_STATIC_CSV  # the vendored copy, inside the clone
    plan(load_campaign(ROOT / "benchmarks" / "campaign_speedup.toml"))


def test_grid_expansion_and_stable_ids(tmp_path):
    extra = "frequency_hz = [0.3, 0.6]\namplitude_deg = [5, 15]\n"
    p = _campaign(tmp_path, ["specimens/basic_wing.toml"], extra=extra)
    tasks = plan(load_campaign(p))
    assert [t.name for t in tasks] == [
        "basic_wing-roll-osc-f0.3-a5",
        "basic_wing-roll-osc-f0.3-a15",
        "basic_wing-roll-osc-f0.6-a5",
        "basic_wing-roll-osc-f0.6-a15",
    ]
    assert all(t.params["alpha_deg"] == [0.0, 10.0] for t in tasks)
    assert len({t.id for t in tasks}) == 4
    assert [t.id for t in plan(load_campaign(p))] == [t.id for t in tasks]


@pytest.mark.parametrize(
    "extra, key, message",
    [
        ("bogus = 1\n", "runs[0].bogus", None),
        ("direction = 'up'\n", "runs[0].direction", None),  # a static key in a roll run
        ("amplitude_deg = 120\n", "runs[0].amplitude_deg", None),
        ("frequency_hz = [0.3, -1]\n", "runs[0].frequency_hz[1]", None),
        ("\n[[compare]]\ndata = 'x.csv'\nrun = 'nope'\n", "compare[0].run", None),
        ("\n[[compare]]\ndata = 'x.csv'\ncolour = 'red'\n", "compare[0].colour", None),
        # type errors describe the value with tunnel.io.toml's wording (TOML dates too)
        ("amplitude_deg = '15'\n", "runs[0].amplitude_deg", "expected a number (got string '15')"),
        ("amplitude_deg = 1979-05-27\n", "runs[0].amplitude_deg", "expected a number (got date 1979-05-27)"),
    ],
)
def test_bad_campaign_keys(tmp_path, extra, key, message):
    p = _campaign(tmp_path, ["specimens/basic_wing.toml"], extra=extra)
    with pytest.raises(InputError) as info:
        load_campaign(p)
    assert info.value.key == key and info.value.file == str(p)
    if message is not None:
        assert info.value.message == message


@pytest.mark.parametrize(
    "value, key, message",
    [
        ("[]", "specimens", "expected at least 1 value (got 0)"),
        ("5", "specimens", "expected a string or an array (got number 5)"),
        ('[""]', "specimens[0]", "must not be empty"),
        ('["a.toml", 3]', "specimens[1]", "expected a string (got number 3)"),
    ],
)
def test_specimens_name_or_list_errors(tmp_path, value, key, message):
    """``specimens`` is a name or a list of names: a value that is neither is reported at the
    key the file has (not at pydantic's member tag, ``specimens.constrained-str``), with the
    message of the member of its own kind, or every kind expected."""
    p = tmp_path / "c.toml"
    for where, text in (
        ("", f"specimens = {value}\n[[runs]]\nkind = 'roll-osc'\n"),
        ("runs[0].", f"[[runs]]\nkind = 'roll-osc'\nspecimens = {value}\n"),
    ):
        p.write_text(text)
        with pytest.raises(InputError) as info:
            load_campaign(p)
        assert (info.value.key, info.value.message) == (where + key, message)


def test_unknown_top_key_and_missing_specimen(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text("speciments = []\n[[runs]]\nkind = 'roll-osc'\n")
    with pytest.raises(InputError, match="speciments"):
        load_campaign(p)
    p.write_text("specimens = ['nothere/*.toml']\n[[runs]]\nkind = 'roll-osc'\n")
    with pytest.raises(InputError) as info:
        load_campaign(p)
    assert info.value.key == "specimens[0]"


def test_campaign_size_refused_before_planning(tmp_path, monkeypatch):
    """More tasks than the limit (`MAX_CAMPAIGN_TASKS`, or ``max_tasks``) are refused with the
    size, counted from the lists' lengths: no grid point is expanded or validated (a grid of
    millions of points would take an hour and its memory to plan), and the count includes every
    axis, the controls' too, and every specimen."""
    import tunnel.campaign.config as config
    from tunnel.config.resources import MAX_CAMPAIGN_TASKS

    expanded = []
    grid_points = config.grid_points
    monkeypatch.setattr(config, "grid_points", lambda *a: expanded.append(a) or grid_points(*a))
    frequencies = ", ".join(f"{0.1 + 0.001 * i:.3f}" for i in range(200))
    amplitudes = ", ".join(f"{5 + 0.01 * i:.2f}" for i in range(200))
    velocities = ", ".join(f"{80 + 0.1 * i:.1f}" for i in range(100))
    extra = f"frequency_hz = [{frequencies}]\namplitude_deg = [{amplitudes}]\nvelocity = [{velocities}]\n"
    p = _campaign(tmp_path, ["specimens/basic_wing.toml"], extra=extra)
    with pytest.raises(InputError) as info:
        load_campaign(p)
    assert info.value.key == "runs[0]" and info.value.file == str(p)
    assert info.value.message.startswith(
        "4000000 tasks (1 specimen(s) x 200 frequency_hz x 200 amplitude_deg x 100 velocity), "
        f"more than the {MAX_CAMPAIGN_TASKS} a campaign may hold"
    )
    assert "--max-tasks" in info.value.message and not expanded
    # the campaign format's page states the limit the code has
    assert (
        f"more than {MAX_CAMPAIGN_TASKS:,} tasks".replace(",", " ") in (ROOT / "rigs/campaigns/README.md").read_text()
    )

    # 2 specimens x 3 frequencies x 2 aileron deflections = 12 tasks: at the limit it plans, one below it
    # is refused; a second run counts on top of the first
    extra = "frequency_hz = [0.2, 0.3, 0.4]\n"
    two = ["specimens/yankee.toml", "specimens/yankee_drooped.toml"]
    p = _campaign(tmp_path, two, extra=extra + "controls = { aileron = [0.0, 5.0] }\n")
    assert len(plan(load_campaign(p, max_tasks=12))) == 12
    with pytest.raises(InputError) as info:
        load_campaign(p, max_tasks=11)
    assert info.value.message.startswith(
        "12 tasks (2 specimen(s) x 3 frequency_hz x 2 controls.aileron), more than the 11"
    )
    p.write_text(p.read_text() + "\n[[runs]]\nlabel = 'again'\nrig = 'rigs/roll_osc.toml'\nalpha_deg = [4]\n")
    with pytest.raises(InputError) as info:
        load_campaign(p, max_tasks=12)
    assert info.value.key == "runs[1]"
    assert info.value.message.startswith(
        "2 tasks (2 specimen(s)), bringing the campaign to at least 14, more than the 12"
    )


def test_batch_command_max_tasks_and_interrupted_planning(tmp_path, monkeypatch, capsys):
    """``tunnel batch --max-tasks``: a bad value and a campaign over it get one line and exit 2;
    Ctrl-C while the campaign is planned says so and exits 130, nothing written."""
    import tunnel.campaign.plan as plan_module
    from tunnel.cli.batch import run_batch

    p = _campaign(tmp_path, ["specimens/basic_wing.toml"], extra="frequency_hz = [0.2, 0.3]\n")
    assert run_batch(p, 1, None, None, max_tasks=0) == 2
    assert capsys.readouterr().err == "error: --max-tasks: must be >= 1 (got 0)\n"
    assert run_batch(p, 1, None, None, max_tasks=1) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {p}: runs[0]: 2 tasks") and err.count("\n") == 1

    def interrupted(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(plan_module, "plan", interrupted)
    assert run_batch(p, 1, None, None) == 130
    assert capsys.readouterr().err == "interrupted while planning the campaign; nothing was run or written\n"
    assert not (tmp_path / "out").exists()


# --------------------------------------------------------------------------- execution


def test_local_workers_failure_reported_others_done(tmp_path):
    bad = _bad_specimen(tmp_path)
    p = _campaign(tmp_path, ["specimens/basic_wing.toml", "specimens/drooped_wing.toml", bad])
    camp = load_campaign(p)
    seen = []
    results = execute(camp, workers=2, progress=lambda t, r: seen.append(r.name))
    r = _by_name(results)
    assert r["basic_wing-roll-osc"].status == "ok" and r["drooped_wing-roll-osc"].status == "ok"
    assert r["bad_wing-roll-osc"].status == "failed"
    assert "chords" in r["bad_wing-roll-osc"].message and "bad_wing.toml" in r["bad_wing-roll-osc"].message
    assert sorted(seen) == sorted(r)
    for t in plan(camp):
        if t.specimen_stem != "bad_wing":
            assert stored_task_id(t.out) == t.id
    index = write_index(camp, results)
    page = index.read_text()
    assert "basic_wing-roll-osc.h5" in page and "overlay-roll-osc-damping.png" in page
    assert (camp.out / "overlay-roll-osc-damping.png").is_file()


def test_dask_scheduler_two_workers(tmp_path):
    distributed = pytest.importorskip("distributed")
    bad = _bad_specimen(tmp_path)
    p = _campaign(tmp_path, ["specimens/basic_wing.toml", "specimens/drooped_wing.toml", bad])
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        results = execute(load_campaign(p), scheduler=cluster.scheduler_address)
    r = _by_name(results)
    assert [r[k].status for k in ("basic_wing-roll-osc", "drooped_wing-roll-osc", "bad_wing-roll-osc")] == [
        "ok",
        "ok",
        "failed",
    ]


def test_killed_dask_worker_is_retried(tmp_path):
    """A Dask worker killed (SIGKILL) while it runs a task: the task is run again and both
    results are intact, complete files.  The worker kills itself as the first task to start
    goes to executing (a worker plugin, registered on the cluster before the campaign): that
    is inside the task whatever the machine's load, so the tasks can be the tiny campaign's
    (2 cycles of 16 steps); a kill from outside needs tasks long enough to be caught running
    (4 cycles of 600 steps, three times over)."""
    distributed = pytest.importorskip("distributed")
    from distributed.diagnostics.plugin import WorkerPlugin

    flag = tmp_path / "killed"

    class KillOnce(WorkerPlugin):
        """Kill this worker's process when the first task of the campaign starts executing."""

        name = "kill-once"

        def __init__(self, flag: str):
            self.flag = flag

        def transition(self, key, start, finish, **kwargs):
            if finish == "executing" and str(key).startswith("tunnel-"):
                import os
                import signal

                try:  # once for the whole cluster, the restarted worker included
                    with open(self.flag, "x") as f:
                        f.write(str(os.getpid()))
                except FileExistsError:
                    return
                os.kill(os.getpid(), signal.SIGKILL)

    p = _campaign(tmp_path, ["specimens/basic_wing.toml", "specimens/drooped_wing.toml"])
    camp = load_campaign(p)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        with distributed.Client(cluster.scheduler_address) as client:
            client.register_plugin(KillOnce(flag.as_posix()))
        results = execute(camp, scheduler=cluster.scheduler_address)
    assert flag.is_file(), "no worker was killed"
    assert int(flag.read_text()) != os.getpid()  # a worker died, not this process
    assert [r.status for r in results] == ["ok", "ok"]
    from tunnel.io.hdf5 import read_run

    for t in plan(camp):
        run = read_run(t.out)  # intact, complete files
        assert len(run.cases) == 2 and stored_task_id(t.out) == t.id
    assert not list(camp.out.glob(".*tmp*"))


def test_killed_local_worker_is_retried(tmp_path, monkeypatch):
    """A local worker killed (SIGKILL) in the middle of a task: the task is run again and both
    tasks end ok.  The worker kills itself at the 3rd solver step of the first task to start:
    the pool's workers are forked, so the wrapped `tunnel.api.run` set here is theirs.  A kill
    at a step is inside the task whatever the machine's load, so the tasks can be the tiny
    campaign's (2 cycles of 16 steps); a kill from outside needs tasks long enough to be caught
    running (4 cycles of 600 steps, three times over)."""
    import signal

    import tunnel.api

    flag = tmp_path / "killed"
    real = tunnel.api.run

    def run_and_die(prepared, progress=None, **kw):
        try:  # the first task to start, in whichever worker: created once, atomically
            flag.open("x").write(str(os.getpid()))
        except FileExistsError:
            return real(prepared, progress=progress, **kw)

        def die(done, total):
            if done == 3:
                os.kill(os.getpid(), signal.SIGKILL)
            if progress is not None:
                progress(done, total)

        return real(prepared, progress=die, **kw)

    monkeypatch.setattr(tunnel.api, "run", run_and_die)
    p = _campaign(tmp_path, ["specimens/basic_wing.toml", "specimens/drooped_wing.toml"])
    camp = load_campaign(p)
    results = execute(camp, workers=2)
    assert flag.is_file(), "no worker was killed"
    assert int(flag.read_text()) != os.getpid()  # a worker died, not this process
    assert [r.status for r in results] == ["ok", "ok"], [r.message for r in results]
    assert max(r.attempts for r in results) >= 2


def test_rerun_runs_only_missing_and_changed(tmp_path):
    a = _copy_specimen(tmp_path, "wing_a")
    b = _copy_specimen(tmp_path, "wing_b")
    p = _campaign(tmp_path, [a.as_posix(), b.as_posix(), "specimens/drooped_wing.toml"])
    camp = load_campaign(p)
    first = execute(camp, workers=2)
    assert [r.status for r in first] == ["ok", "ok", "ok"]
    tasks = {t.name: t for t in plan(camp)}

    # interrupted campaign: one output missing -> only that task runs
    Path(tasks["wing_b-roll-osc"].out).unlink()
    second = _by_name(execute(camp, workers=2))
    assert {k: v.status for k, v in second.items()} == {
        "wing_a-roll-osc": "skipped",
        "wing_b-roll-osc": "ok",
        "drooped_wing-roll-osc": "skipped",
    }

    # inputs change -> that task reruns (new id)
    a.write_text(a.read_text().replace("incidence_deg = 3.5", "incidence_deg = 2.0"), encoding="utf-8")
    camp = load_campaign(p)
    new_id = {t.name: t.id for t in plan(camp)}
    assert new_id["wing_a-roll-osc"] != tasks["wing_a-roll-osc"].id
    assert new_id["wing_b-roll-osc"] == tasks["wing_b-roll-osc"].id
    third = _by_name(execute(camp, workers=1))
    assert {k: v.status for k, v in third.items()} == {
        "wing_a-roll-osc": "ok",
        "wing_b-roll-osc": "skipped",
        "drooped_wing-roll-osc": "skipped",
    }
    assert stored_task_id(tasks["wing_a-roll-osc"].out) == new_id["wing_a-roll-osc"]


# --------------------------------------------------------------------------- command line


def _app():
    from tunnel.cli.batch import register

    app = typer.Typer(add_completion=False)

    @app.callback()
    def _root():
        pass

    register(app)
    return app


def test_cli_exit_codes_and_missing_compare_warning(tmp_path):
    bad = _bad_specimen(tmp_path)
    extra = "\n[[compare]]\ndata = '/nonexistent/tunnel.csv'\nspecimen = '*'\n"
    p = _campaign(tmp_path, ["specimens/basic_wing.toml", bad], extra=extra)
    runner = CliRunner()
    res = runner.invoke(_app(), ["batch", str(p), "--workers", "2"])
    assert res.exit_code == 1, res.output
    assert "failed" in res.output and "basic_wing-roll-osc" in res.output and "chords" in res.output
    assert "not found" in res.output
    page = (tmp_path / "out" / "index.html").read_text()
    assert "not found" in page

    good = _campaign(tmp_path, ["specimens/basic_wing.toml"], name="good.toml")
    res = runner.invoke(_app(), ["batch", str(good), "--out", str(tmp_path / "o2")])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "o2" / "basic_wing-roll-osc.h5").is_file()

    broken = tmp_path / "broken.toml"
    broken.write_text("specimens = ['specimens/basic_wing.toml']\nfoo = 1\n[[runs]]\nkind = 'roll-osc'\n")
    res = runner.invoke(_app(), ["batch", str(broken)])
    assert res.exit_code == 2 and "foo" in res.output


def test_code_change_changes_task_ids(tmp_path, monkeypatch):
    """The code version is part of a task's identity: other source, other ids (so a
    re-run after a solver change recomputes instead of keeping stale results)."""
    from tunnel.campaign import plan as campaign

    p = _campaign(tmp_path, ["specimens/basic_wing.toml"])
    before = [t.id for t in plan(load_campaign(p))]
    monkeypatch.setattr(campaign, "code_fingerprint", lambda: "another version of the source")
    after = [t.id for t in plan(load_campaign(p))]
    assert before != after and len(campaign.code_fingerprint()) > 0


def test_local_workers_fork_after_the_parent_ran_the_solver(tmp_path):
    """The local pool forks; the compiled kernels' thread pool must survive that (GNU
    OpenMP does not: its forked children terminate), so the parent runs the solver
    first and the campaign still completes."""
    import numpy as np

    from tunnel.aero.options import SolverOptions
    from tunnel.io.toml import load_specimen
    from tunnel.rigs.runs import OscillationParameters, run_oscillation

    run_oscillation(
        load_specimen("specimens/basic_wing.toml"),
        OscillationParameters(kind="roll-osc", alpha_deg=np.array([0.0, 4.0]), cycles=2, steps_per_cycle=16),
        SolverOptions(),
    )
    p = _campaign(tmp_path, ["specimens/basic_wing.toml", "specimens/drooped_wing.toml"])
    results = execute(load_campaign(p), workers=2)
    assert [r.status for r in results] == ["ok", "ok"]


def test_the_resource_guard_covers_batch_tasks(tmp_path, monkeypatch):
    """A task is prepared as a command-line run is (`tunnel.api.prepare`): one that does not
    fit in memory fails with the estimate's one line, nothing written, the others unaffected."""
    import tunnel.config.resources
    from tunnel.campaign.batch import run_task

    (task,) = plan(load_campaign(_campaign(tmp_path, ["specimens/basic_wing.toml"])))
    monkeypatch.setattr(tunnel.config.resources, "available_memory", lambda: 1e6)
    result = run_task(task)
    assert result.status == "failed" and "of memory" in result.message and "more than the" in result.message
    assert not Path(task.out).exists()


def test_a_rotary_campaign_runs_as_tunnel_run(tmp_path):
    """A campaign of kind "rotary" (its grid keys as any rig's): each task is prepared and run
    through tunnel.api like the other kinds, so its reduction is tunnel.run's bit for bit."""
    import numpy as np

    import tunnel

    p = tmp_path / "rot.toml"
    p.write_text(
        f'root = "{ROOT.as_posix()}"\nout = "{(tmp_path / "out").as_posix()}"\n'
        'specimens = ["specimens/basic_wing.toml"]\npng = false\n'
        '[[runs]]\nkind = "rotary"\nalpha_deg = [4.0]\nomega_b2v = [0.0, 0.2]\nwake_lengths = 2.0\n'
        "velocity = [20.0, 25.0]\n",
        encoding="utf-8",
    )
    camp = load_campaign(p)
    tasks = plan(camp)
    assert len(tasks) == 2 and {t.kind for t in tasks} == {"rotary"}
    results = execute(camp, workers=1)
    assert [r.status for r in results] == ["ok", "ok"]
    for t in tasks:
        got = tunnel.open(t.out).record
        ref = tunnel.run(ROOT / "specimens" / "basic_wing.toml", "rotary", **t.changes).record
        assert got.rig_kind == "rotary"
        for key in ("CX", "CY", "CZ", "Cl", "Cm", "Cn", "settle_change"):
            assert np.array_equal(got.reduction[key], ref.reduction[key]), key
