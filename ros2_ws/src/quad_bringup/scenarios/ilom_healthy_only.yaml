# Comparison for the default scenario: the same intermittent loss of motor 3 with the
# healthy-mode controller only (no switching). Expected: the vehicle is lost soon after 20 s.
name: ilom_healthy_only
description: intermittent loss of motor 3, healthy-mode controller only (comparison)
duration_s: 40.0
seed: 1
controller: healthy_only
inner_design: ch6_ilom_inner
reference: [[0, 0, 0, 0], [10, 0, 0, 0.5], [30, 0, 0, 0]]
faults:
  - type: loss_of_motor
    motor: 3
    intervals: [[20, 39]]
