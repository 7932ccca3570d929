"""Offline synthesis of every controller gain (seed chapters 5-7); no rclpy import.

Each design is a function returning a :class:`quad_control.synthesis.design.Design`,
written to one YAML gain file by :mod:`quad_control.synthesis.gainfile`; designs are
loaded by name (and per faulty motor) through :mod:`quad_control.synthesis.catalogue`.
"""
