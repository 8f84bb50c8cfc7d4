# crane-gym shield-eval-all --config configs/shield/eval_pushes_double_rest.yaml --out-dir results/shield/pushes_double_rest
# The double-pendulum stress cells of eval.yaml (random, aggressive, bang-coast-bang at
# full limits) on its seeds 100100-100199, behind today's shield with its held pushes
# (on by default): more held-out heavy-payload episodes toward the safety goal's 2,000.
policies: [random, aggressive, bang-coast-bang]
pendulums: [double]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100100            # eval.yaml's seeds 100100..100199
threshold_n: 20.0       # the default buffer
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
