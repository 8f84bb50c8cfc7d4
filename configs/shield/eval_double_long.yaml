# crane-gym shield-eval-all --config configs/shield/eval_double_long.yaml --out-dir results/shield/double_long
# The double agent trained longer (results/models/ppo_double_long/seed0: ppo_double/seed0
# continued for 20M steps) on the first 100 seeds of eval.yaml's double PPO cell, without
# and with the shield, to set beside that cell's records seed by seed.
policies: []
pendulums: [double]
models:
  double: [model:results/models/ppo_double_long/seed0]
episodes: 100           # per arm: the first half of eval.yaml's 200 (9 minutes on 2 cores)
payload_mass: [1.5, 2.5]  # kg, as eval.yaml
seed: 100000            # eval.yaml's seeds
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
