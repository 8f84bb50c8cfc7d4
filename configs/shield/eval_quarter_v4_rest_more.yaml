# crane-gym shield-eval-all --config configs/shield/eval_quarter_v4_rest_more.yaml --out-dir results/shield/quarter_v4_rest_more --workers 2
# eval_quarter_v4_rest.yaml's stress cells on its next 100 fresh held-out heavy seeds
# (100600-100699), the same shield: issue 13's safety count for the quarter brake.
policies: [random, aggressive, bang-coast-bang]
pendulums: [single, double]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100600
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
