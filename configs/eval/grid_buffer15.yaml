# python -m agents.evaluate --grid configs/eval/grid_buffer15.yaml --out results/buffer15 --workers 2
# The heavy regime of grid.yaml (the same seeds 200000-200199) with the shield's buffer at
# 15 N instead of 20 N (issue 13: a smaller buffer, checked on held-out seeds; the
# stress cells at 15 N: configs/shield/eval_buffer15_*.yaml): what it gives back of the
# fine-tuned agents' and zv's heavy-payload deliveries (issue 14's regime (b)).
agents:
  PPO fine-tuned: [results/models/ppo_explore/seed0, results/models/ppo_double_horizon_more/seed0]
baselines: [zv]
pendulums: [single, double]
regimes:
  heavy: {payload_mass: [1.5, 2.5]}                  # default starts
episodes: 200
seed: 200000               # as grid.yaml
threshold_n: 15.0          # the buffer tried (grid.yaml: 20 N)
