# crane-gym shield-eval-all --config configs/shield/eval_three_wheel_shield_trained.yaml --out-dir results/shield/three_wheel_shield_trained --workers 2
# The double agent fine-tuned through the shield since 179cfa0 (ppo_shield_double_three_wheel,
# 0 of 2,672 training episodes bucked) and its control fine-tuned without it
# (ppo_continued_double), both from ppo_double/seed0 with the same budget, in PyBullet on
# eval_three_wheel_agents.yaml's held-out heavy seeds (100500-100599), where ppo_double/seed0
# itself ran: what training through the shield buys in the simulator it was not trained in.
policies: []
pendulums: [double]
models:
  double: [model:results/models/ppo_shield_double_three_wheel/seed0, model:results/models/ppo_continued_double/seed0]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100500
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
