# crane-gym shield-eval-all --config configs/shield/eval_pushes_double_more.yaml --out-dir results/shield/pushes_double_more
# The double-pendulum stress cells of eval.yaml (random, aggressive, bang-coast-bang at
# full limits) on its seeds 100050-100099, the 50 that eval_pushes_double.yaml's run
# did not reach, behind the shield with its held pushes (on by default).
policies: [random, aggressive, bang-coast-bang]
pendulums: [double]
episodes: 50            # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100050            # eval.yaml's seeds 100050..100099
threshold_n: 20.0       # the default buffer
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
