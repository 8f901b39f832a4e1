"""Fuzz benchmark of the envs (issues 9, 16): random, extreme and malformed inputs; every outcome counted.

Each fuzzed episode picks a face: the single env (``gym.make``), the native vector env
(``gym.make_vec(..., vectorization_mode="vector_entry_point")``) or the SB3 ``VecEnv``
(``fsmm_gym.envs.sb3.FSMMVecEnv``, when stable-baselines3 is installed). It builds
``FSMMContact-v0`` or ``FSMMContact1D-v0`` there with random constructor kwargs (mostly valid,
some at or beyond their edges, some of the wrong type; a random ``num_envs`` on the vector
faces), with or without an inner controller (``fsmm_gym.baselines.load_baseline``), in the
residual or the variable-impedance action mode, resets it with random seeds and options (and
``reset_mask`` on the vector env), sometimes steps it before its first reset, and steps it with
random, extreme, NaN/inf, wrong-shape and wrong-type actions. Counted:

* ``named_rejections``: ``FSMMError`` subclasses and Gymnasium's ``ResetNeeded`` raised (the
  wanted answer to bad input);
* ``unnamed_exceptions``: anything else, grouped by type and location (first traceback kept);
* ``nan_inf``: a non-finite value in an observation, reward or info;
* ``accepted_malformed``: an action that had to be refused (another shape than the face's, not
  real numbers; NaN/inf in the single env) but was taken, reshaped or not;
* ``undetected_divergences``: a state beyond physical bounds (|qvel| > 50, |qpos| of the base
  > 0.5 m, |obs| > 1e4 outside the privileged block) after a step that reported ``diverged = False`` for that (sub-)env;
* ``hangs``: a step call over 1 s per sub-env (or any call past the 30 s guard).

``steps`` counts (sub-)env steps: a vector call of N sub-envs is N. Target: 0 for all but the
first. ``python bench/fuzz.py --steps 100000 --seed 0 [--faces single vector sb3] [--json out.json]``.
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
from fsmm_gym.control.observation import PRIVILEGED_SIZE

try:
    from fsmm_gym.envs.sb3 import FSMMVecEnv
except ImportError:  # no train extra: the SB3 face is left out
    FSMMVecEnv = None

CONTROLLERS = {"FSMMContact-v0": ("robust_force_fig4_7", "force_fig4_5", "position_fig4_8", "accel_feedback_fig4_5"),
               "FSMMContact1D-v0": ("force_1d", "robust_position_1d")}
MAX_QVEL, MAX_BASE_QPOS, MAX_OBS = 50.0, 0.5, 1e4  # physical bounds of a state that has not diverged
HANG_S, GUARD_S = 1.0, 30.0  # a step over HANG_S is a hang; any call is cut off after GUARD_S
SLOW_WORK = 400  # physics steps per agent step above which an episode is cut to a few steps
BIG = 10**400  # an int that float() cannot convert
FACES = ("single", "vector", "sb3") if FSMMVecEnv is not None else ("single", "vector")
NAMED = (FSMMError, gym.error.ResetNeeded)  # the wanted answers to bad input
# num_envs of the vector faces: (valid, edge or beyond, wrong type)
NUM_ENVS = ((1, 2, 3, 4, 8), (0, -1, 16_385, 10**6, BIG), (2.5, "2", True, None))
VARIABLE_IMPEDANCE = 0.35  # chance of action_mode="variable_impedance" with a controller
IMPEDANCE_BOUNDS = ((None, {"stiffness_n_per_m": (10.0, 5000.0)}, {"max_damping_rate": 50.0}),
                    ({"damping_n_s_per_m": (1e-9, 1e9)}, {"alpha_fraction": 1.0}, {"stiffness_n_per_m": (0.0, 1e300)},
                     {"max_damping_rate": 1e9}, {"damping_n_s_per_m": (500.0, 600.0)}),
                    ("x", {"damping": (1.0, 2.0)}, {"alpha_fraction": "0.5"}, {"stiffness_n_per_m": 3}))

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
    "force_weight": ((1.0, 0.5), (0.0, 1e6, 1e300, -1.0, BIG), ("1",)),
    "effort_weight": ((0.01,), (0.0, 1e39, 1e300), (None,)),
    "vibration_weight": ((1.0,), (1e6, 1e7, math.inf), ("1",)),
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
    step_calls: int = 0
    steps_by_face: Counter = field(default_factory=Counter)
    variable_impedance_steps: int = 0
    episodes: int = 0
    constructions: int = 0
    resets: int = 0
    named_rejections: Counter = field(default_factory=Counter)
    unnamed_exceptions: int = 0
    unnamed_groups: dict[str, dict[str, Any]] = field(default_factory=dict)
    nan_inf: int = 0
    accepted_malformed: int = 0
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
        return {"steps": self.steps, "step_calls": self.step_calls, "steps_by_face": dict(self.steps_by_face),
                "variable_impedance_steps": self.variable_impedance_steps,
                "episodes": self.episodes, "constructions": self.constructions,
                "resets": self.resets, "named_rejections": sum(self.named_rejections.values()),
                "named_by_class": dict(sorted(self.named_rejections.items())),
                "unnamed_exceptions": self.unnamed_exceptions, "nan_inf": self.nan_inf,
                "accepted_malformed": self.accepted_malformed,
                "undetected_divergences": self.undetected_divergences, "hangs": self.hangs,
                "divergence_groups": dict(self.divergence_groups.most_common()), "max_step_s": self.max_step_s, "unnamed_groups": self.unnamed_groups, "examples": self.examples}


def _on_alarm(signum, frame):
    raise Guard()


def _pick(rng: np.random.Generator, values: tuple) -> Any:
    return values[int(rng.integers(len(values)))]


def _kwargs(rng: np.random.Generator, env_id: str) -> dict[str, Any]:
    """Constructor kwargs: each present with probability 0.3 (80% valid, 15% edge, 5% wrong type); an
    inner controller with probability 0.6, then the variable-impedance mode with VARIABLE_IMPEDANCE."""
    out = {}
    for name, values in KWARGS.items():
        if rng.random() < 0.3:
            out[name] = copy.deepcopy(_pick(rng, _pool(rng, values)))
    if rng.random() < 0.005:
        out["wall_stifness"] = 1e4  # a mistyped kwarg
    if rng.random() < 0.6:
        names = CONTROLLERS[env_id]
        other = CONTROLLERS["FSMMContact1D-v0" if env_id == "FSMMContact-v0" else "FSMMContact-v0"]
        out["controller"] = load_baseline(_pick(rng, names if rng.random() < 0.97 else other))
        if rng.random() < VARIABLE_IMPEDANCE:
            out["action_mode"] = "variable_impedance"
            if rng.random() < 0.3:
                out["impedance_bounds"] = copy.deepcopy(_pick(rng, _pool(rng, IMPEDANCE_BOUNDS)))
    if rng.random() < 0.01:
        out["action_mode"] = _pick(rng, ("variable_impedance", "impedance", None, 1))  # without controller, or unknown
    return out


def _pool(rng: np.random.Generator, values: tuple[tuple, tuple, tuple]) -> tuple:
    """The valid values (80%), the edge ones (15%) or the wrong-typed ones (5%) of ``values`` =
    (valid, edge, wrong); an empty pool's share goes to the others."""
    valid, edge, wrong = values
    u = rng.random()
    if u < 0.8 or not (edge or wrong):
        return valid
    return edge if (u < 0.95 and edge) or not wrong else wrong


