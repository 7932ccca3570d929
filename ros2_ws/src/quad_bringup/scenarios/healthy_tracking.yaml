# Healthy velocity tracking: no fault; the switched scheme with its detector must track
# steps in every axis and never switch (no false alarm under the seed's sensor noise).
name: healthy_tracking
description: fault-free velocity steps in x, y and z, switched scheme with the detector
duration_s: 30.0
seed: 2
controller: switched
inner_design: ch6_ilom_inner
reference: [[0, 0, 0, 0], [2, 0.5, 0, 0], [8, 0, 0, 0], [10, 0, -0.5, 0], [16, 0, 0, 0], [18, 0, 0, 0.5], [22, 0, 0, -0.5], [26, 0, 0, 0]]
