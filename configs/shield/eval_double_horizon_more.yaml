# crane-gym shield-eval-all --config configs/shield/eval_double_horizon_more.yaml --out-dir results/shield/double_horizon_more
# (the fast-env screen: the same with --fast-envs 100 --out-dir results/fast/double_horizon_more)
# ppo_double_horizon_more (ppo_double_horizon trained 10M steps on, results/models/README.md)
# without and with the shield on the heavy seeds of eval_reserve_horizon.yaml, whose
# table has ppo_double_horizon (compare seed by seed with crane-gym shield-compare).
policies: []
pendulums: [double]
models:
  double: [model:results/models/ppo_double_horizon_more/seed0]
episodes: 100           # per arm, as eval_reserve_horizon.yaml
payload_mass: [1.5, 2.5]  # kg, as eval.yaml
seed: 100000            # eval.yaml's seeds
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
pushes: false           # run before the held pushes (same shield as then: results/shield/README.md)
