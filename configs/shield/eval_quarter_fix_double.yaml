# crane-gym shield-eval-all --config configs/shield/eval_quarter_fix_double.yaml --out-dir results/shield/quarter_fix_double
# eval_quarter_rest_more.yaml's double-pendulum stress cells (seeds 100200-100249, where
# the quarter brake replayed blind let seed 100223 tip) rerun after the replay fix
# (REPLAY_MIN_FRACTION, d9909ec).
policies: [random, aggressive, bang-coast-bang]
pendulums: [double]
episodes: 50            # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100200
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
