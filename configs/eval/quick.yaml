# python -m agents.evaluate --grid configs/eval/quick.yaml --out runs/quick --cache none
# The README's main job: the best committed single-pendulum PPO agent (ppo_explore)
# against the ZV baseline, shield off and on, 20 episodes each, nominal regime (a few
# minutes on 2 cores). results/evaluation.md is the full grid.
agents:
  PPO full action: [results/models/ppo_explore/seed0]
baselines: [zv]
pendulums: [single]
regimes:
  nominal: {payload_mass: [0.5, 2.5]}
episodes: 20
seed: 200000
threshold_n: 20.0
