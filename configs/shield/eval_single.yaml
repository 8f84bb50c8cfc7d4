# crane-gym shield-eval-all --config configs/shield/eval_single.yaml --out-dir results/shield/single
# The single-pendulum cells of configs/shield/eval.yaml and eval_planners.yaml together,
# rerun after the linear pendulum was trusted to 0.6 rad of swing on the single pendulum
# (SWING_MAX; the double pendulum's prediction did not change, so its cells in
# results/shield/ and results/shield/planners stand). Stress policies for safety;
# bang-coast-bang, the PPO agent, zv and zv-half also for permissiveness.
policies: [random, aggressive, bang-coast-bang, zv, zv-half]
pendulums: [single]
models:
  single: [model:results/models/ppo/seed0]
episodes: 200           # per cell and arm: 1,200 shielded
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100000            # the seeds of eval.yaml (eval_planners.yaml: the first 100)
threshold_n: 20.0       # the default buffer (how it was chosen: results/shield/README.md)
