# The thesis's random intermittent loss of motor 3 (6.6.2, Fig. 6.22), flown 100 times.
# The default scenario (the chapter-6 switched scheme on the detector's decisions, the
# Fig. 6.19 heave profile, T_D = 100 ms) with its six fixed outages replaced by a seeded
# random schedule drawn like them: over 20-120 s, faulty periods of 10.8 s on average and
# healthy ones of 7.0 s (the means of Fig. 6.19's 19, 15, 10, 12, 3, 6 s outages and the
# 6, 15, 7, 3, 4 s between them), none shorter than 3 s (the shortest there; T_a* of
# ch6_ilom_inner is below it) except the last, which the end of the schedule at 120 s may
# cut short (IntermittentSchedule.random). Each seed draws both the schedule and the noise.
name: thesis_random_ilom
description: "random intermittent loss of motor 3 (Fig. 6.22), chapter-6 switched recovery, 100 seeds"
base: default
set:
  faults:
    - type: loss_of_motor
      motor: 3
      random: {seed: 1, start: 20.0, end: 120.0, mean_on: 10.8, mean_off: 7.0, min_dwell: 3.0}
axes:
  - name: seed
    keys:                       # the schedule's seed and the sensor noise's
      - faults[0].random.seed
      - seed
    range: {start: 1, stop: 101, step: 1}