def _options(rng: np.random.Generator, space) -> Any:
    """Reset options: none, valid draws from the ranges of ``space``, edge values, or not a mapping at all."""
    u = rng.random()
    if u < 0.3:
        return None
    if u < 0.33:
        return copy.deepcopy(_pick(rng, BAD_OPTIONS))
    ranges = space.ranges
    out: dict[str, Any] = {}
    for name in rng.permutation(sorted(ranges))[: int(rng.integers(1, 4))]:
        r = ranges[str(name)]
        out[str(name)] = float(r.sample(rng)) if rng.random() < 0.7 or name not in OPTION_EDGES \
            else _pick(rng, OPTION_EDGES[str(name)])
    if rng.random() < 0.1:
        name = str(_pick(rng, tuple(OPTION_EDGES)))
        out[name] = _pick(rng, OPTION_EDGES[name])
    return out


def _action(rng: np.random.Generator, d: int) -> tuple[Any, bool]:
    """An action and whether it must be refused: 85% in [-1, 1], else extreme (clipped: accepted),
    NaN/inf, wrong shape or wrong type (refused)."""
    u = rng.random()
    if u < 0.85:
        return rng.uniform(-1, 1, d).astype(np.float32), False
    if u < 0.88:
        return _pick(rng, (np.full(d, 1e300), rng.uniform(-10, 10, d), -np.ones(d) * 5)), False
    return _pick(rng, (
        np.full(d, np.nan), np.array([np.inf] * d), np.zeros(d + 1), np.zeros((1, d)), np.zeros(0), 0.5, "a",
        {"a": 1}, object(), None, ["x"] * d, [BIG] * d, np.full(d, 1j), b"ab", [[1.0], [1.0, 2.0]],
    )), True


