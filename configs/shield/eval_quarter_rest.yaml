# crane-gym shield-eval-all --config configs/shield/eval_quarter_rest.yaml --out-dir results/shield/quarter_rest
# A gentler backup (issue 13): today's shield with braking at a quarter of the limits
# added to its backups, on the stress cells (random, aggressive, bang-coast-bang at full
# limits; heavy payloads, default starts) of both pendulums, seeds 100100-100199 (at the
# default backups: pushes_rest_a/, pushes_rest_b/, pushes_double_rest/).
policies: [random, aggressive, bang-coast-bang]
pendulums: [single, double]
episodes: 100           # per cell and arm
payload_mass: [1.5, 2.5]  # kg: the heavy half of the default range, default starts
seed: 100100
threshold_n: 20.0       # the default buffer
backups: [brake_quarter, brake_half, brake_full]
