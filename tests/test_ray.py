"""The Ray backend of the leaderboard and ``fsmm sweep`` (the ray extra), on a local Ray with 2 CPUs."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

ray = pytest.importorskip("ray", reason="the ray extra is not installed (pip install -e '.[ray]')")
pytest.importorskip("stable_baselines3", reason="sb3 entries and sweeps need the train extra")

from fsmm_gym.cli import main  # noqa: E402
from fsmm_gym.config import config_path  # noqa: E402
from fsmm_gym.evaluation import ray_backend  # noqa: E402
from fsmm_gym.evaluation.entries import load_entry, model_path  # noqa: E402
from fsmm_gym.evaluation.runner import evaluate  # noqa: E402
from fsmm_gym.evaluation.suites import load_suite  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
WALL_TIME_LINE = "Wall time of this run:"  # the one output line that embeds wall time (report.markdown)


@pytest.fixture(scope="module")
def local_ray():
    """A local Ray with 2 CPUs for the module; the commands reuse it (ray_session leaves it running)."""
    ray.init(address="local", num_cpus=2, include_dashboard=False, logging_level="WARNING")
    yield ray.get_runtime_context().gcs_address
    ray.shutdown()


@pytest.fixture()
def sb3_entry(tmp_path) -> Path:
    """One training seed of a shipped sb3 entry, its model and baseline given as absolute file paths.

    The workers get both files through the object store (``ray_backend._shipped_files``).
    """
    path = tmp_path / "one_seed.yaml"
    path.write_text(f"name: residual_sac_one_seed\nkind: sb3\nalgo: sac\n"
                    f"baseline: {config_path('baselines', 'robust_force_fig4_7.yaml')}\n"
                    f"models: [{model_path('models/sac_robust_force/seed1/model.zip')}]\n"
                    "env_kwargs: {residual_scale: 20.0}\n")
    return path


def output_files(out: Path) -> dict[str, bytes]:
    """Every file under ``out`` by relative path; leaderboard.md without its wall-time line."""
    files = {}
    for path in sorted(p for p in out.rglob("*") if p.is_file()):
        data = path.read_bytes()
        if path.name == "leaderboard.md":
            data = b"\n".join(line for line in data.split(b"\n") if not line.startswith(WALL_TIME_LINE.encode()))
        files[path.relative_to(out).as_posix()] = data
    return files


def test_ray_backend_writes_the_same_files_as_the_process_backend_and_resumes(local_ray, sb3_entry, tmp_path,
                                                                               monkeypatch):
    common = ["leaderboard", "--suite", "quick", "--entries", "robust_force_fig4_7", str(sb3_entry), "--no-progress"]
    assert main(common + ["--out", str(tmp_path / "process"), "--workers", "1"]) == 0  # no worker depends on it
    common += ["--workers", "2"]
    ran = []
    run_jobs = ray_backend.run_jobs

    def counting(jobs, workers, address=None):
        ran.extend(task.member for task, _, _ in jobs)
        return run_jobs(jobs, workers, address)

    monkeypatch.setattr(ray_backend, "run_jobs", counting)
    assert main(common + ["--out", str(tmp_path / "ray"), "--backend", "ray"]) == 0
    assert sorted(ran) == ["seed1", "single"]  # both members ran as Ray tasks
    expected = output_files(tmp_path / "process")
    assert len([k for k in expected if k.startswith("episodes/")]) == 20
    assert output_files(tmp_path / "ray") == expected

    cache = sorted((tmp_path / "ray" / "episodes").rglob("*.json"))
    for path in cache[:3]:  # an interrupted run: three episodes missing
        path.unlink()
    kept = {p: p.stat().st_mtime_ns for p in cache[3:]}
    ran.clear()
    assert main(common + ["--out", str(tmp_path / "ray"), "--backend", "ray"]) == 0
    assert {p: p.stat().st_mtime_ns for p in kept} == kept  # cached episodes were read, not recomputed
    assert len(ran) == 1
    assert output_files(tmp_path / "ray") == expected


def test_a_local_session_starts_a_ray_of_its_own_beside_a_running_cluster(tmp_path):
    """With a cluster started by ``ray start`` on this machine, ``ray.init()`` without an address joins it (and
    refuses ``num_cpus`` there); a session without ``--address`` (and ``fsmm sweep``) starts a Ray of its own."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    current = Path(tempfile.gettempdir()) / "ray" / "ray_current_cluster"  # where ray start names its cluster
    head = subprocess.Popen([str(Path(sys.executable).with_name("ray")), "start", "--head", "--num-cpus=1",
                             f"--port={port}", "--include-dashboard=false", "--block"], start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while not (current.exists() and current.read_text().strip().endswith(f":{port}")):
            assert time.monotonic() < deadline and head.poll() is None, "ray start did not come up"
            time.sleep(0.5)
        code = ("import ray\nfrom fsmm_gym.evaluation.ray_backend import ray_session\n"
                "with ray_session(None, 1):\n    print(ray.get_runtime_context().gcs_address)\n")
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
        assert out.returncode == 0, out.stderr[-2000:]
        assert not out.stdout.strip().splitlines()[-1].endswith(f":{port}")
    finally:
        os.killpg(head.pid, signal.SIGTERM)
        head.wait(timeout=60)
        if current.exists() and current.read_text().strip().endswith(f":{port}"):
            current.unlink()  # as ray stop does: no later ray.init() looks for the stopped cluster


def test_a_member_whose_worker_dies_is_retried(local_ray, tmp_path, monkeypatch):
    (tmp_path / "one.yaml").write_text("name: one\nenv_id: FSMMContact-v0\nparts:\n  randomized: {episodes: 1, seed: 7}\n")
    died = tmp_path / "died"
    task = ray_backend._run_member_task

    def dies_once(*args):  # pickled by value into the worker, which it kills on the first attempt
        if not died.exists():
            died.touch()
            os._exit(1)
        return task(*args)

    monkeypatch.setattr(ray_backend, "_run_member_task", dies_once)
    records = evaluate([load_entry("robust_force_fig4_7")], load_suite(tmp_path / "one.yaml"), tmp_path / "out",
                       workers=2, progress=False, backend="ray")
    assert died.exists() and len(records) == 1 and len(list((tmp_path / "out").rglob("*.json"))) == 1


@pytest.fixture()
def tiny_sweep(tmp_path) -> Path:
    (tmp_path / "suite.yaml").write_text("name: two\nenv_id: FSMMContact-v0\ndescription: two episodes\n"
                                         "parts:\n  randomized: {episodes: 2, seed: 70000}\n")
    path = tmp_path / "sweep.yaml"
    path.write_text(f"name: tiny\nalgo: sac\nagent_config: sac\ntimesteps: 300\nseeds: [3]\n"
                    f"eval_suite: {tmp_path / 'suite.yaml'}\neval_freq: 300\nmax_concurrent_trials: 1\n"
                    "space:\n  hyperparams.learning_rate: [1.0e-4, 1.0e-3]\n")
    return path


def test_a_sweep_runs_resumes_after_an_interruption_and_promotes_its_best_trial(local_ray, tiny_sweep, tmp_path,
                                                                               capsys):
    out = tmp_path / "sweeps"
    trials = out / "tiny" / "trials"
    command = [sys.executable, "-m", "fsmm_gym.cli", "sweep", "--config", str(tiny_sweep), "--out", str(out),
               "--address", local_ray, "--no-progress"]
    proc = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    first = trials / "p000-seed3" / "model" / "meta.json"
    deadline = time.monotonic() + 600  # a guard against a hang, not a timing: the loop ends when the trial does
    while not first.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)  # while the second trial starts
    text, _ = proc.communicate(timeout=60)
    assert proc.returncode == 130, text[-2000:]
    assert first.exists() and not (trials / "p001-seed3" / "model" / "meta.json").exists()
    stamp = first.stat().st_mtime_ns

    assert main(["sweep", "--config", str(tiny_sweep), "--out", str(out), "--no-progress"]) == 0  # resumes
    assert first.stat().st_mtime_ns == stamp  # the finished trial was not rerun
    for trial in ("p000-seed3", "p001-seed3"):
        model = trials / trial / "model"
        for name in ("model.zip", "config.yaml", "meta.json", "eval_history.json", "learning_curve.png"):
            assert (model / name).stat().st_size > 0, (trial, name)
        assert list((trials / trial / "run" / "tb").rglob("events.out.tfevents.*"))
    assert "1. p00" in capsys.readouterr().out

    assert main(["sweep", "--promote", str(out / "tiny"), "--name", "tiny_best"]) == 0
    entry = (out / "tiny" / "tiny_best.yaml").read_text()
    assert "kind: sb3" in entry and "/trials/p00" in entry


