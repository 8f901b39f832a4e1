"""Sweep configs (``configs/sweeps/*.yaml``): a search over agent-config settings x training seeds.

Layout (``configs/sweeps/sac_residual_lr.yaml`` has one line of rationale per key)::

    name: sac_residual_lr          # experiment folder name
    algo: sac
    base: robust_force             # fsmm train --base (a BASES name or a configs/baselines law)
    agent_config: sac              # configs/agents name or YAML path (the settings not searched)
    timesteps: 40000               # per trial
    seeds: [0, 1]
    eval_suite: validation         # objective suite (name or YAML path)
    eval_freq: 10000
    search: grid                   # or random, with samples: N and search_seed: S
    max_concurrent_trials: 2       # optional
    space:
      hyperparams.learning_rate: [1.0e-4, 3.0e-4]        # grid: values
      # random: {loguniform: [lo, hi]}, {uniform: [lo, hi]} or {choice: [v, ...]}

The space expands to *points* (``points``: every combination for a grid, ``samples`` draws
with ``numpy.random.default_rng(search_seed)`` for random); each point runs once per seed.
A point's agent config (``SweepSpec.trial_config_text``) is the base config with the point's values,
``eval_suite`` and ``eval_freq`` set; every point's config is checked by
``load_agent_config`` before any trial runs.
"""

from __future__ import annotations

import itertools
import math
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from fsmm_gym.config import check_keys, check_name, load_yaml, parse_yaml, resolve_config
from fsmm_gym.errors import ConfigFileError

from .config import ALGOS, BASES, load_agent_config

_KEYS = {"name", "algo", "base", "agent_config", "timesteps", "seeds", "eval_suite", "eval_freq", "search",
         "samples", "search_seed", "max_concurrent_trials", "space"}
SEARCHES = ("grid", "random")
_SECTIONS = ("hyperparams", "policy_kwargs", "env_kwargs")  # what a dotted space key may reach into
_DISTRIBUTIONS = ("loguniform", "uniform", "choice")


@dataclass(frozen=True)
class SweepSpec:
    """A checked sweep config; the file texts it needs travel with it (to Ray workers)."""

    name: str
    text: str
    algo: str
    base: str
    base_config_text: str  # the agent config file's text
    timesteps: int
    seeds: tuple[int, ...]
    eval_suite: str
    suite_text: str | None  # the suite's YAML when ``eval_suite`` is a file, not a shipped name
    eval_freq: int
    points: tuple[dict[str, Any], ...]
    max_concurrent_trials: int

    def trial_config_text(self, point: dict[str, Any], suite: str | None = None) -> str:
        """The agent config YAML of ``point``, evaluating on ``suite`` (default ``eval_suite``)."""
        data = parse_yaml(self.base_config_text, "the sweep's agent config")  # no anchors or aliases
        for key, value in point.items():
            section, _, name = key.partition(".")
            data.setdefault(section, {})[name] = value
        data.update(eval_suite=suite or self.eval_suite, eval_freq=self.eval_freq)
        return yaml.safe_dump(data, sort_keys=False)


def _draw(spec: Any, rng: np.random.Generator, path: str, key: str) -> Any:
    """One random value of ``space.<key>``: ``{loguniform: [lo, hi]}``, ``{uniform: [lo, hi]}`` or ``{choice: [...]}``."""
    field = f"space.{key}"
    if not isinstance(spec, dict) or len(spec) != 1 or next(iter(spec)) not in _DISTRIBUTIONS:
        raise ConfigFileError(path, field, f"random search needs a mapping with one of {_DISTRIBUTIONS}, got {spec!r}")
    (kind, args), = spec.items()
    if not isinstance(args, list) or not args:
        raise ConfigFileError(path, field, f"{kind} needs a non-empty list, got {args!r}")
    if kind == "choice":
        return args[int(rng.integers(len(args)))]
    try:
        lo, hi = (float(a) for a in args)
    except (TypeError, ValueError):
        raise ConfigFileError(path, field, f"{kind} needs [lo, hi] numbers, got {args!r}") from None
    if not lo < hi or (kind == "loguniform" and lo <= 0):
        raise ConfigFileError(path, field, f"{kind} needs lo < hi" + (" and lo > 0" if kind == "loguniform" else ""))
    if kind == "loguniform":
        return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
    return float(rng.uniform(lo, hi))


