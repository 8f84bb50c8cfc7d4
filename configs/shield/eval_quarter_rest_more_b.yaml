# crane-gym shield-eval-all --config configs/shield/eval_quarter_rest_more_b.yaml --out-dir results/shield/quarter_rest_more_b
# eval_quarter_rest.yaml's stress cells (random, aggressive, bang-coast-bang at full
# limits; heavy payloads, default starts) on more held-out seeds, 100250-100299, toward
# the safety goal's 2,000 (no run at the default backups on these seeds).
policies: [random, aggressive, bang-coast-bang]
pendulums: [single, double]
episodes: 50            # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100250
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
