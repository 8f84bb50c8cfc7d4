# crane-gym shield-eval-all --config configs/shield/eval_three_wheel_rest_more.yaml --out-dir results/shield/three_wheel_rest_more --workers 2
# eval_quarter_v4_rest_more.yaml's cells with the replay's ramp on three wheels of 179cfa0
# (REPLAY_THREE_WHEEL_JERK), seed by seed against the same cells before it
# (results/shield/quarter_v4_rest_more, at f4c5b13's shield): issue 13's safety count at today's shield.
policies: [random, aggressive, bang-coast-bang]
pendulums: [single, double]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100600
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
against: results/shield/quarter_v4_rest_more/shield_eval.json
