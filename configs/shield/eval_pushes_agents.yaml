# crane-gym shield-eval-all --config configs/shield/eval_pushes_agents.yaml --out-dir results/shield/pushes_agents
# The single-pendulum agents of eval_swing_agents.yaml (same seeds) behind the shield with
# its held pushes (``pushes``, on by default since this config; results/shield/README.md):
# compare seed by seed with crane-gym shield-compare against results/shield/swing_agents/.
policies: []
pendulums: [single]
models:
  single: [model:results/models/ppo_explore/seed0, model:results/models/ppo/seed0]
episodes: 100           # per cell and arm, as eval_explore.yaml
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100000            # eval.yaml's seeds
threshold_n: 20.0       # the default buffer
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
