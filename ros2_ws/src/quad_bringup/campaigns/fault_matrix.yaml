# The fault-space matrix of issue 13: motor 1-4 x fault family x scheme, one seed (a lockstep
# flight is deterministic). The short families fly 20 s: a heave step at 2 s, the fault
# from 4 s; the thesis ILOM schedule keeps the default scenario's faults and flies to 44.5 s
# (motor lost at 20 s, back at 39 s, 5.5 s to settle before the schedule's next loss).
# Families: ilom = the default scenario's intermittent loss (Fig. 6.19); loc_* = the motor
# intermittently stuck (4-9 s and 13-17 s) at 0.3, 1.0 and 1.8 m g / 4 (m g / 4 = 1.14777 N,
# Table 4.1), T_D = 500 ms as in 6.6.1; loe_* = its effectiveness lost by 30, 50 and 80 %
# (k = 0.7, 0.5, 0.2) over 4-14 s; two_opposite = the motor and its opposite lost together
# over 4-14 s (rows 1 and 3 lose the same pair, as do 2 and 4). Schemes: ch6 = the chapter-6
# switched H-inf controllers on the detector (its ILOM design for a lost or weakened motor, its
# ILOC design for a stuck one), named without a motor suffix: the controller loads every
# motor's gain set (ch6_ilom_inner_m1, ...) and flies the isolated motor's, which a pair of
# lost motors needs (a suffixed design has one motor's gains, and the scenario check refuses
# the other motor of the pair); ch7 = the chapter-7 min-switching state feedback (7.12), no
# detector, so the design of the row's motor (ch7_switched_hinf_min_m1, ...). The ILOM and
# two_opposite cells keep the default scenario's detector and controller options (tuned for
# a lost motor: its lost_motor_probe_n); the LOC and LOE cells fly the node defaults
# (controller_options: null), LOE with the default scenario's detector. The test of this matrix: quad_bringup/test/test_fault_matrix.py; its table:
# quad_control/README.md (quad_bringup.fault_matrix).
name: fault_matrix
description: "issue 13's matrix: motor x {ILOM, intermittent LOC, LOE, two opposite lost} x scheme"
base: default
set:
  duration_s: 20.0
  reference: [[0, 0, 0, 0], [2, 0, 0, 0.3], [8, 0, 0, 0]]
axes:
  - name: fault
    points:
      - label: ilom                 # the default scenario's faults and reference, to 44.5 s
        set: {duration_s: 44.5, reference: [[0, 0, 0, 0], [10, 0, 0, 0.5], [30, 0, 0, 0]]}
        vars: {ch6: ilom}
      - label: loc_0.3
        set: {faults: [{type: loss_of_control, motor: 3, force: 0.344331, intervals: [[4.0, 9.0], [13.0, 17.0]]}], detector: {decision_delay_s: 0.5}, controller_options: null}
        vars: {ch6: iloc}
      - label: loc_1.0
        set: {faults: [{type: loss_of_control, motor: 3, force: 1.14777, intervals: [[4.0, 9.0], [13.0, 17.0]]}], detector: {decision_delay_s: 0.5}, controller_options: null}
        vars: {ch6: iloc}
      - label: loc_1.8
        set: {faults: [{type: loss_of_control, motor: 3, force: 2.065986, intervals: [[4.0, 9.0], [13.0, 17.0]]}], detector: {decision_delay_s: 0.5}, controller_options: null}
        vars: {ch6: iloc}
      - label: loe_30
        set: {faults: [{type: loss_of_effectiveness, motor: 3, profile: {steps: {initial: 1.0, steps: [[4.0, 0.7], [14.0, 1.0]]}}}], controller_options: null}
        vars: {ch6: ilom}
      - label: loe_50
        set: {faults: [{type: loss_of_effectiveness, motor: 3, profile: {steps: {initial: 1.0, steps: [[4.0, 0.5], [14.0, 1.0]]}}}], controller_options: null}
        vars: {ch6: ilom}
      - label: loe_80
        set: {faults: [{type: loss_of_effectiveness, motor: 3, profile: {steps: {initial: 1.0, steps: [[4.0, 0.2], [14.0, 1.0]]}}}], controller_options: null}
        vars: {ch6: ilom}
      - label: two_opposite
        set:
          faults:
            - {type: loss_of_motor, motor: 3, intervals: [[4.0, 14.0]]}
            - {type: loss_of_motor, motor: {template: "{motor[opposite]}", as: int}, intervals: [[4.0, 14.0]]}
        vars: {ch6: ilom}
  - name: motor
    points:
      - {label: 1, set: {faults.0.motor: 1}, vars: {suffix: _m1, opposite: 3}}
      - {label: 2, set: {faults.0.motor: 2}, vars: {suffix: _m2, opposite: 4}}
      - {label: 3, set: {faults.0.motor: 3}, vars: {suffix: "", opposite: 1}}
      - {label: 4, set: {faults.0.motor: 4}, vars: {suffix: _m4, opposite: 2}}
  - name: scheme
    points:
      - label: ch6_switched
        set:
          controller: switched
          inner_design: {template: "ch6_{fault[ch6]}_inner"}   # every motor's gain set: the isolated motor's flies
          fallback_design: {template: "ch7_switched_hinf_relaxed{motor[suffix]}"}
      - label: ch7_min_switching
        set:
          controller: min_switching
          inner_design: {template: "ch7_switched_hinf_min{motor[suffix]}"}
          controller_options.monitor_detector: true        # the detector flies beside it, for the unrecoverable verdict only
          detector: {}                                     # the node's defaults (the loop reads no decision: no T_D to model)
