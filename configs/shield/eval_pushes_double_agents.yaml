# crane-gym shield-eval-all --config configs/shield/eval_pushes_double_agents.yaml --out-dir results/shield/pushes_double_agents
# The best double agent of eval_double_horizon_more.yaml (same seeds) behind the shield
# with its held pushes (``pushes``, on by default since this config): compare seed by
# seed with crane-gym shield-compare against results/shield/double_horizon_more/.
policies: []
pendulums: [double]
models:
  double: [model:results/models/ppo_double_horizon_more/seed0]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100000            # eval.yaml's seeds
threshold_n: 20.0       # the default buffer
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
