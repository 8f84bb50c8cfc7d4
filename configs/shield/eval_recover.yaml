# crane-gym shield-eval-all --config configs/shield/eval_recover.yaml --out-dir results/shield/recover
# The shield's recovery (recover: true, crane_gym/wrappers/shield.py; now the default)
# on the first seeds of configs/shield/eval_more.yaml and zv, the sample on which it was
# first checked before it became the default: safety under the stress policies, and what
# it gives back of the deliveries held below the buffer.
policies: [random, aggressive, bang-coast-bang, zv]
pendulums: [single, double]
models:                 # the full-action PPO agents, each on the pendulum it was trained on
  single: [model:results/models/ppo/seed0]
  double: [model:results/models/ppo_double/seed0]
episodes: 25            # per cell and arm: 250 shielded (the first 25 of eval_more.yaml's seeds)
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100200            # eval_more.yaml's
threshold_n: 20.0       # the default buffer
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
recover: true
