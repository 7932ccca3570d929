"""quad_fdd: actuator fault detection and diagnosis (seed Remarks 2 and 3).

- :mod:`quad_fdd.observer`: observer with rotor-force and input-fault states,
  nonlinear prediction, Kalman-designed constant gain; residual = estimated
  input fault per motor [N].
- :mod:`quad_fdd.detector`: threshold + persistence decisions with hysteresis,
  Remark 3's yaw-rate recovery rule, a decision delay T_D, and a stuck motor held
  faulty while its demand cannot reveal a recovery.
- :mod:`quad_fdd.observer_kernel`, :mod:`quad_fdd.detector_kernel`: the observer's
  arithmetic and the decisions compiled with Numba, bit for bit the readable forms.
- :mod:`quad_fdd.pipeline`: the per-sample logic (pair sensor reading and command by
  stamp, correct, decide, predict), shared by the node and ``quad replay --through fdd``.

All are pure (no rclpy); :mod:`quad_fdd.node` is the thin ROS 2 node over them.
"""
