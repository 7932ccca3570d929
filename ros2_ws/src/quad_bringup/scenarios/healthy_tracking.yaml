# Healthy velocity tracking: no fault; the switched scheme with its detector must track
# steps in every axis and never switch (no false alarm under the seed's sensor noise).
name: healthy_tracking
description: fault-free velocity steps in x, y and z, switched scheme with the detector
duration_s: 50.0
seed: 2
controller: switched
inner_design: ch6_ilom_inner
# Levels last 10-12 s: the outer PI (ch6_outer_pi) settles a 0.5 m/s step in about 10 s.
reference: [[0, 0, 0, 0], [2, 0.5, 0, 0], [14, 0, -0.5, 0], [26, 0, 0, 0.5], [36, 0, 0, -0.5], [46, 0, 0, 0]]
