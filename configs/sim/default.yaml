# PyBullet settings and limits of the driven motions (crane_gym.sim.SimConfig), SI units,
# radians. Load with SimConfig.from_yaml("configs/sim/default.yaml"); unknown keys are rejected.
dt: 0.004166666666666667   # physics step, 1/240 s
solver_iterations: 20
speed_max: 3.0             # |v| front axle [m/s]
steer_max: null            # |gamma| [rad]; null: the crane's gamma_max
slew_rate_max: 1.2         # [rad/s]
luff_min: 0.0              # [rad]
luff_max: 1.3962634015954636  # 80 deg
luff_rate_max: 0.6         # [rad/s]
accel_max: 3.0             # commands beyond these are errors [m/s^2, rad/s, rad/s^2]
steer_rate_max: 1.0
slew_accel_max: 2.0
luff_accel_max: 1.0        # also the braking at the ends of the luff range
fixed_cart: false          # lock heave, pitch and roll
