# crane-gym shield-eval-all --config configs/shield/eval_horizon.yaml --out-dir results/shield/horizon
# ppo_horizon (gamma 0.995; its control ppo_explore), results/models/README.md, without
# and with the shield, on the heavy seeds of eval_explore.yaml, to set beside
# results/shield/explore/ seed by seed.
policies: []
pendulums: [single]
models:
  single: [model:results/models/ppo_horizon/seed0]
episodes: 100           # per arm, as eval_explore.yaml
payload_mass: [1.5, 2.5]  # kg, as eval.yaml
seed: 100000            # eval.yaml's seeds
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
