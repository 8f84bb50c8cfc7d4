# crane-gym shield-eval-all --config configs/shield/eval_reserve_strong.yaml --out-dir results/shield/reserve_strong
# (the fast-env screen: the same with --fast-envs 100 --out-dir results/fast/reserve_strong)
# ppo_reserve_strong (the reserve penalty at 0.05 per N below 20 N, ten times
# ppo_reserve's; results/models/README.md) beside its controls ppo_reserve (0.005) and
# ppo_explore (none), without and with the shield, on the heavy seeds of eval_explore.yaml.
policies: []
pendulums: [single]
models:
  single:
    - model:results/models/ppo_explore/seed0
    - model:results/models/ppo_reserve/seed0
    - model:results/models/ppo_reserve_strong/seed0
episodes: 100           # per cell and arm, as eval_explore.yaml
payload_mass: [1.5, 2.5]  # kg, as eval.yaml
seed: 100000            # eval.yaml's seeds
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
pushes: false           # run before the held pushes (same shield as then: results/shield/README.md)
