# crane-gym shield-eval-all --config configs/shield/eval_refusals_light.yaml --out-dir results/shield/refusals_light
# Why the shield changes a light-payload random policy's actions: the first 20 seeds of
# eval_pushes_light.yaml (the same episodes, today's shield), with the checks that refused
# each proposal (`crane-gym shield-cost`).
policies: [random]
pendulums: [single, double]
episodes: 20
payload_mass: [0.2, 0.4]  # kg
seed: 100000
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
