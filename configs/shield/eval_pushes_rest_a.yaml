# crane-gym shield-eval-all --config configs/shield/eval_pushes_rest_a.yaml --out-dir results/shield/pushes_rest_a
# The single-pendulum stress cells of eval.yaml (random, aggressive, bang-coast-bang at
# full limits) on its seeds 100100-100149 (swing_rest/'s, there before the pushes) behind
# today's shield with its held pushes (on by default); eval_pushes_rest_a.yaml and
# eval_pushes_rest_b.yaml split swing_rest/'s 100 seeds in two runs of 50.
policies: [random, aggressive, bang-coast-bang]
pendulums: [single]
episodes: 50            # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100100            # eval.yaml's seeds 100100..100149
threshold_n: 20.0       # the default buffer
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
