# crane-gym shield-eval-all --config configs/shield/eval_three_wheel_grid.yaml --out-dir results/shield/three_wheel_grid --workers 2
# eval_quarter_v4_grid.yaml's cells with the replay's ramp on three wheels of 179cfa0
# (REPLAY_THREE_WHEEL_JERK), seed by seed against the same cells before it
# (results/shield/quarter_v4_grid, at f4c5b13's shield): issue 13's safety count at today's shield.
policies: []
pendulums: [single, double]
models:
  single: [model:results/models/ppo_explore/seed0]
  double: [model:results/models/ppo_double_horizon_more/seed0]
episodes: 200           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the grid's heavy regime, default starts
seed: 200000            # the grid's seeds
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
against: results/shield/quarter_v4_grid/shield_eval.json
