# python -m agents.evaluate --grid configs/eval/quick.yaml --out runs/quick
# The README's main job: the committed seed-0 models and the ZV baseline, shield off and
# on, 20 episodes each (a few minutes on 2 cores). results/evaluation.md is the full grid.
agents:
  PPO trained shielded: [results/models/ppo_residual_shield/seed0]
  PPO trained unshielded: [results/models/ppo_residual/seed0]
baselines: [zv]
pendulum: single
payload_mass: [0.5, 2.5]
start_reserve_n: 50.0
episodes: 20
seed: 200000
threshold_n: 50.0
