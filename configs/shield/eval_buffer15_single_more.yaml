# crane-gym shield-eval-all --config configs/shield/eval_buffer15_single_more.yaml --out-dir results/shield/buffer15_single_more
# More held-out seeds for eval_buffer15_single.yaml's cells (random, aggressive,
# bang-coast-bang at full limits, heavy payloads, default starts) at a 15 N buffer:
# 100150-100299 (100150-100199 are pushes_rest_b/'s at 20 N).
policies: [random, aggressive, bang-coast-bang]
pendulums: [single]
episodes: 150           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100150
threshold_n: 15.0       # the buffer tried
