"""Issue 19's law searches: the retune axes against their physical meaning, the search file's checks, the
sampled model's verdict on every shipped setting, and the shipped tuned configs against their records."""

from __future__ import annotations

import json
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml

import fsmm_gym  # noqa: F401
from fsmm_gym.baselines import load_baseline
from fsmm_gym.baselines.retune import retuned, setting_name
from fsmm_gym.errors import ConfigFileError, InvalidParameterError
from fsmm_gym.evaluation.aggregate import iqm
from fsmm_gym.evaluation.entries import load_entry
from fsmm_gym.evaluation.gap_config import load_gap_config
from fsmm_gym.evaluation.gap_run import Arm, Job, episode_specs, run_job
from fsmm_gym.evaluation.rival_search import controller_name, law_settings, load_searches, rank_key
from fsmm_gym.evaluation.suites import BASE_TASK, task_ids, task_slug

ROOT = Path(__file__).resolve().parents[1]
LAW_SEARCHES = ("robust_position_tuned", "accel_feedback_tuned")
POLICY_SEARCHES = ("pi_robust_force_tuned", "adaptive_robust_force")


def _natural_frequency_and_damping_ratio(m: float, b: float, k: float) -> tuple[float, float]:
    return math.sqrt(k / m), b / (2.0 * math.sqrt(k * m))


@pytest.mark.parametrize("scale", [0.5, 1.4])
def test_the_bandwidth_scale_multiplies_the_impedance_frequency_and_keeps_its_damping_ratio(scale):
    base = load_baseline("robust_position_fig4_9")
    law = retuned(base, bandwidth_scale=scale)
    for wall in (1e3, 1e5):  # the impedance on a wall: m_d s^2 + b_d s + (k_d + k_w)
        w0, z0 = _natural_frequency_and_damping_ratio(base.m_d, base.b_d, base.k_d + wall)
        w1, z1 = _natural_frequency_and_damping_ratio(law.m_d, law.b_d, law.k_d + wall)
        assert w1 == pytest.approx(scale * w0) and z1 == pytest.approx(z0)
    assert (law.k_d, law.k_s, law.b_s, law.tau1, law.tau2) == (base.k_d, base.k_s, base.b_s, base.tau1, base.tau2)


def test_the_other_axes_move_what_they_name():
    pos = load_baseline("robust_position_fig4_9")
    law = retuned(pos, k_d=100.0, servo_scale=2.0, q_corner_scale=0.5)
    m = 8.75  # any mass: the servo's frequency on it doubles, its damping ratio stays
    w0, z0 = _natural_frequency_and_damping_ratio(m, pos.b_s, pos.k_s)
    w1, z1 = _natural_frequency_and_damping_ratio(m, law.b_s, law.k_s)
    assert w1 == pytest.approx(2.0 * w0) and z1 == pytest.approx(z0)
    assert (law.k_d, law.tau1, law.tau2, law.tau1 / law.tau2) == (100.0, 0.005, 0.05, pytest.approx(pos.tau1 / pos.tau2))
    acc = load_baseline("accel_feedback_fig4_5")
    assert retuned(acc, accel_corner_scale=4.0).a == 4.0 * acc.a
    assert type(retuned(acc, k_d=10.0)) is type(acc)
    with pytest.raises(InvalidParameterError, match="q_corner_scale"):
        retuned(acc, q_corner_scale=2.0)  # D(s)'s law has no Q(s)
    with pytest.raises(InvalidParameterError, match="servo_scale"):
        retuned(load_baseline("robust_force_fig4_7"), servo_scale=2.0)
    with pytest.raises(InvalidParameterError, match="bandwidth_scale"):
        retuned(pos, bandwidth_scale=float("nan"))
    with pytest.raises(InvalidParameterError, match="k_d"):
        retuned(pos, k_d=0.0)


def test_the_gates_candidates_are_retunes_of_its_base():
    config = load_gap_config("grid")
    base = load_baseline("robust_force_fig4_7")
    grid = [c for c in config.candidates if c.name.startswith("kd")]
    assert len(grid) == 18
    for cand in grid:
        k_d, bw, q = (float(part[len(p):]) for part, p in zip(cand.name.split("-"), ("kd", "bw", "q")))
        assert cand.parameters == {"m_d": base.m_d / bw ** 2, "b_d": base.b_d / bw, "k_d": k_d, "tau1": base.tau1 * q,
                                   "tau2": base.tau2 * q, "q_enable_time_s": 0.0, "task_dim": 2}
        assert setting_name({"k_d": k_d, "bandwidth_scale": bw, "q_corner_scale": q}) == cand.name


