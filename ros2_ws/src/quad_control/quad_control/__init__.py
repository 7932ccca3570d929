"""quad_control: controllers of quadft and the offline synthesis of their gains.

- :mod:`quad_control.synthesis` (never imports rclpy): linear models derived from
  the plant code, H-infinity / H2 designs of seed chapters 5-7, switching
  certificates, gain files.
- The controller cores and their ROS 2 nodes land with the closed-loop issue.
"""
