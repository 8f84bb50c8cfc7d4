# python -m agents.train --config configs/train/ppo_double_horizon_more.yaml --seed 0 --out results/models/ppo_double_horizon_more/seed0
# results/models/ppo_double_horizon/seed0 (60M steps, gamma 0.995, still improving)
# continued 10M more steps with its recipe, unshielded, its log std as loaded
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
total_timesteps: 10000000    # on top of init_from's 60M
init_from: results/models/ppo_double_horizon/seed0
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
