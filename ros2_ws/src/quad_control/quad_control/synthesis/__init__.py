"""Offline synthesis of every controller gain (seed chapters 5-7); no rclpy import.

Each design is a function returning a :class:`quad_control.gains.design.Design`,
written to one YAML gain file by :mod:`quad_control.gains.gainfile`. This is the
offline side (the LMI and H-infinity solvers, imported lazily); what a flight needs to
load and re-check those files is :mod:`quad_control.gains`, which imports no solver.
"""
