# crane-gym shield-eval-all --config configs/shield/eval_planners.yaml --out-dir results/shield/planners
# The ZV planners without and with the shield on the seeds of configs/shield/eval.yaml:
# how many of their deliveries the shield keeps, and at what cost in time.
policies: [zv, zv-half]
pendulums: [single, double]
episodes: 100
payload_mass: [1.5, 2.5]  # kg, default starts
seed: 100000
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
