# python -m agents.evaluate --grid configs/eval/grid.yaml --out results
# The comparison of results/evaluation.md: every agent (one model per training seed) and
# baseline, shield off and on, on the same evaluation seeds.
agents:
  PPO trained shielded: [results/models/ppo_residual_shield/seed0, results/models/ppo_residual_shield/seed1, results/models/ppo_residual_shield/seed2]
  PPO trained unshielded: [results/models/ppo_residual/seed0, results/models/ppo_residual/seed1, results/models/ppo_residual/seed2]
baselines: [zv-half, zv, bang-coast-bang, random]
pendulum: single
payload_mass: [0.5, 2.5]   # kg, the env's default range
start_reserve_n: 50.0      # start poses inside the shield's safe set (46% of default starts are not)
episodes: 200              # per cell and per training seed
seed: 200000               # clear of the training (0..) and shield (0.., 10000.., 100000..) seeds
threshold_n: 50.0          # the calibrated buffer (results/shield/calibration.json)
gifs: 2                    # seeds recorded (results/gifs), shield off and on: where gif_policy bucks unshielded first
gif_policy: bang-coast-bang
