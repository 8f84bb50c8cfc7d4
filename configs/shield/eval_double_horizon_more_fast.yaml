# crane-gym shield-eval-all --config configs/shield/eval_double_horizon_more_fast.yaml --out-dir results/fast/double_horizon_more
# A fast-env screen of ppo_double_horizon_more (ppo_double_horizon trained on,
# results/models/README.md), without and with VectorStabilityShield, on the heavy seeds
# of eval_reserve_horizon_fast.yaml (whose table has ppo_double_horizon in the fast env);
# not yet played in PyBullet.
fast_envs: 100          # all at once
policies: []
pendulums: [double]
models:
  double: [model:results/models/ppo_double_horizon_more/seed0]
episodes: 100           # per arm
payload_mass: [1.5, 2.5]  # kg, as eval.yaml
seed: 100000            # eval.yaml's seeds
threshold_n: 20.0
