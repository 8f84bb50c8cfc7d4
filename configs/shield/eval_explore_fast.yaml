# crane-gym shield-eval-all --config configs/shield/eval_explore_fast.yaml --out-dir results/fast/explore
# The fast-env screen of eval_explore.yaml (same cells and seeds, the reduced model).
# The agents fine-tuned with their exploration re-opened (results/models/README.md):
# ppo_explore (from ppo/seed0) and ppo_double_explore (from ppo_double_long/seed0, its
# control ppo_double_more), without and with the shield, on the heavy seeds of eval.yaml
# and double_long/, to set beside those tables seed by seed.
fast_envs: 100          # all at once
policies: []
pendulums: [single, double]
models:
  single: [model:results/models/ppo_explore/seed0]
  double: [model:results/models/ppo_double_explore/seed0]
episodes: 100           # per cell and arm, as eval_double_long.yaml
payload_mass: [1.5, 2.5]  # kg, as eval.yaml
seed: 100000            # eval.yaml's seeds
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
