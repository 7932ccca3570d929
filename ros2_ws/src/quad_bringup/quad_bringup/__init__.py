"""Bring-up of quadft scenarios and the ``quad`` command-line interface.

This package ties the simulator, fault detection and control packages
together: it hosts the ``quad`` CLI (:mod:`quad_bringup.cli`), which runs a
scenario or the test suite, and the scenario files shipped under
``share/quad_bringup/scenarios``.
"""
