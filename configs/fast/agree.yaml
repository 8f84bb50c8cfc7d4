# crane-gym agree-all --config configs/fast/agree.yaml --out-dir results/fast
# The fast env against PyBullet on the same action sequences from the same starts.
# Goals (issue 12): zv-half payload position RMS <= 3 cm and swing RMS <= 0.02 rad;
# bucking agreement >= 0.95 over >= 200 heavy-payload random and aggressive episodes,
# single and double pendulum.
cells:
  - {policy: zv-half, pendulum: single, episodes: 100, seed: 300000}
  - {policy: zv-half, pendulum: double, episodes: 100, seed: 300000}
  - {policy: random, pendulum: single, episodes: 200, payload_mass: [1.5, 2.5], seed: 300000}
  - {policy: random, pendulum: double, episodes: 200, payload_mass: [1.5, 2.5], seed: 300000}
  - {policy: aggressive, pendulum: single, episodes: 200, payload_mass: [1.5, 2.5], seed: 300000}
  - {policy: aggressive, pendulum: double, episodes: 200, payload_mass: [1.5, 2.5], seed: 300000}
tyre_springs: [true, false]   # the default wheel-load model first, then quasi-static
overlays: 2                   # episodes per cell drawn in overlays.png
