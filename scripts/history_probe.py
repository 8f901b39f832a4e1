"""Does a memory of past observations, or another reward, let the residual PPO reject the base shaker? A probe (issue 19).

On ``FSMMBaseShaker-v0`` every row's error is the same 2–20 Hz forced response
(``results/rivals/spectra/base_shaker.md``: 0.183 of a total of 0.183 for the tuned law). The
residual PPO maps the present observation to its action, so, like the tuned law, it is a fixed map
of what it sees now. It cannot tell the shaker's frequency or phase and cannot notch it. This probe
gives the same PPO (``configs/agents/ppo_integral_tuned_base_shaker.yaml``, the searched
hyperparameters, the tuned law as its base) the last ``--stack`` observations (SB3's
``VecFrameStack``: 80 ms at 8), which are the measured signals every controller gets, and nothing
privileged. It trains one seed, picks its model on the task's ``validation`` suite by the
leaderboard's rule (stability, then IQM), as ``fsmm train`` does every ``eval_freq`` steps, and
scores the pick on ``standard``. ``--reward-weights`` sets the training reward's vibration and
effort weights. The leaderboard scores only the metrics, so the reward is the learner's own choice.

What it found (one seed each, ``results/rivals/history/``): the memory does not help. With the
env's reward, 8 or 16 frames give a standard IQM of 0.163 and 0.178; the tuned law has 0.163. The
reward does help. Without its base-acceleration term (``--reward-weights 0 0``), with an 8 N
residual, the PPO's standard IQM is 0.078 with no memory (stable on 53 of 53). With 8 frames it is
0.106 and 0.082 (two seeds). Hence ``configs/sweeps/ppo_integral_force_reward_base_shaker.yaml``.

Usage: ``python scripts/history_probe.py [--task base_shaker] --stack 8 [--residual-scale 2] [--reward-weights 0 0] [--seed 0]
[--out results/rivals/history]``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np

import fsmm_gym  # noqa: F401  (registers the envs)
from fsmm_gym.errors import InvalidParameterError

TASK = "base_shaker"  # the default --task: FSMMBaseShaker-v0, its searched PPO config and its tuned law
ROOT = Path(__file__).resolve().parents[1]


class StackedPolicy:
    """SB3's batched ``predict`` of a model trained on ``VecFrameStack(n_stack)``: the stack kept per episode
    as the wrapper keeps it (zeros at an episode's start, the newest observation last)."""

    def __init__(self, model: Any, n_stack: int) -> None:
        if isinstance(n_stack, bool) or not isinstance(n_stack, int) or n_stack < 1:
            raise InvalidParameterError("n_stack", n_stack, "must be an int >= 1")
        self.model, self.n_stack = model, n_stack

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation, dtype=np.float32)
        batch = obs.reshape(1, -1) if obs.ndim == 1 else obs
        d = batch.shape[1]
        stack = np.zeros((batch.shape[0], d * self.n_stack), np.float32) if state is None else state.copy()
        if episode_start is not None:
            stack[np.asarray(episode_start, bool)] = 0.0
        stack = np.roll(stack, -d, axis=1)
        stack[:, -d:] = batch
        action, _ = self.model.predict(stack, deterministic=deterministic)
        return (action[0] if obs.ndim == 1 else action), stack


def score(env_id: str, policy: Any, suite: str, env_kwargs: dict[str, Any]) -> dict[str, float]:
    from fsmm_gym.evaluation.aggregate import iqm
    from fsmm_gym.evaluation.metrics import episode_metrics
    from fsmm_gym.evaluation.rollout import lockstep_rollouts
    from fsmm_gym.evaluation.suites import load_suite

    episodes = load_suite(suite, task=env_id).episodes
    metrics = [episode_metrics(trace) for _, trace in lockstep_rollouts(env_id, env_kwargs, episodes, policy)]
    errors = np.array([m.force_error_rel for m in metrics])
    return {"episodes": len(metrics), "stability_rate": float(np.mean([m.stable for m in metrics])),
            "iqm_force_error_rel": float(iqm(errors)), "errors": errors.tolist(),
            "instability_reasons": [";".join(m.instability_reasons) for m in metrics]}