def expand_space(space: dict[str, Any], search: str, samples: int, seed: int, path: str) -> list[dict[str, Any]]:
    """The points of ``space``: every combination (grid) or ``samples`` random draws."""
    for key in space:
        section, dot, name = str(key).partition(".")
        if section not in _SECTIONS or not dot or not name:
            raise ConfigFileError(path, f"space.{key}", f"expected <section>.<name> with a section of {_SECTIONS}")
    if search == "grid":
        for key, values in space.items():
            if not isinstance(values, list) or not values:
                raise ConfigFileError(path, f"space.{key}", "grid search needs a non-empty list of values")
        return [dict(zip(space, combo)) for combo in itertools.product(*space.values())]
    rng = np.random.default_rng(seed)
    return [{key: _draw(spec, rng, path, key) for key, spec in space.items()} for _ in range(samples)]


def _int(data: dict[str, Any], key: str, path: str, minimum: int, default: int | None = None) -> int:
    value = data.get(key, default)
    if not isinstance(value, int) or isinstance(value, bool) or value < minimum:
        raise ConfigFileError(path, key, f"must be an integer >= {minimum}, got {value!r}")
    return value


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and check a sweep config (a path, a shipped name or ``configs/sweeps/<file>`` from any
    folder: ``resolve_config``), and every point's agent config.

    Raises:
        ConfigFileError: Naming the file and the key: malformed, unknown or missing keys,
            bad values, or a point whose agent config ``load_agent_config`` rejects.
    """
    from fsmm_gym.agents.train import MAX_TRAINING_SEED
    from fsmm_gym.evaluation.suites import load_suite, shipped_suites

    path = resolve_config(path, "sweeps")
    src = str(path)
    data = load_yaml(path)
    check_keys(data, _KEYS, src)
    for key in ("name", "algo", "agent_config", "timesteps", "seeds", "space"):
        if key not in data:
            raise ConfigFileError(src, key, "required")
    name = check_name(data["name"], src, "name")
    if data["algo"] not in ALGOS:
        raise ConfigFileError(src, "algo", f"must be one of {ALGOS}, got {data['algo']!r}")
    base = data.get("base", "robust_force")
    if base not in BASES:  # else a configs/baselines name or path, as fsmm train --base takes
        from fsmm_gym.baselines import load_baseline
        from fsmm_gym.errors import FSMMError

        try:
            load_baseline(str(base))
        except FSMMError as exc:
            raise ConfigFileError(src, "base", f"must be one of {tuple(BASES)} or a configs/baselines law, got "
                                               f"{base!r} ({exc})") from None
    seeds = data["seeds"]
    if not isinstance(seeds, list) or not seeds or any(not isinstance(s, int) or not 0 <= s < MAX_TRAINING_SEED
                                                       for s in seeds) or len(set(seeds)) < len(seeds):
        raise ConfigFileError(src, "seeds", f"expected distinct integers in [0, {MAX_TRAINING_SEED}), got {seeds!r}")
    search = data.get("search", "grid")
    if search not in SEARCHES:
        raise ConfigFileError(src, "search", f"must be one of {SEARCHES}, got {search!r}")
    if not isinstance(data["space"], dict) or not data["space"]:
        raise ConfigFileError(src, "space", "expected a non-empty mapping of dotted keys")
    points = expand_space(data["space"], search, _int(data, "samples", src, 1, 1), _int(data, "search_seed", src, 0, 0), src)
    agent = resolve_config(str(data["agent_config"]), "agents")
    suite = str(data.get("eval_suite", "validation"))
    suite_file = None if suite in shipped_suites() else resolve_config(suite, "suites")
    load_suite(suite)  # raises for an unknown name or a bad file
    load_yaml(agent)  # raises for a missing or malformed file
    spec = SweepSpec(name=name, text=Path(path).read_text(), algo=data["algo"], base=base,
                     base_config_text=agent.read_text(), timesteps=_int(data, "timesteps", src, 1),
                     seeds=tuple(seeds), eval_suite=suite,
                     suite_text=suite_file.read_text() if suite_file is not None else None,
                     eval_freq=_int(data, "eval_freq", src, 1, 10_000), points=tuple(points),
                     max_concurrent_trials=_int(data, "max_concurrent_trials", src, 0, 0))
    with tempfile.TemporaryDirectory() as tmp:
        for i, point in enumerate(points):
            file = Path(tmp) / f"point{i}.yaml"
            file.write_text(spec.trial_config_text(point))
            try:
                load_agent_config(file, spec.algo)
            except ConfigFileError as exc:
                reason = exc.args[0].replace(f"{file}, ", "")  # the temporary file's name says nothing
                raise ConfigFileError(src, "space", f"the agent config of point {point} is invalid: {reason}") from None
    return spec
