# Thesis 6.6.2 (Figs. 6.19-6.24): intermittent loss of motor 3, off during 20-39, 45-60, 75-85, 92-104,
# 107-110 and 114-120 s (printed; Fig. 6.22 is this profile), T_D = 100 ms, the thesis's sensor noise.
# Readings (docs/fidelity.md): the heave demand of Fig. 6.19 is not printed: levels of 0 / +-0.5 m/s (the
# magnitude 6.6.1 gives), each spanning fault switches and none changing within 3 s after one (climb over the
# loss at 20 s and over 92 s, hover over 39/45, 75/85 and 104-120 s, descent over the return at 60 s).
# Detector: the residual detector publishing a loss as soon as it decides (persistence 8 ms: ~25-30 ms, the
# thesis's Fig. 6.22 zoom shows 40 ms) and a return as soon as it decides.
name: thesis_ilom_switched
description: "ILOM, chapter-6 switched recovery with the re-initialisation (6.61) (Figs. 6.19b-6.24)"
duration_s: 125.0
seed: 1
controller: switched
inner_design: ch6_ilom_inner
reinitialise: true
reference: [[0, 0, 0, 0], [10, 0, 0, 0.5], [30, 0, 0, 0], [50, 0, 0, -0.5], [70, 0, 0, 0], [89, 0, 0, 0.5], [100, 0, 0, 0]]
detector: {persistence_s: 0.008, decision_delay_s: 0.0, recovery_delay_s: 0.0, clear_persistence_s: 0.004}
faults:
  - type: loss_of_motor
    motor: 3
    intervals: [[20, 39], [45, 60], [75, 85], [92, 104], [107, 110], [114, 120]]
