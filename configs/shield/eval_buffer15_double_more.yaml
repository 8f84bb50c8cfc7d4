# crane-gym shield-eval-all --config configs/shield/eval_buffer15_double_more.yaml --out-dir results/shield/buffer15_double_more
# More held-out seeds for eval_buffer15_double.yaml's cells (random, aggressive,
# bang-coast-bang at full limits, heavy payloads, default starts) at a 15 N buffer:
# 100100-100249 (100100-100199 are pushes_double_rest/'s and pushes_bcb_double/'s at 20 N).
policies: [random, aggressive, bang-coast-bang]
pendulums: [double]
episodes: 150           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100100
threshold_n: 15.0       # the buffer tried
