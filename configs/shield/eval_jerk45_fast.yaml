# crane-gym shield-eval-all --config configs/shield/eval_jerk45_fast.yaml --out-dir results/shield/jerk45_fast
# The cell of eval_jerk30_fast.yaml where the shield at 30 N/kg let a crane buck in the fast
# env (single pendulum, random policy, seed 300164), at the step limit's default constant,
# 45 N/kg (JERK_N_PER_KG), on the same seeds: its baseline.
policies: [random]
pendulums: [single]
episodes: 512           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: heavy, default starts
seed: 300000            # eval_jerk30_fast.yaml's seeds
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
jerk_n_per_kg: 45.0     # the default (JERK_N_PER_KG)
fast_envs: 512
