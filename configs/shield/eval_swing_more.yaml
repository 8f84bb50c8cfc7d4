# crane-gym shield-eval-all --config configs/shield/eval_swing_more.yaml --out-dir results/shield/swing_more
# The single-pendulum cells of configs/shield/eval_more.yaml (the stress policies and
# ppo/seed0 on the next 50 seeds, 100200-100249, held out) with the single pendulum's
# linear prediction trusted to 0.6 rad, as eval_swing.yaml.
policies: [random, aggressive, bang-coast-bang]
pendulums: [single]
models:
  single: [model:results/models/ppo/seed0]
episodes: 50            # per cell and arm, as eval_more.yaml
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100200            # eval_more.yaml's seeds
threshold_n: 20.0       # the default buffer
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
pushes: false           # run before the held pushes (same shield as then: results/shield/README.md)
