# python -m agents.evaluate --grid configs/eval/agents_double_b.yaml --out results/agents_v2/double_b
# The best committed double-pendulum agent (ppo_double_horizon_more, the full action,
# results/models/) against the ZV baseline, shield off and on (today's shield, with its
# held pushes), on the grid's seeds in the nominal regime, which results/evaluation.md
# did not measure at today's shield (issue 14's double goal): the 100 seeds after
# agents_double.yaml's (with them 200 per cell, the goal's count).
agents:
  PPO full action: [results/models/ppo_double_horizon_more/seed0]
baselines: [zv]
pendulums: [double]
regimes:
  nominal: {payload_mass: [0.5, 2.5]}                # the env's default payloads and starts
episodes: 100
seed: 200100               # after agents_double.yaml's 200000..200099
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
