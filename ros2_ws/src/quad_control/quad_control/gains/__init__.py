"""The runtime's gains: what a flight reads, checks and flies; no solver, no rclpy.

- :mod:`~quad_control.gains.design`: the gain-file model (:class:`~quad_control.gains.design.StateSpace`,
  :class:`~quad_control.gains.design.Design`, :class:`~quad_control.gains.design.DesignKind`).
- :mod:`~quad_control.gains.gainfile`: the sealed YAML format, its writer and its loader (which
  re-checks everything an edit would break).
- :mod:`~quad_control.gains.models`: the plant's linear design models (from quad_sim's plant code) a
  gain file names and the loader rebuilds.
- :mod:`~quad_control.gains.discretisation`: the discrete controllers as flown, and their re-derivation on load.
- :mod:`~quad_control.gains.registry`: every design by name, with its load-time check (and, by name
  only, its offline build function).
- :mod:`~quad_control.gains.catalogue`: designs by name, the gain-file directory, the per-motor sets.
- :mod:`~quad_control.gains.switching_certificates`: the dwell-time and average-dwell-time
  certificates of seed section 6.4 as values, and their numpy re-checks.
- :mod:`~quad_control.gains.matrix_checks`: the numpy predicates every certificate check uses.

Offline, :mod:`quad_control.synthesis` solves for the gains (cvxpy, Clarabel, python-control,
SLICOT: the optional ``synthesis`` extra) and writes them with :mod:`~quad_control.gains.gainfile`;
nothing here imports a solver (``tests/test_runtime_without_solvers.py``).
"""
