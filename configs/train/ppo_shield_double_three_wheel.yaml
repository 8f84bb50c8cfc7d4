# python -m agents.train --config configs/train/ppo_shield_double_three_wheel.yaml --seed 0 --out results/models/ppo_shield_double_three_wheel/seed0
# ppo_shield_double_quarter.yaml again through the shield since 179cfa0: on three wheels a
# replay approaches its brake by one step limit per step (REPLAY_THREE_WHEEL_JERK), the fix
# of that run's one early bucking. The same start (results/models/ppo_double/seed0), budget
# and recipe; its training buckings are compared with ppo_shield_double_quarter's, with
# ppo_shield_double's and with ppo_continued_double's (no shield). results/models/README.md.
pendulum: double
fast: true
shield: true
shield_pushes: true          # the default: the held pushes (ee2a9bd), stated
shield_threshold_n: 20.0     # the shield's default buffer
shield_backups: [brake_quarter, brake_half, brake_full]  # the default since c1dfe1d, stated
store_executed: true
shield_recover: true         # the default, stated
residual: none
payload_mass: [0.5, 2.5]     # kg, the env's default range
start_reserve_n: 0.0         # the env's default starts
reward_weights:
  time: 0.02                 # per step (the env's default is 0.01): deliver sooner
  swing: 0.3                 # per rad^2 and step (default 0.1): arrive with the swing damped
  bucking: 50.0              # the env's default is 10
total_timesteps: 1000000     # on top of init_from's 30M
init_from: results/models/ppo_double/seed0
seed: 0
n_envs: 512
torch_threads: 1
normalize: true
eval_freq: 250000            # on 64 fast envs through the shield, deterministic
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
