"""Fuzz benchmark of the envs (issue 9): random, extreme and malformed inputs; every outcome counted.

Each fuzzed episode builds ``FSMMContact-v0`` or ``FSMMContact1D-v0`` with random constructor
kwargs (mostly valid, some at or beyond their edges, some of the wrong type), with or without
an inner controller (``fsmm_gym.baselines.load_baseline``), resets it with random options, and
steps it with random, extreme, NaN/inf, wrong-shape and wrong-type actions. Counted:

* ``named_rejections``: ``FSMMError`` subclasses raised (the wanted answer to bad input);
* ``unnamed_exceptions``: anything else, grouped by type and location (first traceback kept);
* ``nan_inf``: a non-finite value in an observation, reward or info;
* ``undetected_divergences``: a state beyond physical bounds (|qvel| > 50, |qpos| of the base
  > 0.5 m, |obs| > 1e4) after a step that reported ``info["diverged"] = False``;
* ``hangs``: a single step over 1 s (or any call past the 30 s guard).

Target: 0 for all but the first. ``python bench/fuzz.py --steps 100000 --seed 0 [--json out.json]``.
"""

from __future__ import annotations

import argparse
import copy
import json
import logging
import math
import signal
import sys
import time
import traceback
import warnings
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

import fsmm_gym
from fsmm_gym.baselines import load_baseline
from fsmm_gym.errors import FSMMError

CONTROLLERS = {"FSMMContact-v0": ("robust_force_fig4_7", "force_fig4_5", "position_fig4_8", "accel_feedback_fig4_5"),
               "FSMMContact1D-v0": ("force_1d", "robust_position_1d")}
MAX_QVEL, MAX_BASE_QPOS, MAX_OBS = 50.0, 0.5, 1e4  # physical bounds of a state that has not diverged
HANG_S, GUARD_S = 1.0, 30.0  # a step over HANG_S is a hang; any call is cut off after GUARD_S
SLOW_WORK = 400  # physics steps per agent step above which an episode is cut to a few steps
BIG = 10**400  # an int that float() cannot convert

# constructor kwargs: (valid values, edge or beyond, wrong type)
KWARGS: dict[str, tuple[tuple, tuple, tuple]] = {
    "agent_frequency_hz": ((100.0, 50.0, 200.0, 1000.0), (1e-6, 0.01, 1.0, 3000.0, 1e300, BIG, 0.0), ("100", True)),
    "control_frequency_hz": ((1000.0, 2000.0), (100.0, 1e5, 1e-300, -1.0), (None,)),
    "physics_timestep_s": ((5e-4, 2.5e-4, 1e-4), (1e-6, 1e-9, 1e-300, 1e-3, math.nan), ("5e-4",)),
    "force_step_time_s": ((1.0, 0.5, 2.0), (0.0, 1e9, -1.0, math.inf), ([1.0],)),
    "randomize": ((True, False), (), ("no", 1, None)),
    "sensor_noise": ((True, False), (), ("False", 0)),
    "privileged_observation": ((False, True), (), ("yes",)),
    "residual_scale": ((20.0, 5.0, 50.0), (1e-9, 1e6, 0.0, -1.0), ("20",)),
    "max_command_force": ((100.0, 50.0), (1e-9, 1e6, math.inf), (object(),)),
    "force_weight": ((1.0, 0.5), (0.0, 1e300, -1.0, BIG), ("1",)),
    "effort_weight": ((0.01,), (0.0, 1e300), (None,)),
    "contact_grace_s": ((0.5,), (0.0, 1e9), ("0.5",)),
    "initial_gap_m": ((1e-3, 0.0, 5e-3), (0.01, 0.02, -1e-3, BIG), ("0.001",)),
    "randomization": ((None, {"wall_stiffness": {"high": 1e6}}),
                      ({"wall_stiffness": {"low": 1e8, "high": 1e9}}, {"base_mass": {"low": 1e-3, "high": 1e-2}},
                       {"wall_stiffness": {"low": BIG}}, {"base_mass": {"low": 20.0, "high": 10.0}},
                       {"wall_stiffness": {"high": 3e6}}),
                      ("x", {"wall_stiffness": 3}, {"base_mas": {"low": 1.0}}, {"wall_stiffness": {"low": True}})),
}
# reset options: edge or beyond (valid values are drawn from the env's own ranges)
OPTION_EDGES: dict[str, tuple] = {
    "wall_stiffness": (1e9, 1e-3, 1e3, 1e6, 0.0, -1e4, 2e9, BIG, True),
    "wall_damping_ratio": (0.0, 10.0, 11.0),
    "wall_damping": (0.0, 1e7, -1.0),
    "wall_position_offset": (-0.01, 0.01, 0.02),
    "base_mass": (1e-3, 1e4, 0.0, "heavy"),
    "ee_mass": (1e-3, 1e3),
    "base_natural_frequency_hz": (1e-3, 1e3, math.nan),
    "base_damping_ratio": (0.0, 10.0),
    "base_stiffness": (1e-6, 1e9),
    "base_damping": (0.0, 1e7),
    "preload_force": (1e-9, 500.0, math.inf),
    "target_force": (1e-9, 500.0, -5.0),
    "sensor_noise_scale": (0.0, 100.0),
}
BAD_OPTIONS = ([1, 2], "x", 3, {1: 2}, {"wall_stifness": 1e4})


