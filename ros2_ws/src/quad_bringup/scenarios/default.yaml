# Default scenario of `./quad run`: the seed's intermittent loss of motor 3 (6.6.2,
# Fig. 6.19) flown by the chapter-6 switched scheme on the detector's decisions.
# Motor 3 is off during 20-39, 45-60, 75-85, 92-104, 107-110 and 114-120 s; the
# heave-velocity profile approximates Fig. 6.19 (the text gives no levels: climb,
# hover and descend at 0 / +-0.5 m/s with every level spanning fault switches).
name: ilom_switched
description: intermittent loss of motor 3 (seed Fig. 6.19), switched recovery with the detector
duration_s: 125.0
seed: 1
mode: lockstep
control_rate_hz: 250
physics_rate_hz: 1000
controller: switched
inner_design: ch6_ilom_inner
reinitialise: true
reference: [[0, 0, 0, 0], [10, 0, 0, 0.5], [30, 0, 0, 0], [50, 0, 0, -0.5], [70, 0, 0, 0], [90, 0, 0, 0.5], [105, 0, 0, 0]]
# Detector (seed T_D = 100 ms for ILOM): a fault is published 20 ms after the residual
# rule decides (~36-40 ms after the motor stops), so the controller switches 56-60 ms after
# the onset; a recovery is published as soon as it is decided, 72-80 ms after the motor
# restarts. The return is seen that fast because the faulty controller keeps commanding
# the lost motor the hover force m g / 4 (lost_motor_probe_n ~ 1.15 N: what the healthy
# controller will ask of it again), so the residual of a restarting rotor grows with its
# spin-up at once; with a 0.3 N probe the returns took 120-156 ms, past the T_D = 0.1 s
# the ADT certificate of ch6_ilom_inner assumes (6 violations). Both now stay within it.
detector: {decision_delay_s: 0.02, recovery_delay_s: 0.0, clear_persistence_s: 0.004}
controller_options: {lost_motor_probe_n: 1.15}
faults:
  - type: loss_of_motor
    motor: 3
    intervals: [[20, 39], [45, 60], [75, 85], [92, 104], [107, 110], [114, 120]]
