# crane-gym shield-eval-all --config configs/shield/eval_fast_double.yaml --out-dir results/shield/fast_double
# The double pendulum's stress policies through VectorStabilityShield on the fast env,
# heavy payloads, at today's default shield: the cells of eval_jerk45_fast.yaml (single,
# random) on the double pendulum, run once each crane's plans were predicted over its own
# horizon (a batched crane as alone). Fewer episodes than the single pendulum's 512: a
# double-pendulum cell costs about 2.5 times as much.
policies: [random, aggressive]
pendulums: [double]
episodes: 256           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: heavy, default starts
seed: 300000            # eval_jerk45_fast.yaml's seeds
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
fast_envs: 256