@pytest.mark.parametrize("change, field", [
    ({"grid": {"k_d": [1.0, 2.0]}}, "e.grid"),                                   # 2 settings, not 20
    ({"grid": {"k_d": [1.0] * 20}}, "e.grid.k_d"),                              # repeats
    ({"grid": {"stiffness": list(range(1, 21))}}, "e.grid.stiffness"),          # not a retune axis
    ({"base": "no_such_law"}, "e.base"),
    ({"stability_check": {"walls_n_per_m": [1e6, 1e3]}}, "e.stability_check.walls_n_per_m"),
    ({"stability_check": None}, "e.stability_check"),                          # a law search needs one
    ({"colour": "red"}, "e.colour"),
])
def test_a_bad_search_is_refused_by_field(tmp_path, change, field):
    spec = {"out": "x.json", "base": "accel_feedback_fig4_5", "stability_check": {"walls_n_per_m": [1e3, 1e6]},
            "grid": {"k_d": [float(k) for k in range(1, 21)]}, **change}
    path = tmp_path / "search.yaml"
    path.write_text(yaml.safe_dump({"e": spec}))
    with pytest.raises(ConfigFileError) as err:
        load_searches(path)
    assert err.value.field == field


def test_every_shipped_search_has_the_budget_of_the_gates_fixed_law():
    searches = load_searches()
    assert set(LAW_SEARCHES) <= set(searches)
    assert all(len(s.settings()) == len(load_gap_config("grid").candidates) for s in searches.values())


@pytest.mark.parametrize("entry", LAW_SEARCHES)
def test_the_shipped_law_grids_lie_where_the_sampled_model_predicts_stability(entry):
    settings = law_settings(load_searches()[entry])
    assert len(settings) == 20 and all(s.predicted_stable for s in settings)
    record = json.loads((ROOT / load_searches()[entry].out).read_text())
    recorded = {p["name"]: p["unstable_ranges_n_per_m"] for p in record["predicted"]}
    assert set(recorded) == {s.name for s in settings}
    for s in settings:  # the edges are found by bisection to rtol 1e-3
        assert len(recorded[s.name]) == len(s.unstable_ranges_n_per_m)
        if s.unstable_ranges_n_per_m:
            np.testing.assert_allclose(recorded[s.name], s.unstable_ranges_n_per_m, rtol=1e-2)


@pytest.mark.parametrize("entry", LAW_SEARCHES)
def test_the_shipped_tuned_laws_are_the_records_choices(entry):
    search = load_searches()[entry]
    record = json.loads((ROOT / search.out).read_text())
    base = load_baseline(search.base)
    tuned = load_entry(entry)
    assert record["train_episodes"] == 40 and record["train_seed"] == 300000
    for env_id, task in record["tasks"].items():
        assert len(task["rows"]) == 20
        best = min(task["rows"], key=lambda r: rank_key(r, search.grid))
        assert task["chosen_name"] == best["name"]
        law = load_baseline(tuned.for_task(env_id).baseline)
        assert tuned.for_task(env_id).baseline == f"{entry}_{task_slug(env_id)}"
        expected = retuned(base, **task["chosen"])
        assert type(law) is type(expected)
        assert law.parameters() == pytest.approx(expected.parameters(), rel=1e-12)


@pytest.mark.parametrize("entry", POLICY_SEARCHES)
def test_the_shipped_policy_settings_are_the_records_choices_on_every_task(entry):
    """The PI and adaptive rows: on each of the suite's six tasks the entry runs the setting its search chose
    (the record's best of 20 by the leaderboard's rule) over the task's base law."""
    from fsmm_gym import identity

    search = load_searches()[entry]
    record = json.loads((ROOT / search.out).read_text())
    assert set(record["tasks"]) == set(identity.TASK_ENV_IDS)
    for env_id, task in record["tasks"].items():
        assert len(task["rows"]) == 20
        best = min(task["rows"], key=lambda r: rank_key(r, search.grid))
        assert task["chosen"] == {k: best[k] for k in search.grid}
        ran = load_entry(entry).for_task(env_id)
        assert ran.baseline == task["base"]
        assert {k: ran.policy_kwargs[k] for k in search.grid} == pytest.approx(task["chosen"], rel=1e-12)


def test_a_records_row_is_what_its_law_does_on_the_training_episodes():
    """Re-run one recorded setting (D(s) on the layered wall, 40 episodes): its stability rate and IQM
    error match the record within a tolerance that allows another machine's last bits (an episode near
    the stability edge may flip: one episode of 40)."""
    search = load_searches()["accel_feedback_tuned"]
    record = json.loads((ROOT / search.out).read_text())
    row = next(r for r in record["tasks"]["FSMMLayeredWall-v0"]["rows"] if r["name"] == "kd100-bw0.7")
    law = retuned(load_baseline(search.base), k_d=100.0, bandwidth_scale=0.7)
    records = run_job(Job("FSMMLayeredWall-v0", Arm(row["name"], law=law.parameters(), controller=controller_name(law)),
                          episode_specs("train", 300000, 40)))
    assert np.mean([r["stable"] for r in records]) == pytest.approx(row["stability_rate"], abs=1.0 / 40 + 1e-9)
    assert iqm(np.array([r["force_error_rel"] for r in records])) == pytest.approx(row["iqm_force_error_rel"], rel=0.02)


