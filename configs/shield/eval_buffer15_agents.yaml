# crane-gym shield-eval-all --config configs/shield/eval_buffer15_agents.yaml --out-dir results/shield/buffer15_agents
# A smaller buffer (issue 13): the fine-tuned PPO agents trained without the shield
# (the grid's "PPO fine-tuned" row) on eval_pushes_agents_more.yaml's heavy seeds
# 100100-100199, behind today's shield at 15 N instead of the default 20 N: what a
# smaller buffer gives back of their deliveries, and whether it keeps them upright.
policies: []
pendulums: [single, double]
models:
  single: [model:results/models/ppo_explore/seed0]
  double: [model:results/models/ppo_double_horizon_more/seed0]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100100            # as pushes_agents_more/ (20 N)
threshold_n: 15.0       # the buffer tried
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
