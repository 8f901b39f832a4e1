"""Packaging like a library: a light core, extras, a clean wheel with its data, and the project files."""

from __future__ import annotations

import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
HEAVY = ("torch", "stable-baselines3", "stable_baselines3", "tensorboard", "rl_zoo3", "rl-zoo3", "ray")
# what a process without the train extra sees: these imports raise ModuleNotFoundError
NO_TRAIN = """
import sys
class _NotInstalled:
    blocked = ("torch", "stable_baselines3", "tensorboard", "rl_zoo3")
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in self.blocked:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
sys.meta_path.insert(0, _NotInstalled())
"""


def _name(requirement: str) -> str:
    return requirement.split(";")[0].split("[")[0].split(">")[0].split("=")[0].split("<")[0].strip().lower()


def test_core_dependencies_are_light_and_extras_hold_the_rest():
    core = {_name(r) for r in PYPROJECT["project"]["dependencies"]}
    assert not core & set(HEAVY)
    assert {"gymnasium", "mujoco", "numpy", "scipy", "control", "pyyaml", "matplotlib", "numba"} <= core
    extras = PYPROJECT["project"]["optional-dependencies"]
    assert {_name(r) for r in extras["train"]} >= {"torch", "stable-baselines3", "tensorboard", "rl_zoo3", "requests"}
    assert {"train", "ray", "dev", "all"} <= set(extras)


def _run_without_train_extra(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", NO_TRAIN + code], capture_output=True, text=True, cwd=ROOT,
                          timeout=120)


def test_envs_and_cli_work_without_the_train_extra():
    proc = _run_without_train_extra(
        "import gymnasium, fsmm_gym\n"
        "env = gymnasium.make('FSMMContact-v0'); env.reset(seed=0); env.step(env.action_space.sample())\n"
        "from fsmm_gym.cli import main\n"
        "main(['--help'])\n")
    assert proc.returncode == 0, proc.stderr
    assert "train" in proc.stdout and "leaderboard" in proc.stdout


@pytest.mark.parametrize("argv", [["train", "--algo", "sac", "--timesteps", "10"],
                                  ["leaderboard", "--suite", "quick", "--entries", "residual_sac_robust_force"],
                                  ["sweep", "--config", "configs/sweeps/sac_residual_lr.yaml"]])
def test_training_commands_without_the_train_extra_name_it(argv, tmp_path):
    proc = _run_without_train_extra(f"from fsmm_gym.cli import main\nsys.exit(main({argv + ['--out', str(tmp_path)]!r}))\n")
    assert proc.returncode == 2, proc.stderr
    assert "'train' extra" in proc.stderr and "torch" in proc.stderr and "pip install 'fsmm-gym[train]'" in proc.stderr
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


def test_baseline_leaderboard_runs_without_the_train_extra(tmp_path):
    suite = tmp_path / "tiny.yaml"
    suite.write_text("name: tiny\nenv_id: FSMMContact-v0\nparts:\n  randomized: {episodes: 1, seed: 7}\n")
    argv = ["leaderboard", "--suite", str(suite), "--entries", "robust_force_fig4_7", "--out", str(tmp_path / "lb"),
            "--workers", "1", "--no-progress", "--no-plots"]
    proc = _run_without_train_extra(f"from fsmm_gym.cli import main\nsys.exit(main({argv!r}))\n")
    assert proc.returncode == 0, proc.stderr[-2000:]


@pytest.mark.timeout(60)
def test_wheel_builds_without_warnings_and_ships_its_data(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps", "-v", "-w", str(tmp_path)],
                          capture_output=True, text=True, timeout=60)
    log = proc.stdout + proc.stderr
    assert proc.returncode == 0, log[-3000:]
    for warning in ("absent from the `packages`", "BuildBackendWarning", "SetuptoolsDeprecationWarning"):
        assert warning not in log, warning
    (wheel,) = tmp_path.glob("fsmm_gym-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    expected = {"fsmm_gym/py.typed", "fsmm_gym/assets/fsmm_2dof.xml", "fsmm_gym/assets/fsmm_1d.xml"}
    expected |= {f"fsmm_gym/configs/{p.relative_to(ROOT / 'configs')}" for p in (ROOT / "configs").rglob("*.yaml")}
    expected |= {f"fsmm_gym/agents/{p.relative_to(ROOT / 'agents')}" for p in (ROOT / "agents" / "models").rglob("*")
                 if p.suffix in (".zip", ".yaml", ".json", ".png")}
    assert any(n.endswith("model.zip") for n in expected)
    assert expected <= names, sorted(expected - names)[:5]
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names)
    metadata = next(zipfile.ZipFile(wheel).read(n).decode() for n in names if n.endswith(".dist-info/METADATA"))
    core = [line for line in metadata.splitlines() if line.startswith("Requires-Dist:") and "extra ==" not in line]
    assert core and not {_name(line.split(":", 1)[1]) for line in core} & set(HEAVY)


def test_license_citation_and_changelog_match_the_package():
    assert PYPROJECT["project"]["license"] == "MIT"
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0" and cff["license"] == "MIT"
    assert cff["version"] == PYPROJECT["project"]["version"]
    (report,) = cff["references"]
    assert report["title"].startswith("Force Control of a Flexible Structure Mounted Manipulator")
    changelog = (ROOT / "CHANGELOG.md").read_text()
    assert "## [Unreleased]" in changelog and f"## [{PYPROJECT['project']['version']}]" in changelog
    assert (ROOT / "fsmm_gym" / "py.typed").exists()
