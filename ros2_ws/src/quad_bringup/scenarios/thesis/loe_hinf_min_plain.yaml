# Thesis 7.6, Figs. 7.15-7.16: the min-switching flight of loe_hinf_min.yaml with the plain rule (7.12), no
# hysteresis band. It is the reference the thesis compares the relaxed rule with ("the relaxed rule significantly
# reduces the chattering", docs/fidelity.md); the plain rule chatters on the seed's sensor noise, which is why
# loe_hinf_min.yaml flies the certified band. Same fault, demand, seed and outer loop as loe_hinf_min.yaml.
name: thesis_loe_hinf_min_plain
description: "LOE, switched H-inf state feedback, plain min-switching (7.12), no hysteresis: the relaxed rule's reference (Fig. 7.15)"
duration_s: 50.0
seed: 1
controller: min_switching
inner_design: ch7_switched_hinf_min
reference: [[0, 0, 0, 0], [2, 0, 0, 0.5], [17, 0, 0, -0.5], [28, 0, 0, 0.5], [46, 0, 0, 0]]
faults:
  - type: loss_of_effectiveness
    motor: 3
    profile:
      points: [[0, 1.0], [10, 1.0], [10, 0.6], [25, 0.6], [25, 1.0], [32, 1.0], [32, 0.9], [40, 0.9], [40, 0.5]]
controller_options:
  outer_design: ch7_outer_pi
