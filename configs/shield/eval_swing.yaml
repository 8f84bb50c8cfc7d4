# crane-gym shield-eval-all --config configs/shield/eval_swing.yaml --out-dir results/shield/swing
# The single-pendulum cells of configs/shield/eval.yaml (the stress policies and the
# unshielded-trained PPO agent, the same 200 seeds) rerun with the single pendulum's
# linear prediction trusted to SWING_TESTED (0.6 rad; was 0.3: the cone bound beyond held
# agents standing still with a payload swinging just past it, results/shield/README.md),
# and the best single agent behind the shield, ppo_explore. The double pendulum's shield
# is unchanged: its cells in eval.yaml's and eval_more.yaml's tables stand.
policies: [random, aggressive, bang-coast-bang]
pendulums: [single]
models:
  single: [model:results/models/ppo/seed0, model:results/models/ppo_explore/seed0]
episodes: 200           # per cell and arm, as eval.yaml
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100000            # eval.yaml's seeds
threshold_n: 20.0       # the default buffer
