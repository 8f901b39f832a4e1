"""Issue 19's analytical rivals: the adaptive law's stiffness estimate against the quasi-static
series stiffness of wall and base, its schedule against its formula, and entries tuned per task."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym  # noqa: F401
from fsmm_gym.baselines.adaptive import AdaptiveImpedance, make
from fsmm_gym.errors import ConfigFileError, InvalidParameterError
from fsmm_gym.evaluation.entries import load_entry

VI = dict(controller="robust_force_fig4_7", action_mode="variable_impedance",
          impedance_bounds={"max_damping_rate": 1000.0})


@pytest.mark.parametrize("wall", [1e3, 1e4, 1e5])
def test_the_estimate_converges_to_the_series_stiffness_of_wall_and_base(wall):
    """The encoders measure the tip relative to the base, which yields by F / k_b: quasi-statically
    dF/dx = k_w k_b / (k_w + k_b). After the step has settled the estimate is within 5% of it."""
    env = gym.make("FSMMContact-v0", sensor_noise=False, **VI)
    policy = AdaptiveImpedance(env)
    obs, info = env.reset(seed=0, options={"wall_stiffness": wall})
    k_b = info["params"]["base_stiffness"]
    start = True
    for _ in range(250):
        action, _ = policy.predict(obs, episode_start=np.array([start]))
        start = False
        obs, *_ = env.step(action)
    assert policy.estimate[0] == pytest.approx(wall * k_b / (wall + k_b), rel=0.05)


def test_the_schedule_follows_its_formula_within_the_box():
    env = gym.make("FSMMContact-v0", **VI)
    policy = make(env, damping_ratio=0.7, bandwidth_hz=2.0, stiffness_n_per_m=100.0)
    estimate = np.array([0.0, 1e3, 1e4, 1e6])
    b_d, k_d = policy.impedance(estimate)
    k = estimate + 100.0
    expected = np.clip(np.minimum(2 * 0.7 * np.sqrt(50.0 * k), k / (2 * np.pi * 2.0)), 100.0, 1000.0)
    expected[0] = 439.8  # no estimate yet: the law's own
    np.testing.assert_allclose(b_d, expected)
    np.testing.assert_array_equal(k_d, 100.0)
    action, _ = policy.predict(np.zeros((4, env.observation_space.shape[0]), np.float32))
    assert action.shape == (4, 2) and np.all(np.abs(action) <= 1.0)
    with pytest.raises(InvalidParameterError, match="bandwidth_hz"):
        make(env, bandwidth_hz=float("nan"))
    with pytest.raises(InvalidParameterError, match="variable_impedance"):
        make(gym.make("FSMMContact-v0", controller="robust_force_fig4_7"))


def test_an_entry_runs_with_its_per_task_overrides():
    tuned = load_entry("robust_force_tuned")
    assert tuned.for_task("FSMMLayeredWall-v0").baseline == "robust_force_tuned_layered_wall"
    assert tuned.for_task("FSMMContact-v0").baseline == "robust_force_tuned_contact"
    assert tuned.for_task("FSMMLayeredWall-v0").per_task == {}
    assert tuned.config_hash != tuned.for_task("FSMMLayeredWall-v0").config_hash
    adaptive = load_entry("adaptive_robust_force")
    own = adaptive.for_task("FSMMForceTracking-v0").policy_kwargs
    assert own["damping_ratio"] == 0.7 and "stiffness_n_per_m" in own
    assert load_entry("robust_force_fig4_7").for_task("FSMMLayeredWall-v0") == load_entry("robust_force_fig4_7")


@pytest.mark.parametrize("per_task, field", [
    ("x", "per_task"),
    ({"FSMMNoSuch-v0": {}}, "per_task"),
    ({"FSMMLayeredWall-v0": {"models": []}}, "per_task.FSMMLayeredWall-v0"),
    ({"FSMMLayeredWall-v0": {"baseline": 3}}, "per_task.FSMMLayeredWall-v0.baseline"),
    ({"FSMMLayeredWall-v0": {"policy_kwargs": {"a": 1}}}, "per_task.FSMMLayeredWall-v0.policy_kwargs"),
])
def test_bad_per_task_overrides_are_refused_by_field(tmp_path, per_task, field):
    import yaml

    path = tmp_path / "e.yaml"
    path.write_text(yaml.safe_dump({"name": "e", "kind": "baseline", "baseline": "robust_force_fig4_7",
                                    "per_task": per_task}))
    with pytest.raises(ConfigFileError) as err:
        load_entry(path)
    assert err.value.field == field


def test_the_rivals_tables_stress_counts_are_the_stress_screens_episodes():
    """results/rivals/rivals.json (scripts/rivals_table.py): each row's stress-screen failures and
    member-episodes are the unstable and all records of its entry in the task's stress episodes.csv
    (a row of several members counts each member's episodes once)."""
    import csv
    import json
    from pathlib import Path

    from fsmm_gym.evaluation.suites import task_slug

    results = Path(__file__).resolve().parents[1] / "results" / "rivals"
    table = json.loads((results / "rivals.json").read_text())
    for env_id, task in table.items():
        with (results / "stress" / task_slug(env_id) / "episodes.csv").open(newline="") as f:
            records = list(csv.DictReader(f))
        for cell in task["rows"].values():
            if cell["stress_member_episodes"] is None:
                continue
            mine = [r for r in records if r["entry"] == cell["entry"]]
            assert cell["stress_member_episodes"] == len(mine) > 0, (env_id, cell["entry"])
            assert cell["stress_failures"] == sum(r["stable"] != "True" for r in mine), (env_id, cell["entry"])


def test_the_rivals_tables_paired_stress_counts_and_bounds():
    """Each row's paired stress figures (scripts/rivals_table.py) recounted from the stress episodes: extra
    (fails where the tuned law holds) and fewer (holds where it fails), member-episode by member-episode;
    the upper bound on the extra rate is the exact one-sided 95% Clopper-Pearson bound (for 0 in n it is
    1 - 0.05^(1/n), about 3/n) and McNemar's p the two-sided binomial tail of extra against fewer."""
    import csv
    import json
    import math
    from pathlib import Path

    from fsmm_gym.evaluation.suites import task_slug

    results = Path(__file__).resolve().parents[1] / "results" / "rivals"
    table = json.loads((results / "rivals.json").read_text())
    checked = 0
    for env_id, task in table.items():
        with (results / "stress" / task_slug(env_id) / "episodes.csv").open(newline="") as f:
            records = list(csv.DictReader(f))
        tuned = {r["seed"]: r["stable"] == "True" for r in records if r["entry"] == "robust_force_tuned"}
        for cell in task["rows"].values():
            paired = cell.get("stress_paired")
            if paired is None:
                continue
            mine = [r for r in records if r["entry"] == cell["entry"]]
            extra = sum(tuned[r["seed"]] and r["stable"] != "True" for r in mine)
            fewer = sum(not tuned[r["seed"]] and r["stable"] == "True" for r in mine)
            assert (paired["extra"], paired["fewer"], paired["paired"]) == (extra, fewer, len(mine))
            assert cell["stress_extra_failures"] == extra
            n, k = len(mine), extra
            # the bound u solves P(X <= k | n, u) = 0.05
            u = paired["extra_rate_upper"]
            tail = sum(math.exp(math.lgamma(n + 1) - math.lgamma(i + 1) - math.lgamma(n - i + 1)
                                + i * math.log(u) + (n - i) * math.log1p(-u)) for i in range(k + 1))
            assert tail == pytest.approx(0.05, rel=1e-6)
            m = extra + fewer
            two_sided = 1.0 if m == 0 else min(1.0, 2 * float(sum(math.comb(m, i) for i in range(min(extra, fewer) + 1))
                                                                / 2 ** m))
            assert paired["mcnemar_p"] == pytest.approx(two_sided, rel=1e-9, abs=1e-300)
            checked += 1
    assert checked > 30
    assert 1 - 0.05 ** (1 / 1000) == pytest.approx(3 / 1000, rel=0.01)  # the "0 in n: below about 3/n"


def test_the_rivals_tables_bar_and_verdicts_follow_the_rule():
    """Per task, the bar a learned row must clear (scripts/rivals_table.py) is recomputed from the table's rival
    rows: IQM at most 0.75 x the lowest rival IQM, the top of its CI below the lowest rival CI's bottom; a
    learned row's verdict is "wins" exactly when it clears both with 0 extra stress failures."""
    import json
    from pathlib import Path

    rivals = ("tuned fixed", "tuned position-based", "tuned D(s)", "tuned PI", "adaptive")
    table = json.loads((Path(__file__).resolve().parents[1] / "results" / "rivals" / "rivals.json").read_text())
    assert set(table) == {"FSMMForceTracking-v0", "FSMMContactAcquisition-v0", "FSMMBaseShaker-v0",
                          "FSMMLayeredWall-v0", "FSMMSurfaceFollow-v0", "FSMMDegradedSensing-v0"}
    for env_id, task in table.items():
        rows = [task["rows"][label] for label in rivals]
        bar = task["bar"]
        assert bar["iqm_at_most"] == pytest.approx(0.75 * min(r["iqm_force_error_rel"] for r in rows), rel=1e-12)
        assert bar["ci_high_below"] == min(r["iqm_ci_low"] for r in rows)
        o = task["oracle"]
        assert bar["oracle_clears_it"] == (o["iqm_force_error_rel"] <= bar["iqm_at_most"]
                                           and o["iqm_ci_high"] < bar["ci_high_below"])
        for name, verdict in task["learned"].items():
            mine = task["rows"][f"learned: {name}"]
            clears = mine["iqm_force_error_rel"] <= bar["iqm_at_most"] and mine["iqm_ci_high"] < bar["ci_high_below"]
            expected = ("wins" if mine["stress_extra_failures"] == 0 else "better on error, not on stress") if clears \
                else "does not win"
            assert verdict == expected, (env_id, name)
