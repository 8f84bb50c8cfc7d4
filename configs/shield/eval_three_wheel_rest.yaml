# crane-gym shield-eval-all --config configs/shield/eval_three_wheel_rest.yaml --out-dir results/shield/three_wheel_rest --workers 2
# eval_quarter_v4_rest.yaml's cells (the stress policies, heavy payloads,
# seeds 100500..) with the replay's ramp on three wheels of 179cfa0
# (REPLAY_THREE_WHEEL_JERK), seed by seed against the same cells before it
# (results/shield/quarter_v4_rest, at f4c5b13's shield): which episodes the fix changes, and
# issue 13's safety count at today's shield (the double cells ran first, at d7e4f8c, and
# were reused from the cache when the single ones were added).
policies: [random, aggressive, bang-coast-bang]
pendulums: [single, double]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100500
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
against: results/shield/quarter_v4_rest/shield_eval.json
