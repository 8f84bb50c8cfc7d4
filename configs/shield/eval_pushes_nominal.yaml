# crane-gym shield-eval-all --config configs/shield/eval_pushes_nominal.yaml --out-dir results/shield/pushes_nominal
# The best single agent (ppo_explore/seed0) in issue 14's nominal regime (payload
# 0.5-2.5 kg, the env's default starts, the evaluation grid's seeds 200000..) behind the
# shield with its held pushes and the 0.6 rad envelope; the same cell before both:
# results/shield/explore_nominal/ (compare seed by seed with crane-gym shield-compare).
policies: []
pendulums: [single]
models:
  single: [model:results/models/ppo_explore/seed0]
episodes: 100           # per cell and arm, as the grid
payload_mass: [0.5, 2.5]  # kg, the env's default range (the grid's nominal regime)
seed: 200000            # the grid's evaluation seeds
threshold_n: 20.0       # the default buffer
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
