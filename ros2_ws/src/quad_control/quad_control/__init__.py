"""quad_control: controllers of quadft and the offline synthesis of their gains.

- :mod:`quad_control.synthesis` (never imports rclpy): linear models derived from
  the plant code, H-infinity / H2 designs of seed chapters 5-7, switching
  certificates, gain files.
- Runtime cores (outer loop, chapter-6 inner loop, chapter-7 min-switching) and
  :mod:`quad_control.node`, the thin ROS 2 controller node over them.
"""