def _batch_action(rng: np.random.Generator, n: int, d: int) -> tuple[Any, bool]:
    """Actions of N sub-envs and whether they must be refused: 85% (N, d) in [-1, 1], else extreme or
    NaN/inf (a vector env ignores the rows of the sub-envs it resets), or of another shape than
    (N, d) (none reshaped, even (N * d,)) or not real numbers: refused."""
    u = rng.random()
    if u < 0.85:
        return rng.uniform(-1, 1, (n, d)).astype(np.float32), False
    if u < 0.89:
        one_nan = rng.uniform(-1, 1, (n, d))
        one_nan[int(rng.integers(n)), int(rng.integers(d))] = _pick(rng, (np.nan, np.inf, -np.inf))
        extreme = (np.full((n, d), 1e300), rng.uniform(-10, 10, (n, d)), one_nan, np.full((n, d), np.nan))
        return _pick(rng, extreme), False
    action = _pick(rng, (
        np.zeros(n * d), np.zeros((1, n * d)), np.zeros((n, d, 1)), np.zeros((n + 1, d)), np.zeros((n, d + 1)),
        np.zeros(d), np.zeros((0, d)), 0.5, "a", None, [[BIG] * d] * n, np.full((n, d), 1j), [["x"] * d] * n,
        [[1.0]] * n, object(),
    ))
    return action, not _real_array(action, (n, d))  # for N = 1 or d = 1 some of these are (N, d) after all


def _real_array(x: Any, shape: tuple[int, ...]) -> bool:
    """Whether ``x`` is an array of real numbers of ``shape`` (a valid action of that shape)."""
    try:
        a = np.asarray(x)
    except ValueError:  # ragged
        return False
    return a.dtype.kind in "biuf" and a.shape == shape


def _refused(tally: Tally, what: dict[str, Any], ok: bool, must_refuse: bool) -> None:
    """Count an input that had to be refused but was accepted (silently reshaped, say)."""
    if ok and must_refuse:
        tally.accepted_malformed += 1
        tally.example("accepted malformed action", what)


def _finite(*values: Any) -> bool:
    """Whether every number in ``values`` (scalars, numeric arrays, nested dicts, lists, tuples and
    object arrays) is finite."""
    for x in values:
        if isinstance(x, (bool, int, float, np.number, np.bool_)):
            if not math.isfinite(float(x)):
                return False
        elif isinstance(x, np.ndarray):
            if x.dtype.kind in "biuf" and not np.isfinite(x).all() or x.dtype == object and not _finite(*x.ravel()):
                return False
        elif isinstance(x, dict) and not _finite(*x.values()) or isinstance(x, (list, tuple)) and not _finite(*x):
            return False
    return True