class Guard(BaseException):
    """A call ran past ``GUARD_S`` (raised by the alarm; not an ``Exception``, so never caught as one)."""


@dataclass
class Tally:
    """What a fuzz run counted (see the module docstring)."""

    steps: int = 0
    episodes: int = 0
    constructions: int = 0
    resets: int = 0
    named_rejections: Counter = field(default_factory=Counter)
    unnamed_exceptions: int = 0
    unnamed_groups: dict[str, dict[str, Any]] = field(default_factory=dict)
    nan_inf: int = 0
    undetected_divergences: int = 0
    hangs: int = 0
    divergence_groups: Counter = field(default_factory=Counter)
    examples: dict[str, list[dict[str, Any]]] = field(default_factory=dict)
    max_step_s: float = 0.0

    def example(self, kind: str, what: dict[str, Any], keep: int = 3) -> None:
        self.examples.setdefault(kind, [])
        if len(self.examples[kind]) < keep:
            self.examples[kind].append(what)

    def unnamed(self, exc: BaseException, what: dict[str, Any]) -> None:
        self.unnamed_exceptions += 1
        frames = traceback.extract_tb(exc.__traceback__)
        ours = [f for f in frames if "fsmm_gym" in f.filename] or frames
        where = f"{ours[-1].filename.split('site-packages/')[-1]}:{ours[-1].lineno}" if ours else "?"
        key = f"{type(exc).__name__} at {where}"
        group = self.unnamed_groups.setdefault(key, {"count": 0, "message": str(exc)[:300], "input": what,
                                                     "traceback": "".join(traceback.format_exception(exc))})
        group["count"] += 1

    def summary(self) -> dict[str, Any]:
        return {"steps": self.steps, "episodes": self.episodes, "constructions": self.constructions,
                "resets": self.resets, "named_rejections": sum(self.named_rejections.values()),
                "named_by_class": dict(sorted(self.named_rejections.items())),
                "unnamed_exceptions": self.unnamed_exceptions, "nan_inf": self.nan_inf,
                "undetected_divergences": self.undetected_divergences, "hangs": self.hangs,
                "divergence_groups": dict(self.divergence_groups.most_common()), "max_step_s": self.max_step_s, "unnamed_groups": self.unnamed_groups, "examples": self.examples}


def _on_alarm(signum, frame):
    raise Guard()


def _pick(rng: np.random.Generator, values: tuple) -> Any:
    return values[int(rng.integers(len(values)))]


def _kwargs(rng: np.random.Generator, env_id: str) -> dict[str, Any]:
    """Constructor kwargs: each present with probability 0.3; 80% valid, 15% edge, 5% wrong type."""
    out = {}
    for name, (valid, edge, wrong) in KWARGS.items():
        if rng.random() < 0.3:
            u = rng.random()
            pool = valid if u < 0.8 or not (edge or wrong) else (edge if (u < 0.95 and edge) or not wrong else wrong)
            out[name] = copy.deepcopy(_pick(rng, pool))
    if rng.random() < 0.005:
        out["wall_stifness"] = 1e4  # a mistyped kwarg
    if rng.random() < 0.6:
        names = CONTROLLERS[env_id]
        other = CONTROLLERS["FSMMContact1D-v0" if env_id == "FSMMContact-v0" else "FSMMContact-v0"]
        out["controller"] = load_baseline(_pick(rng, names if rng.random() < 0.97 else other))
    return out


