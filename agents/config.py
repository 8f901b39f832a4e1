"""Agent configs (``configs/agents/<algo>.yaml``) and the names of the inner controllers.

A config file holds everything a training run needs besides the CLI's algorithm, base,
seed and budget::

    algo: sac                         # must equal --algo
    env_id: FSMMContact-v0            # gym id; its suite is the evaluation suite's env
    env_kwargs: {residual_scale: 20.0}
    n_envs: 8                         # episodes stepped together (fsmm_gym.envs.sb3.FSMMVecEnv); 1: one env
    n_timesteps: 300000               # default of --timesteps
    eval_suite: quick                 # name or YAML path of a fsmm_gym.evaluation suite
    eval_freq: 10000                  # env steps between evaluations (0: none)
    checkpoint_freq: 10000            # env steps between checkpoints (0: none)
    keep_checkpoints: 2               # newest checkpoints kept on disk
    torch_threads: 1                  # torch.set_num_threads
    env_threads: 2                    # threads stepping the vector env's sub-envs (num_threads; needs n_envs >= 2)
    policy: MlpPolicy
    policy_kwargs: {net_arch: [64, 64], activation_fn: relu}
    hyperparams: {learning_rate: 3.0e-4, ...}   # keyword arguments of the SB3 class
    lagrangian: {cost_budget: 1.0, lambda_lr: 0.05}  # optional: PPO-Lagrangian on info["cost"]
    action_rate_weight: 0.1           # optional: reward -= w |a_t - a_{t-1}|^2 during training

``lagrangian`` (keys of ``agents.shaping.LagrangianSettings``: ``cost_budget`` >= 0, in agent
steps in violation per episode, i.e. ``cost_budget * dt`` seconds of violation,
``lambda_lr`` > 0, optional ``lambda_init`` >= 0 and ``lambda_max`` > 0) and
``action_rate_weight`` (>= 0, default 0: off) shape the reward of training only
(``agents.shaping``) and need the vector env (``n_envs`` >= 2).

Unknown keys, at the top level or in ``hyperparams`` (checked against the SB3 class's
constructor) or ``policy_kwargs``, raise ``ConfigFileError`` naming the file and the key.
"""

from __future__ import annotations

import hashlib
import inspect
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fsmm_gym.config import check_keys, config_path, load_yaml, resolve_config
from fsmm_gym.errors import ConfigFileError, UnknownParameterError

ALGOS = ("sac", "ppo")
CHECKPOINT_INTERVAL_S = 300.0  # s of wall time between checkpoints at most (fsmm train --checkpoint-interval)
BASES: dict[str, str | None] = {  # CLI name -> configs/baselines config (None: no inner controller)
    "robust_force": "robust_force_fig4_7",
    "robust_position": "robust_position_fig4_9",
    "none": None,
}
TOP_LEVEL_KEYS = {"algo", "env_id", "env_kwargs", "n_envs", "n_timesteps", "eval_suite", "eval_freq", "checkpoint_freq",
                  "keep_checkpoints", "torch_threads", "env_threads", "policy", "policy_kwargs", "hyperparams",
                  "lagrangian", "action_rate_weight"}
LAGRANGIAN_KEYS = {"cost_budget", "lambda_lr", "lambda_init", "lambda_max"}
POLICY_KWARGS_KEYS = {"net_arch", "activation_fn", "log_std_init", "ortho_init", "n_critics",
                      "share_features_extractor", "use_expln", "full_std"}
ACTIVATIONS = ("relu", "tanh", "elu", "leaky_relu")
# set by the trainer itself, never by a config
_MANAGED_HYPERPARAMS = {"self", "policy", "env", "seed", "tensorboard_log", "verbose", "device", "policy_kwargs",
                        "_init_setup_model", "replay_buffer_class", "replay_buffer_kwargs", "action_noise",
                        "rollout_buffer_class", "rollout_buffer_kwargs"}
_MANAGED_ENV_KWARGS = {"controller", "record_trace", "render_mode"}


