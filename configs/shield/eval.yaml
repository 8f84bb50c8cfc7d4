# crane-gym shield-eval-all --config configs/shield/eval.yaml --out-dir results/shield
# Every policy x pendulum cell on the same seeds without and with the shield: the stress
# policies (random, aggressive, bang-coast-bang at full limits, the unshielded-trained PPO
# agents) for safety, the planners and PPO for permissiveness (kept deliveries, time).
policies: [random, aggressive, bang-coast-bang, zv, zv-half]
pendulums: [single, double]
models:                 # the full-action PPO agents, each on the pendulum it was trained on
  single: [model:results/models/ppo/seed0]
  double: [model:results/models/ppo_double/seed0]
episodes: 250           # per cell and arm: 2,000 shielded stress episodes, 3,000 in all
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100000            # clear of the calibration and held-out seeds
threshold_n: 20.0       # the buffer chosen by shield-calibrate (results/shield/calibration.json)
