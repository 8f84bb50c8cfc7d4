# crane-gym shield-eval-all --config configs/shield/eval_refusals_heavy.yaml --out-dir results/shield/refusals_heavy
# Why the shield holds double-pendulum bang-coast-bang back where it would not have come
# near tipping: seeds 100080-100099 of eval_pushes_bcb_double.yaml (the same episodes,
# today's shield), with the checks that refused each proposal (`crane-gym shield-cost`).
policies: [bang-coast-bang]
pendulums: [double]
episodes: 20
payload_mass: [1.5, 2.5]  # kg
seed: 100080
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
