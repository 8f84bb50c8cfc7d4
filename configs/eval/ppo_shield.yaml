# python -m agents.evaluate --grid configs/eval/ppo_shield.yaml --out results/ppo_shield --cache none
# Full-action PPO fine-tuned through the batched shield (results/models/ppo_shield, 3M steps
# on top of ppo/seed0) against its start (ppo/seed0), the same start trained on for as
# many steps without the shield (ppo_continued: is a change the shield's or just more
# training?) and the ZV baseline, shield off and on, in PyBullet on the same seeds.
agents:
  PPO full action: [results/models/ppo/seed0]
  PPO fine-tuned through the shield: [results/models/ppo_shield/seed0]
  PPO continued without the shield: [results/models/ppo_continued/seed0]
baselines: [zv]
pendulums: [single]
regimes:
  nominal: {payload_mass: [0.5, 2.5]}   # the env's default payloads and starts
  heavy: {payload_mass: [1.5, 2.5]}     # default starts
episodes: 60               # per cell (for time: 2 regimes x 4 policies x shield off/on)
seed: 200000               # the seeds of configs/eval/grid.yaml, clear of training
threshold_n: 20.0          # the shield's default buffer
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