SEARCHED_ROWS = [*((f"ppo_integral_{task}", f"residual_ppo_integral_tuned_{task}")
                   for task in ("force_tracking", "layered_wall", "degraded_sensing", "base_shaker", "surface_follow")),
                 # the search chose the shipped settings: the shipped row is the searched one
                 ("ppo_integral_contact_acquisition", "residual_ppo_integral_contact_acquisition"),
                 # the variable-impedance SAC's search ran on every task of the suite
                 *((f"sac_variable_impedance_{task}", f"sac_variable_impedance_tuned_{task}")
                   for task in (task_slug(env_id) for env_id in task_ids() if env_id != BASE_TASK)),
                 # the second search of the residual PPO, over its training reward's vibration weight
                 ("ppo_integral_force_reward_base_shaker", "residual_ppo_integral_force_reward_tuned_base_shaker")]


@pytest.mark.parametrize(("sweep", "entry_name"), SEARCHED_ROWS)
def test_the_searched_learned_rows_run_what_their_search_chose(sweep, entry_name):
    """The record of each learned row's search (scripts/sweep_choice.py) has 20 trials ranked by the
    leaderboard's rule; its shipped agent config, models and entry are that choice."""
    from fsmm_gym.agents.config import load_agent_config
    from fsmm_gym.agents.sweep_config import load_sweep
    from fsmm_gym.evaluation.aggregate import rank_entries

    spec = load_sweep(ROOT / "configs" / "sweeps" / f"{sweep}.yaml")
    record = json.loads((ROOT / "results" / "rivals" / "sweeps" / f"{spec.name}.json").read_text())

    def canonical(points):  # a point's values may be mappings (impedance bounds)
        return sorted(json.dumps(p, sort_keys=True) for p in points)

    assert len(record["trials"]) == 20 and canonical(t["point"] for t in record["trials"]) == canonical(spec.points)
    scores = [SimpleNamespace(name=t["trial"], stability_rate=t["stability_rate"],
                              iqm_force_error_rel=t["iqm_force_error_rel"]) for t in record["trials"]]
    assert rank_entries(scores)[0].name == record["chosen"]["trial"]
    agent = load_agent_config(ROOT / record["agent_config"], spec.algo)
    for key, value in record["chosen"]["point"].items():
        section, _, name = key.partition(".")
        assert {"hyperparams": agent.hyperparams, "env_kwargs": agent.env_kwargs}[section][name] == value
    entry = load_entry(entry_name)
    assert entry.algo == spec.algo and entry.env_kwargs == agent.env_kwargs and len(entry.models) == 3
    for model in entry.models:
        meta = json.loads((ROOT / "agents" / Path(model).parent / "meta.json").read_text())
        assert meta["config_file"] == record["agent_config"] and meta["base"] == spec.base
        assert meta["baseline"] == entry.baseline


def test_the_variable_impedance_sac_on_the_tuned_law_runs_the_searchs_choice_on_that_law():
    """sac_variable_impedance_on_tuned_force_tracking: the hyperparameters the search chose (on the printed
    law's base), its seeds trained on the task's tuned law, whose impedance lies in the action's box."""
    from fsmm_gym.agents.config import load_agent_config
    from fsmm_gym.control.impedance import ImpedanceBounds
    from fsmm_gym.control.law import as_law

    chosen = load_agent_config(ROOT / "configs" / "agents" / "sac_variable_impedance_tuned_force_tracking.yaml", "sac")
    on_tuned = load_agent_config(ROOT / "configs" / "agents" / "sac_variable_impedance_on_tuned_force_tracking.yaml",
                                 "sac")
    assert on_tuned.hyperparams == chosen.hyperparams and on_tuned.env_kwargs == chosen.env_kwargs
    entry = load_entry("sac_variable_impedance_on_tuned_force_tracking")
    assert entry.baseline == "robust_force_tuned_force_tracking" and entry.env_kwargs == on_tuned.env_kwargs
    ImpedanceBounds(**on_tuned.env_kwargs["impedance_bounds"]).check_law(as_law(load_baseline(entry.baseline)))
    for model in entry.models:
        meta = json.loads((ROOT / "agents" / Path(model).parent / "meta.json").read_text())
        assert meta["baseline"] == entry.baseline and meta["config_file"].endswith(
            "sac_variable_impedance_on_tuned_force_tracking.yaml")
