# crane-gym shield-eval-all --config configs/shield/eval_pushes_planners_single.yaml --out-dir results/shield/pushes_planners_single
# eval_planners.yaml (the ZV planners without and with the shield, on the seeds of
# configs/shield/eval.yaml) behind today's shield with its held pushes (on by default):
# how many of their deliveries the shield keeps, and at what cost in time. zv only, single pendulum (a run short enough to land; the
# recovery goal's planner; zv-half left for the time a session had).
policies: [zv]
pendulums: [single]
episodes: 100
payload_mass: [1.5, 2.5]  # kg, default starts
seed: 100000
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it

