"""A specimen states its model (``[model]``: stall_model, separation); rig keys, campaign keys
and options override it; the result file records where each value came from.

References: the precedence rule of `tunnel.api.configure` (default < specimen < rig file <
option or campaign), and the committed specimens themselves (the prediction specimens are
the paper's airframe on basic_wing_tips.toml's wing mesh, bit for bit).
"""

from __future__ import annotations

import numpy as np
import pytest

import tunnel
from tests.conftest import ROOT, SPECIMENS
from tunnel.io.toml import InputError, load_specimen

PREDICT = SPECIMENS / "basic_wing_predict.toml"
STATIC = dict(alpha_deg=[4.0], direction="up")


def _surfaces_equal(a, b):
    for k in ("stations", "chords", "root_quarter_chord"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k))
    assert (a.name, a.kind, a.sections, a.span, a.dihedral, a.incidence, a.sweep) == (
        b.name,
        b.kind,
        b.sections,
        b.span,
        b.dihedral,
        b.incidence,
        b.sweep,
    )


def test_the_prediction_specimens_state_the_recommended_model_on_the_tip_mesh():
    """basic_wing_predict.toml is basic_wing_tips.toml (36 panels) with [model]; yankee_predict.toml
    is yankee.toml with that wing; both state spread + memory, and the paper's files state none."""
    tips, yankee = load_specimen(SPECIMENS / "basic_wing_tips.toml"), load_specimen(SPECIMENS / "yankee.toml")
    wing, airplane = load_specimen(PREDICT), load_specimen(SPECIMENS / "yankee_predict.toml")
    for spec in (wing, airplane):
        assert spec.model == {"stall_model": "spread", "separation": "memory"}
    assert yankee.model == {} and load_specimen(SPECIMENS / "basic_wing.toml").model == {}
    assert len(wing.surfaces) == 1 and wing.surfaces[0].n_panels == 36
    _surfaces_equal(wing.surfaces[0], tips.surfaces[0])
    assert (wing.reference_area, wing.reference_span, wing.reference_chord, wing.mass) == (
        tips.reference_area,
        tips.reference_span,
        tips.reference_chord,
        tips.mass,
    )
    assert [s.name for s in airplane.surfaces] == ["wing", "tail", "fin"]
    _surfaces_equal(airplane.surfaces[0], tips.surfaces[0])
    for a, b in zip(airplane.surfaces[1:], yankee.surfaces[1:]):
        _surfaces_equal(a, b)
    assert (airplane.reference_area, airplane.mass, airplane.section_moment, airplane.moment_center.tolist()) == (
        yankee.reference_area,
        yankee.mass,
        yankee.section_moment,
        yankee.moment_center.tolist(),
    )


@pytest.mark.parametrize(
    "table, key, message",
    [
        ('stall_model = "sprad"', "model.stall_model", "expected 'paper', 'regularised' or 'spread'"),
        ("separation = true", "model.separation", "expected 'static' or 'memory'"),
        ("core_radius = 0.1", "model.core_radius", "unknown key 'core_radius'"),
    ],
)
def test_a_bad_model_table_is_one_line_naming_its_key(tmp_path, table, key, message):
    text = (SPECIMENS / "basic_wing.toml").read_text().replace('table = "sections/', f'table = "{SPECIMENS}/sections/')
    path = tmp_path / "w.toml"
    path.write_text(text + f"\n[model]\n{table}\n")
    with pytest.raises(InputError) as err:
        load_specimen(path)
    assert err.value.key == key and message in err.value.message


