# The thesis's chapter-5 comparison: analytic max payload (lines) against the PyBullet
# simulation (points), for the lab crane, single and double pendulum (hook 1 kg, l1 0.5 m).
# Regenerate (about 5 minutes on 2 cores):
#   crane-gym validate-all --config configs/validation/thesis.yaml --out-dir results/validation
# sweep_deg: simulated slew angles (polar charts) or luff angles (alpha charts).
# Manoeuvres: see crane_gym/validation/cases.py.
charts:
  - name: static_single
    kind: polar
    title: "Static, single pendulum"
    pendulum: single
    max_kg: 15
    sweep_deg: [0, 30, 60, 90, 120, 150, 180, 210, 240, 270, 300, 330]
    curves:
      - {label: "alpha 0°", motion: static, alpha_deg: 0}
      - {label: "alpha 30°", motion: static, alpha_deg: 30}
      - {label: "alpha 45°", motion: static, alpha_deg: 45}
  - name: straight_alpha30_single
    kind: polar
    title: "Straight 1.0 m/s² to 1 m/s, alpha 30°, single pendulum"
    pendulum: single
    max_kg: 10
    sweep_deg: [0, 30, 60, 90, 120, 150, 180, 210, 240, 270, 300, 330]
    curves:
      - {label: "static", motion: static, alpha_deg: 30}
      - {label: "bang-coast-bang 1.0 m/s², 1 m/s", motion: straight, accel: 1.0, speed: 1.0, alpha_deg: 30}
  - name: straight_alpha45_single
    kind: polar
    title: "Straight 1.0 m/s² to 1 m/s, alpha 45°, single pendulum"
    pendulum: single
    max_kg: 10
    sweep_deg: [0, 30, 60, 90, 120, 150, 180, 210, 240, 270, 300, 330]
    curves:
      - {label: "static", motion: static, alpha_deg: 45}
      - {label: "bang-coast-bang 1.0 m/s², 1 m/s", motion: straight, accel: 1.0, speed: 1.0, alpha_deg: 45}
  - name: circular_alpha45_single
    kind: polar
    title: "Circular path at gamma_max, alpha 45°, single pendulum"
    pendulum: single
    max_kg: 15
    sweep_deg: [0, 30, 60, 90, 120, 150, 180, 210, 240, 270, 300, 330]
    curves:
      - {label: "1 m/s", motion: circular, speed: 1.0, alpha_deg: 45}
      - {label: "2 m/s", motion: circular, speed: 2.0, alpha_deg: 45}
      - {label: "3 m/s", motion: circular, speed: 3.0, alpha_deg: 45}
  - name: slew_single
    kind: alpha
    title: "Slewing one turn from beta 0°, single pendulum (prediction: worst of 0/90/270°)"
    pendulum: single
    max_kg: 10
    sweep_deg: [0, 10, 20, 30, 40, 50, 60, 70, 80]
    curves:
      - {label: "0.5 rad/s² to 0.73 rad/s", motion: slew, accel: 0.5, rate: 0.73, beta_deg: 0}
      - {label: "0.75 rad/s² to 1.09 rad/s", motion: slew, accel: 0.75, rate: 1.09, beta_deg: 0}
  - name: luff_single
    kind: alpha
    title: "Luffing down from 90° to alpha, beta 90°, single pendulum"
    pendulum: single
    max_kg: 10
    sweep_deg: [0, 10, 20, 30, 40, 50, 60, 70, 80]
    curves:
      - {label: "-0.05 rad/s² to -0.59 rad/s", motion: luff, accel: 0.05, rate: 0.59, beta_deg: 90}
      - {label: "-0.25 rad/s² to -0.59 rad/s", motion: luff, accel: 0.25, rate: 0.59, beta_deg: 90}
      - {label: "-0.5 rad/s² to -0.59 rad/s", motion: luff, accel: 0.5, rate: 0.59, beta_deg: 90}
  - name: static_double
    kind: polar
    title: "Static, double pendulum"
    pendulum: double
    max_kg: 15
    sweep_deg: [0, 30, 60, 90, 120, 150, 180, 210, 240, 270, 300, 330]
    curves:
      - {label: "alpha 0°", motion: static, alpha_deg: 0}
      - {label: "alpha 30°", motion: static, alpha_deg: 30}
      - {label: "alpha 45°", motion: static, alpha_deg: 45}
  - name: straight_alpha30_double
    kind: polar
    title: "Straight 1.0 m/s² to 1 m/s, alpha 30°, double pendulum"
    pendulum: double
    max_kg: 10
    sweep_deg: [0, 30, 60, 90, 120, 150, 180, 210, 240, 270, 300, 330]
    curves:
      - {label: "static", motion: static, alpha_deg: 30}
      - {label: "bang-coast-bang 1.0 m/s², 1 m/s", motion: straight, accel: 1.0, speed: 1.0, alpha_deg: 30}
  - name: straight_alpha45_double
    kind: polar
    title: "Straight 1.0 m/s² to 1 m/s, alpha 45°, double pendulum"
    pendulum: double
    max_kg: 10
    sweep_deg: [0, 30, 60, 90, 120, 150, 180, 210, 240, 270, 300, 330]
    curves:
      - {label: "static", motion: static, alpha_deg: 45}
      - {label: "bang-coast-bang 1.0 m/s², 1 m/s", motion: straight, accel: 1.0, speed: 1.0, alpha_deg: 45}
  - name: circular_alpha45_double
    kind: polar
    title: "Circular path at gamma_max, alpha 45°, double pendulum"
    pendulum: double
    max_kg: 15
    sweep_deg: [0, 30, 60, 90, 120, 150, 180, 210, 240, 270, 300, 330]
    curves:
      - {label: "1 m/s", motion: circular, speed: 1.0, alpha_deg: 45}
      - {label: "2 m/s", motion: circular, speed: 2.0, alpha_deg: 45}
      - {label: "3 m/s", motion: circular, speed: 3.0, alpha_deg: 45}
  - name: slew_double
    kind: alpha
    title: "Slewing one turn from beta 0°, double pendulum (prediction: worst of 0/90/270°)"
    pendulum: double
    max_kg: 10
    sweep_deg: [0, 10, 20, 30, 40, 50, 60, 70, 80]
    curves:
      - {label: "0.5 rad/s² to 0.73 rad/s", motion: slew, accel: 0.5, rate: 0.73, beta_deg: 0}
      - {label: "0.75 rad/s² to 1.09 rad/s", motion: slew, accel: 0.75, rate: 1.09, beta_deg: 0}
  - name: luff_double
    kind: alpha
    title: "Luffing down from 90° to alpha, beta 90°, double pendulum"
    pendulum: double
    max_kg: 10
    sweep_deg: [0, 10, 20, 30, 40, 50, 60, 70, 80]
    curves:
      - {label: "-0.05 rad/s² to -0.59 rad/s", motion: luff, accel: 0.05, rate: 0.59, beta_deg: 90}
      - {label: "-0.25 rad/s² to -0.59 rad/s", motion: luff, accel: 0.25, rate: 0.59, beta_deg: 90}
      - {label: "-0.5 rad/s² to -0.59 rad/s", motion: luff, accel: 0.5, rate: 0.59, beta_deg: 90}
