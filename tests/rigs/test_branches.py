"""Every static branch (`tunnel.rigs.branches`, `tunnel static --branches`).

References: below the stall the steady lifting line has one solution (the
attached one; the section slope is positive everywhere, theory.md section 2);
above it a symmetric wing in symmetric flow has unsymmetrical solutions in
mirror-image pairs (Schairer 1939), which the mirror-exact arithmetic must
give with opposite Cl to the bit and alike stability.
"""

from __future__ import annotations

import numpy as np

from tests.conftest import ROOT
from tunnel.aero.options import SolverOptions
from tunnel.config.rigs import rig_for
from tunnel.io.toml import load_specimen
from tunnel.plots.static import plot_branches
from tunnel.rigs.branches import map_branches

STATIC = rig_for("static")  # the static rig's speed and density


def _run(model="paper", alpha=(10.0, 17.0)):
    spec = load_specimen(ROOT / "specimens" / "basic_wing.toml")
    return map_branches(
        spec,
        np.array(alpha),
        SolverOptions(stall_model=model),
        velocity=STATIC.velocity,
        density=STATIC.density,
        march_chords=4.0,
        cells=3,
    )


def test_branches_below_and_above_the_stall(tmp_path):
    run = _run()
    red = run.reduction
    a = red["alpha_deg"]
    # below the stall: one branch, attached, stable
    assert np.sum(a == 10.0) == 1
    i = int(np.flatnonzero(a == 10.0)[0])
    assert red["stalled_panels"][i] == 0 and red["stable"][i] and red["Cl"][i] == 0.0
    for alpha in (17.0,):
        sel = np.flatnonzero(a == alpha)
        assert sel.size >= 3  # several stall patterns
        assert np.all(red["residual"][sel] <= 1e-10)  # every branch converged
        gam = [run.cases[k].panels["gamma"][-1] for k in sel]
        for p in range(len(gam)):  # distinct (de-duplicated)
            for q in range(p):
                assert np.max(np.abs(gam[p] - gam[q])) > 1e-6 * np.max(np.abs(gam[p]))
        # unsymmetrical branches come in mirror pairs: opposite Cl bit for bit, same stability
        cl = red["Cl"][sel]
        for k, v in zip(sel, cl):
            if v != 0.0:
                twin = sel[cl == -v]
                assert twin.size == 1
                assert red["stable"][twin[0]] == red["stable"][k]
                assert red["CL"][twin[0]] == red["CL"][k]
        assert np.any(red["stable"][sel])
    fig = plot_branches(run)
    fig.savefig(tmp_path / "b.png")
    assert (tmp_path / "b.png").stat().st_size > 0


def test_cli_branches_writes_the_diagram(tmp_path):
    from typer.testing import CliRunner

    from tunnel.cli.main import app
    from tunnel.io.hdf5 import read_run

    out = tmp_path / "b.h5"
    res = CliRunner().invoke(
        app, ["static", str(ROOT / "specimens" / "basic_wing.toml"), "--alpha", "17", "--branches", "--out", str(out)]
    )
    assert res.exit_code == 0, res.output
    assert (tmp_path / "b-branches.png").stat().st_size > 0
    run = read_run(out)
    assert run.rig["direction"] == "branches" and run.rig["stall_model"] == "paper"
    assert "stable" in run.reduction and len(run.reduction["stable"]) == len(run.cases)


def test_roll_oscillation_records_its_nearest_static_branch(tmp_path):
    """`tunnel roll-osc --branches`: the static branches over the angles the cycle passes
    through, and the nearest one of every step, in the file and its figure.
    - at 4 deg (below the stall: one steady solution, the attached one) every step is
      on it: branch 0 of its angle, no panel's stall state differs, and the recorded Cl
      is that branch's (0: the static map is at beta = 0 and symmetric);
    - at 18 deg every step has a branch of the nearest whole degree of its angle of
      attack, and where it reports no mismatch its stall pattern is that branch's,
      panel for panel (checked against the map in the file);
    - the file reads back what was computed (round trip of /cases/NNNN/branch and
      /branch_map)."""
    from typer.testing import CliRunner

    from tunnel.cli.main import app
    from tunnel.io.hdf5 import read_run

    out = tmp_path / "r.h5"
    res = CliRunner().invoke(
        app,
        [
            "roll-osc",
            str(ROOT / "specimens" / "basic_wing.toml"),
            "--alpha",
            "4,18",
            "--cycles",
            "2",
            "--steps-per-cycle",
            "16",
            "--branches",
            "--out",
            str(out),
        ],
    )
    assert res.exit_code == 0, res.output
    assert (tmp_path / "r-branches.png").stat().st_size > 0
    run = read_run(out)
    bm = run.branch_map
    assert set(bm) >= {"alpha_deg", "branch", "CL", "Cl", "stable", "stalled_panels"}
    low, high = run.cases
    assert np.all(low.branch["branch"] == 0) and np.all(low.branch["mismatch"] == 0)
    assert np.all(low.branch["Cl"] == 0.0)
    alpha = high.state["alpha_deg"]
    assert np.all(high.branch["branch"] >= 0)
    assert np.all(np.abs(high.branch["map_alpha_deg"] - alpha) <= 0.5)
    assert np.all(high.branch["map_alpha_deg"] == np.rint(alpha))
    n_map = int(np.sum(bm["alpha_deg"] == 18.0))
    assert n_map >= 2  # several static branches at 18 deg
    exact = np.flatnonzero(high.branch["mismatch"] == 0)
    assert exact.size > 0
    for t in exact:
        row = np.flatnonzero(
            (bm["alpha_deg"] == high.branch["map_alpha_deg"][t]) & (bm["branch"] == high.branch["branch"][t])
        )
        assert row.size == 1
        assert bm["stalled_panels"][row[0]] == np.count_nonzero(high.panels["stalled"][t])
        assert high.branch["Cl"][t] == bm["Cl"][row[0]]


def test_the_map_solves_its_seeds_by_the_search_under_the_spread_model(monkeypatch):
    """A branch map wants every steady solution, unstable ones too, so its seeds are solved by
    the search whatever the stall model's own rule (the spread model's is the transient, which
    leaves a seed whose Newton fails for an attracting solution): under the spread model the
    map never calls the transient and its file records no ``branch_rule``, and a seed's
    solutions are those of the model's equations (every branch converged)."""
    from tunnel.aero import lifting_line

    monkeypatch.delenv("TUNNEL_BRANCH_RULE", raising=False)

    def refuse(*args, **kwargs):
        raise AssertionError("the map's seeds were solved by the transient")

    monkeypatch.setattr(lifting_line, "transient", refuse)
    run = _run("spread", alpha=(17.0,))
    assert "branch_rule" not in run.rig
    assert run.cases and all(c.attrs["converged"] for c in run.cases)
