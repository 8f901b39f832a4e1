"""Files of a training run: the scratch folder and the model folder, both under ``runs/`` by default.

Scratch (``runs/<algo>_<base>/seed<S>/``, gitignored)::

    run.json                  what the run is (algo, base, seed, env, config hash; ``read_run_json``)
    monitor.csv               SB3 Monitor: one row per training episode, with EPISODE_KEYS
    tb/                       TensorBoard logs
    checkpoints/              rl_model_<N>_steps.zip (+ _replay_buffer_, _state_ files)
    evals/best_<N>.zip        each model that was the best evaluation so far
    eval_history.json         every evaluation (suite aggregates per step)
    final_model.zip           the model at the end of training

Model folder (``runs/models/<algo>_<base>/seed<S>/`` unless ``--out`` says otherwise; the
shipped ones are in ``agents/models/``, overwritten only with ``--force``; every file
written atomically, ``meta.json`` last)::

    model.zip                 the selected model (best evaluation, else the final one)
    config.yaml               the agent config file used, verbatim
    eval_history.json         as above
    learning_curve.png        training episodes (Monitor) and evaluations
    meta.json                 seed, training steps, wall time, selection, versions
"""

from __future__ import annotations

import csv
import io
import json
import pickletools
import platform
import re
import shutil
import zipfile
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from fsmm_gym.errors import ModelMismatchError, RunStateError
from fsmm_gym.identity import __version__
from fsmm_gym.evaluation.model_files import read_model_zip
from fsmm_gym.io import atomic_path, atomic_write_json, atomic_write_text

_CKPT = re.compile(r"^rl_model_(\d+)_steps\.zip$")


@dataclass(frozen=True)
class RunPaths:
    """The scratch folder of one run."""

    root: Path

    @property
    def run_json(self) -> Path:
        return self.root / "run.json"

    @property
    def monitor(self) -> Path:
        return self.root / "monitor.csv"

    @property
    def tensorboard(self) -> Path:
        return self.root / "tb"

    @property
    def checkpoints(self) -> Path:
        return self.root / "checkpoints"

    @property
    def history(self) -> Path:
        return self.root / "eval_history.json"

    @property
    def final_model(self) -> Path:
        return self.root / "final_model.zip"


def shipped_models_dir() -> Path:
    """The installed ``fsmm_gym.agents`` package's ``models/`` folder, where the shipped models live."""
    return Path(str(resources.files("fsmm_gym.agents"))) / "models"


def default_model_dir(algo: str, label: str, seed: int) -> Path:
    """``runs/models/<algo>_<label>/seed<seed>`` under the working directory (never inside the package)."""
    return Path("runs") / "models" / f"{algo}_{label}" / f"seed{seed}"


def is_shipped_model(folder: Path) -> bool:
    """Whether ``folder`` holds a model (``model.zip``) under ``shipped_models_dir()``."""
    return (folder / "model.zip").exists() and folder.resolve().is_relative_to(shipped_models_dir().resolve())


def checkpoint_steps(folder: Path) -> list[int]:
    """Steps of the complete checkpoints (model zip present) in ``folder``, ascending."""
    if not folder.is_dir():
        return []
    return sorted(int(m.group(1)) for p in folder.iterdir() if (m := _CKPT.match(p.name)))


def checkpoint_files(folder: Path, step: int) -> tuple[Path, Path, Path]:
    """``(model zip, replay buffer pkl, state json)`` of the checkpoint at ``step``."""
    return (folder / f"rl_model_{step}_steps.zip", folder / f"rl_model_replay_buffer_{step}_steps.pkl",
            folder / f"rl_model_state_{step}_steps.json")


def checkpoint_problem(folder: Path, step: int) -> str | None:
    """Why the checkpoint at ``step`` cannot be resumed from (unreadable zip, state or replay
    buffer), or None."""
    model_file, buffer_file, state_file = checkpoint_files(folder, step)
    try:
        raw = read_model_zip(model_file)  # sizes checked before anything is unpacked
        with zipfile.ZipFile(io.BytesIO(raw)) as z:
            bad = z.testzip()
        read_json(state_file)
    except ModelMismatchError as exc:
        return str(exc)
    except (OSError, zipfile.BadZipFile, json.JSONDecodeError, UnicodeDecodeError) as exc:
        return f"{exc.__class__.__name__}: {exc}"
    if bad is not None:
        return f"corrupt member {bad} in {model_file.name}"
    return incomplete_pickle(buffer_file) if buffer_file.exists() else None


def incomplete_pickle(path: Path) -> str | None:
    """Why ``path`` is not one whole pickle (truncated, as by a full disk, or not a pickle), or None.

    Reads the opcodes only (``pickletools``): nothing is unpickled, no code runs.
    """
    try:
        with path.open("rb") as f:
            for _ in pickletools.genops(f):
                pass
            trailing = bool(f.read(1))
    except (OSError, ValueError) as exc:  # ValueError: truncated ("pickle exhausted before seeing STOP"), bad opcode
        return f"{path.name} is not a complete pickle ({exc.__class__.__name__}: {exc})"
    return f"{path.name} has bytes after its pickle's end" if trailing else None


