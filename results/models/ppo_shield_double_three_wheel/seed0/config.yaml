pendulum: double
fast: true
shield: true
shield_threshold_n: 20.0
store_executed: true
shield_recover: true
shield_pushes: true
shield_backups:
- brake_quarter
- brake_half
- brake_full
residual: none
residual_scale: 0.5
residual_actions:
- accel
- steer_rate
- slew_accel
- luff_accel
residual_phase: all
payload_mass:
- 0.5
- 2.5
start_reserve_n: 0.0
reward_weights:
  time: 0.02
  swing: 0.3
  bucking: 50.0
total_timesteps: 1000000
seed: 0
n_envs: 512
torch_threads: 1
normalize: true
eval_freq: 250000
eval_episodes: 64
checkpoint_freq: 0
init_from: results/models/ppo_double/seed0
init_log_std: null
ppo:
  learning_rate: 0.0003
  n_steps: 64
  batch_size: 4096
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  target_kl: null
  log_std_init: -1.0
  net_arch:
  - 128
  - 128
