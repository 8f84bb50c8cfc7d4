# python -m agents.train --config configs/train/ppo_shield.yaml --seed 0 --out results/models/ppo_shield/seed0
# Full-action PPO fine-tuned *through* the stability shield: the recipe of ppo_full.yaml,
# starting from the weights and normalization statistics of results/models/ppo/seed0
# (30M steps without the shield), trained on with every action of the 512 fast envs
# filtered by VectorStabilityShield (the fast env's crane, batched). The learner stores the
# action it proposed (the shield sits inside the env). Its unshielded control on the same
# budget: configs/train/ppo_continued.yaml. Played and evaluated in the PyBullet env.
pendulum: single
fast: true
shield: true
shield_pushes: false         # trained before the shield's held pushes (ee2a9bd)
shield_threshold_n: 20.0     # the shield's default buffer
shield_backups: [brake_half, brake_full]  # the default when it was trained, before the quarter brake joined it
residual: none
payload_mass: [0.5, 2.5]     # kg, the env's default range
start_reserve_n: 0.0         # the env's default starts
reward_weights:
  time: 0.02                 # per step (the env's default is 0.01): deliver sooner
  swing: 0.3                 # per rad^2 and step (default 0.1): arrive with the swing damped
  bucking: 50.0              # the env's default is 10
total_timesteps: 3000000     # on top of init_from's 30M
init_from: results/models/ppo/seed0
seed: 0
n_envs: 512
torch_threads: 1
normalize: true
eval_freq: 500000            # on 64 fast envs through the shield, deterministic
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