def test_unreachable_address_and_missing_ray_exit_2_with_one_line(tmp_path, capsys, monkeypatch):
    base = ["leaderboard", "--suite", "quick", "--entries", "robust_force_fig4_7", "--out", str(tmp_path),
            "--backend", "ray"]
    for address in ("127.0.0.1:1", "no-port-here"):
        assert main(base + ["--address", address]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and f"--address {address!r}" in err, err
    monkeypatch.setitem(sys.modules, "ray", None)  # as if the ray extra were not installed
    assert main(base) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "'ray' extra" in err, err
    assert not list(tmp_path.iterdir())  # nothing ran


def test_sweep_configs_expand_to_points_and_bad_ones_name_the_key(tmp_path):
    from fsmm_gym.agents.sweep_config import load_sweep
    from fsmm_gym.errors import ConfigFileError

    shipped = load_sweep(ROOT / "configs" / "sweeps" / "sac_residual_lr.yaml")
    assert [p["hyperparams.learning_rate"] for p in shipped.points] == [1e-4, 3e-4, 1e-3] and shipped.seeds == (0, 1)
    assert "learning_rate: 0.0003" in shipped.trial_config_text(shipped.points[1])
    path = tmp_path / "random.yaml"
    text = ("name: rnd\nalgo: sac\nagent_config: sac\ntimesteps: 300\nseeds: [0]\nsearch: random\nsamples: 4\n"
            "space:\n  hyperparams.learning_rate: {loguniform: [1.0e-4, 1.0e-3]}\n  hyperparams.gamma: {choice: [0.97, 0.98]}\n")
    path.write_text(text)
    points = load_sweep(path).points
    assert len(points) == 4 and points == load_sweep(path).points  # drawn with a fixed seed
    assert all(1e-4 <= p["hyperparams.learning_rate"] <= 1e-3 and p["hyperparams.gamma"] in (0.97, 0.98) for p in points)
    for bad, match in (("hyperparams.gamma", "hyperparams.gamme"), ("[1.0e-4, 1.0e-3]", "[0, 1.0e-3]")):
        path.write_text(text.replace(bad, match))
        with pytest.raises(ConfigFileError, match="gamme|lo > 0"):
            load_sweep(path)


def test_a_sweep_over_a_tuned_law_loads_and_a_base_that_is_no_law_is_refused(tmp_path):
    from fsmm_gym.agents.sweep_config import load_sweep
    from fsmm_gym.errors import ConfigFileError

    for task in ("force_tracking", "layered_wall", "degraded_sensing", "contact_acquisition", "base_shaker",
                 "surface_follow"):  # issue 19's searches of the residual PPO
        spec = load_sweep(ROOT / "configs" / "sweeps" / f"ppo_integral_{task}.yaml")
        assert spec.base == f"robust_force_tuned_{task}" and len(spec.points) == 20 and spec.seeds == (0,)
        assert "residual_scale: 32.0" in spec.trial_config_text(spec.points[4])
    path = tmp_path / "bad.yaml"
    path.write_text("name: b\nalgo: ppo\nbase: no_such_law\nagent_config: ppo\ntimesteps: 300\nseeds: [0]\n"
                    "space:\n  hyperparams.learning_rate: [1.0e-4]\n")
    with pytest.raises(ConfigFileError) as err:
        load_sweep(path)
    assert err.value.field == "base" and "no_such_law" in str(err.value)
