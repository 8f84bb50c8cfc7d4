# crane-gym shield-eval-all --config configs/shield/eval_pushes_planners_half_double.yaml --out-dir results/shield/pushes_planners_half_double
# eval_planners.yaml's zv-half (double pendulum) on the seeds of configs/shield/eval.yaml
# behind today's shield with its held pushes (on by default): how many of its
# deliveries the shield keeps, and at what cost in time (zv: eval_pushes_planners_double.yaml).
policies: [zv-half]
pendulums: [double]
episodes: 100
payload_mass: [1.5, 2.5]  # kg, default starts
seed: 100000
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