def _options(rng: np.random.Generator, env: gym.Env) -> Any:
    """Reset options: none, valid draws from the env's ranges, edge values, or not a mapping at all."""
    u = rng.random()
    if u < 0.3:
        return None
    if u < 0.33:
        return copy.deepcopy(_pick(rng, BAD_OPTIONS))
    ranges = env.unwrapped.space.ranges
    out: dict[str, Any] = {}
    for name in rng.permutation(sorted(ranges))[: int(rng.integers(1, 4))]:
        r = ranges[str(name)]
        out[str(name)] = float(r.sample(rng)) if rng.random() < 0.7 or name not in OPTION_EDGES \
            else _pick(rng, OPTION_EDGES[str(name)])
    if rng.random() < 0.1:
        name = str(_pick(rng, tuple(OPTION_EDGES)))
        out[name] = _pick(rng, OPTION_EDGES[name])
    return out


def _action(rng: np.random.Generator, d: int) -> Any:
    """An action: 85% in [-1, 1], else extreme, NaN/inf, wrong shape or wrong type."""
    u = rng.random()
    if u < 0.85:
        return rng.uniform(-1, 1, d).astype(np.float32)
    return _pick(rng, (
        np.full(d, 1e300), rng.uniform(-10, 10, d), -np.ones(d) * 5, np.full(d, np.nan), np.array([np.inf] * d),
        np.zeros(d + 1), np.zeros((1, d)), np.zeros(0), 0.5, "a", {"a": 1}, object(), None, ["x"] * d,
        [BIG] * d, np.full(d, 1j), b"ab", [[1.0], [1.0, 2.0]],
    ))


def _finite(obs: Any, reward: Any, info: dict[str, Any]) -> bool:
    values = [np.asarray(obs, dtype=np.float64).ravel(), np.asarray([reward], dtype=np.float64)]
    for v in info.values():
        if isinstance(v, (bool, int, float, np.number)) or (isinstance(v, tuple) and all(
                isinstance(x, (int, float, np.number)) for x in v)):
            values.append(np.asarray(v, dtype=np.float64).ravel())
    return all(np.all(np.isfinite(v)) for v in values)


def _beyond_bounds(env: gym.Env, obs: np.ndarray) -> dict[str, float] | None:
    data, d = env.unwrapped.physics.data, env.unwrapped.core.task_dim
    state = {"max_abs_qvel": float(np.max(np.abs(data.qvel))), "max_abs_base_qpos": float(np.max(np.abs(data.qpos[:d]))),
             "max_abs_obs": float(np.max(np.abs(obs)))}
    bad = not all(math.isfinite(v) for v in state.values()) or state["max_abs_qvel"] > MAX_QVEL \
        or state["max_abs_base_qpos"] > MAX_BASE_QPOS or state["max_abs_obs"] > MAX_OBS
    return state if bad else None


def _signature(what: dict[str, Any], bounds: dict[str, float]) -> str:
    """A group of undetected divergences: env, inner controller, the bound crossed."""
    crossed = [name for name, value, limit in (("qvel", bounds["max_abs_qvel"], MAX_QVEL),
                                               ("base qpos", bounds["max_abs_base_qpos"], MAX_BASE_QPOS),
                                               ("obs", bounds["max_abs_obs"], MAX_OBS)) if not value <= limit]
    return f"{what['env_id']}, {what.get('controller', 'no controller')}: |{'|, |'.join(crossed)}| beyond bounds"


def _call(tally: Tally, what: dict[str, Any], fn, *args, **kwargs) -> tuple[bool, Any, float]:
    """Run ``fn`` under the guard; count a rejection; return (ok, result, seconds)."""
    started = time.perf_counter()
    signal.setitimer(signal.ITIMER_REAL, GUARD_S)
    try:
        return True, fn(*args, **kwargs), time.perf_counter() - started
    except FSMMError as exc:
        tally.named_rejections[type(exc).__name__] += 1
    except Guard:
        tally.hangs += 1
        tally.example("hang", {**what, "seconds": GUARD_S})
    except Exception as exc:  # noqa: BLE001 -- the point: count what is not a named error
        tally.unnamed(exc, what)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
    return False, None, time.perf_counter() - started


def _describe(x: Any) -> Any:
    """A JSON-able description of a fuzzed input (repr for what JSON cannot hold)."""
    if isinstance(x, dict):
        return {str(k): _describe(v) for k, v in x.items()}
    if isinstance(x, (bool, str)) or x is None or (isinstance(x, (int, float)) and abs(x) < 1e308):
        return x if not (isinstance(x, float) and not math.isfinite(x)) else repr(x)
    return repr(x)[:80]


