# crane-gym shield-eval-all --config configs/shield/eval_buffer15_double.yaml --out-dir results/shield/buffer15_double
# A smaller buffer (issue 13): the double-pendulum stress cells of
# eval_pushes_double_more.yaml (random, aggressive, bang-coast-bang at full limits;
# heavy payloads, default starts, the same seeds 100050-100099) behind today's shield at
# 15 N instead of the default 20 N.
policies: [random, aggressive, bang-coast-bang]
pendulums: [double]
episodes: 50            # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100050            # as pushes_double_more/ (20 N)
threshold_n: 15.0       # the buffer tried
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
