"""sb3 entries trained under VecNormalize (issue 20, item 3): ``vecnormalize:`` normalizes the
observations with the saved statistics, read without unpickling code; a model with statistics
beside it and no ``vecnormalize:`` is refused instead of being ranked on raw observations."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import gymnasium as gym  # noqa: E402
from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize  # noqa: E402

import fsmm_gym  # noqa: E402,F401
from fsmm_gym.cli import main  # noqa: E402
from fsmm_gym.errors import ConfigFileError, ModelMismatchError  # noqa: E402
from fsmm_gym.evaluation.cache import entry_fingerprint  # noqa: E402
from fsmm_gym.evaluation.entries import load_entry  # noqa: E402
from fsmm_gym.evaluation.vecnormalize_files import read_vecnormalize  # noqa: E402
from fsmm_gym.evaluation.policies import NormalizedObservations  # noqa: E402
from fsmm_gym.evaluation.rollout import lockstep_rollouts  # noqa: E402
from fsmm_gym.evaluation.suites import EpisodeSpec  # noqa: E402

ENV_ID = "FSMMContact-v0"


@pytest.fixture(scope="module")
def trained(tmp_path_factory) -> tuple[Path, Path]:
    """A small (untrained) PPO model and the VecNormalize statistics of 40 random steps, as rl-zoo3 lays
    them out: ``<folder>/<env id>.zip`` and ``<folder>/<env id>/vecnormalize.pkl``."""
    folder = tmp_path_factory.mktemp("zoo") / "ppo" / f"{ENV_ID}_1"
    (folder / ENV_ID).mkdir(parents=True)
    venv = VecNormalize(DummyVecEnv([lambda: gym.make(ENV_ID, controller="robust_force_fig4_7")]), clip_obs=3.0)
    venv.seed(0)
    venv.reset()
    rng = np.random.default_rng(0)
    for _ in range(40):
        venv.step(rng.uniform(-1, 1, (1, 2)))
    model = PPO("MlpPolicy", venv, policy_kwargs={"net_arch": [16]}, seed=0, device="cpu")
    model.save(folder / f"{ENV_ID}.zip")
    venv.save(str(folder / ENV_ID / "vecnormalize.pkl"))
    return folder / f"{ENV_ID}.zip", folder / ENV_ID / "vecnormalize.pkl"


def _entry(tmp_path: Path, model: Path, extra: str = "") -> Path:
    path = tmp_path / "entry.yaml"
    path.write_text(f"name: vn\nkind: sb3\nalgo: ppo\nbaseline: robust_force_fig4_7\nmodels: [{model}]\n{extra}")
    return path


class _Recorder:
    """Passes ``predict`` on, keeping every observation batch it saw."""

    def __init__(self, policy) -> None:
        self.policy, self.seen = policy, []

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        self.seen.append(np.array(observation))
        return self.policy.predict(observation, state, episode_start, deterministic)


def test_the_policy_sees_observations_normalized_as_vecnormalize_does(trained, tmp_path):
    model_file, stats_file = trained
    entry = load_entry(_entry(tmp_path, model_file, f"vecnormalize: [{stats_file}]\n"))
    env = entry.make_env(ENV_ID)
    policy = entry.make_policy(env, entry.members[0])
    assert isinstance(policy, NormalizedObservations)
    inner = policy.policy = _Recorder(policy.policy)
    outer = _Recorder(policy)
    episodes = [EpisodeSpec("t", "p", i, 40 + i, {}) for i in range(2)]
    lockstep_rollouts(ENV_ID, entry.env_config(), episodes, outer)
    reference = VecNormalize.load(str(stats_file), DummyVecEnv([lambda: gym.make(ENV_ID)]))  # our own file
    for raw, seen in zip(outer.seen, inner.seen, strict=True):
        assert raw.shape == (2, 9) and np.array_equal(seen, reference.normalize_obs(raw))
    assert not np.allclose(inner.seen[0], outer.seen[0])  # the statistics did change the observations
    sb3 = PPO.load(model_file, device="cpu")
    actions, _ = policy.predict(outer.seen[-1])
    expected, _ = sb3.predict(reference.normalize_obs(outer.seen[-1]), deterministic=True)
    np.testing.assert_allclose(actions, expected, atol=1e-5)


def test_beside_finds_rl_zoo3s_statistics_file(trained, tmp_path):
    model_file, stats_file = trained
    entry = load_entry(_entry(tmp_path, model_file, "vecnormalize: beside\n"))
    assert entry.vecnormalize == (str(stats_file),)
    assert "vecnormalize" in entry.config()


def test_a_model_with_statistics_beside_it_and_no_field_is_refused(trained, tmp_path, capsys):
    model_file, stats_file = trained
    path = _entry(tmp_path, model_file)
    with pytest.raises(ConfigFileError, match="ranked on raw observations") as exc:
        load_entry(path)
    assert exc.value.path == str(path) and exc.value.field == "vecnormalize" and str(stats_file) in str(exc.value)
    code = main(["leaderboard", "--suite", "quick", "--entries", str(path), "--out", str(tmp_path / "lb"),
                 "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err and str(stats_file) in err


@pytest.mark.parametrize("value, message", [
    ("[a.pkl, b.pkl]", "a list of 1 statistics file"),
    ("[/no/such/vecnormalize.pkl]", "file not found"),
    ("yes", "expected 'beside'"),
])
def test_a_bad_vecnormalize_field_is_a_config_error(trained, tmp_path, value, message):
    with pytest.raises(ConfigFileError, match=message) as exc:
        load_entry(_entry(tmp_path, trained[0], f"vecnormalize: {value}\n"))
    assert exc.value.field == "vecnormalize"


def test_beside_without_a_file_is_refused(trained, tmp_path):
    bare = tmp_path / "bare" / "seed0"
    bare.mkdir(parents=True)
    (bare / "model.zip").write_bytes(trained[0].read_bytes())
    with pytest.raises(ConfigFileError, match="has no vecnormalize.pkl beside it"):
        load_entry(_entry(tmp_path, bare / "model.zip", "vecnormalize: beside\n"))


class _Exploit:
    def __reduce__(self):
        import os

        return (os.system, ("touch pwned",))


def test_a_pickle_that_runs_code_is_refused_before_it_runs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "vecnormalize.pkl"
    path.write_bytes(pickle.dumps(_Exploit()))
    with pytest.raises(ModelMismatchError, match="os.system|posix.system"):
        read_vecnormalize(path, 9)
    assert not (tmp_path / "pwned").exists()


def test_statistics_of_another_observation_size_are_refused(trained):
    with pytest.raises(ModelMismatchError, match=r"shape \(9,\).*expected floats of shape \(5,\)"):
        read_vecnormalize(trained[1], 5)


def test_the_statistics_file_is_in_the_fingerprint(trained, tmp_path):
    model_file, stats_file = trained
    copy = tmp_path / "copy.pkl"
    copy.write_bytes(stats_file.read_bytes())
    entry = load_entry(_entry(tmp_path, model_file, f"vecnormalize: [{copy}]\n"))
    before = entry_fingerprint(entry)
    venv = VecNormalize.load(str(copy), DummyVecEnv([lambda: gym.make(ENV_ID)]))
    venv.obs_rms.mean = venv.obs_rms.mean + 1.0
    venv.save(str(copy))
    assert entry_fingerprint(entry) != before
