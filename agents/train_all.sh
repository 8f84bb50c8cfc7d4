#!/usr/bin/env bash
# Train the committed models of results/models/: both configs, training seeds 0-2.
# On 2 cores: about 3-4 min per unshielded and 7-9 min per shielded run.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-.venv/bin/python}
for cfg in ppo_residual ppo_residual_shield; do
  for seed in 0 1 2; do
    "$PY" -m agents.train --config "configs/train/$cfg.yaml" --seed "$seed" --out "results/models/$cfg/seed$seed" --no-progress
  done
done
