# crane-gym shield-eval-all --config configs/shield/eval_pushes_agents_more.yaml --out-dir results/shield/pushes_agents_more
# The PPO agents trained without the shield (the full-action ppo_explore and
# ppo_double_horizon_more, the earlier ppo/seed0 and ppo_double/seed0) on the seeds
# after eval_pushes_agents.yaml's and eval_pushes_double_agents.yaml's (100100-100199),
# behind today's shield with its held pushes: held-out heavy-payload episodes toward the
# safety goal's 2,000, and what the shield keeps of each agent's deliveries.
policies: []
pendulums: [single, double]
models:
  single: [model:results/models/ppo_explore/seed0, model:results/models/ppo/seed0]
  double: [model:results/models/ppo_double_horizon_more/seed0, model:results/models/ppo_double/seed0]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100100            # eval.yaml's seeds 100100..100199
threshold_n: 20.0       # the default buffer
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
