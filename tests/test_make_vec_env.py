"""SB3's ``make_vec_env`` on the registered string id (it passes ``render_mode="rgb_array"``).

``SubprocVecEnv``'s workers (forkserver or spawn) import the main script, so a script that
imports fsmm_gym has the ids registered there too: that is tested as a user runs it, a script
in its own process. Without a main script (a notebook, pytest) the id ``"fsmm_gym:FSMMContact-v0"``
makes each worker import fsmm_gym itself.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest

import fsmm_gym  # noqa: F401  (registers the envs)

env_util = pytest.importorskip("stable_baselines3.common.env_util", reason="needs the train extra")
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv  # noqa: E402

SCRIPT = """
import numpy as np
import fsmm_gym
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import {cls}

if __name__ == "__main__":
    venv = make_vec_env("FSMMContact-v0", n_envs=2, seed=0, vec_env_cls={cls})
    obs = venv.reset()
    for _ in range(5):
        obs, reward, done, info = venv.step(np.zeros((2, 2), np.float32))
    assert obs.shape == (2, 9) and np.isfinite(reward).all() and not np.array_equal(obs[0], obs[1])
    assert venv.render_mode == "rgb_array"
    venv.close()
    print("ok")
"""


def _steps(venv) -> None:
    try:
        assert venv.render_mode == "rgb_array"
        obs = venv.reset()
        for _ in range(5):
            obs, reward, done, info = venv.step(np.zeros((2, 2), np.float32))
        assert obs.shape == (2, 9) and reward.shape == (2,) and np.isfinite(reward).all()
        assert not np.array_equal(obs[0], obs[1])  # seeds 0 and 1: different episodes
    finally:
        venv.close()


def test_make_vec_env_dummy_on_the_string_id():
    _steps(env_util.make_vec_env("FSMMContact-v0", n_envs=2, seed=0, vec_env_cls=DummyVecEnv))


@pytest.mark.timeout(120)
@pytest.mark.parametrize("cls", ["DummyVecEnv", "SubprocVecEnv"])
def test_make_vec_env_in_a_script_that_imports_fsmm_gym(cls, tmp_path):
    script = tmp_path / "train.py"
    script.write_text(textwrap.dedent(SCRIPT.format(cls=cls)))
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=110)
    assert proc.returncode == 0 and "ok" in proc.stdout, proc.stderr[-2000:]


@pytest.mark.timeout(120)
def test_make_vec_env_subproc_with_the_module_qualified_id():
    _steps(env_util.make_vec_env("fsmm_gym:FSMMContact-v0", n_envs=2, seed=0, vec_env_cls=SubprocVecEnv))
