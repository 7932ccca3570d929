"""quad_control: controllers of quadft and the offline synthesis of their gains.

- :mod:`quad_control.gains` (runtime, no solver): the gain-file model, format and
  loader, the linear design models derived from the plant code, the design registry,
  the discretisation and its re-check, designs by name, the switching certificates and
  their numpy re-checks.
- :mod:`quad_control.synthesis` (offline, never imports rclpy): the H-infinity / H2 /
  LMI designs of seed chapters 5-7 and `quad synth`.
- Runtime cores (outer loop, chapter-6 inner loop, chapter-7 min-switching) and
  :mod:`quad_control.node`, the thin ROS 2 controller node over them.
"""