def read_monitor(path: Path) -> list[dict[str, str]]:
    """Rows of an SB3 Monitor CSV (the ``#`` metadata line skipped); empty if absent."""
    if not path.exists():
        return []
    with path.open(newline="") as f:
        lines = [line for line in f if not line.startswith("#")]
    return list(csv.DictReader(lines))


def truncate_monitor(path: Path, n_episodes: int) -> None:
    """Keep the metadata line, the header and the first ``n_episodes`` rows of a Monitor CSV.

    A resumed run restarts from its checkpoint, so episodes logged after it are dropped.
    """
    if not path.exists():
        return
    lines = path.read_text().splitlines(keepends=True)
    head = [line for line in lines[:2] if line.startswith("#")]
    body = lines[len(head):]
    atomic_write_text(path, "".join(head + body[:1 + n_episodes]))


def versions() -> dict[str, str]:
    """Versions of Python and of the packages that a saved model depends on."""
    import gymnasium
    import mujoco
    import numpy
    import stable_baselines3
    import torch

    return {"python": platform.python_version(), "fsmm_gym": __version__,
            "stable_baselines3": stable_baselines3.__version__, "torch": torch.__version__,
            "gymnasium": gymnasium.__version__, "numpy": numpy.__version__, "mujoco": mujoco.__version__}


def _rolling(values: list[float], window: int) -> list[float]:
    out, acc = [], 0.0
    for i, v in enumerate(values):
        acc += v
        if i >= window:
            acc -= values[i - window]
        out.append(acc / min(i + 1, window))
    return out


def plot_learning_curve(monitor_path: Path, history: list[dict[str, Any]], out: Path, title: str) -> None:
    """Learning curve PNG: episode return and force error (Monitor), and evaluations (suite).

    Args:
        monitor_path: The run's Monitor CSV.
        history: ``EvalRecord.to_dict()`` of each evaluation.
        out: PNG file, written atomically.
        title: Figure title.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = read_monitor(monitor_path)
    steps, total = [], 0
    for r in rows:
        total += int(r["l"])
        steps.append(total)
    fig, axes = plt.subplots(3, 1, figsize=(7, 7.5), sharex=True)
    window = max(1, len(rows) // 20)
    panels = ((axes[0], "r", "episode return"), (axes[1], "force_error_rel", "episode force error (rel.)"))
    for ax, key, label in panels:
        values = [float(r[key]) for r in rows if key in r]
        if values:
            ax.plot(steps[:len(values)], values, ".", ms=2, alpha=0.3, color="C0")
            ax.plot(steps[:len(values)], _rolling(values, window), color="C0", label=f"mean of {window}")
            ax.legend(loc="best", fontsize=8)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    ax = axes[2]
    if history:
        x = [h["step"] for h in history]
        ax.plot(x, [h["stability_rate"] for h in history], "o-", color="C2", label="stability rate")
        ax.set_ylim(-0.05, 1.05)
        ax.set_ylabel("suite stability rate", color="C2")
        ax2 = ax.twinx()
        ax2.plot(x, [h["iqm_force_error_rel"] for h in history], "s-", color="C3")
        ax2.set_ylabel("IQM force error (rel.)", color="C3")
        best = [h for h in history if h.get("model_file")]
        if best:  # each new best gets a model file, so the last one is the selected model
            ax.plot([best[-1]["step"]], [best[-1]["stability_rate"]], "*", ms=14, color="k", label="selected")
            ax.legend(loc="lower right", fontsize=8)
        ax.set_title("evaluations (best: highest stability rate, then lowest IQM)", fontsize=9)
    else:
        ax.text(0.5, 0.5, "no evaluation", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel("env steps")
    ax.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    with atomic_path(out) as tmp:
        fig.savefig(tmp, format="png", dpi=90)
    plt.close(fig)


def write_model_dir(out: Path, model_file: Path, config_text: str, history: list[dict[str, Any]],
                    monitor_path: Path, meta: dict[str, Any]) -> None:
    """Write the model folder ``out`` (see the module docstring); ``meta.json`` last."""
    out.mkdir(parents=True, exist_ok=True)
    with atomic_path(out / "model.zip") as tmp:
        shutil.copyfile(model_file, tmp)
    atomic_write_text(out / "config.yaml", config_text)
    atomic_write_json(out / "eval_history.json", history)
    title = f"{meta['algo'].upper()} on {meta['base']} (seed {meta['seed']}), {meta['training_steps']} steps"
    plot_learning_curve(monitor_path, history, out / "learning_curve.png", title)
    atomic_write_json(out / "meta.json", meta)


def read_json(path: Path) -> Any:
    return json.loads(path.read_text())


def read_run_json(path: Path) -> dict[str, Any]:
    """A run's ``run.json`` (what the run is), or RunStateError naming the file and why it cannot be read."""
    try:
        run = read_json(path)
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise RunStateError(f"{path}: cannot read the run's identity ({exc.__class__.__name__}: {exc}); "
                            "fix or remove the file, or use another --runs-dir") from None
    if not isinstance(run, dict):
        raise RunStateError(f"{path}: holds {type(run).__name__}, not the run's identity (a JSON object); "
                            "fix or remove the file, or use another --runs-dir")
    return run
