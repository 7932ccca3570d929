# Comparison for the default scenario, without re-initialisation: the seed's intermittent loss of motor 3 (6.6.2,
# Fig. 6.19) flown by the chapter-6 switched scheme on the detector's decisions.
# Motor 3 is off during 20-39, 45-60, 75-85, 92-104, 107-110 and 114-120 s; the
# heave-velocity profile approximates Fig. 6.19 (the text gives no levels: climb,
# hover and descend at 0 / +-0.5 m/s with every level spanning fault switches).
name: ilom_no_reinit
description: "intermittent loss of motor 3 (seed Fig. 6.19), switched recovery without the re-initialisation (6.61) (comparison)"
duration_s: 125.0
seed: 1
mode: lockstep
control_rate_hz: 250
physics_rate_hz: 1000
controller: switched
inner_design: ch6_ilom_inner
reinitialise: false
reference: [[0, 0, 0, 0], [10, 0, 0, 0.5], [30, 0, 0, 0], [50, 0, 0, -0.5], [70, 0, 0, 0], [90, 0, 0, 0.5], [105, 0, 0, 0]]
# Detector (seed T_D = 100 ms for ILOM): a fault is published 40 ms after the residual
# rule decides (which takes ~45-50 ms after the motor stops), so the controller switches
# ~90-95 ms after the onset; a recovery is published as soon as it is decided (one sample
# of confirmation, ~70-90 ms after the motor restarts: it has to spin up first). Both stay
# within the T_D = 0.1 s the ADT certificate of ch6_ilom_inner assumes.
detector: {decision_delay_s: 0.02, recovery_delay_s: 0.0, clear_persistence_s: 0.004}  # as default.yaml
controller_options: {lost_motor_probe_n: 1.15}
faults:
  - type: loss_of_motor
    motor: 3
    intervals: [[20, 39], [45, 60], [75, 85], [92, 104], [107, 110], [114, 120]]