def _beyond_bounds(core, b: int, obs: np.ndarray) -> dict[str, float] | None:
    """The state of slot ``b`` of ``core`` (and its observation) if it is beyond the physical bounds, else None.

    The privileged block is left out of the observation's bound: it encodes the episode's parameters,
    not its state (``base_damping=1e7`` pinned reads as a damping ratio of 5e4 there).
    """
    data, d = core.physics[b].data, core.task_dim
    if core.privileged_observation:  # the block follows the layout's entries (fsmm_gym.batch.core)
        obs = np.delete(obs, np.s_[core.layout.size:core.layout.size + PRIVILEGED_SIZE])
    state = {"max_abs_qvel": float(np.max(np.abs(data.qvel))), "max_abs_base_qpos": float(np.max(np.abs(data.qpos[:d]))),
             "max_abs_obs": float(np.max(np.abs(obs)))}
    bad = not all(math.isfinite(v) for v in state.values()) or state["max_abs_qvel"] > MAX_QVEL \
        or state["max_abs_base_qpos"] > MAX_BASE_QPOS or state["max_abs_obs"] > MAX_OBS
    return state if bad else None


def _check_slots(tally: Tally, what: dict[str, Any], core, obs: np.ndarray, slots) -> None:
    """Count an undetected divergence for each slot in ``slots`` (not reported diverged) beyond the bounds."""
    for b in slots:
        bounds = _beyond_bounds(core, int(b), obs[b])
        if bounds is not None:
            tally.undetected_divergences += 1
            group = _signature(what, bounds)
            tally.divergence_groups[group] += 1
            tally.example(f"undetected divergence ({group})", {**what, "slot": int(b), **bounds}, keep=1)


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
    except NAMED as exc:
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


def _episode(rng: np.random.Generator, tally: Tally, budget: int, faces: tuple[str, ...]) -> None:
    env_id, face = _pick(rng, fsmm_gym.ENV_IDS), _pick(rng, faces)
    kwargs = _kwargs(rng, env_id)
    what = {"env_id": env_id, "face": face, "kwargs": _describe({k: (type(v).__name__ if k == "controller" else v)
                                                                 for k, v in kwargs.items()})}
    if "controller" in kwargs:
        what["controller"] = type(kwargs["controller"]).__name__
    tally.constructions += 1
    if face == "single":
        # gymnasium 1.4's PassiveEnvChecker raises TypeError at the first step after a refused first reset
        # (its _previous_data stays None); that is gymnasium's, not the env's, so the fuzz leaves it out
        ok, env, _ = _call(tally, what, gym.make, env_id, disable_env_checker=True, **kwargs)
    else:
        n = _pick(rng, _pool(rng, NUM_ENVS))
        what["num_envs"] = _describe(n)
        build = (lambda: gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)) \
            if face == "vector" else (lambda: FSMMVecEnv(env_id, num_envs=n, **kwargs))
        ok, env, _ = _call(tally, what, build)
    if not ok:
        return
    try:
        (_run if face == "single" else _run_batch)(rng, tally, env, what, budget)
    finally:
        env.close()


def _count_step(tally: Tally, what: dict[str, Any], core, seconds: float) -> None:
    """Count one step call of ``core``'s slots and its time (a hang: over HANG_S per slot)."""
    n = core.num_slots
    tally.steps += n
    tally.step_calls += 1
    tally.steps_by_face[what["face"]] += n
    if core.action_mode == "variable_impedance":
        tally.variable_impedance_steps += n
    tally.max_step_s = max(tally.max_step_s, seconds / n)
    if seconds > HANG_S * n:
        tally.hangs += 1
        tally.example("hang", {**what, "seconds": seconds})


