# crane-gym shield-eval-all --config configs/shield/eval_jerk30_grid.yaml --out-dir results/shield/jerk30_grid --workers 2
# eval_three_wheel_grid.yaml's cells and seeds with the step limit's constant lowered from 45
# (JERK_N_PER_KG) to 30 N/kg, seed by seed against today's shield there (results/shield/three_wheel_grid).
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
jerk_n_per_kg: 30.0     # the step limit's constant (default 45)
against: results/shield/three_wheel_grid/shield_eval.json
