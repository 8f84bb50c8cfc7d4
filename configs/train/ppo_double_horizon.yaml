# python -m agents.train --config configs/train/ppo_double_horizon.yaml --seed 0 --out results/models/ppo_double_horizon/seed0
# As ppo_double_explore.yaml (results/models/ppo_double_long/seed0 continued 10M steps,
# unshielded, log std reset to -1.5) with a longer horizon: gamma 0.995 (about 200 steps,
# 8 s) instead of 0.99 (100 steps). Under gamma 0.99 a delivery some 150 steps away is
# worth 0.22 of its reward while a bucking on the way costs nearly all of its penalty, so
# waiting short of the target can be the better bet; ppo_double_explore is the control
# (results/models/README.md).
pendulum: double
fast: true
shield: false
residual: none
payload_mass: [0.5, 2.5]     # kg, the env's default range
start_reserve_n: 0.0         # the env's default starts
reward_weights:
  time: 0.02                 # per step (the env's default is 0.01): deliver sooner
  swing: 0.3                 # per rad^2 and step (default 0.1): arrive with the swing damped
  bucking: 50.0              # the env's default is 10
total_timesteps: 10000000    # on top of init_from's 50M
init_from: results/models/ppo_double_long/seed0
init_log_std: -1.5           # std 0.22 of the normalized action (the loaded one: about 0.05)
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
  gamma: 0.995               # ppo_double_explore: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  target_kl: null
  log_std_init: -1.0         # std 0.37 of the normalized action
  net_arch: [128, 128]
