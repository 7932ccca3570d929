# Thesis 6.6.1 (Figs. 6.13-6.18): intermittent loss of control of motor 3 from t = 5 s, T_D = 500 ms, the
# thesis's sensor noise. Readings (docs/fidelity.md): the LOC profile of Fig. 6.13 is not printed: motor 3 stuck
# at its hover force m g / 4 (B_g2 = B_g1 lambda_f with k_3 = 0: its deviation is zero) over 5-21, 24-28 and
# 31-40 s (the text has the fault acting through the climb, 5-16 s, and the landing from 30 s; gaps of 3 s; an
# average dwell of 7 s, above T_a*); the heave demand of Fig. 6.14: climb at 0.5 m/s over 5-15 s, hover, land
# at -0.5 m/s from 30 s.
name: thesis_iloc_no_reinit
description: "ILOC, switched recovery without (6.61) on the ideal FDD (T_D = 0.5 s) (comparison)"
duration_s: 40.0
seed: 1
controller: switched
inner_design: ch6_iloc_inner
reinitialise: false
reference: [[0, 0, 0, 0], [5, 0, 0, 0.5], [15, 0, 0, 0], [30, 0, 0, -0.5]]
ideal_detector_delay_s: 0.5
faults:
  - type: loss_of_control
    motor: 3
    force: 1.14777  # m g / 4 (Table 4.1)
    intervals: [[5, 21], [24, 28], [31, 1.0e9]]
