# crane-gym shield-eval-all --config configs/shield/eval.yaml --out-dir results/shield
# Every policy x pendulum cell on the same seeds without and with the shield.
policies: [random, aggressive]
pendulums: [single, double]
episodes: 250           # per cell and arm: 1000 shielded episodes in all
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range
seed: 100000            # clear of the calibration and held-out seeds
threshold_n: 50.0       # the buffer chosen by shield-calibrate (results/shield/calibration.json)
