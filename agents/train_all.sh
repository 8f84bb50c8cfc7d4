#!/usr/bin/env bash
# Train the committed models of results/models/.
#   full-action PPO on the fast env (configs/train/ppo_full*.yaml), seed 0, single and
#   double pendulum: about 40 minutes each on one core (two run side by side on 2 cores);
#   the residual agents (configs/train/ppo_residual*.yaml), seeds 0-2, PyBullet: about
#   3-4 min per unshielded and 7-9 min per shielded run.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-.venv/bin/python}
"$PY" -m agents.train --config configs/train/ppo_full.yaml --seed 0 --out results/models/ppo/seed0 --no-progress &
"$PY" -m agents.train --config configs/train/ppo_full_double.yaml --seed 0 --out results/models/ppo_double/seed0 --no-progress &
wait
for cfg in ppo_residual ppo_residual_shield; do
  for seed in 0 1 2; do
    "$PY" -m agents.train --config "configs/train/$cfg.yaml" --seed "$seed" --out "results/models/$cfg/seed$seed" --no-progress
  done
done
# fine-tuning ppo/seed0 through the batched shield (about 95 minutes on one core for 3M
# steps; the committed run was stopped at 2.13M) and its unshielded control (about 14 min)
"$PY" -m agents.train --config configs/train/ppo_shield.yaml --seed 0 --out results/models/ppo_shield/seed0 --no-progress
"$PY" -m agents.train --config configs/train/ppo_continued.yaml --seed 0 --out results/models/ppo_continued/seed0 --no-progress
