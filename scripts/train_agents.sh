#!/usr/bin/env bash
# Retrain the shipped agents: 3 seeds each of residual SAC and PPO on the robust force-based and
# robust position-based baselines, and plain SAC. Budgets: SAC 40k steps, PPO 100k steps.
# Usage: scripts/train_agents.sh [RUN ...]   with RUN = algo:base:seed (default: all 15 runs)
# Also shipped: residual SAC selected on the validation suite (entry
# residual_sac_robust_force_validated), made with, for S in 0 1 2:
#   fsmm train --algo sac --base robust_force --timesteps 40000 --seed S \
#     --config configs/agents/sac_validated.yaml --out agents/models/sac_robust_force_validated/seedS \
#     --runs-dir runs/validated/seedS --force
set -euo pipefail
cd "$(dirname "$0")/.."
FSMM=${FSMM:-.venv/bin/fsmm}
runs=("$@")
if [ ${#runs[@]} -eq 0 ]; then
  for seed in 0 1 2; do
    for base in robust_force robust_position; do runs+=("sac:$base:$seed" "ppo:$base:$seed"); done
    runs+=("sac:none:$seed")
  done
fi
for run in "${runs[@]}"; do
  IFS=: read -r algo base seed <<< "$run"
  if [ "$algo" = sac ]; then steps=40000; else steps=100000; fi
  resume=()
  [ -d "runs/${algo}_${base}/seed${seed}/checkpoints" ] && resume=(--resume)
  echo "== $algo on $base, seed $seed, $steps steps ${resume[*]}"
  "$FSMM" train --algo "$algo" --base "$base" --timesteps "$steps" --seed "$seed" \
    --config "configs/agents/$algo.yaml" --out "agents/models/${algo}_${base}/seed${seed}" --force \
    --no-progress "${resume[@]}"
done
