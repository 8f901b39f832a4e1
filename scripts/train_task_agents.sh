#!/usr/bin/env bash
# Retrain issue 19's per-task residual PPO rows (configs/entries/residual_ppo_integral_<task>.yaml): 3 seeds
# x 300k steps of configs/agents/ppo_integral_<task>.yaml on each task, the residual over the task's tuned
# law (robust_force_tuned_<task>), the model selected on the task's validation suite. Two runs at a time
# (the 2 cores; each run uses one torch thread), each logging to runs/train_task_agents.<task>_<seed>.log. A run interrupted resumes from its last checkpoint.
# Usage: scripts/train_task_agents.sh [TASK ...]   (default: all six tasks of the suite)
set -euo pipefail
cd "$(dirname "$0")/.."
FSMM=${FSMM:-.venv/bin/fsmm}
tasks=("$@")
mkdir -p runs
[ ${#tasks[@]} -eq 0 ] && tasks=(force_tracking contact_acquisition base_shaker layered_wall surface_follow degraded_sensing)
run() {
  local task=$1 seed=$2 resume=()
  local runs="runs/ppo_robust_force_tuned_${task}/seed${seed}"
  [ -d "$runs/checkpoints" ] && resume=(--resume)
  echo "== residual PPO on $task, seed $seed ${resume[*]}"
  "$FSMM" train --algo ppo --base "robust_force_tuned_${task}" --timesteps 300000 --seed "$seed" \
    --config "configs/agents/ppo_integral_${task}.yaml" --out "agents/models/ppo_integral_${task}/seed${seed}" \
    --runs-dir "$runs" --force --no-progress "${resume[@]}"
}
jobs=()
for task in "${tasks[@]}"; do for seed in 0 1 2; do jobs+=("$task $seed"); done; done
for ((i = 0; i < ${#jobs[@]}; i += 2)); do
  pids=()
  for j in $i $((i + 1)); do
    ((j < ${#jobs[@]})) || continue
    run ${jobs[j]} > "runs/train_task_agents.${jobs[j]// /_}.log" 2>&1 &
    pids+=($!)
  done
  for pid in "${pids[@]}"; do wait "$pid"; done  # set -e: a failed run stops the script
done
