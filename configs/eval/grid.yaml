# python -m agents.evaluate --grid configs/eval/grid.yaml --out results
# The comparison of results/evaluation.md: every agent (one model per training seed,
# evaluated on the pendulum it was trained on) and baseline, shield off and on, on the
# same evaluation seeds, in three regimes (issue 14). Finished blocks are saved in
# runs/eval_cache/grid/ and reused: `--only-pendulum single` and `--only-pendulum double`
# can run in two processes, and a last call without it writes everything. The grid with
# half and full braking (results/evaluation_half_full/) ran 100 episodes first and was then
# extended to 200, playing only the seeds 200100-200199 (`--extend`; block_commits names
# both runs). With the quarter brake (below) all 6 blocks are rerun (before 179cfa0), their
# unshielded arms reused from it: ... --out results --extend results/evaluation.json --extend
# results/evaluation_half_full/evaluation.json (results/evaluation_half_full/README.md).
agents:
  PPO full action: [results/models/ppo/seed0, results/models/ppo_double/seed0]
  # the best agents, trained without the shield: fine-tuned with the exploration re-opened
  # (double: and a longer horizon, gamma 0.995); results/models/README.md says how
  PPO fine-tuned: [results/models/ppo_explore/seed0, results/models/ppo_double_horizon_more/seed0]
baselines: [bang-coast-bang, zv, zv-half, zvd]
pendulums: [single, double]
regimes:
  nominal: {payload_mass: [0.5, 2.5]}                # the env's default payloads and starts
  heavy: {payload_mass: [1.5, 2.5]}                  # default starts
  ood: {payload_mass: [2.5, 3.5], crane: configs/crane/lab_long_cable.yaml}   # heavier than trained, cable 20% longer
episodes: 200              # per cell and per training seed
seed: 200000               # clear of the training (0..) and shield (0.., 10000.., 100000..) seeds
threshold_n: 20.0          # the shield v2 buffer (results/shield/README.md)
backups: [brake_quarter, brake_half, brake_full]  # the shield's backups: with the quarter brake (results/shield/README.md, 'Since f4c5b13')
gifs: 2                    # seeds recorded (results/gifs), shield off and on, single nominal: where gif_policy bucks unshielded first
gif_policy: PPO full action
