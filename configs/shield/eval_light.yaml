# crane-gym shield-eval-all --config configs/shield/eval_light.yaml --out-dir results/shield/light
# A light payload: how often the shield changes a random policy's actions.
policies: [random]
pendulums: [single, double]
episodes: 50
payload_mass: [0.2, 0.4]  # kg
seed: 100000
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
