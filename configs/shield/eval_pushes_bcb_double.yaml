# crane-gym shield-eval-all --config configs/shield/eval_pushes_bcb_double.yaml --out-dir results/shield/pushes_bcb_double
# Bang-coast-bang on the double pendulum (heavy payloads, eval.yaml's first 100 seeds)
# behind today's shield, since the settle phase's fix (c8998f5), before which it
# delivered none either way: what the shield keeps of its deliveries.
policies: [bang-coast-bang]
pendulums: [double]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100000            # eval.yaml's seeds
threshold_n: 20.0       # the default buffer
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
