# Seed 7.6: time-varying loss of effectiveness of motor 3 shaped like Fig. 7.10 (LOE 0.4
# from 10 s, fault-free again at 25 s, LOE 0.1 from 32 s, LOE 0.5 from 40 s;
# FIG_7_10_EFFECTIVENESS in quad_bringup/test/test_flight_ch7.py) under the heave demand approximating
# Fig. 7.11(a) (FIG_7_11_HEAVE there). No fault detector runs.
# The rule is the plain (7.12), as printed, which chatters on the sensor noise (the reference of the relaxed
# rule's comparison, test_recovery.py); the thesis scenario thesis/loe_hinf_min.yaml flies it with the certified
# hysteresis band (controller_options: {ch7_switching_hysteresis: 1.1}, quad_control.min_switching).
name: loe_min_switching
description: "time-varying loss of effectiveness of motor 3 (Fig. 7.10), min-switching H-inf state feedback (7.12), no detector"
duration_s: 50.0
seed: 1
controller: min_switching
inner_design: ch7_switched_hinf_min
reference: [[0, 0, 0, 0], [5, 0, 0, 0.5], [15, 0, 0, 0], [20, 0, 0, -0.5], [28, 0, 0, 0], [36, 0, 0, 0.5], [44, 0, 0, 0]]
faults:
  - type: loss_of_effectiveness
    motor: 3
    profile:
      points: [[0, 1.0], [10, 1.0], [10, 0.6], [25, 0.6], [25, 1.0], [32, 1.0], [32, 0.9], [40, 0.9], [40, 0.5]]