def sb3_class(algo: str) -> type:
    """The stable-baselines3 class of ``algo`` (``"sac"`` or ``"ppo"``)."""
    import stable_baselines3 as sb3

    if algo not in ALGOS:
        raise UnknownParameterError(algo, ALGOS, where="algorithm")
    return getattr(sb3, algo.upper())


def resolve_base(base: str) -> tuple[str, str | None]:
    """``(label, baseline)`` of a base name.

    Args:
        base: A ``BASES`` name (the CLI's choices), or any config name or YAML path that
            ``fsmm_gym.baselines.load_baseline`` accepts.

    Returns:
        The label used in folder names (``robust_force``, or the file's stem) and the
        baseline config (None for ``"none"``: the agent acts alone, plain RL).
    """
    if base in BASES:
        return base, BASES[base]
    return Path(base).stem, base


@dataclass(frozen=True)
class AgentConfig:
    """A checked agent config; see the module docstring for the meaning of each field."""

    path: str
    text: str
    algo: str
    env_id: str = "FSMMContact-v0"
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    n_envs: int = 1
    n_timesteps: int = 100_000
    eval_suite: str = "quick"
    eval_freq: int = 10_000
    checkpoint_freq: int = 10_000
    keep_checkpoints: int = 2
    torch_threads: int = 1
    env_threads: int = 1
    policy: str = "MlpPolicy"
    policy_kwargs: dict[str, Any] = field(default_factory=dict)
    hyperparams: dict[str, Any] = field(default_factory=dict)
    lagrangian: dict[str, float] | None = None
    action_rate_weight: float = 0.0

    @property
    def source(self) -> str:
        """The file as recorded in meta.json: ``configs/agents/<file>`` for a shipped one."""
        p = Path(self.path)
        return f"configs/agents/{p.name}" if p.parent == config_path("agents") else self.path

    @property
    def sha256(self) -> str:
        """Hash of the file's text (what a resumed run must match)."""
        return hashlib.sha256(self.text.encode()).hexdigest()

    def apply_torch_settings(self) -> None:
        """Set this process's torch up for training: ``torch_threads`` threads and no argument checks in
        ``torch.distributions`` (SB3's Gaussian policies build a ``Normal`` per call; its checks were ~3%
        of a profiled PPO ``learn`` through the vector env, docs/results.md). A non-finite
        policy output still stops a run with a named error: the envs refuse such actions
        (``InvalidActionError``)."""
        import torch

        torch.set_num_threads(self.torch_threads)
        torch.distributions.Distribution.set_default_validate_args(False)

    def sb3_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of the SB3 constructor (lists become tuples, names classes)."""
        import torch.nn as nn

        kwargs = dict(self.hyperparams)
        if isinstance(kwargs.get("train_freq"), list):
            kwargs["train_freq"] = tuple(kwargs["train_freq"])
        policy_kwargs = dict(self.policy_kwargs)
        if "activation_fn" in policy_kwargs:
            policy_kwargs["activation_fn"] = {"relu": nn.ReLU, "tanh": nn.Tanh, "elu": nn.ELU,
                                              "leaky_relu": nn.LeakyReLU}[policy_kwargs["activation_fn"]]
        kwargs["policy_kwargs"] = policy_kwargs
        return kwargs


def _positive_int(data: dict[str, Any], key: str, path: str, minimum: int) -> None:
    value = data.get(key)
    if key in data and (not isinstance(value, int) or isinstance(value, bool) or value < minimum):
        raise ConfigFileError(path, key, f"must be an integer >= {minimum}, got {value!r}")


def _number(value: Any, path: str, key: str, minimum: float, strict: bool = False) -> float:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and (value > minimum if strict else value >= minimum)
    if not ok:
        raise ConfigFileError(path, key, f"must be a number {'>' if strict else '>='} {minimum}, got {value!r}")
    return float(value)


def _shaping(data: dict[str, Any], path: str) -> dict[str, Any]:
    """The checked ``lagrangian`` and ``action_rate_weight`` fields (training-only reward shaping)."""
    out: dict[str, Any] = {}
    if data.get("lagrangian") is not None:
        lag = data["lagrangian"]
        if not isinstance(lag, dict):
            raise ConfigFileError(path, "lagrangian", f"expected a mapping, got {type(lag).__name__}")
        check_keys(lag, LAGRANGIAN_KEYS, path, "lagrangian")
        for key in ("cost_budget", "lambda_lr"):
            if key not in lag:
                raise ConfigFileError(path, f"lagrangian.{key}", "required")
        strict = {"lambda_lr", "lambda_max"}
        out["lagrangian"] = {k: _number(v, path, f"lagrangian.{k}", 0.0, k in strict) for k, v in lag.items()}
    if "action_rate_weight" in data:
        out["action_rate_weight"] = _number(data["action_rate_weight"], path, "action_rate_weight", 0.0)
    if (out.get("lagrangian") or out.get("action_rate_weight")) and int(data.get("n_envs", 1)) < 2:
        raise ConfigFileError(path, "n_envs", "reward shaping (lagrangian, action_rate_weight) needs n_envs >= 2")
    return out


def load_agent_config(path: str | Path | None, algo: str) -> AgentConfig:
    """Read and check an agent config.

    Args:
        path: YAML file, a shipped config's name (``sac``) or its path under ``configs/``
            from any folder (``fsmm_gym.config.resolve_config``); None for the shipped
            ``configs/agents/<algo>.yaml``.
        algo: The algorithm asked for; the file's ``algo`` must equal it.

    Raises:
        ConfigFileError: Malformed file, unknown key (named with its section), wrong
            type, or an ``algo`` other than ``algo``.
        UnknownParameterError: ``algo`` is not one of ``ALGOS``.
    """
    cls = sb3_class(algo)
    path = resolve_config(path, "agents") if path is not None else config_path("agents", f"{algo}.yaml")
    src = str(path)
    data = load_yaml(path)
    check_keys(data, TOP_LEVEL_KEYS, src)
    if data.get("algo") != algo:
        raise ConfigFileError(src, "algo", f"is {data.get('algo')!r} but the run asks for {algo!r}")
    for key, minimum in (("n_envs", 1), ("n_timesteps", 1), ("eval_freq", 0), ("checkpoint_freq", 0), ("keep_checkpoints", 1),
                         ("torch_threads", 1), ("env_threads", 1)):
        _positive_int(data, key, src, minimum)
    if int(data.get("env_threads", 1)) > 1 and int(data.get("n_envs", 1)) < 2:
        raise ConfigFileError(src, "env_threads", "threads share the sub-envs of a vector env: it needs n_envs >= 2")
    for key in ("env_kwargs", "policy_kwargs", "hyperparams"):
        if not isinstance(data.get(key) or {}, dict):
            raise ConfigFileError(src, key, f"expected a mapping, got {type(data[key]).__name__}")
    env_kwargs = dict(data.get("env_kwargs") or {})
    for key in env_kwargs:
        if key in _MANAGED_ENV_KWARGS:
            raise ConfigFileError(src, f"env_kwargs.{key}", "is set by the trainer (use --base for the controller)")
    hyperparams = dict(data.get("hyperparams") or {})
    allowed = set(inspect.signature(cls.__init__).parameters) - _MANAGED_HYPERPARAMS
    check_keys(hyperparams, allowed, src, "hyperparams")
    policy_kwargs = dict(data.get("policy_kwargs") or {})
    check_keys(policy_kwargs, POLICY_KWARGS_KEYS, src, "policy_kwargs")
    if "activation_fn" in policy_kwargs and policy_kwargs["activation_fn"] not in ACTIVATIONS:
        raise ConfigFileError(src, "policy_kwargs.activation_fn", f"must be one of {ACTIVATIONS}")
    top = {k: data[k] for k in ("env_id", "n_envs", "n_timesteps", "eval_suite", "eval_freq", "checkpoint_freq",
                                "keep_checkpoints", "torch_threads", "env_threads", "policy") if k in data}
    return AgentConfig(path=src, text=path.read_text(), algo=algo, env_kwargs=env_kwargs,
                       policy_kwargs=policy_kwargs, hyperparams=hyperparams, **top, **_shaping(data, src))
