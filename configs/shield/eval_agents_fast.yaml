# crane-gym shield-eval-all --config configs/shield/eval_agents_fast.yaml --out-dir results/fast/agents
# The full-action PPO agents in the fast env (the reduced model) on the heavy seeds of the
# PyBullet tables, without and with VectorStabilityShield, each episode set beside the
# same seed in PyBullet (`against`): is the fast env a stand-in for evaluating an agent,
# closed loop? Single: the first 100 seeds of eval.yaml's PPO cell; double: those of
# double_long/ (the same seeds).
policies: []
pendulums: [single, double]
models:
  single: [model:results/models/ppo/seed0]
  double: [model:results/models/ppo_double_long/seed0]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg, as eval.yaml
seed: 100000            # eval.yaml's seeds
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
fast_envs: 100          # all at once
against: [results/shield/shield_eval.json, results/shield/double_long/shield_eval.json]