def _run(rng: np.random.Generator, tally: Tally, env: gym.Env, what: dict[str, Any], budget: int) -> None:
    core = env.unwrapped.core
    slow = core.timing.ticks_per_step * core.timing.substeps > SLOW_WORK
    d = env.action_space.shape[0]
    ready, taken, length = False, 0, min(budget, 5 if slow else int(rng.integers(1, 400)))
    while taken < length:
        if not ready:
            options = _options(rng, core.task.space)
            seed = int(rng.integers(2**31)) if rng.random() < 0.98 else _pick(rng, ("1", 1.5, -1))
            what = {**what, "options": _describe(options), "seed": _describe(seed)}
            tally.resets += 1
            tally.episodes += 1
            ready, reset, _ = _call(tally, what, env.reset, seed=seed, options=options)
            if not ready and rng.random() < 0.5:
                return  # else retry with other options
            if ready and not _finite(reset[0]):
                tally.nan_inf += 1
                tally.example("nan_inf", {**what, "at": "reset"})
            continue
        action, must_refuse = _action(rng, d)
        step_what = {**what, "action": _describe(action)}
        ok, out, seconds = _call(tally, step_what, env.step, action)
        _count_step(tally, what, core, seconds)
        _refused(tally, step_what, ok, must_refuse)
        taken += 1
        if not ok:
            continue
        obs, reward, terminated, truncated, info = out
        if not _finite(obs, reward, info):
            tally.nan_inf += 1
            tally.example("nan_inf", {**what, "at": "step"})
        _check_slots(tally, {**what, "time_s": info.get("time_s")}, core, obs[None, :],
                     [] if info.get("diverged") else [0])
        ready = not (terminated or truncated)


def _batch_seed(rng: np.random.Generator, n: int, face: str) -> Any:
    """A reset seed of a vector face: an int, one per sub-env (vector env), None, or a bad one."""
    u = rng.random()
    if u < 0.85:
        return int(rng.integers(2**31))
    if u < 0.95:
        return [int(s) for s in rng.integers(2**31, size=n)] if face == "vector" else None
    return _pick(rng, ("1", 1.5, -1, [1] * (n + 1), [1.5] * n, True))


def _reset_mask(rng: np.random.Generator, n: int) -> Any:
    """``options["reset_mask"]``: 85% a bool array with at least one True, else a bad one."""
    if rng.random() < 0.85:
        mask = rng.random(n) < 0.5
        mask[int(rng.integers(n))] = True
        return mask
    return _pick(rng, ("ab", None, np.ones(n + 1, np.bool_), np.zeros(n, np.bool_), np.ones(n, np.int64),
                       [True] * (n + 2)))


def _reset_batch(rng: np.random.Generator, tally: Tally, env, what: dict[str, Any],
                 started: bool) -> dict[str, Any] | None:
    """Reset a vector face with random seeds and options (and a reset mask once started); ``what``
    with them if it worked, else None."""
    n, face = env.num_envs, what["face"]
    core = env.unwrapped.core if face == "vector" else env.core
    seed, options = _batch_seed(rng, n, face), _options(rng, core.task.space)
    if face == "vector" and started and rng.random() < 0.5:
        options = {**(options if isinstance(options, dict) else {}), "reset_mask": _reset_mask(rng, n)}
    what = {**what, "options": _describe(options), "seed": _describe(seed)}
    tally.resets += 1
    tally.episodes += n
    if face == "vector":
        ok, reset, _ = _call(tally, what, env.reset, seed=seed, options=options)
        obs = reset[0] if ok else None
    else:
        ok = _call(tally, what, env.seed, seed)[0] and _call(tally, what, env.set_options, options)[0]
        ok, obs, _ = _call(tally, what, env.reset) if ok else (False, None, 0.0)
    if ok and not _finite(obs):
        tally.nan_inf += 1
        tally.example("nan_inf", {**what, "at": "reset"})
    return what if ok else None


