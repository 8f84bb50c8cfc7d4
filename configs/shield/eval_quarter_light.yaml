# crane-gym shield-eval-all --config configs/shield/eval_quarter_light.yaml --out-dir results/shield/quarter_light
# A gentler backup (issue 13): today's shield with braking at a quarter of the limits
# added to its backups, behind a random policy with a light payload (0.2-0.4 kg, seeds
# 100000-100049; at the default backups: pushes_light/): the <= 5% interventions goal.
policies: [random]
pendulums: [single, double]
episodes: 50            # per cell and arm
payload_mass: [0.2, 0.4]  # kg
seed: 100000
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
