# Thesis 7.6 (Figs. 7.10-7.18): time-varying loss of effectiveness of motor 3, no fault detector, the thesis's
# sensor noise. Readings (docs/fidelity.md): Fig. 7.10 is not printed; 7.6 names LOE 0.4 at t = 10 s, LOE 0.1 at
# t = 32 s and LOE 0.5 at t = 40 s: read as steps, fault-free again from 25 s (0.1 at 32 s is called a new small
# fault) and 0.5 (the degraded vertex) held to the end. Fig. 7.11(a)'s heave demand is not printed: +0.5 m/s from
# 2 s, -0.5 m/s from 17 s, +0.5 m/s from 28 s, hover from 46 s, so every fault step (10, 25, 32, 40 s) meets a
# non-zero demand held for at least 4 s (a heave loss in per cent of the demand needs one).
# Outer loop: ch7_outer_pi, the chapter-6 PI procedure (6.3.3) placed for the chapter-7 inner loops (7.5), 2.8 rad/s
# (the chapter-6 loop, 0.7 rad/s, took 3-5 s to make up the lift a loss of effectiveness takes; quad_control/designs.yaml).
name: thesis_loe_hinf_relaxed
description: "LOE, switched H-inf state feedback, relaxed min-switching (7.28) (Figs. 7.14, 7.15)"
duration_s: 50.0
seed: 1
controller: min_switching
inner_design: ch7_switched_hinf_relaxed
reference: [[0, 0, 0, 0], [2, 0, 0, 0.5], [17, 0, 0, -0.5], [28, 0, 0, 0.5], [46, 0, 0, 0]]
faults:
  - type: loss_of_effectiveness
    motor: 3
    profile:
      points: [[0, 1.0], [10, 1.0], [10, 0.6], [25, 0.6], [25, 1.0], [32, 1.0], [32, 0.9], [40, 0.9], [40, 0.5]]
controller_options:
  outer_design: ch7_outer_pi