def _run_batch(rng: np.random.Generator, tally: Tally, env, what: dict[str, Any], budget: int) -> None:
    """Step a vector face (``"vector"``: Gymnasium's autoreset; ``"sb3"``: SB3's) for a random number of calls."""
    vector = what["face"] == "vector"
    core = env.unwrapped.core if vector else env.core
    n, d = env.num_envs, core.action_size
    slow = core.timing.ticks_per_step * core.timing.substeps > SLOW_WORK
    calls = min(max(budget // n, 1), 5 if slow else int(rng.integers(1, 400)))
    started, built = False, what
    if rng.random() < 0.1:  # step before the first reset: ResetNeeded
        _call(tally, what, env.step, _batch_action(rng, n, d)[0])
    for _ in range(calls):
        if not started or rng.random() < 0.01:
            reset = _reset_batch(rng, tally, env, built, started)
            started, what = started or reset is not None, reset or what
            if not started and rng.random() < 0.5:
                return  # else retry with other seeds and options
            continue
        action, must_refuse = _batch_action(rng, n, d)
        step_what = {**what, "action": _describe(action)}
        ok, out, seconds = _call(tally, step_what, env.step, action)
        _count_step(tally, what, core, seconds)
        _refused(tally, step_what, ok, must_refuse)
        if not ok:
            continue
        if vector:
            obs, reward, terminated, truncated, info = out
            ended, diverged = terminated | truncated, info["diverged"] & info["_diverged"]
        else:
            obs, reward, ended, info = out
            diverged = np.array([i["diverged"] for i in info])
        if not _finite(obs, reward, info):
            tally.nan_inf += 1
            tally.example("nan_inf", {**what, "at": "step"})
        # SB3 resets an ended sub-env at once (its obs is the new episode's): check those that go on
        _check_slots(tally, what, core, obs, np.flatnonzero(~diverged & (True if vector else ~ended)))


def run(steps: int = 100_000, seed: int = 0, faces: tuple[str, ...] = FACES) -> Tally:
    """Fuzz the ``faces`` until ``steps`` (sub-)env steps were taken; return the tally."""
    logging.getLogger("fsmm_gym.mujoco").setLevel(logging.ERROR)  # "unstable simulation" warnings expected
    previous = signal.signal(signal.SIGALRM, _on_alarm)
    rng, tally = np.random.default_rng(seed), Tally()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            while tally.steps < steps:
                _episode(rng, tally, steps - tally.steps, faces)
    finally:
        signal.signal(signal.SIGALRM, previous)
    return tally


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100_000, help="env steps to take (default 100000)")
    parser.add_argument("--seed", type=int, default=0, help="seed of every random choice (default 0)")
    parser.add_argument("--faces", nargs="+", choices=FACES, default=list(FACES),
                        help=f"faces to fuzz (default: {' '.join(FACES)})")
    parser.add_argument("--json", metavar="PATH", help="also write the results as JSON")
    parser.add_argument("--show", type=int, default=3, help="unnamed-exception groups to print with tracebacks")
    args = parser.parse_args(argv)
    started = time.perf_counter()
    tally = run(args.steps, args.seed, tuple(args.faces))
    result = {"seed": args.seed, "faces": args.faces, "wall_s": round(time.perf_counter() - started, 1),
              **tally.summary()}
    print(f"fuzz: {tally.steps} steps in {tally.step_calls} calls, {tally.episodes} episodes, "
          f"{tally.constructions} constructions, {tally.resets} resets in {result['wall_s']} s (seed {args.seed})")
    print(f"  steps by face: {json.dumps(dict(tally.steps_by_face))}; variable impedance: "
          f"{tally.variable_impedance_steps}")
    for key in ("named_rejections", "unnamed_exceptions", "nan_inf", "accepted_malformed", "undetected_divergences",
                "hangs"):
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
