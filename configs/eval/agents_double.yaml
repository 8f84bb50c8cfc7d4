# python -m agents.evaluate --grid configs/eval/agents_double.yaml --out results/agents_v2/double --workers 1
# The best committed double-pendulum agent (ppo_double_horizon_more, the full action,
# results/models/) against the ZV baseline, shield off and on (today's shield, with its
# held pushes), on the grid's seeds in the nominal regime, which results/evaluation.md
# did not measure at today's shield (issue 14's double goal).
agents:
  PPO full action: [results/models/ppo_double_horizon_more/seed0]
baselines: [zv]
pendulums: [double]
regimes:
  nominal: {payload_mass: [0.5, 2.5]}                # the env's default payloads and starts
episodes: 100              # per cell (the time a session had; the goal asks 200)
seed: 200000               # the grid's seeds (configs/eval/grid.yaml)
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
