# crane-gym shield-eval-all --config configs/shield/eval_pushes_double.yaml --out-dir results/shield/pushes_double
# The double-pendulum stress cells of eval.yaml (random, aggressive, bang-coast-bang at
# full limits; its first 50 seeds) behind the shield with its held pushes (``pushes``,
# on by default since this config; results/shield/README.md). The double agent:
# eval_pushes_double_agents.yaml.
policies: [random, aggressive, bang-coast-bang]
pendulums: [double]
episodes: 50            # per cell and arm (the time a session had)
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100000            # eval.yaml's seeds
threshold_n: 20.0       # the default buffer
backups: [brake_half, brake_full]  # the default when this ran, before the quarter brake joined it
