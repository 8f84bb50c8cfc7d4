# crane-gym shield-eval-all --config configs/shield/eval_jerk30_fast.yaml --out-dir results/shield/jerk30_fast
# The step limit's constant lowered from 45 (JERK_N_PER_KG) to 30 N/kg, screened on the fast
# env: the stress policies, heavy payloads. Single pendulum only: the double's cells were
# planned too (the one-off probe of stop 40 had not run them), but each single cell took
# 16-60 minutes beside the PyBullet runs, and the random cell's one shielded bucking
# (seed 300164) had already settled the question (results/shield/README.md).
policies: [random, aggressive]
pendulums: [single]
episodes: 512           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: heavy, default starts
seed: 300000            # fresh seeds, clear of every PyBullet table's
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
jerk_n_per_kg: 30.0     # the step limit's constant (default 45)
fast_envs: 512
