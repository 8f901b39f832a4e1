"""Training-only reward shaping for stability (issue 12): PPO-Lagrangian and the action-rate penalty."""

from __future__ import annotations

import json
import re
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from fsmm_gym.config import config_path
from fsmm_gym.errors import ConfigFileError

pytest.importorskip("stable_baselines3")

from stable_baselines3.common.vec_env import DummyVecEnv  # noqa: E402

from fsmm_gym.agents.config import load_agent_config  # noqa: E402
from fsmm_gym.agents.shaping import (  # noqa: E402
    LagrangianSettings,
    VecActionRatePenalty,
    VecCostPenalty,
    dual_ascent,
)
from fsmm_gym.agents.train import train  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


class _CostEnv(gym.Env):
    """Reward 1 and cost |a[0]| every step; episodes of 3 steps."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (1,))
    action_space = gym.spaces.Box(-1.0, 1.0, (2,))

    def reset(self, *, seed=None, options=None):
        self.t = 0
        return np.zeros(1, np.float32), {}

    def step(self, action):
        self.t += 1
        return np.zeros(1, np.float32), 1.0, self.t >= 3, False, {"cost": abs(float(action[0]))}


def _venv(n: int = 2) -> DummyVecEnv:
    return DummyVecEnv([_CostEnv for _ in range(n)])


def test_cost_penalty_subtracts_lambda_times_cost():
    env = VecCostPenalty(_venv(), lam=2.5)
    env.reset()
    _, rewards, _, infos = env.step(np.array([[0.4, 0.0], [-1.0, 0.3]]))
    np.testing.assert_allclose(rewards, [1.0 - 2.5 * 0.4, 1.0 - 2.5 * 1.0])
    assert [i["cost"] for i in infos] == pytest.approx([0.4, 1.0])


def test_action_rate_penalty_is_squared_change_and_skips_first_step_of_each_episode():
    env = VecActionRatePenalty(_venv(1), weight=0.5)
    env.reset()
    actions = [[0.2, -0.2], [0.5, 0.2], [0.5, 0.2], [1.0, 1.0], [0.0, 0.0]]  # step 4 starts a new episode
    rewards = [float(env.step(np.array([a]))[1][0]) for a in actions]
    expected = [1.0, 1.0 - 0.5 * (0.3 ** 2 + 0.4 ** 2), 1.0, 1.0, 1.0 - 0.5 * 2.0]
    np.testing.assert_allclose(rewards, expected)


def test_dual_ascent_rises_over_budget_falls_under_it_and_is_clipped():
    s = LagrangianSettings(cost_budget=5.0, lambda_lr=0.1, lambda_max=2.0)
    assert dual_ascent(1.0, 9.0, s) == pytest.approx(1.4)
    assert dual_ascent(1.0, 3.0, s) == pytest.approx(0.8)
    assert dual_ascent(0.1, 0.0, s) == 0.0
    assert dual_ascent(1.9, 100.0, s) == 2.0


def _config(tmp_path: Path, extra: str, n_envs: int = 2) -> Path:
    path = tmp_path / "ppo_shaped.yaml"
    path.write_text(f"algo: ppo\nn_envs: {n_envs}\npolicy_kwargs: {{net_arch: [8]}}\n"
                    f"hyperparams: {{n_steps: 300, batch_size: 200, n_epochs: 1}}\n{extra}\n")
    return path


@pytest.mark.parametrize("extra, field", [
    ("lagrangian: {cost_budget: 1.0}", "lagrangian.lambda_lr"),
    ("lagrangian: {cost_budget: 1.0, lambda_lr: 0.1, lambda_mx: 3}", "lagrangian.lambda_mx"),
    ("lagrangian: {cost_budget: -1.0, lambda_lr: 0.1}", "lagrangian.cost_budget"),
    ("lagrangian: {cost_budget: 1.0, lambda_lr: 0.0}", "lagrangian.lambda_lr"),
    ("lagrangian: 3", "lagrangian"),
    ("action_rate_weight: -0.1", "action_rate_weight"),
    ("action_rate_weight: true", "action_rate_weight"),
])
def test_bad_shaping_config_names_the_key(tmp_path, extra, field):
    with pytest.raises(ConfigFileError) as err:
        load_agent_config(_config(tmp_path, extra), "ppo")
    assert err.value.field == field


def test_shaping_needs_the_vector_env(tmp_path):
    with pytest.raises(ConfigFileError) as err:
        load_agent_config(_config(tmp_path, "action_rate_weight: 0.1", n_envs=1), "ppo")
    assert err.value.field == "n_envs"


@pytest.mark.parametrize("name", ["ppo_lagrangian", "ppo_action_rate"])
def test_shipped_shaping_configs_load_with_a_rationale_per_key(name):
    cfg = load_agent_config(config_path("agents", f"{name}.yaml"), "ppo")
    assert cfg.lagrangian is not None or cfg.action_rate_weight > 0
    for line in Path(cfg.path).read_text().splitlines():
        if re.match(r"^\s*[A-Za-z_]+:", line):
            assert "#" in line, f"{cfg.path}: key without a rationale comment: {line!r}"


@pytest.mark.parametrize("lagrangian, final", [
    ("{cost_budget: 0.0, lambda_lr: 100.0, lambda_max: 3.0}", 3.0),  # exploring PPO violates: lambda hits its cap
    ("{cost_budget: 1000.0, lambda_lr: 1.0, lambda_init: 2.0}", 0.0),  # far under budget: lambda falls to 0
])
def test_tiny_lagrangian_run_moves_lambda_and_records_it(tmp_path, lagrangian, final):
    cfg = _config(tmp_path, f"lagrangian: {lagrangian}\naction_rate_weight: 0.1")
    result = train("ppo", "robust_force", timesteps=1200, seed=0, config=cfg, out=tmp_path / "model",
                   runs_dir=tmp_path / "run", eval_freq=0, checkpoint_freq=600, progress=False)
    shaping = json.loads((result.model_dir / "meta.json").read_text())["reward_shaping"]
    assert shaping["final_lambda"] == pytest.approx(final)
    assert shaping["action_rate_weight"] == 0.1
    states = sorted((tmp_path / "run" / "checkpoints").glob("rl_model_state_*_steps.json"))
    assert json.loads(states[-1].read_text())["lagrange_lambda"] == pytest.approx(final)
    assert list((tmp_path / "run" / "tb").rglob("events.out.tfevents*"))


def test_resume_of_a_finished_budget_evaluates_without_learning(tmp_path):
    """A run stopped at its checkpoint and resumed with --timesteps equal to it writes its model folder."""
    cfg = _config(tmp_path, f"eval_suite: {REPO / 'configs' / 'suites' / 'quick.yaml'}")
    kw = dict(config=cfg, out=tmp_path / "model", runs_dir=tmp_path / "run", progress=False)
    train("ppo", "robust_force", timesteps=600, seed=0, eval_freq=0, checkpoint_freq=600, **kw)
    result = train("ppo", "robust_force", timesteps=600, seed=0, eval_freq=600, resume=True, force=True, **kw)
    assert result.meta["model_selection"]["step"] == 600
