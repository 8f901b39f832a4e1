"""Issue 19, round nine: the low-passed learned row runs what scripts/lowpass_choice.py chose, by its stated rule."""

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


@pytest.fixture(scope="module")
def record() -> dict:
    return json.loads(RECORD.read_text())


def test_the_choice_follows_the_rule_from_the_recorded_counts(record):
    """McNemar's p is recomputed from each corner's extra / fewer; eligible and the choice follow from them."""
    for corner in record["corners"]:
        d = corner["design"]
        p = 1.0 if d["extra"] + d["fewer"] == 0 else stats.binomtest(d["extra"], d["extra"] + d["fewer"], 0.5).pvalue
        assert d["mcnemar_p"] == pytest.approx(p, rel=1e-9)
        assert corner["eligible"] == (p >= lowpass_choice.P_MIN or d["extra"] <= d["fewer"])
        assert d["paired"] == 1000
    eligible = [c for c in record["corners"] if c["eligible"]]
    assert record["choice_hz"] == min(eligible, key=lambda c: c["design"]["iqm_force_error_rel"])["corner_hz"]
    assert any(c["corner_hz"] is None for c in record["corners"])  # the unfiltered row is a candidate too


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