def main(argv: list[str] | None = None) -> int:
    from stable_baselines3 import PPO
    from stable_baselines3.common.logger import Logger
    from stable_baselines3.common.vec_env import VecFrameStack

    from fsmm_gym.agents.config import load_agent_config
    from fsmm_gym.agents.envs import make_vec_env
    from fsmm_gym.baselines import load_baseline
    from fsmm_gym.config import config_path
    from fsmm_gym.io import atomic_write_json

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default=TASK, help="a task slug: its ppo_integral_tuned_<task> config and tuned law "
                        f"(default {TASK})")
    parser.add_argument("--stack", type=int, default=8, help="observations stacked (default 8: 80 ms)")
    parser.add_argument("--residual-scale", type=float, default=None, help="N (default: the agent config's)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--timesteps", type=int, default=None, help="default: the agent config's")
    parser.add_argument("--reward-weights", type=float, nargs=2, metavar=("VIBRATION", "EFFORT"), default=None,
                        help="the training reward's vibration_weight and effort_weight (default: the env's)")
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "rivals" / "history")
    args = parser.parse_args(argv)
    agent_config, baseline = f"ppo_integral_tuned_{args.task}", f"robust_force_tuned_{args.task}"
    cfg = load_agent_config(config_path("agents", f"{agent_config}.yaml"), "ppo")
    env_id = cfg.env_id
    cfg.apply_torch_settings()
    env_kwargs = dict(cfg.env_kwargs)
    if args.residual_scale is not None:
        env_kwargs["residual_scale"] = args.residual_scale
    train_kwargs = dict(env_kwargs)
    if args.reward_weights is not None:  # the learner's own reward; the scores are the leaderboard's metrics
        train_kwargs["vibration_weight"], train_kwargs["effort_weight"] = args.reward_weights
    timesteps = args.timesteps or cfg.n_timesteps
    t0 = time.process_time()
    env = VecFrameStack(make_vec_env(env_id, baseline, train_kwargs, cfg.n_envs), args.stack)
    model = PPO(cfg.policy, env, seed=args.seed, device="cpu", **cfg.sb3_kwargs())
    model.set_logger(Logger(None, []))  # no output: without it every learn() makes an empty /tmp/SB3-<time> folder
    eval_kwargs = {**env_kwargs, "controller": load_baseline(baseline)}
    candidates, best = [], None
    done = 0
    while done < timesteps:
        model.learn(min(cfg.eval_freq, timesteps - done), reset_num_timesteps=False)
        done = model.num_timesteps
        s = score(env_id, StackedPolicy(model, args.stack), cfg.eval_suite, eval_kwargs)
        candidates.append({"step": done, "stability_rate": s["stability_rate"], "iqm_force_error_rel": s["iqm_force_error_rel"]})
        print(f"step {done}: validation stability {s['stability_rate']:.3f}, IQM {s['iqm_force_error_rel']:.4f}", flush=True)
        key = (-s["stability_rate"], s["iqm_force_error_rel"])
        if best is None or key < best[0]:
            best = (key, done, [p.detach().clone() for p in model.policy.parameters()])
    for p, saved in zip(model.policy.parameters(), best[2]):
        p.data.copy_(saved)
    standard = score(env_id, StackedPolicy(model, args.stack), "standard", eval_kwargs)
    out = {"env_id": env_id, "agent_config": f"configs/agents/{agent_config}.yaml", "base": baseline,
           "stack": args.stack, "residual_scale_n": env_kwargs["residual_scale"], "seed": args.seed,
           "reward_weights": None if args.reward_weights is None else
           {"vibration_weight": args.reward_weights[0], "effort_weight": args.reward_weights[1]},
           "timesteps": done, "candidates": candidates, "selected_step": best[1], "standard": standard,
           "cpu_minutes": (time.process_time() - t0) / 60.0}
    name = ("" if args.task == TASK else f"{args.task}_") + f"stack{args.stack}_res{env_kwargs['residual_scale']:g}_seed{args.seed}" + (
        "" if args.reward_weights is None else "_w{:g}_{:g}".format(*args.reward_weights))
    atomic_write_json(args.out / f"{name}.json", out)
    model.save(args.out / f"{name}.zip")  # the selected model, to look at again
    print(f"{name}: selected step {best[1]}; standard stability {standard['stability_rate']:.3f}, "
          f"IQM {standard['iqm_force_error_rel']:.4f} ({out['cpu_minutes']:.1f} CPU-min)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
