# crane-gym shield-eval-all --config configs/shield/eval_quarter_v4_agents.yaml --out-dir results/shield/quarter_v4_agents --workers 2
# The unshielded-trained PPO agents (two per pendulum) on eval_quarter_v4_rest.yaml's
# fresh held-out heavy seeds (100500-100599), with the quarter brake after the replay's
# brake rule was set: the rest of issue 13's safety count, and kept deliveries.
policies: []
pendulums: [single, double]
models:
  single: [model:results/models/ppo_explore/seed0, model:results/models/ppo/seed0]
  double: [model:results/models/ppo_double_horizon_more/seed0, model:results/models/ppo_double/seed0]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100500
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
