"""One name for the inner controller (issue 20, item 6): ``controller=`` takes a baseline config name,
``FSMMContactResidual-v0`` is registered by ``import fsmm_gym``, ``fsmm train --base`` takes the names,
and a baseline pinned to the other task dimension is refused with the one that fits."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym
from fsmm_gym.baselines import BASELINE_CONFIGS, load_baseline
from fsmm_gym.cli import build_parser
from fsmm_gym.errors import ControllerMismatchError, UnknownParameterError
from fsmm_gym.control.law import as_law

PACKAGE = Path(fsmm_gym.__file__).resolve().parent


def _rollout(env: gym.Env, steps: int) -> list[np.ndarray]:
    obs, _ = env.reset(seed=7)
    out = [obs]
    rng = np.random.default_rng(0)
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(rng.uniform(-1, 1, env.action_space.shape))
        out += [obs, np.array([reward, info["contact_force"]])]
    return out


@pytest.mark.parametrize("env_id, name", [("FSMMContact-v0", "robust_force_fig4_7"),
                                          ("FSMMContact1D-v0", "robust_position_1d")])
def test_a_name_runs_the_same_bits_as_the_loaded_baseline(env_id, name):
    by_name = _rollout(gym.make(env_id, controller=name), 50)
    by_object = _rollout(gym.make(env_id, controller=load_baseline(name)), 50)
    assert all(a.tobytes() == b.tobytes() for a, b in zip(by_name, by_object, strict=True))
    plain = _rollout(gym.make(env_id), 50)  # the name did select a controller
    assert any(a.tobytes() != b.tobytes() for a, b in zip(by_name, plain))


def test_the_law_of_a_name_is_the_baselines():
    assert as_law("robust_force_fig4_6") == load_baseline("robust_force_fig4_6").law()


def test_an_unknown_name_lists_the_names():
    with pytest.raises(UnknownParameterError, match="robust_force_fig4_7") as exc:
        gym.make("FSMMContact-v0", controller="robust_force_fig9_9")
    assert exc.value.name == "robust_force_fig9_9" and set(BASELINE_CONFIGS) <= set(exc.value.known)


@pytest.mark.parametrize("env_id, controller, suggested", [
    ("FSMMContact1D-v0", "robust_force_fig4_7", "'robust_force_1d'"),
    ("FSMMContact-v0", "robust_force_1d", "'robust_force_fig4_7'"),  # the twin, not fig4_6 or the soft set-point
    ("FSMMContact1D-v0", "robust_position_fig4_8", "'robust_position_1d'"),  # no twin: the law's 1-D config
    ("FSMMContact-v0", "accel_feedback_1d", "'accel_feedback_fig4_5'"),
])
def test_a_baseline_of_the_other_task_dimension_suggests_the_one_that_fits(env_id, controller, suggested):
    with pytest.raises(ControllerMismatchError, match=f"use {suggested}") as exc:
        gym.make(env_id, controller=controller)
    assert f"controller {controller!r}" in str(exc.value)
    with pytest.raises(ControllerMismatchError, match=f"use {suggested}"):  # an object: the same hint
        gym.make(env_id, controller=load_baseline(controller))


def test_the_residual_env_is_registered_by_importing_fsmm_gym_alone():
    code = ("import gymnasium as gym, fsmm_gym; spec = gym.spec('FSMMContactResidual-v0'); "
            "env = gym.make('FSMMContactResidual-v0', baseline='robust_force_fig4_6'); "
            "print(spec.max_episode_steps, type(env.unwrapped).__name__, env.unwrapped.controller)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.split() == [str(fsmm_gym.EPISODE_STEPS), "FSMMContactRigEnv", "robust_force_fig4_6"]


def test_the_residual_env_on_the_1d_env_suggests_the_1d_baseline():
    with pytest.raises(ControllerMismatchError, match="use 'robust_force_1d'"):
        gym.make("FSMMContactResidual-v0", base_env_id="FSMMContact1D-v0")


@pytest.mark.parametrize("base", ["robust_force", "none", "robust_position_fig4_9", "robust_force_soft_setpoint",
                                  "my/baseline.yaml"])
def test_fsmm_train_base_takes_short_and_config_names(base):
    args = build_parser().parse_args(["train", "--algo", "sac", "--base", base])
    assert args.base == base


def test_fsmm_train_base_refuses_other_names_listing_them(capsys):
    with pytest.raises(SystemExit) as exc:
        build_parser().parse_args(["train", "--algo", "sac", "--base", "robust"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "'robust' is no base" in err and "robust_force_fig4_7" in err


def _imported_modules(path: Path) -> set[str]:
    """Every module a source file imports, at any depth (lazy imports included)."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


@pytest.mark.parametrize("path", sorted([*(PACKAGE / "envs").glob("*.py"), PACKAGE / "control" / "law.py",
                                         PACKAGE / "control" / "controller.py", *(PACKAGE / "batch").glob("*.py")]), ids=lambda p: p.name)
def test_the_envs_and_the_control_layer_do_not_import_the_baselines(path):
    assert not {m for m in _imported_modules(path) if m.startswith("fsmm_gym.baselines")}
