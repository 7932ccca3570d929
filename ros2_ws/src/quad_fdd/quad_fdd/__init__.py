"""Actuator fault detection and diagnosis (FDD) for quadft.

This package is not built yet: it exists so that the ROS 2 workspace and the
virtual environment bootstrapped by ``./quad`` install cleanly. The fault
detector and its ROS 2 node land with later issues.
"""
