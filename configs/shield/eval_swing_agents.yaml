# crane-gym shield-eval-all --config configs/shield/eval_swing_agents.yaml --out-dir results/shield/swing_agents
# The single-pendulum agents with the single pendulum's linear prediction trusted to
# 0.6 rad (as eval_swing.yaml): the unshielded-trained ppo/seed0 (a stress cell of
# eval.yaml) and the best single agent behind the shield, ppo_explore, on the heavy seeds
# of eval_explore.yaml (its table at 0.3 rad: results/shield/explore/; compare seed by
# seed with crane-gym shield-compare).
policies: []
pendulums: [single]
models:
  single: [model:results/models/ppo_explore/seed0, model:results/models/ppo/seed0]
episodes: 100           # per cell and arm, as eval_explore.yaml
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100000            # eval.yaml's seeds
threshold_n: 20.0       # the default buffer
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
pushes: false           # run before the held pushes (same shield as then: results/shield/README.md)
