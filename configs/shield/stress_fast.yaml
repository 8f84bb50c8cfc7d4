# crane-gym shield-eval-all --config configs/shield/stress_fast.yaml --out-dir results/shield/fast
# The stress policies and the unshielded-trained PPO agents through VectorStabilityShield
# on the fast env (the reduced model, MobileBoomCraneFast-v0), many episodes to count rare
# shield failures cheaply; the PyBullet tables (eval*.yaml) are what the goals are
# measured on. Nominal payloads: the replay failures were seen at 0.8-0.9 kg.
policies: [random, aggressive]
pendulums: [single, double]
models:
  single: [model:results/models/ppo/seed0]
  double: [model:results/models/ppo_double/seed0]
episodes: 500           # per cell and arm
payload_mass: [0.5, 2.5]  # kg: the env's default range, default starts
seed: 300000            # clear of the PyBullet tables' and the grid's seeds
threshold_n: 20.0       # the default buffer
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
fast_envs: 250          # envs stepped at once (one process)
