# Every motor x every fault family (with severities) x both fault-tolerant schemes, three
# noise seeds each. A 30 s flight: heave steps, the fault from 5 s to 20 s, then healthy.
# Schemes: ch6 = the chapter-6 switched H-inf controllers on the detector's decisions
# (its inner design for the fault's family and motor: ILOM for a lost motor, ILOC for a
# stuck one; it has no loss-of-effectiveness mode, so it flies its ILOM design there) and
# ch7 = the chapter-7 min-switching H-inf state feedback (7.12), which reads no detector.
# The LOC and LOE points fly the controller's node defaults (controller_options: null): the
# default scenario's options are tuned for a lost motor (its hover-force lost_motor_probe_n).
# Designs for motor 3 are <design>, for motors 1, 2, 4 <design>_m1/_m2/_m4: a motor without
# its gain file gives rows refused for missing gains (failing cells, never missing ones).
name: fault_space
description: "motor x fault family x severity x scheme (chapter 6 switched, chapter 7 min-switching)"
base: default
set:
  duration_s: 30.0
  reference: [[0, 0, 0, 0], [2, 0, 0, 0.5], [12, 0, 0, 0], [24, 0, 0, -0.5]]
axes:
  - name: fault
    points:
      - label: lom
        set: {faults: [{type: loss_of_motor, motor: 3, intervals: [[5.0, 20.0]]}]}
        vars: {ch6: ilom}
      - label: loc_hover            # stuck at the hover force m g / 4 (Table 4.1), T_D = 500 ms as in 6.6.1
        set: {faults: [{type: loss_of_control, motor: 3, force: 1.14777, intervals: [[5.0, 20.0]]}], detector: {decision_delay_s: 0.5}, controller_options: null}
        vars: {ch6: iloc}
      - label: loc_half_hover       # stuck at half of it
        set: {faults: [{type: loss_of_control, motor: 3, force: 0.573885, intervals: [[5.0, 20.0]]}], detector: {decision_delay_s: 0.5}, controller_options: null}
        vars: {ch6: iloc}
      - label: loe_50               # effectiveness 0.5 over 5-20 s
        set: {faults: [{type: loss_of_effectiveness, motor: 3, profile: {steps: {initial: 1.0, steps: [[5.0, 0.5], [20.0, 1.0]]}}}], controller_options: null}
        vars: {ch6: ilom}
      - label: loe_75               # effectiveness 0.25
        set: {faults: [{type: loss_of_effectiveness, motor: 3, profile: {steps: {initial: 1.0, steps: [[5.0, 0.25], [20.0, 1.0]]}}}], controller_options: null}
        vars: {ch6: ilom}
  - name: motor
    points:
      - {label: 1, set: {faults.0.motor: 1}, vars: {suffix: _m1}}
      - {label: 2, set: {faults.0.motor: 2}, vars: {suffix: _m2}}
      - {label: 3, set: {faults.0.motor: 3}, vars: {suffix: ""}}
      - {label: 4, set: {faults.0.motor: 4}, vars: {suffix: _m4}}
  - name: scheme
    points:
      - label: ch6_switched
        set:
          controller: switched
          inner_design: {template: "ch6_{fault[ch6]}_inner{motor[suffix]}"}
          fallback_design: {template: "ch7_switched_hinf_relaxed{motor[suffix]}"}
      - label: ch7_min_switching
        set:
          controller: min_switching
          inner_design: {template: "ch7_switched_hinf_min{motor[suffix]}"}
          detector: null
  - name: seed
    key: seed
    values: [1, 2, 3]
