# crane-gym shield-eval-all --config configs/shield/eval_quarter_v4_planners.yaml --out-dir results/shield/quarter_v4_planners --workers 2
# eval_quarter_planners.yaml (the ZV planners behind the quarter brake, heavy payloads,
# default starts, seeds 100000-100099: the recovery goal's zv) rerun after the replay's
# brake rule was set (f4c5b13); the same seeds as pushes_planners_*/ (default backups).
policies: [zv, zv-half]
pendulums: [single, double]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg, default starts
seed: 100000
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
