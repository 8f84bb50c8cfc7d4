# crane-gym shield-eval-all --config configs/shield/eval_three_wheel_planners.yaml --out-dir results/shield/three_wheel_planners --workers 2
# eval_quarter_v4_planners.yaml's cells with the replay's ramp on three wheels of 179cfa0
# (REPLAY_THREE_WHEEL_JERK), seed by seed against the same cells before it
# (results/shield/quarter_v4_planners): the planners' kept deliveries and the recovery goal's zv at today's shield.
policies: [zv, zv-half]
pendulums: [single, double]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg, default starts
seed: 100000
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
against: results/shield/quarter_v4_planners/shield_eval.json
