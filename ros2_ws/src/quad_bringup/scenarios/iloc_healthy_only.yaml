# Seed 6.6.1: loss of control of motor 3 from t = 5 s (stuck at the hover force m g / 4;
# the seed's random LOC profile of Fig. 6.13 is not printed), detection delay T_D = 500 ms,
# heave-velocity profile approximating Fig. 6.14 (climb at 0.5 m/s over 5-15 s, hover,
# descend at -0.5 m/s from 30 s; FIG_6_14_HEAVE in quad_bringup/test/test_flight_ch6.py).
name: iloc_healthy_only
description: "loss of control of motor 3 from 5 s, healthy-mode controller only (comparison; seed: the vehicle is lost, x-velocity reaching -11 m/s)"
duration_s: 40.0
seed: 1
controller: healthy_only
inner_design: ch6_iloc_inner
reinitialise: true
reference: [[0, 0, 0, 0], [5, 0, 0, 0.5], [15, 0, 0, 0], [30, 0, 0, -0.5]]
faults:
  - type: loss_of_control
    motor: 3
    force: 1.14777  # m g / 4 (Table 4.1)
    intervals: [[5, 1.0e9]]
