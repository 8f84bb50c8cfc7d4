# crane-gym shield-eval-all --config configs/shield/eval_jerk30_rest.yaml --out-dir results/shield/jerk30_rest --workers 2
# eval_three_wheel_rest.yaml's cells and seeds with the step limit's constant lowered from 45
# (JERK_N_PER_KG) to 30 N/kg, seed by seed against today's shield there (results/shield/three_wheel_rest).
policies: [random, aggressive, bang-coast-bang]
pendulums: [single, double]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100500
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
jerk_n_per_kg: 30.0     # the step limit's constant (default 45)
against: results/shield/three_wheel_rest/shield_eval.json
