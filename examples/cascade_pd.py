"""An example controller for quadft's graph: a cascaded PI velocity loop over a PID attitude loop.

It is not the thesis's controller (no fault tolerance, no gain file): it shows what a
controller of your own needs to fly through quadft's simulator, faults, recorder and
KPIs. Name it in a scenario::

    controller: external
    command_source: cascade_pd:make_controller     # this module must be importable (PYTHONPATH=examples)
    command_source_options: {velocity_gain: 1.2}

Per sample it gets the measured 12-state [phi theta psi p q r x y z vx vy vz] (rad, rad/s,
m, m/s world; what every node decodes from /quad/sensors/odom) and answers with rotor
demands f1..f4 [N] and its state in the order of ``quad_msgs_py.topics.CONTROL_STATE_FIELDS``
(the recorder, the plots, the KPIs and the Foxglove layout read those). Geometry (seed eq.
4.18): tau_p = L (f4 - f2), tau_q = L (f3 - f1), tau_r = d (f1 - f2 + f3 - f4).

With ``command_source_options: {reads_decisions: true}`` it also reads the thesis's
detector: in lockstep each sample t_k is answered once the decision on t_{k-1} is in (the
detector then flies in the graph), and the controller index is 2 while a motor is
declared faulty; the control law itself does not change (that is where yours would).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from quad_control.flight_controller import ControlOutput
from quad_control.pipeline import Answer


@dataclass(frozen=True)
class Gains:
    """Loop gains (natural frequencies in rad/s, damping ratios)."""

    velocity: float = 1.0  # horizontal velocity loop [1/s]: acceleration demand per velocity error
    velocity_integral: float = 0.3  # [1/s^2]: acceleration demand per integrated velocity error (holds off a torque imbalance)
    heave: float = 2.0  # vertical velocity loop [1/s]
    heave_integral: float = 0.5  # [1/s^2]
    attitude: float = 4.0  # roll/pitch natural frequency [rad/s] (the rotors lag by 0.2 s: keep it well below 1/0.2)
    attitude_damping: float = 0.8
    attitude_integral: float = 10.0  # [1/s^3]: holds a rotor's loss of thrust off the roll and pitch
    yaw: float = 1.5  # yaw natural frequency [rad/s]
    max_tilt_rad: float = 0.35


class CascadePd:
    """The controller (see the module docstring): the pipeline interface quadft flies.

    Parameters
    ----------
    parameters : quad_bringup.command_source.CommandSourceParameters
        The scenario's reference, design vehicle, rate and options.
    gains : Gains
    reads_decisions : bool
        Wait for (lockstep) and show the detector's decisions.
    """

    def __init__(self, parameters, gains: Gains, reads_decisions: bool) -> None:
        self.vehicle = parameters.vehicle
        self.reference = parameters.reference
        self.period_ns = parameters.period_ns
        self.gains = gains
        self.reads_decisions = reads_decisions
        self._pending: dict[int, tuple[float, ...]] = {}  # samples waiting for the previous sample's decision
        self._decisions: dict[int, tuple[int, ...]] = {}
        self._faulty: tuple[int, ...] = ()
        self._answered = 0
        self._index = 1.0  # the controller index last reported
        self._integral = [0.0, 0.0, 0.0]  # integrated world velocity error [m]
        self._tilt_integral = [0.0, 0.0]  # integrated roll and pitch error [rad s]

    # -- the pipeline interface ----------------------------------------------------------

    def add_sensor(self, stamp_ns: int, measured) -> list[Answer]:
        self._pending[stamp_ns] = tuple(float(v) for v in measured)
        return self._drain()

    def add_decision(self, stamp_ns: int, faulty_motors, residuals) -> list[Answer]:
        self._decisions[stamp_ns] = tuple(faulty_motors)
        return self._drain()

    def detector_gone(self, reason: str) -> list[Answer]:
        self.reads_decisions = False  # fly on without it
        return self._drain()

    def status(self) -> dict[str, str]:
        return {"faulty_motors": ",".join(map(str, self._faulty)), "samples": str(self._answered)}

    # -- the controller --------------------------------------------------------------------

    def _drain(self) -> list[Answer]:
        answers = []
        while self._pending:
            stamp = min(self._pending)
            previous = stamp - self.period_ns
            if self.reads_decisions and self._answered:
                if previous not in self._decisions:
                    return answers  # lockstep: the simulator waits for this answer until the decision is in
                self._faulty = self._decisions.pop(previous)
            answers.append(self._answer(stamp, self._pending.pop(stamp)))
        return answers

    def _answer(self, stamp_ns: int, x: tuple[float, ...]) -> Answer:
        phi, theta, psi, p, q, r, _, _, _, vx, vy, vz = x
        v, g = self.vehicle, self.gains
        vx_ref, vy_ref, vz_ref = self.reference(stamp_ns / 1e9)
        errors = (vx_ref - vx, vy_ref - vy, vz_ref - vz)
        dt = self.period_ns / 1e9
        self._integral = [min(5.0, max(-5.0, i + e * dt)) for i, e in zip(self._integral, errors)]  # clamped: no wind-up
        # Outer loop: world accelerations -> tilt references (small angles, rotated by the yaw) and total thrust.
        ax = g.velocity * errors[0] + g.velocity_integral * self._integral[0]
        ay = g.velocity * errors[1] + g.velocity_integral * self._integral[1]
        az = g.heave * errors[2] + g.heave_integral * self._integral[2]
        c, s = math.cos(psi), math.sin(psi)
        theta_ref = max(-g.max_tilt_rad, min(g.max_tilt_rad, (ax * c + ay * s) / v.gravity))
        phi_ref = max(-g.max_tilt_rad, min(g.max_tilt_rad, (ax * s - ay * c) / v.gravity))
        thrust = v.mass * (v.gravity + az) / max(0.5, math.cos(phi) * math.cos(theta))
        # Inner loop: PID on roll and pitch, PD on yaw -> body torques [N m].
        w, z = g.attitude, g.attitude_damping
        tilt_errors = (phi_ref - phi, theta_ref - theta)
        self._tilt_integral = [min(1.0, max(-1.0, i + e * dt)) for i, e in zip(self._tilt_integral, tilt_errors)]
        tau_p = v.inertia_xx * (w * w * tilt_errors[0] + g.attitude_integral * self._tilt_integral[0] - 2 * z * w * p)
        tau_q = v.inertia_yy * (w * w * tilt_errors[1] + g.attitude_integral * self._tilt_integral[1] - 2 * z * w * q)
        tau_r = v.inertia_zz * (g.yaw * g.yaw * (0.0 - psi) - 2 * g.yaw * r)
        # Mixer: the inverse of eq. 4.18, then the rotors' limits.
        L, d = v.arm_length, v.yaw_moment_coefficient
        raw = (
            thrust / 4 - tau_q / (2 * L) + tau_r / (4 * d),
            thrust / 4 - tau_p / (2 * L) - tau_r / (4 * d),
            thrust / 4 + tau_q / (2 * L) + tau_r / (4 * d),
            thrust / 4 + tau_p / (2 * L) - tau_r / (4 * d),
        )
        forces = tuple(min(v.max_rotor_force, max(v.min_rotor_force, f)) for f in raw)
        saturated = sum(f != c for f, c in zip(raw, forces))
        index = 2.0 if self._faulty else 1.0
        switched = index != self._index
        self._index = index
        self._answered += 1
        state = (vx_ref, vy_ref, vz_ref, phi_ref, theta_ref, 0.0, thrust, index, 0.0, float(saturated))
        mode = "faulty" if self._faulty else "healthy"
        return Answer(stamp_ns, ControlOutput(forces, state, mode, switched, ()), "")


def make_controller(parameters) -> CascadePd:
    """The factory a scenario names (``command_source: cascade_pd:make_controller``).

    Options (``command_source_options``): any field of :class:`Gains`, and ``reads_decisions`` (bool).
    """
    options = dict(parameters.options)
    reads = options.pop("reads_decisions", False)
    if not isinstance(reads, bool):
        raise ValueError(f"reads_decisions = {reads!r}: expected true or false")
    return CascadePd(parameters, Gains(**options), reads)
