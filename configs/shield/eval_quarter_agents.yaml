# crane-gym shield-eval-all --config configs/shield/eval_quarter_agents.yaml --out-dir results/shield/quarter_agents
# A gentler backup (issue 13: "several backups"): today's shield with braking at a quarter
# of the limits added to its backups. The fine-tuned agents of the grid's "PPO
# fine-tuned" row on the grid's heavy cell (configs/eval/grid.yaml: payloads 1.5-2.5 kg,
# default starts, seeds 200000-200199), so the unshielded arm is the grid's and the
# shielded arm sets beside the grid's shielded one (issue 14's regime (b)).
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
