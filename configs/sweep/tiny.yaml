# python -m agents.sweep --config configs/sweep/tiny.yaml
# The sweep CI runs (tests/agents/test_sweep.py): two trials of a few thousand steps of
# full-action PPO on the fast env, local Ray.
base: configs/train/ppo_full.yaml
seeds: [0]
set:
  n_envs: 16
  eval_freq: 0
  checkpoint_freq: 0
  ppo.n_steps: 128
  ppo.batch_size: 512
grid:
  ppo.learning_rate: [0.0003, 0.0001]
timesteps: 4096
cpus_per_trial: 1
num_cpus: 2
