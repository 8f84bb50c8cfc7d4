pendulum: single
fast: true
shield: false
shield_threshold_n: 20.0
store_executed: false
shield_recover: true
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
  reserve: 0.05
  reserve_level_n: 20.0
total_timesteps: 10000000
seed: 0
n_envs: 512
torch_threads: 1
normalize: true
eval_freq: 1000000
eval_episodes: 64
checkpoint_freq: 0
init_from: results/models/ppo/seed0
init_log_std: -1.5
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
