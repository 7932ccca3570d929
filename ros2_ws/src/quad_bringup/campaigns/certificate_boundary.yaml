# The empirical switching-rate boundary of each design against its certificate: motor 3
# fails and recovers periodically (a random schedule whose mean periods equal its minimum
# dwell is periodic: every healthy and every faulty period lasts exactly `dwell`) from 5 s
# to 65 s of a 70 s hover, for dwells from 0.1 s to 16 s, two noise seeds each.
# The report compares the shortest dwell at which the faults are still recovered with the
# design's certified average dwell time T_a* and dwell time T_d (gain files, chapter 6).
name: certificate_boundary
description: "periodic intermittent fault of motor 3, dwell sweep per design"
base: default
set:
  duration_s: 70.0
  reference: [[0, 0, 0, 0]]
  faults:
    - type: loss_of_motor
      motor: 3
      random: {seed: 1, start: 5.0, end: 65.0, mean_on: 1.0, mean_off: 1.0, min_dwell: 1.0}
axes:
  - name: design
    points:
      - label: ch6_ilom_inner       # lost motor, switched on the detector (T_D = 100 ms)
        set: {controller: switched, inner_design: ch6_ilom_inner}
      - label: ch6_iloc_inner       # motor stuck at the hover force, switched on the detector (T_D = 500 ms)
        set: {controller: switched, inner_design: ch6_iloc_inner, faults.0.type: loss_of_control, faults.0.force: 1.14777, detector: {decision_delay_s: 0.5}}
      - label: ch7_switched_hinf_min   # lost motor, min-switching state feedback, no detector
        set: {controller: min_switching, inner_design: ch7_switched_hinf_min, detector: null}
  - name: dwell
    keys:
      - faults[0].random.min_dwell
      - faults[0].random.mean_on
      - faults[0].random.mean_off
    values: [0.1, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 5.0, 8.0, 12.0, 16.0]
  - name: seed
    key: seed
    values: [1, 2]
