# crane-gym shield-eval-all --config configs/shield/eval_buffer15_single.yaml --out-dir results/shield/buffer15_single
# A smaller buffer (issue 13: "a smaller buffer ... checked on held-out seeds"): the
# single-pendulum stress cells of eval_pushes_rest_a.yaml (random, aggressive,
# bang-coast-bang at full limits; heavy payloads, default starts, the same seeds
# 100100-100149) behind today's shield at 15 N instead of the default 20 N.
policies: [random, aggressive, bang-coast-bang]
pendulums: [single]
episodes: 50            # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100100            # as pushes_rest_a/ (20 N)
threshold_n: 15.0       # the buffer tried
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
