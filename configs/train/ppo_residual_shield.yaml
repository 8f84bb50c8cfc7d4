# python -m agents.train --config configs/train/ppo_residual_shield.yaml --seed 0
# PPO trained through the stability shield, learning a residual on the ZV-shaped point-and-drive baseline at
# half the limits (agents/baselines.py, "zv-half") in its settle phase, on the base, slew and
# luff accelerations: executed = clip(zv_half + 0.3 * ppo, -1, 1) (agents/envs.py).
pendulum: single
shield: true
shield_threshold_n: 50.0   # the buffer of the shield this residual agent was trained through (v1)
shield_backups: [brake_half, brake_full]  # the default when it was trained, before the quarter brake joined it
residual: zv-half
residual_scale: 0.3
residual_actions: [accel, slew_accel, luff_accel]
residual_phase: settle       # the plan is open loop: corrections during it only accumulate
payload_mass: [0.5, 2.5]     # kg, the env's default range
start_reserve_n: 50.0        # start poses inside the shield's safe set (as in the evaluation)
reward_weights:
  time: 0.02                 # per step (the env's default is 0.01): deliver sooner
  swing: 5.0                 # per rad^2 and step (default 0.1): the settle waits for the swing to die
  bucking: 50.0              # the env's default is 10
total_timesteps: 150000
seed: 0
n_envs: 2
normalize: true
eval_freq: 25000
eval_episodes: 4
checkpoint_freq: 50000
ppo:
  learning_rate: 0.0003
  n_steps: 1024              # per env: 2048 steps per update
  batch_size: 256
  n_epochs: 10
  gamma: 0.999              # episodes last 200-700 steps: the delivery must stay in view
  gae_lambda: 0.98
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  target_kl: 0.01            # keeps each update near the baseline it refines
  log_std_init: -1.0         # std 0.37, times residual_scale
  net_arch: [64, 64]
