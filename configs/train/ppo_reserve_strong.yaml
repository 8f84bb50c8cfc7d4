# python -m agents.train --config configs/train/ppo_reserve_strong.yaml --seed 0 --out results/models/ppo_reserve_strong/seed0
# As ppo_reserve.yaml (results/models/ppo/seed0 continued 10M steps, unshielded, log std
# reset to -1.5, the reserve penalty below the shield's 20 N buffer) with the penalty ten
# times as strong: 0.05 per step and newton (1.0 per step at 0 N, fifty times the time
# penalty). At 0.005 the penalty changed nothing measurable (results/models/README.md);
# ppo_reserve and ppo_explore (no penalty) are the controls.
pendulum: single
fast: true
shield: false
residual: none
payload_mass: [0.5, 2.5]     # kg, the env's default range
start_reserve_n: 0.0         # the env's default starts
reward_weights:
  time: 0.02                 # per step (the env's default is 0.01): deliver sooner
  swing: 0.3                 # per rad^2 and step (default 0.1): arrive with the swing damped
  bucking: 50.0              # the env's default is 10
  reserve: 0.05              # per N below reserve_level_n and step (default 0: off)
  reserve_level_n: 20.0      # [N], the shield's buffer (shield_threshold_n)
total_timesteps: 10000000    # on top of init_from's 30M
init_from: results/models/ppo/seed0
init_log_std: -1.5           # std 0.22 of the normalized action (the loaded one: 0.05-0.11)
seed: 0
n_envs: 512
torch_threads: 1
normalize: true
eval_freq: 1000000           # on 64 fast envs, deterministic
eval_episodes: 64
checkpoint_freq: 0
ppo:
  learning_rate: 0.0003
  n_steps: 64                # per env: 32,768 samples per update
  batch_size: 4096
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  target_kl: null
  log_std_init: -1.0         # std 0.37 of the normalized action
  net_arch: [128, 128]
