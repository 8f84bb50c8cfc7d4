# python -m agents.evaluate --grid configs/eval/agents_single_ood.yaml --out results/agents_v2/single_ood --workers 1
# The best committed single-pendulum agent (ppo_explore, the full action,
# results/models/) against the ZV baseline, shield off and on (today's shield, with its
# held pushes), on the grid's seeds out of distribution (issue 14's regime c: heavier
# than trained, the cable 20% longer than the planners plan for and the agent trained on).
agents:
  PPO full action: [results/models/ppo_explore/seed0]
baselines: [zv]
pendulums: [single]
regimes:
  ood: {payload_mass: [2.5, 3.5], crane: configs/crane/lab_long_cable.yaml}
episodes: 50               # per cell (the time a session had; the goal asks 200)
seed: 200000               # the grid's seeds (configs/eval/grid.yaml)
threshold_n: 20.0
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
