# crane-gym shield-eval-all --config configs/shield/eval_quarter_v3_rest.yaml --out-dir results/shield/quarter_v3_rest --workers 2
# The stress cells (random, aggressive, bang-coast-bang at full limits, both pendulums) on
# fresh held-out heavy seeds 100300-100499, with the quarter brake, after its replay rule
# was settled (a gentler brake replayed only where predicted upright: REPLAY_MIN_FRACTION,
# FLOOR_N): issue 13's safety count for the quarter brake.
policies: [random, aggressive, bang-coast-bang]
pendulums: [single, double]
episodes: 200           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100300
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
