# crane-gym shield-eval-all --config configs/shield/eval_quarter_planners.yaml --out-dir results/shield/quarter_planners
# A gentler backup (issue 13): today's shield with braking at a quarter of the limits
# added to its backups, behind the ZV planners (heavy payloads, default starts, seeds
# 100000-100099; at the default backups: pushes_planners_*/): the recovery goal's zv.
policies: [zv, zv-half]
pendulums: [single, double]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg, default starts
seed: 100000
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
