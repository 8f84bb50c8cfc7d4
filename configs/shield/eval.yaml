# crane-gym shield-eval-all --config configs/shield/eval.yaml --out-dir results/shield
# Every policy x pendulum cell on the same seeds without and with the shield: the stress
# policies (random, aggressive, bang-coast-bang at full limits, the unshielded-trained PPO
# agents) for safety, bang-coast-bang and PPO also for permissiveness (kept deliveries,
# time); zv and zv-half: configs/shield/eval_planners.yaml.
policies: [random, aggressive, bang-coast-bang]
pendulums: [single, double]
models:                 # the full-action PPO agents, each on the pendulum it was trained on
  single: [model:results/models/ppo/seed0]
  double: [model:results/models/ppo_double/seed0]
episodes: 200           # per cell and arm: 1,600 shielded (about 50 minutes on 2 cores)
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100000            # clear of the calibration and held-out seeds
threshold_n: 20.0       # the default buffer (how it was chosen: results/shield/README.md)
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
