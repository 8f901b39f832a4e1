"""Untrusted files and absurd sizes get a named error, not harm (issue 16, items 6-10).

Model zips are loaded without unpickling their code and after a size check, YAML anchors
and aliases are refused, suites are capped, and leaderboard workers die with their parent.
"""

from __future__ import annotations

import base64
import json
import os
import pickle
import signal
import subprocess
import sys
import time
import warnings
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym  # noqa: F401  (registers the envs)
from fsmm_gym.errors import ConfigFileError, ModelMismatchError
from fsmm_gym.evaluation import model_files, suites
from fsmm_gym.evaluation.entries import load_actor, load_entry, load_sb3_model, model_path, shipped_entries
from fsmm_gym.evaluation.suites import MAX_SUITE_EPISODES, load_suite

sb3 = pytest.importorskip("stable_baselines3")
torch = pytest.importorskip("torch")

ENV_ID = "FSMMContact-v0"


class _Payload:
    """Unpickling it creates ``path`` (what a hostile model file would do, harmlessly)."""

    def __init__(self, path: Path) -> None:
        self.path = str(path)

    def __reduce__(self):
        return open, (self.path, "w")


def _serialized(path: Path) -> dict[str, str]:
    """A ``data`` value as SB3 stores a cloudpickled object, holding ``_Payload(path)``."""
    return {":type:": "<class 'builtins.object'>", ":serialized:": base64.b64encode(pickle.dumps(_Payload(path))).decode()}


def _rewrite(src: Path, dst: Path, data: dict | None = None, members: dict[str, bytes] | None = None) -> Path:
    """Copy the model zip ``src`` to ``dst`` with keys of its ``data`` JSON and whole members replaced."""
    with zipfile.ZipFile(src) as z:
        files = {name: z.read(name) for name in z.namelist()}
    files["data"] = json.dumps({**json.loads(files["data"]), **(data or {})}).encode()
    files.update(members or {})
    with zipfile.ZipFile(dst, "w") as z:
        for name, content in files.items():
            z.writestr(name, content)
    return dst


@pytest.fixture(scope="module")
def env() -> gym.Env:
    env = gym.make(ENV_ID)
    yield env
    env.close()


@pytest.fixture(scope="module")
def tiny_sac(tmp_path_factory, env) -> Path:
    path = tmp_path_factory.mktemp("models") / "sac.zip"
    sb3.SAC("MlpPolicy", env, policy_kwargs={"net_arch": [8]}, buffer_size=100, learning_starts=10).save(path)
    return path


# --- 6: no code runs from a model file ---

def test_the_payload_runs_under_sb3s_own_load(tmp_path, tiny_sac):
    """The crafted file is live: SB3's plain load writes the marker file (what fsmm_gym must never do)."""
    marker = tmp_path / "pwned"
    crafted = _rewrite(tiny_sac, tmp_path / "evil.zip", {"lr_schedule": _serialized(marker)})
    sb3.SAC.load(crafted, device="cpu")
    assert marker.exists()


@pytest.mark.parametrize("key, error", [
    ("lr_schedule", None),  # rebuilt by SB3 from the plain learning_rate: ignored with a warning
    ("evil_extra_key", None),
    ("policy_kwargs", "its policy_kwargs cannot be read safely .*io.open"),  # the architecture
    ("policy_class", "its policy_class cannot be read safely .*io.open"),
    ("observation_space", "the model's observation_space is not a readable Box space"),  # never unpickled
])
def test_a_pickled_payload_in_a_model_zip_is_never_unpickled(tmp_path, env, tiny_sac, key, error):
    marker = tmp_path / "pwned"
    crafted = _rewrite(tiny_sac, tmp_path / "evil.zip", {key: _serialized(marker)})
    if error is None:
        with pytest.warns(RuntimeWarning, match=f"evil.zip: ignored the model's pickled '{key}' "
                                                r"\(io.open is not on fsmm_gym's list of safe values\)"):
            model = load_sb3_model("sac", crafted, env)
        assert model.predict(env.observation_space.sample(), deterministic=True)[0].shape == env.action_space.shape
    else:
        with pytest.raises(ModelMismatchError, match=f"evil.zip: {error}"):
            load_sb3_model("sac", crafted, env)
    assert not marker.exists()


def test_the_resume_path_loads_through_the_safe_loader(tmp_path, env, tiny_sac):
    """``fsmm train --resume`` attaches the env; the payload stays inert there too."""
    marker = tmp_path / "pwned"
    crafted = _rewrite(tiny_sac, tmp_path / "evil.zip", {"ep_info_buffer": _serialized(marker)})
    with pytest.warns(RuntimeWarning, match="ep_info_buffer"):
        model = model_files.load_sb3_zip(sb3.SAC, crafted, env, attach_env=True, tensorboard_log=str(tmp_path))
    assert model.get_env() is not None and model.tensorboard_log == str(tmp_path)
    assert not marker.exists()


