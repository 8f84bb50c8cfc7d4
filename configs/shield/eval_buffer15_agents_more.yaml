# crane-gym shield-eval-all --config configs/shield/eval_buffer15_agents_more.yaml --out-dir results/shield/buffer15_agents_more
# The other PPO agents trained without the shield (ppo/seed0, ppo_double/seed0) on
# eval_buffer15_agents.yaml's heavy seeds 100100-100199 at a 15 N buffer (at 20 N:
# pushes_agents_more/).
policies: []
pendulums: [single, double]
models:
  single: [model:results/models/ppo/seed0]
  double: [model:results/models/ppo_double/seed0]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100100            # as pushes_agents_more/ (20 N)
threshold_n: 15.0       # the buffer tried
