"""Nominal and fault-tolerant quadcopter controllers for quadft.

This package is not built yet: it exists so that the ROS 2 workspace and the
virtual environment bootstrapped by ``./quad`` install cleanly. The
controllers and their ROS 2 nodes land with later issues.
"""
