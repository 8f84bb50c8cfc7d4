# crane-gym shield-eval-all --config configs/shield/eval_explore_nominal.yaml --out-dir results/shield/explore_nominal
# The single agent before and after its exploration was re-opened (ppo/seed0 and
# ppo_explore/seed0, results/models/README.md) in issue 14's nominal regime: payload
# 0.5-2.5 kg, the env's default starts, on the evaluation grid's seeds (200000..), without
# and with today's shield (the grid's shielded cells ran at ee0b3da, before the replay's fixes).
policies: []
pendulums: [single]
models:
  single: [model:results/models/ppo/seed0, model:results/models/ppo_explore/seed0]
episodes: 100           # per cell and arm, as the grid
payload_mass: [0.5, 2.5]  # kg, the env's default range (the grid's nominal regime)
seed: 200000            # the grid's evaluation seeds
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
