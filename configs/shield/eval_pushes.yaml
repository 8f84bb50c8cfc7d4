# crane-gym shield-eval-all --config configs/shield/eval_pushes.yaml --out-dir results/shield/pushes
# The single-pendulum stress cells of eval_swing.yaml (random, aggressive, bang-coast-bang
# at full limits; eval.yaml's first 100 seeds) behind the shield with its held pushes
# (``pushes``, on by default since this config; results/shield/README.md). The agents:
# eval_pushes_agents.yaml; the double pendulum: eval_pushes_double.yaml.
policies: [random, aggressive, bang-coast-bang]
pendulums: [single]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100000            # eval.yaml's seeds
threshold_n: 20.0       # the default buffer
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
