# crane-gym shield-eval-all --config configs/shield/eval_quarter_v3_agents.yaml --out-dir results/shield/quarter_v3_agents --workers 2
# The unshielded-trained PPO agents (two per pendulum) on the same fresh held-out heavy
# seeds as eval_quarter_v3_rest.yaml (the first 100: 100300-100399), with the quarter brake after its
# replay rule was settled: the rest of issue 13's safety count, and kept deliveries.
policies: []
pendulums: [single, double]
models:
  single: [model:results/models/ppo_explore/seed0, model:results/models/ppo/seed0]
  double: [model:results/models/ppo_double_horizon_more/seed0, model:results/models/ppo_double/seed0]
episodes: 100           # per cell and arm (100300-100399)
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100300
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
