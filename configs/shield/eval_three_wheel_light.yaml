# crane-gym shield-eval-all --config configs/shield/eval_three_wheel_light.yaml --out-dir results/shield/three_wheel_light --workers 2
# eval_quarter_light.yaml's cells with the replay's ramp on three wheels of 179cfa0
# (REPLAY_THREE_WHEEL_JERK), seed by seed against the same cells before it
# (results/shield/quarter_light): the light payload's interventions at today's shield.
policies: [random]
pendulums: [single, double]
episodes: 50            # per cell and arm
payload_mass: [0.2, 0.4]  # kg
seed: 100000
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
against: results/shield/quarter_light/shield_eval.json
