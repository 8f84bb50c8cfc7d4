# crane-gym shield-eval-all --config configs/shield/eval_quarter_fix_rest.yaml --out-dir results/shield/quarter_fix_rest --workers 2
# eval_quarter_rest_more_b.yaml's stress cells (random, aggressive, bang-coast-bang at full
# limits, both pendulums, heavy seeds 100250-100299) rerun after the replay fix
# (REPLAY_MIN_FRACTION, d9909ec): more held-out safety episodes with the quarter brake.
policies: [random, aggressive, bang-coast-bang]
pendulums: [single, double]
episodes: 50            # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100250
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
