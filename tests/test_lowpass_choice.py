"""Issue 19, rounds nine and eleven: the low-passed learned row runs what scripts/lowpass_choice.py chose, and the
supervised one what scripts/supervisor_choice.py chose, by their stated rule; scripts/design_reselect.py ranks a
search's trials by the same rule."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest
import yaml
from scipy import stats

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))

import lowpass_choice  # noqa: E402
import rivals_table  # noqa: E402

RECORD = ROOT / "results" / "rivals" / "lowpass" / "base_shaker.json"
SUPERVISOR_RECORD = ROOT / "results" / "rivals" / "supervisor" / "base_shaker.json"


@pytest.fixture(scope="module")
def record() -> dict:
    return json.loads(RECORD.read_text())


def _chosen_by_the_rule(candidates: list[dict]) -> dict | None:
    """McNemar's p recomputed from each candidate's extra / fewer; eligibility and the choice from them (None: none
    eligible)."""
    for c in candidates:
        d = c["design"]
        p = 1.0 if d["extra"] + d["fewer"] == 0 else stats.binomtest(d["extra"], d["extra"] + d["fewer"], 0.5).pvalue
        assert d["mcnemar_p"] == pytest.approx(p, rel=1e-9)
        assert c["eligible"] == (p >= lowpass_choice.P_MIN or d["extra"] <= d["fewer"])
        assert d["paired"] == 1000
    return min((c for c in candidates if c["eligible"]), key=lambda c: c["design"]["iqm_force_error_rel"], default=None)


def test_the_choice_follows_the_rule_from_the_recorded_counts(record):
    assert record["choice_hz"] == _chosen_by_the_rule(record["corners"])["corner_hz"]
    assert any(c["corner_hz"] is None for c in record["corners"])  # the unfiltered row is a candidate too


DESIGN_RECORDS = sorted((ROOT / "results" / "rivals" / "design").glob("*.json"))


def test_the_base_shakers_reward_search_has_its_reselection():
    assert ROOT / "results" / "rivals" / "design" / "ppo_integral_force_reward_base_shaker.json" in DESIGN_RECORDS


@pytest.mark.parametrize("path", DESIGN_RECORDS, ids=[p.stem for p in DESIGN_RECORDS])
def test_each_reselection_follows_the_same_rule_over_all_its_searchs_trials(path):
    """scripts/design_reselect.py: every trial of the search ranked on the design set, by the same rule."""
    reselect = json.loads(path.read_text())
    search = json.loads((ROOT / "results" / "rivals" / "sweeps" / f"{reselect['sweep']}.json").read_text())
    assert path.stem == reselect["sweep"]
    assert sorted(t["trial"] for t in reselect["trials"]) == sorted(t["trial"] for t in search["trials"])
    assert reselect["search_choice"] == search["chosen"]["trial"]
    choice = _chosen_by_the_rule(reselect["trials"])
    assert reselect["design_choice"] == (None if choice is None else choice["trial"])


def test_the_shipped_config_entry_and_models_are_the_choice(record):
    base = yaml.safe_load((ROOT / "configs" / "agents" / f"{lowpass_choice.AGENT}.yaml").read_text())
    shipped = yaml.safe_load((ROOT / record["agent_config"]).read_text())
    assert shipped == {**base, "env_kwargs": {**base["env_kwargs"], "residual_lowpass_hz": record["choice_hz"]}}
    entry = yaml.safe_load((ROOT / "configs" / "entries" / f"residual_{lowpass_choice.SHIPPED}.yaml").read_text())
    assert entry["env_kwargs"] == shipped["env_kwargs"] and len(entry["models"]) == 3
    for model in entry["models"]:
        meta = json.loads((ROOT / "agents" / Path(model).parent / "meta.json").read_text())
        assert meta["config_file"] == record["agent_config"] and meta["env_kwargs"] == shipped["env_kwargs"]


def test_the_row_counts_the_probe_and_its_parents_searches_in_cpu_minutes(record):
    searches = [json.loads(p.read_text()) for folder in ("sweeps", "lowpass")
                for p in sorted((ROOT / "results" / "rivals" / folder).glob("*.json"))]
    parent = rivals_table.cpu_minutes(f"residual_{lowpass_choice.AGENT}", searches)
    mine = rivals_table.cpu_minutes(f"residual_{lowpass_choice.SHIPPED}", searches)
    seeds = sum(json.loads((ROOT / "agents" / "models" / lowpass_choice.SHIPPED / f"seed{s}" / "meta.json").read_text())
                ["cpu_time_s"] for s in range(3)) / 60.0
    parent_seeds = sum(json.loads((ROOT / "agents" / "models" / lowpass_choice.AGENT / f"seed{s}" / "meta.json").read_text())
                       ["cpu_time_s"] for s in range(3)) / 60.0
    assert mine == pytest.approx(parent - parent_seeds + record["cpu_minutes"] + seeds, rel=1e-9)


def test_the_supervised_row_runs_its_parents_models_with_the_threshold_the_rule_chose():
    import supervisor_choice

    record = json.loads(SUPERVISOR_RECORD.read_text())
    assert record["choice_threshold_n"] == _chosen_by_the_rule(record["candidates"])["threshold_n"]
    assert any(c["threshold_n"] is None for c in record["candidates"])  # the unsupervised row is a candidate too
    parent = yaml.safe_load((ROOT / "configs" / "entries" / f"{supervisor_choice.PARENT}.yaml").read_text())
    entry = yaml.safe_load((ROOT / record["entry"]).read_text())
    assert entry["models"] == parent["models"] and entry["baseline"] == parent["baseline"]
    assert entry["env_kwargs"] == {**parent["env_kwargs"], "residual_supervisor": {"threshold_n": record["choice_threshold_n"]}}
    searches = [json.loads(p.read_text()) for folder in ("sweeps", "lowpass")
                for p in sorted((ROOT / "results" / "rivals" / folder).glob("*.json"))]
    assert rivals_table.cpu_minutes(entry["name"], searches) == rivals_table.cpu_minutes(parent["name"], searches)
