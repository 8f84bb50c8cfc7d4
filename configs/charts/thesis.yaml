# Load charts of the analytic model for the lab crane (results/charts/).
# Regenerate: crane-gym charts --config configs/charts/thesis.yaml --out-dir results/charts
# kind polar: max payload over slew angle beta at each curve's alpha_deg.
# kind alpha: max payload over luff angle alpha at each curve's beta_deg ("worst": the
# smallest over beta = 0, 90, 270 deg, the thesis's conservative slewing prediction).
charts:
  - name: static_single
    kind: polar
    title: "Static load chart, single pendulum"
    pendulum: single
    max_kg: 15
    curves:
      - {label: "alpha 0°", motion: static, alpha_deg: 0}
      - {label: "alpha 30°", motion: static, alpha_deg: 30}
      - {label: "alpha 45°", motion: static, alpha_deg: 45}

  - name: static_double
    kind: polar
    title: "Static load chart, double pendulum (hook 1 kg)"
    pendulum: double
    max_kg: 15
    curves:
      - {label: "alpha 0°", motion: static, alpha_deg: 0}
      - {label: "alpha 30°", motion: static, alpha_deg: 30}
      - {label: "alpha 45°", motion: static, alpha_deg: 45}

  - name: straight_alpha30
    kind: polar
    title: "Straight base motion 1.0 m/s², alpha 30°"
    max_kg: 10
    curves:
      - {label: "static", motion: static, alpha_deg: 30}
      - {label: "bang-coast-bang 1.0 m/s²", motion: straight, accel: 1.0, alpha_deg: 30}

  - name: straight_alpha45
    kind: polar
    title: "Straight base motion 1.0 m/s², alpha 45°"
    max_kg: 10
    curves:
      - {label: "static", motion: static, alpha_deg: 45}
      - {label: "bang-coast-bang 1.0 m/s²", motion: straight, accel: 1.0, alpha_deg: 45}

  - name: circular_alpha45
    kind: polar
    title: "Circular path, left turn at gamma_max, alpha 45°"
    max_kg: 15
    curves:
      - {label: "static", motion: static, alpha_deg: 45}
      - {label: "1 m/s", motion: circular, speed: 1.0, alpha_deg: 45}
      - {label: "2 m/s", motion: circular, speed: 2.0, alpha_deg: 45}
      - {label: "3 m/s", motion: circular, speed: 3.0, alpha_deg: 45}

  - name: slew
    kind: alpha
    title: "Slewing, worst of beta 0/90/270°"
    max_kg: 10
    curves:
      - {label: "static", motion: static, beta_deg: worst}
      - {label: "0.5 rad/s² to 0.73 rad/s", motion: slew, rate: 0.73, beta_deg: worst}
      - {label: "0.75 rad/s² to 1.09 rad/s", motion: slew, rate: 1.09, beta_deg: worst}

  - name: luff
    kind: alpha
    title: "Luffing down from 90°, worst of beta 0/90/270°"
    max_kg: 10
    curves:
      - {label: "static", motion: static, beta_deg: worst}
      # The thesis's estimate [3.30] depends on the rate only: the three accelerations
      # (-0.05, -0.25, -0.5 rad/s² up to -0.59 rad/s) give one and the same curve.
      - {label: "-0.05, -0.25 or -0.5 rad/s² to -0.59 rad/s", motion: luff, rate: 0.59, beta_deg: worst}
