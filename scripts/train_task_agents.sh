#!/usr/bin/env bash
# Retrain issue 19's per-task learned rows, 3 seeds per task, each model selected on the task's validation suite:
#   ppo:    configs/entries/residual_ppo_integral_<task>.yaml, 300k steps of configs/agents/ppo_integral_<task>.yaml,
#           the residual over the task's tuned law (robust_force_tuned_<task>);
#   sac_vi: configs/entries/sac_variable_impedance_<task>.yaml, 100k steps of
#           configs/agents/sac_variable_impedance_<task>.yaml, setting b_d, k_d of the robust force-based law.
# Two runs at a time (the 2 cores; each run uses one torch thread), each logging to
# runs/train_task_agents.<agent>_<task>_<seed>.log. A run interrupted resumes from its last checkpoint.
# Usage: scripts/train_task_agents.sh {ppo|sac_vi} [TASK ...]   (default: all six tasks of the suite)
set -euo pipefail
cd "$(dirname "$0")/.."
FSMM=${FSMM:-.venv/bin/fsmm}
usage='usage: scripts/train_task_agents.sh ppo|sac_vi [TASK ...]'
agent=${1:?$usage}
case "$agent" in ppo|sac_vi) ;; *) echo "unknown agent '$agent'; $usage" >&2; exit 2 ;; esac
shift
tasks=("$@")
mkdir -p runs
[ ${#tasks[@]} -eq 0 ] && tasks=(force_tracking contact_acquisition base_shaker layered_wall surface_follow degraded_sensing)
run() {
  local task=$1 seed=$2 resume=() args runs
  case "$agent" in
    ppo) args=(--algo ppo --base "robust_force_tuned_${task}" --timesteps 300000
               --config "configs/agents/ppo_integral_${task}.yaml" --out "agents/models/ppo_integral_${task}/seed${seed}")
         runs="runs/ppo_robust_force_tuned_${task}/seed${seed}" ;;
    sac_vi) args=(--algo sac --base robust_force --timesteps 100000
                  --config "configs/agents/sac_variable_impedance_${task}.yaml"
                  --out "agents/models/sac_variable_impedance_${task}/seed${seed}")
            runs="runs/sac_vi_${task}/seed${seed}" ;;
  esac
  [ -d "$runs/checkpoints" ] && resume=(--resume)
  echo "== $agent on $task, seed $seed ${resume[*]}"
  "$FSMM" train "${args[@]}" --seed "$seed" --runs-dir "$runs" --force --no-progress "${resume[@]}"
}
jobs=()
for task in "${tasks[@]}"; do for seed in 0 1 2; do jobs+=("$task $seed"); done; done
for ((i = 0; i < ${#jobs[@]}; i += 2)); do
  pids=()
  for j in $i $((i + 1)); do
    ((j < ${#jobs[@]})) || continue
    run ${jobs[j]} > "runs/train_task_agents.${agent}_${jobs[j]// /_}.log" 2>&1 &
    pids+=($!)
  done
  for pid in "${pids[@]}"; do wait "$pid"; done  # set -e: a failed run stops the script
done
