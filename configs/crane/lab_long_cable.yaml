# The lab crane (lab.yaml) with every cable segment 20% longer: the out-of-distribution
# regime of the evaluation (configs/eval/grid.yaml), where the controllers, planned and
# trained for lab.yaml, meet slower swing modes. SI units.
# Load with CraneParams.from_yaml("configs/crane/lab.yaml"); unknown keys are rejected.
m_c: 24.9        # cart mass [kg]
m_b: 8.0         # boom mass [kg]
l_c: 1.10        # wheel base [m]
b_c: 0.70        # track [m]
l_a: 0.30        # slew axis ahead of the cart centre [m]
l_a2: 0.28       # boom foot from the slew axis [m]
h: 0.14          # boom foot above the cart centre [m]
l_b: 1.70        # boom length [m]
l_bcom: 0.80     # boom centre of mass from the boom foot [m]
l_com: 0.12      # cart centre of mass ahead of the cart centre [m]
b_com: 0.0       # cart centre of mass left of the cart centre [m]
r: 0.14          # wheel radius [m]
l: 1.2           # cable length, tip to payload (double: l1 + l2) [m]: 20% longer than lab.yaml
pendulum: single # single | double
m1: 1.0          # hook mass, double pendulum [kg]
l1: 0.6          # tip to hook, double pendulum [m]: 20% longer than lab.yaml
stiff: 250000.0  # tyre spring per wheel [N/m]
damp: 1000.0     # tyre damper per wheel [N s/m]
gamma_max: 0.35  # maximum steering angle [rad]
g: 9.81          # [m/s^2]
