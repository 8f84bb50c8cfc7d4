# crane-gym shield-eval-all --config configs/shield/eval_more.yaml --out-dir results/shield/more
# The stress cells of configs/shield/eval.yaml on the next 50 seeds (100200-100249, held
# out like those): with it, 250 shielded heavy-payload episodes per cell, 2,000 in all.
policies: [random, aggressive, bang-coast-bang]
pendulums: [single, double]
models:                 # the full-action PPO agents, each on the pendulum it was trained on
  single: [model:results/models/ppo/seed0]
  double: [model:results/models/ppo_double/seed0]
episodes: 50            # per cell and arm: 400 shielded (about 20 minutes on 2 cores)
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100200            # the seeds after configs/shield/eval.yaml's
threshold_n: 20.0       # the default buffer
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
