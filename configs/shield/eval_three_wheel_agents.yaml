# crane-gym shield-eval-all --config configs/shield/eval_three_wheel_agents.yaml --out-dir results/shield/three_wheel_agents --workers 2
# eval_quarter_v4_agents.yaml's cells with the replay's ramp on three wheels of 179cfa0
# (REPLAY_THREE_WHEEL_JERK), seed by seed against the same cells before it
# (results/shield/quarter_v4_agents, at f4c5b13's shield): issue 13's safety count at today's shield.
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
against: results/shield/quarter_v4_agents/shield_eval.json
