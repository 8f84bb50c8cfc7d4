# python -m agents.train --config configs/train/ppo_horizon.yaml --seed 0 --out results/models/ppo_horizon/seed0
# As ppo_explore.yaml (results/models/ppo/seed0 continued 10M steps, unshielded, log std
# reset to -1.5) with gamma 0.995, as ppo_double_horizon.yaml does for the double agent;
# ppo_explore is the control (results/models/README.md).
pendulum: single
fast: true
shield: false                # the shield wraps the PyBullet env only (issue 13)
residual: none
payload_mass: [0.5, 2.5]     # kg, the env's default range
start_reserve_n: 0.0         # the env's default starts
reward_weights:
  time: 0.02                 # per step (the env's default is 0.01): deliver sooner
  swing: 0.3                 # per rad^2 and step (default 0.1): arrive with the swing damped
  bucking: 50.0              # the env's default is 10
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
  gamma: 0.995               # ppo_explore: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  target_kl: null
  log_std_init: -1.0         # std 0.37 of the normalized action
  net_arch: [128, 128]
