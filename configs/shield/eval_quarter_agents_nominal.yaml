# crane-gym shield-eval-all --config configs/shield/eval_quarter_agents_nominal.yaml --out-dir results/shield/quarter_agents_nominal
# eval_quarter_agents.yaml on the grid's nominal cell (configs/eval/grid.yaml: the env's
# default payloads 0.5-2.5 kg and starts, seeds 200000-200199; issue 14's regime (a)):
# today's shield with braking at a quarter of the limits added to its backups.
policies: []
pendulums: [single, double]
models:
  single: [model:results/models/ppo_explore/seed0]
  double: [model:results/models/ppo_double_horizon_more/seed0]
episodes: 200           # per cell and arm
payload_mass: [0.5, 2.5]  # kg: the env's default range, default starts
seed: 200000            # the grid's seeds
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
