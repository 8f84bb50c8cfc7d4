# crane-gym shield-calibrate --config configs/shield/calibrate.yaml --out results/shield/calibration.json
# Buffers (holding-load reserve far from tipping, N) tried in ascending order; the first
# under which no calibration episode bucks is chosen, then run on the held-out seeds.
thresholds_n: [10.0, 12.0, 15.0, 20.0, 30.0]
policies: [random, aggressive]
pendulums: [single, double]
episodes: 50            # calibration episodes per policy x pendulum and buffer (seeds 0..49)
held_out_episodes: 25   # per policy x pendulum at the chosen buffer (seeds 10000..)
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range
seed: 0
held_out_seed: 10000
# The shield calibrated: its settings (each the default, stated). results/shield/calibration.json
# ran at bacf887, before the held pushes and the quarter brake (results/shield/README.md).
recover: true
pushes: true
backups: [brake_quarter, brake_half, brake_full]
