# crane-gym shield-eval-all --config configs/shield/eval_swing.yaml --out-dir results/shield/swing
# The single-pendulum stress cells of configs/shield/eval.yaml (random, aggressive,
# bang-coast-bang at full limits) on its first 100 seeds, rerun with the single
# pendulum's linear prediction trusted to SWING_TESTED (0.6 rad; was 0.3: the cone bound
# beyond held agents standing still with a payload swinging just past it,
# results/shield/README.md). The agents: eval_swing_agents.yaml. The double pendulum's
# shield is unchanged: its cells in eval.yaml's and eval_more.yaml's tables stand.
policies: [random, aggressive, bang-coast-bang]
pendulums: [single]
episodes: 100           # per cell and arm: eval.yaml's first 100 seeds (the time a session had)
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100000            # eval.yaml's seeds
threshold_n: 20.0       # the default buffer
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
pushes: false           # run before the held pushes (same shield as then: results/shield/README.md)
