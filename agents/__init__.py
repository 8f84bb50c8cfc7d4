"""Training and evaluation scripts (PPO with and without the stability shield, classical
baselines). They build on the environment and the shield; see the project README."""
