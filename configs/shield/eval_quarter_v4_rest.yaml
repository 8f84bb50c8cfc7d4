# crane-gym shield-eval-all --config configs/shield/eval_quarter_v4_rest.yaml --out-dir results/shield/quarter_v4_rest --workers 2
# The stress cells (random, aggressive, bang-coast-bang at full limits, both pendulums) on
# fresh held-out heavy seeds 100500-100599, with the quarter brake, after the replay's
# brake rule (REPLAY_MIN_FRACTION, FLOOR_N, REPLAY_GENTLE_GAP_N) was set on seeds 100223,
# 100291 and 100357: issue 13's safety count for the quarter brake.
policies: [random, aggressive, bang-coast-bang]
pendulums: [single, double]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100500
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