@pytest.mark.parametrize("entry", ["residual_sac_robust_force_validated", "residual_ppo_robust_force"])
def test_shipped_models_load_safely_and_act_as_sb3s_plain_load(entry):
    e = load_entry(entry)
    env = e.make_env(ENV_ID)
    path = model_path(e.models[0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing of a shipped model is ignored
        safe = load_sb3_model(e.algo, path, env)
    plain = getattr(sb3, e.algo.upper()).load(path, device="cpu")
    obs = np.random.default_rng(1).normal(0.0, 1.0, (32, *env.observation_space.shape)).astype(np.float32)
    np.testing.assert_allclose(safe.predict(obs, deterministic=True)[0], plain.predict(obs, deterministic=True)[0],
                               atol=1e-6)
    assert safe.policy_kwargs == plain.policy_kwargs
    assert getattr(safe.policy, "ortho_init", None) == getattr(plain.policy, "ortho_init", None)
    plain_weights = plain.policy.state_dict()  # built without PPO's init, still every tensor the file's
    assert all(torch.equal(t, plain_weights[k]) for k, t in safe.policy.state_dict().items())


def test_every_shipped_models_actor_read_from_its_weights_is_the_loaded_models():
    """MLPActor.from_file (the weights alone, as the leaderboard loads them) gives every layer, activation,
    squash and bound of MLPActor.from_sb3 of SB3's loaded model, bit for bit."""
    from fsmm_gym.evaluation.policies import MLPActor
    from fsmm_gym.evaluation.suite_run import _training_env_id

    checked = 0
    for name in shipped_entries():
        e = load_entry(name)
        for model in e.models if e.kind == "sb3" else ():
            env_id = _training_env_id(model) or ENV_ID
            env = e.for_task(env_id).make_env(env_id)
            fast, full = MLPActor.from_file(e.algo, model_path(model), env), MLPActor.from_sb3(load_sb3_model(e.algo, model_path(model), env))
            env.close()
            assert (fast.squash, len(fast.layers)) == (full.squash, len(full.layers)), model
            for (w, b, act), (w_full, b_full, act_full) in zip(fast.layers, full.layers):
                assert np.array_equal(w, w_full) and np.array_equal(b, b_full) and act == act_full, model
            assert np.array_equal(fast.low, full.low) and np.array_equal(fast.high, full.high)
            checked += 1
    assert checked >= 60


def test_an_actor_without_its_weights_is_refused(tmp_path, tiny_sac, env):
    from fsmm_gym.evaluation.policies import MLPActor

    with zipfile.ZipFile(tiny_sac) as z:
        files = {name: z.read(name) for name in z.namelist() if name != "policy.pth"}
    broken = tmp_path / "no_weights.zip"
    with zipfile.ZipFile(broken, "w") as z:
        for name, content in files.items():
            z.writestr(name, content)
    with pytest.raises(ModelMismatchError, match="no_weights.zip.*weights cannot be read"):
        MLPActor.from_file("sac", broken, env)
    marker = tmp_path / "pwned"  # and no code of the file runs on this path either
    with pytest.warns(RuntimeWarning, match="lr_schedule"):
        MLPActor.from_file("sac", _rewrite(tiny_sac, tmp_path / "evil.zip", {"lr_schedule": _serialized(marker)}), env)
    assert not marker.exists()


def test_an_actor_is_loaded_once_per_version_of_its_file(tmp_path):
    e = load_entry("residual_ppo_robust_force")
    env = e.make_env(ENV_ID)
    path = tmp_path / "model.zip"
    path.write_bytes(model_path(e.models[0]).read_bytes())
    first = load_actor(e.algo, path, env)
    assert load_actor(e.algo, path, e.make_env(ENV_ID)) is first  # another env with the same spaces
    other = model_path(e.models[1]).read_bytes()
    path.write_bytes(other)
    os.utime(path, ns=(path.stat().st_atime_ns, path.stat().st_mtime_ns + 1_000_000))
    second = load_actor(e.algo, path, env)
    assert second is not first
    obs = np.random.default_rng(2).normal(0.0, 1.0, (8, *env.observation_space.shape)).astype(np.float32)
    assert not np.array_equal(second.predict(obs)[0], first.predict(obs)[0])
    with pytest.raises(ModelMismatchError, match="missing.zip"):
        load_actor(e.algo, tmp_path / "missing.zip", env)
    env.close()


def test_weights_of_another_shape_are_a_mismatch_naming_the_tensor(tmp_path, env, tiny_sac):
    wide = tmp_path / "wide.zip"
    sb3.SAC("MlpPolicy", env, policy_kwargs={"net_arch": [16]}, buffer_size=100, learning_starts=10).save(wide)
    with zipfile.ZipFile(wide) as z:
        weights = z.read("policy.pth")
    crafted = _rewrite(tiny_sac, tmp_path / "swapped.zip", members={"policy.pth": weights})
    with pytest.raises(ModelMismatchError, match=r"(?s)swapped.zip: .*size mismatch for actor\.latent_pi\.0\.weight"):
        load_sb3_model("sac", crafted, env)


def test_a_model_of_another_env_is_refused_from_the_files_plain_description(tmp_path):
    path = tmp_path / "sac_1d.zip"
    sb3.SAC("MlpPolicy", gym.make("FSMMContact1D-v0"), policy_kwargs={"net_arch": [8]}, buffer_size=100).save(path)
    with pytest.raises(ModelMismatchError, match=r"sac_1d.zip: model observation_space of shape \(\d+,\) does not match"):
        load_sb3_model("sac", path, gym.make(ENV_ID))


# --- 7: sizes are checked before anything is unpacked ---

def _bomb(path: Path, member: str, size: int) -> Path:
    """A zip whose ``member`` unpacks to ``size`` zero bytes (deflated to about size / 1000)."""
    chunk = bytes(2**20)
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=1) as z:
        z.writestr("data", "{}")
        with z.open(member, "w", force_zip64=True) as f:
            for _ in range(size // len(chunk)):
                f.write(chunk)
    return path


def test_a_zip_bomb_is_refused_at_once_naming_the_member_and_its_size(tmp_path, env):
    bomb = _bomb(tmp_path / "bomb.zip", "policy.pth", 300 * 2**20)
    assert bomb.stat().st_size < 2**20 * 2
    start = time.perf_counter()
    with pytest.raises(ModelMismatchError, match=r"bomb.zip: member 'policy.pth' unpacks to 314572800 bytes "
                                                 r"\(300.0 MiB\).*over the 268435456 bytes"):
        load_sb3_model("sac", bomb, env)
    assert time.perf_counter() - start < 2.0


def test_a_member_packed_over_100_times_is_refused(tmp_path, env):
    bomb = _bomb(tmp_path / "dense.zip", "policy.optimizer.pth", 8 * 2**20)
    with pytest.raises(ModelMismatchError, match=r"dense.zip: member 'policy.optimizer.pth' unpacks to 8388608 bytes"
                                                 r".* over 100 times"):
        load_sb3_model("ppo", bomb, env)


def test_a_file_over_the_cap_is_refused_before_it_is_read(tmp_path, env, tiny_sac, monkeypatch):
    monkeypatch.setattr(model_files, "MAX_MODEL_BYTES", tiny_sac.stat().st_size - 1)
    with pytest.raises(ModelMismatchError, match=f"sac.zip: the file is {tiny_sac.stat().st_size} bytes"):
        load_sb3_model("sac", tiny_sac, env)


# --- 8: YAML anchors and aliases; entry descriptions ---

LAUGHS = "a: &a ['lol','lol','lol','lol','lol','lol','lol','lol','lol']\n" + "".join(
    f"{b}: &{b} [*{a},*{a},*{a},*{a},*{a},*{a},*{a},*{a},*{a}]\n" for a, b in zip("abcdefgh", "bcdefghi"))


@pytest.mark.parametrize("text, found", [
    ("name: x\nkind: baseline\nbaseline: robust_force_fig4_7\n" + LAUGHS, "&a at line 4"),
    ("name: &n x\nkind: baseline\nbaseline: robust_force_fig4_7\n", "&n at line 1"),
    ("name: x\nkind: baseline\nbaseline: robust_force_fig4_7\ndescription: *undefined\n", "*undefined at line 4"),
])
def test_yaml_anchors_and_aliases_are_refused_naming_the_file(tmp_path, text, found):
    path = tmp_path / "laughs.yaml"
    path.write_text(text)
    start = time.perf_counter()
    with pytest.raises(ConfigFileError, match=f"laughs.yaml: YAML anchors and aliases are not allowed "
                                              f"\\(found {found.replace('*', '[*]')}"):
        load_entry(path)
    assert time.perf_counter() - start < 1.0


def test_a_merge_key_in_a_suite_is_refused(tmp_path):
    path = tmp_path / "merge.yaml"
    path.write_text("name: m\nenv_id: FSMMContact-v0\nparts:\n  a: &base {episodes: 2, seed: 1}\n"
                    "  b: {<<: *base, seed: 5}\n")
    with pytest.raises(ConfigFileError, match="merge.yaml: YAML anchors and aliases are not allowed"):
        load_suite(path)


@pytest.mark.parametrize("value", ["[1, 2]", "3", "{a: b}", "null"])
def test_an_entry_description_must_be_a_string(tmp_path, value):
    path = tmp_path / "e.yaml"
    path.write_text(f"name: x\nkind: baseline\nbaseline: robust_force_fig4_7\ndescription: {value}\n")
    with pytest.raises(ConfigFileError, match="e.yaml, field 'description': expected a string"):
        load_entry(path)
    path.write_text("name: x\nkind: baseline\nbaseline: robust_force_fig4_7\ndescription: '3'\n")
    assert load_entry(path).description == "3"


# --- 9: suite sizes ---

@pytest.mark.parametrize("parts, field, total, built", [
    ("r: {episodes: 30000000, seed: 1}", "parts.r.episodes", 30000000, 0),
    ("s: {seed: 1, sweep: {wall_stiffness: {start: 1.0e+3, stop: 1.0e+6, num: 30000000}}}",
     "parts.s.sweep.wall_stiffness.num", 30000000, 0),
    ("r: {episodes: 60000, seed: 1}\n  q: {episodes: 60000, seed: 2}", "parts.q.episodes", 120000, 60000),
])
def test_a_suite_over_the_episode_cap_is_refused_at_load_time(tmp_path, monkeypatch, parts, field, total, built):
    """Refused from the counts, before the part over the cap builds a single episode (not timed: counted)."""
    made = []

    class CountedSpec(suites.EpisodeSpec):
        def __init__(self, *args, **kwargs):
            made.append(1)
            super().__init__(*args, **kwargs)

    monkeypatch.setattr(suites, "EpisodeSpec", CountedSpec)
    path = tmp_path / "huge.yaml"
    path.write_text(f"name: huge\nenv_id: FSMMContact-v0\nparts:\n  {parts}\n")
    with pytest.raises(ConfigFileError, match=rf"huge.yaml, field '{field}': \d+ episodes would make the suite hold "
                                              rf"{total}, over the cap of {MAX_SUITE_EPISODES} episodes per suite"):
        load_suite(path)
    assert len(made) == built  # only the parts before it, which fit


def test_a_suite_at_the_cap_loads(tmp_path):
    path = tmp_path / "full.yaml"
    path.write_text(f"name: full\nenv_id: FSMMContact-v0\nparts:\n  r: {{episodes: {MAX_SUITE_EPISODES - 1}, seed: 1}}\n"
                    "  s: {seed: 1, sweep: {wall_stiffness: {start: 1.0e+3, stop: 1.0e+3, num: 1}}}\n")
    assert len(load_suite(path).episodes) == MAX_SUITE_EPISODES


# --- 10: leaderboard workers die with their parent ---

PARENT = """
import os, sys, time
from pathlib import Path

from fsmm_gym.evaluation import runner
from fsmm_gym.evaluation.runner import worker_pool

if os.environ.get("FSMM_TEST_NO_PRCTL"):  # runs in the workers too (they import this file): no kernel signal
    import types

    def _no_libc(*args, **kwargs):
        raise OSError("no libc in this test")

    runner.ctypes = types.SimpleNamespace(CDLL=_no_libc)


def hold(folder):
    Path(folder, str(os.getpid())).touch()
    time.sleep(600)


if __name__ == "__main__":
    pool = worker_pool(2)
    futures = [pool.submit(hold, sys.argv[1]) for _ in range(2)]
    time.sleep(600)
"""


def _alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie that nobody reaps has exited)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[0]
    except FileNotFoundError:  # it exited meanwhile, or there is no /proc (not Linux): os.kill's answer
        return not Path("/proc/self").exists()
    return state not in ("Z", "X")


@pytest.mark.skipif(sys.platform == "win32", reason="kill -9 is POSIX")
@pytest.mark.parametrize("mechanism", ["prctl", "polling"])
def test_pool_workers_exit_when_the_leaderboard_process_is_killed(tmp_path, mechanism):
    script, folder = tmp_path / "parent.py", tmp_path / "pids"
    script.write_text(PARENT)
    folder.mkdir()
    env = {**os.environ, **({"FSMM_TEST_NO_PRCTL": "1"} if mechanism == "polling" else {})}
    parent = subprocess.Popen([sys.executable, str(script), str(folder)], env=env)
    pids: list[int] = []
    try:
        deadline = time.monotonic() + 180
        while len(list(folder.iterdir())) < 2:
            assert parent.poll() is None, "the parent script failed"
            assert time.monotonic() < deadline, "the workers did not start"
            time.sleep(0.1)
        pids = [int(p.name) for p in folder.iterdir()]
        parent.send_signal(signal.SIGKILL)
        parent.wait()
        deadline = time.monotonic() + 10
        while any(_alive(pid) for pid in pids) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not [pid for pid in pids if _alive(pid)], "workers outlived their parent"
    finally:
        if parent.poll() is None:
            parent.kill()
            parent.wait()
        for pid in pids:  # the test's own workers, should one have survived
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)
