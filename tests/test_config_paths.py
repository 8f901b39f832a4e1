"""Configs named by bare name, by a path from the working folder, or by their shipped path, from any folder."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from fsmm_gym.agents.config import load_agent_config
from fsmm_gym.agents.sweep_config import load_sweep
from fsmm_gym.baselines import load_baseline
from fsmm_gym.config import config_path, resolve_config
from fsmm_gym.errors import ConfigFileError
from fsmm_gym.evaluation.entries import load_entry
from fsmm_gym.evaluation.suites import load_suite


@pytest.fixture
def elsewhere(tmp_path, monkeypatch):
    """A working folder outside the clone."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize("given", ["sac", "configs/agents/sac.yaml", "agents/sac.yaml"])
def test_an_agent_config_is_found_by_name_or_shipped_path(elsewhere, given):
    cfg = load_agent_config(given, "sac")
    assert Path(cfg.path) == config_path("agents", "sac.yaml") and cfg.source == "configs/agents/sac.yaml"


def test_suites_entries_baselines_and_sweeps_take_shipped_paths(elsewhere):
    assert load_suite("configs/suites/quick.yaml").name == "quick"
    assert load_entry("configs/entries/robust_force_fig4_7.yaml").source == "configs/entries/robust_force_fig4_7.yaml"
    assert load_baseline("configs/baselines/robust_force_fig4_7.yaml").law() == load_baseline("robust_force_fig4_7").law()
    assert load_sweep("configs/sweeps/sac_residual_lr.yaml").name == load_sweep("sac_residual_lr").name


def test_a_file_in_the_working_folder_wins_over_the_shipped_one(elsewhere):
    local = elsewhere / "configs" / "agents" / "sac.yaml"
    local.parent.mkdir(parents=True)
    local.write_text(config_path("agents", "sac.yaml").read_text().replace("n_timesteps:", "n_timesteps: 77 #"))
    assert resolve_config("configs/agents/sac.yaml", "agents") == Path("configs/agents/sac.yaml")
    assert load_agent_config("configs/agents/sac.yaml", "sac").n_timesteps == 77


def test_a_path_that_is_nowhere_is_a_config_error_naming_it(elsewhere):
    with pytest.raises(ConfigFileError, match="configs/agents/nope.yaml.*file not found"):
        load_agent_config("configs/agents/nope.yaml", "sac")


@pytest.mark.timeout(300)
def test_fsmm_train_with_the_shipped_config_path_runs_outside_the_clone(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "fsmm_gym.cli", "train", "--algo", "sac", "--base", "robust_force",
                           "--timesteps", "64", "--seed", "0", "--config", "configs/agents/sac.yaml", "--eval-freq",
                           "0", "--checkpoint-freq", "0", "--no-progress", "--out", "model", "--runs-dir", "runs"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=280)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert (tmp_path / "model" / "model.zip").is_file()
