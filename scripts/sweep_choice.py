"""Ship the choice of a learned row's hyperparameter search (``fsmm sweep``; issue 19) and its record.

``record``: from a finished sweep's experiment folder, write every trial's point, validation score and
CPU time (the process's, where the trial recorded it; else its wall time) to ``results/rivals/sweeps/<sweep>.json`` (atomically) and the best trial's agent config (the
leaderboard's rule on the sweep's validation suite) to ``configs/agents/<agent>.yaml``, then print the
``fsmm train`` commands of its seeds; where the best trial's agent config is the one the search started
from (its ``agent_config``), the record names that config and nothing new is written or trained: that
config's shipped seeds and entry are the searched row. ``entry``: after those seeds are trained into
``agents/models/<agent>/seed<S>``, write its entry: ``configs/entries/residual_<agent>.yaml`` for a residual
agent, ``configs/entries/<agent>.yaml`` for a variable-impedance one (its baseline from the seeds' ``meta.json``). Usage::

    python scripts/sweep_choice.py record --sweep ppo_integral_degraded_sensing --agent ppo_integral_tuned_degraded_sensing
    python scripts/sweep_choice.py entry --sweep ppo_integral_degraded_sensing --agent ppo_integral_tuned_degraded_sensing
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import yaml

from fsmm_gym.agents.sweep import trial_label, trial_scores
from fsmm_gym.agents.sweep_config import load_sweep
from fsmm_gym.config import config_path, resolve_config
from fsmm_gym.io import atomic_write_json, atomic_write_text

SEEDS = (0, 1, 2)
SCRIPT = "scripts/sweep_choice.py"


def point_text(point: dict) -> str:
    """A search point as ``key value, ...`` (numbers as %g, a mapping such as impedance bounds as its items)."""
    def text(v):
        return ", ".join(f"{k} {text(x)}" for k, x in v.items()) if isinstance(v, dict) else f"{v:g}"
    return ", ".join(f"{k} {text(v)}" for k, v in point.items())


def record(sweep: str, agent: str, experiments: Path) -> None:
    spec = load_sweep(sweep)
    folder = experiments / spec.name
    scores = trial_scores(folder)
    if len(scores) != len(spec.points) * len(spec.seeds):
        raise SystemExit(f"{folder}: {len(scores)} of {len(spec.points) * len(spec.seeds)} trials finished")
    points = {trial_label(i, seed): point for i, point in enumerate(spec.points) for seed in spec.seeds}
    trials = []
    for s in scores:
        trials.append({"trial": s.name, "point": points[s.name], "seed": s.meta["seed"], "stability_rate": s.stability_rate,
                       "iqm_force_error_rel": s.iqm_force_error_rel, "selected_step": s.meta["model_selection"]["step"],
                       "wall_time_s": s.meta["wall_time_s"], "cpu_time_s": s.meta.get("cpu_time_s")})
    best = trials[0]
    out = {"sweep": spec.name, "config": f"configs/sweeps/{spec.name}.yaml", "algo": spec.algo, "base": spec.base,
           "timesteps": spec.timesteps, "eval_suite": spec.eval_suite,
           "rule": "stability rate on the validation suite, then IQM relative force error (rank_entries)",
           "trials": trials, "chosen": best,
           "cpu_minutes": sum(t["cpu_time_s"] or t["wall_time_s"] for t in trials) / 60.0,
           "agent_config": f"configs/agents/{agent}.yaml"}
    text = (folder / "trials" / best["trial"] / "agent_config.yaml").read_text()
    shipped = resolve_config(str(yaml.safe_load(spec.text)["agent_config"]), "agents")
    if yaml.safe_load(text) == yaml.safe_load(shipped.read_text()):  # the search chose the settings it started from
        out["agent_config"] = shipped.resolve().relative_to(config_path().resolve().parent).as_posix()
        out["chosen_is_the_shipped_config"] = True
        atomic_write_json(Path("results/rivals/sweeps") / f"{spec.name}.json", out)
        print(f"chosen {best['trial']} {best['point']}: the settings of {out['agent_config']}, whose seeds and entry "
              f"are then the searched row (nothing to train); search {out['cpu_minutes']:.1f} CPU-min")
        return
    atomic_write_json(Path("results/rivals/sweeps") / f"{spec.name}.json", out)
    header = (f"# Issue 19: the choice of the hyperparameter search configs/sweeps/{spec.name}.yaml (20 settings, seed 0,\n"
              f"# {spec.timesteps} steps each, selected on the task's validation suite): {best['trial']}, "
              f"{point_text(best['point'])};\n"
              f"# validation stability {best['stability_rate']:.3f}, IQM rel. error {best['iqm_force_error_rel']:.4f} "
              f"(results/rivals/sweeps/{spec.name}.json). Written by {SCRIPT}.\n")
    atomic_write_text(config_path("agents", f"{agent}.yaml"), header + text)
    print(f"chosen {best['trial']} {best['point']}: stability {best['stability_rate']:.3f}, "
          f"IQM {best['iqm_force_error_rel']:.4f}; search {out['cpu_minutes']:.1f} CPU-min")
    for seed in SEEDS:
        print(f".venv/bin/fsmm train --algo {spec.algo} --base {spec.base} --seed {seed} --config "
              f"configs/agents/{agent}.yaml --out agents/models/{agent}/seed{seed} --runs-dir runs/{agent}/seed{seed} "
              "--force --no-progress")


def entry(sweep: str, agent: str) -> None:
    spec = load_sweep(sweep)
    config = yaml.safe_load(config_path("agents", f"{agent}.yaml").read_text())
    models = [f"models/{agent}/seed{s}/model.zip" for s in SEEDS]
    for m in models:
        if not (Path("agents") / m).exists():
            raise SystemExit(f"agents/{m} is missing: train the seeds first ({SCRIPT} record prints how)")
    baseline = json.loads((Path("agents") / Path(models[0]).parent / "meta.json").read_text())["baseline"]
    chosen = json.loads((Path("results/rivals/sweeps") / f"{spec.name}.json").read_text())["chosen"]["point"]
    env_kwargs = config.get("env_kwargs", {})
    env_id = config["env_id"]
    if env_kwargs.get("action_mode") == "variable_impedance":
        name, what = agent, f"variable-impedance {spec.algo.upper()} (the agent sets b_d and k_d of {baseline})"
    else:
        name, what = f"residual_{agent}", f"residual {spec.algo.upper()} on {baseline}"
    text = (f"# Issue 19's learned row on {env_id} with its hyperparameters searched: {what}\n"
            f"# (configs/agents/{agent}.yaml, chosen by configs/sweeps/{spec.name}.yaml on the validation suite; "
            f"3 seeds). Written by {SCRIPT}.\n"
            + yaml.safe_dump({"name": name, "kind": "sb3", "algo": spec.algo, "baseline": baseline, "models": models,
                              "env_kwargs": env_kwargs,
                              "description": f"{what[0].upper()}{what[1:]} on {env_id}, hyperparameters searched "
                                             f"({point_text(chosen)}; "
                                             f"3 seeds, {spec.timesteps // 1000}k steps each)"}, sort_keys=False))
    atomic_write_text(config_path("entries", f"{name}.yaml"), text)
    print(f"wrote configs/entries/{name}.yaml")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("step", choices=("record", "entry"))
    parser.add_argument("--sweep", required=True, help="configs/sweeps name")
    parser.add_argument("--agent", required=True, help="the agent config / model folder name to write")
    parser.add_argument("--experiments", default="runs/sweeps", help="fsmm sweep's --out")
    args = parser.parse_args()
    if args.step == "record":
        record(args.sweep, args.agent, Path(args.experiments))
    else:
        entry(args.sweep, args.agent)


if __name__ == "__main__":
    main()
