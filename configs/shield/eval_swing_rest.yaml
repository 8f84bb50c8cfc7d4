# crane-gym shield-eval-all --config configs/shield/eval_swing_rest.yaml --out-dir results/shield/swing_rest
# The single-pendulum cells of configs/shield/eval.yaml on its other 100 seeds
# (100100-100199), at the 0.6 rad envelope: with eval_swing.yaml (seeds 100000-100099)
# and eval_swing_agents.yaml (ppo/seed0 on 100000-100099) every single-pendulum cell of
# eval.yaml has been rerun at today's shield.
policies: [random, aggressive, bang-coast-bang]
pendulums: [single]
models:
  single: [model:results/models/ppo/seed0]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100100            # eval.yaml's seeds 100100-100199
threshold_n: 20.0       # the default buffer
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
pushes: false           # run before the held pushes (same shield as then: results/shield/README.md)
