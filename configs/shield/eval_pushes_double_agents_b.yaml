# crane-gym shield-eval-all --config configs/shield/eval_pushes_double_agents_b.yaml --out-dir results/shield/pushes_double_agents_b
# The earlier double-pendulum agent trained without the shield (ppo_double/seed0) on
# eval_pushes_double_agents.yaml's seeds (100000-100099), behind today's shield with its
# held pushes: held-out heavy-payload episodes toward the safety goal's 2,000.
policies: []
pendulums: [double]
models:
  double: [model:results/models/ppo_double/seed0]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100000            # eval.yaml's seeds
threshold_n: 20.0       # the default buffer
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
