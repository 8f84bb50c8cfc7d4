# crane-gym shield-eval-all --config configs/shield/eval_pushes_light.yaml --out-dir results/shield/pushes_light
# eval_light.yaml (a light payload: how often the shield changes a random policy's
# actions) behind today's shield with its held pushes (on by default).
policies: [random]
pendulums: [single, double]
episodes: 50
payload_mass: [0.2, 0.4]  # kg
seed: 100000
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
