# crane-gym shield-eval-all --config configs/shield/eval_quarter_v4_grid.yaml --out-dir results/shield/quarter_v4_grid --workers 2
# eval_quarter_fix_agents.yaml's cells (the fine-tuned agents on the grid's heavy seeds
# 200000-200199: issue 14's heavy regime) with the quarter brake after its replay rule was
# settled (a gentler brake replayed only where predicted upright or REPLAY_GENTLE_GAP_N
# safer than half braking).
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
