# crane-gym shield-eval-all --config configs/shield/eval_horizon_check.yaml --out-dir results/shield/horizon_check
# A check that predicting each crane over its own horizon (so that a batched crane is
# filtered as alone) left one crane's decisions in PyBullet as they were: cells of
# eval_three_wheel_rest.yaml and eval_three_wheel_agents.yaml on their first 20 seeds,
# seed by seed against those results (every record the same if nothing changed).
policies: [aggressive, bang-coast-bang]
pendulums: [single, double]
models:
  single: [model:results/models/ppo_explore/seed0]
  double: [model:results/models/ppo_double_horizon_more/seed0]
episodes: 20            # per cell and arm
payload_mass: [1.5, 2.5]  # kg: heavy, default starts
seed: 100500            # the first seeds of both
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
against: [results/shield/three_wheel_rest/shield_eval.json, results/shield/three_wheel_agents/shield_eval.json]
