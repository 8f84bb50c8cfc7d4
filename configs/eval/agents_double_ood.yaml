# python -m agents.evaluate --grid configs/eval/agents_double_ood.yaml --out results/agents_v2/double_ood
# The best committed double-pendulum agent (ppo_double_horizon_more, the full action,
# results/models/) against the ZV baseline, shield off and on (today's shield, with its
# held pushes), out of distribution (issue 14's regime c: heavier than trained, every
# cable segment 20% longer), which results/evaluation.md did not run at ee0b3da.
agents:
  PPO full action: [results/models/ppo_double_horizon_more/seed0]
baselines: [zv]
pendulums: [double]
regimes:
  ood: {payload_mass: [2.5, 3.5], crane: configs/crane/lab_long_cable.yaml}
episodes: 100              # per cell (the time a session had; the goal asks 200)
seed: 200000               # the grid's seeds (configs/eval/grid.yaml)
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
