pendulum: single
shield: false
shield_threshold_n: 50.0
residual: zv-half
residual_scale: 0.3
residual_actions:
- accel
- slew_accel
- luff_accel
residual_phase: settle
payload_mass:
- 0.5
- 2.5
start_reserve_n: 50.0
reward_weights:
  time: 0.02
  swing: 5.0
  bucking: 50.0
total_timesteps: 150000
seed: 0
n_envs: 2
normalize: true
eval_freq: 25000
eval_episodes: 4
checkpoint_freq: 50000
ppo:
  learning_rate: 0.0003
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.98
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  target_kl: 0.01
  log_std_init: -1.0
  net_arch:
  - 64
  - 64