def test_default_specimen_rig_option_campaign_in_that_order(tmp_path):
    """Each setting from the highest source that gives it; `Prepared.sources` says which."""
    p = tunnel.prepare(SPECIMENS / "basic_wing.toml", "static", **STATIC)
    assert (p.options.stall_model, p.sources["stall_model"]) == ("paper", "default")
    p = tunnel.prepare(PREDICT, "static", **STATIC)
    assert (p.options.stall_model, p.options.separation) == ("spread", "memory")
    assert (p.sources["stall_model"], p.sources["separation"]) == ("specimen", "specimen")
    rig = tmp_path / "static.toml"
    rig.write_text((ROOT / "rigs" / "static.toml").read_text() + '\nseparation = "static"\n')
    p = tunnel.prepare(PREDICT, rig, **STATIC)
    assert (p.options.stall_model, p.options.separation) == ("spread", "static")
    assert (p.sources["stall_model"], p.sources["separation"]) == ("specimen", "rig")
    p = tunnel.prepare(PREDICT, rig, stall_model="paper", **STATIC)
    assert (p.options.stall_model, p.sources["stall_model"]) == ("paper", "option")
    p = tunnel.prepare(PREDICT, "static", origin="campaign", separation="static", **STATIC)
    assert (p.options.separation, p.sources["separation"], p.sources["stall_model"]) == (
        "static",
        "campaign",
        "specimen",
    )


def test_the_result_file_records_each_source(tmp_path):
    """``/rig`` attributes ``stall_model_source`` and ``separation_source`` beside the values."""
    import h5py

    out = tmp_path / "r.h5"
    tunnel.run(PREDICT, "static", stall_model="paper", **STATIC).save(out)
    with h5py.File(out) as f:
        rig = f["rig"].attrs
        assert (rig["stall_model"], rig["stall_model_source"]) == ("paper", "option")
        assert (rig["separation"], rig["separation_source"]) == ("memory", "specimen")


def test_the_result_file_says_when_a_branch_rule_other_than_the_search_made_it(tmp_path, monkeypatch):
    """A run whose rule is not the search records ``/rig`` ``branch_rule``: the spread model's own
    (the transient) and a run under ``TUNNEL_BRANCH_RULE=transient``; under the search (the
    paper model's own) the attribute is absent (those files stay as they were), and
    ``TUNNEL_BRANCH_RULE=search`` takes the spread model back to the search."""
    import h5py

    monkeypatch.delenv("TUNNEL_BRANCH_RULE", raising=False)
    tunnel.run(PREDICT, "static", stall_model="paper", **STATIC).save(tmp_path / "default.h5")
    tunnel.run(PREDICT, "static", **STATIC).save(tmp_path / "spread.h5")  # the specimen's spread + memory
    monkeypatch.setenv("TUNNEL_BRANCH_RULE", "transient")
    tunnel.run(PREDICT, "static", stall_model="paper", **STATIC).save(tmp_path / "rule.h5")
    monkeypatch.setenv("TUNNEL_BRANCH_RULE", "search")
    tunnel.run(PREDICT, "static", **STATIC).save(tmp_path / "spread-search.h5")
    for name, rule in (("default", None), ("spread", "transient"), ("rule", "transient"), ("spread-search", None)):
        with h5py.File(tmp_path / f"{name}.h5") as f:
            assert f["rig"].attrs.get("branch_rule") == rule, name


def test_a_campaign_run_takes_the_specimens_model_and_records_its_own_keys(tmp_path):
    """A campaign task is configured with the specimen's [model] (its id and options say so);
    a campaign key overrides it and is recorded as "campaign"."""
    from tunnel.campaign.batch import run_task
    from tunnel.campaign.plan import load_campaign, plan
    from tunnel.io.hdf5 import read_run

    campaign = tmp_path / "c.toml"
    campaign.write_text(
        f'root = "{ROOT.as_posix()}"\nout = "{(tmp_path / "o").as_posix()}"\npng = false\n'
        'specimens = ["specimens/basic_wing_predict.toml"]\n'
        '[[runs]]\nkind = "static"\nalpha_deg = [4.0]\ndirection = "up"\nseparation = "static"\n'
    )
    (task,) = plan(load_campaign(campaign))
    assert (task.options["stall_model"], task.options["separation"]) == ("spread", "static")
    assert run_task(task).status == "ok"
    rig = read_run(task.out).rig
    assert (rig["stall_model"], rig["stall_model_source"]) == ("spread", "specimen")
    assert (rig["separation"], rig["separation_source"]) == ("static", "campaign")
