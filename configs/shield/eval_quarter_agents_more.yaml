# crane-gym shield-eval-all --config configs/shield/eval_quarter_agents_more.yaml --out-dir results/shield/quarter_agents_more
# The quarter brake (eval_quarter_agents.yaml) behind every PPO agent trained without the
# shield, on pushes_agents_more/'s heavy seeds 100100-100199 (the same cells at the
# default backups): held-out heavy-payload episodes toward the safety goal's 2,000.
policies: []
pendulums: [single, double]
models:
  single: [model:results/models/ppo_explore/seed0, model:results/models/ppo/seed0]
  double: [model:results/models/ppo_double_horizon_more/seed0, model:results/models/ppo_double/seed0]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100100
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