def _episode(rng: np.random.Generator, tally: Tally, budget: int) -> None:
    env_id = _pick(rng, fsmm_gym.ENV_IDS)
    kwargs = _kwargs(rng, env_id)
    what = {"env_id": env_id, "kwargs": _describe({k: (type(v).__name__ if k == "controller" else v)
                                                 for k, v in kwargs.items()})}
    if "controller" in kwargs:
        what["controller"] = type(kwargs["controller"]).__name__
    tally.constructions += 1
    # gymnasium 1.4's PassiveEnvChecker raises TypeError at the first step after a refused first reset
    # (its _previous_data stays None); that is gymnasium's, not the env's, so the fuzz leaves it out
    ok, env, _ = _call(tally, what, gym.make, env_id, disable_env_checker=True, **kwargs)
    if not ok:
        return
    try:
        _run(rng, tally, env, what, budget)
    finally:
        env.close()


def _run(rng: np.random.Generator, tally: Tally, env: gym.Env, what: dict[str, Any], budget: int) -> None:
    core = env.unwrapped.core
    slow = core.timing.ticks_per_step * core.timing.substeps > SLOW_WORK
    d = env.action_space.shape[0]
    ready, taken, length = False, 0, min(budget, 5 if slow else int(rng.integers(1, 400)))
    while taken < length:
        if not ready:
            options = _options(rng, env)
            seed = int(rng.integers(2**31)) if rng.random() < 0.98 else _pick(rng, ("1", 1.5, -1))
            what = {**what, "options": _describe(options), "seed": _describe(seed)}
            tally.resets += 1
            tally.episodes += 1
            ready, reset, _ = _call(tally, what, env.reset, seed=seed, options=options)
            if not ready and rng.random() < 0.5:
                return  # else retry with other options
            if ready and not _finite(reset[0], 0.0, {}):
                tally.nan_inf += 1
                tally.example("nan_inf", {**what, "at": "reset"})
            continue
        action = _action(rng, d)
        ok, out, seconds = _call(tally, {**what, "action": _describe(action)}, env.step, action)
        tally.steps += 1
        taken += 1
        tally.max_step_s = max(tally.max_step_s, seconds)
        if seconds > HANG_S:
            tally.hangs += 1
            tally.example("hang", {**what, "seconds": seconds})
        if not ok:
            continue
        obs, reward, terminated, truncated, info = out
        if not _finite(obs, reward, info):
            tally.nan_inf += 1
            tally.example("nan_inf", {**what, "at": "step"})
        bounds = None if info.get("diverged") else _beyond_bounds(env, obs)
        if bounds is not None:
            tally.undetected_divergences += 1
            group = _signature(what, bounds)
            tally.divergence_groups[group] += 1
            tally.example(f"undetected divergence ({group})", {**what, "time_s": info.get("time_s"), **bounds}, keep=1)
        ready = not (terminated or truncated)


def run(steps: int = 100_000, seed: int = 0) -> Tally:
    """Fuzz until ``steps`` env steps were taken; return the tally."""
    logging.getLogger("fsmm_gym.mujoco").setLevel(logging.ERROR)  # "unstable simulation" warnings expected
    previous = signal.signal(signal.SIGALRM, _on_alarm)
    rng, tally = np.random.default_rng(seed), Tally()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            while tally.steps < steps:
                _episode(rng, tally, steps - tally.steps)
    finally:
        signal.signal(signal.SIGALRM, previous)
    return tally


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100_000, help="env steps to take (default 100000)")
    parser.add_argument("--seed", type=int, default=0, help="seed of every random choice (default 0)")
    parser.add_argument("--json", metavar="PATH", help="also write the results as JSON")
    parser.add_argument("--show", type=int, default=3, help="unnamed-exception groups to print with tracebacks")
    args = parser.parse_args(argv)
    started = time.perf_counter()
    tally = run(args.steps, args.seed)
    result = {"seed": args.seed, "wall_s": round(time.perf_counter() - started, 1), **tally.summary()}
    print(f"fuzz: {tally.steps} steps, {tally.episodes} episodes, {tally.constructions} constructions, "
          f"{tally.resets} resets in {result['wall_s']} s (seed {args.seed})")
    for key in ("named_rejections", "unnamed_exceptions", "nan_inf", "undetected_divergences", "hangs"):
        print(f"  {key:24s} {result[key]}")
    for key, group in sorted(tally.unnamed_groups.items(), key=lambda kv: -kv[1]["count"])[: args.show]:
        print(f"\n--- unnamed: {key} ({group['count']}x), input {json.dumps(group['input'])}\n{group['traceback']}")
    for key, count in tally.divergence_groups.most_common():
        print(f"  undetected divergence: {key} ({count}x)")
    for kind, examples in tally.examples.items():
        print(f"\n--- {kind}: first input {json.dumps(examples[0])}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=1, default=str)
    return 0


if __name__ == "__main__":
    sys.exit(main())
