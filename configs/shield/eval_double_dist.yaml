# crane-gym shield-eval-all --config configs/shield/eval_double_dist.yaml --out-dir results/shield/double_dist
# The double agent 10M steps on from ppo_double_long (results/models/README.md): with the
# distance penalty (ppo_double_dist) and its control without (ppo_double_more), on the
# seeds of eval_double_long.yaml, without and with the shield, to set beside
# results/shield/double_long/ seed by seed.
policies: []
pendulums: [double]
models:
  double: [model:results/models/ppo_double_dist/seed0, model:results/models/ppo_double_more/seed0]
episodes: 100           # per arm, as eval_double_long.yaml
payload_mass: [1.5, 2.5]  # kg, as eval.yaml
seed: 100000            # eval.yaml's seeds
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
