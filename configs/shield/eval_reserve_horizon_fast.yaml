# crane-gym shield-eval-all --config configs/shield/eval_reserve_horizon_fast.yaml --out-dir results/fast/reserve_horizon
# The fast-env screen of eval_reserve_horizon.yaml (same cells and seeds, the reduced model).
# ppo_reserve (the reserve penalty; its control ppo_explore) and ppo_double_horizon (gamma
# 0.995; its control ppo_double_explore), results/models/README.md, without and with the
# shield, on the heavy seeds of eval_explore.yaml, to set beside results/shield/explore/
# seed by seed.
fast_envs: 100          # all at once
policies: []
pendulums: [single, double]
models:
  single: [model:results/models/ppo_reserve/seed0]
  double: [model:results/models/ppo_double_horizon/seed0]
episodes: 100           # per cell and arm, as eval_explore.yaml
payload_mass: [1.5, 2.5]  # kg, as eval.yaml
seed: 100000            # eval.yaml's seeds
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
