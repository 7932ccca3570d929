"""The quad_sim node in one process: lockstep protocol, determinism, bad commands, real time."""

import math
import time

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from quad_msgs_py import topics
from quad_msgs_py.conversions import (
    diagnostics_to_motor_conditions,
    forces_to_joint_state,
    ns_from_stamp,
    odometry_to_state,
)
from quad_msgs_py.testing import isolated_graph
from quad_sim.node import SimNode
from quad_sim.params import VehicleParams

pytestmark = [pytest.mark.ros]
HOVER = VehicleParams().hover_force


class Pilot(Node):
    """Answers each sensor sample with a deterministic attitude-damping command."""

    def __init__(self, context, bad_first=None):
        super().__init__("pilot", context=context)
        self.samples, self.truth, self.faults, self.diagnostics = [], [], [], []
        self.bad_first = list(bad_first or [])
        self.pub = self.create_publisher(JointState, topics.ROTOR_COMMANDS.name, topics.rclpy_qos(topics.ROTOR_COMMANDS))
        self.create_subscription(Odometry, topics.SENSORS.name, self.on_sensor, topics.rclpy_qos(topics.SENSORS))
        self.create_subscription(Odometry, topics.GROUND_TRUTH.name, lambda m: self.truth.append(odometry_to_state(m)), topics.rclpy_qos(topics.GROUND_TRUTH))
        self.create_subscription(
            DiagnosticArray,
            topics.FAULT_STATE.name,
            lambda m: self.faults.append((ns_from_stamp(m.header.stamp), diagnostics_to_motor_conditions(m))),
            topics.rclpy_qos(topics.FAULT_STATE),
        )
        self.create_subscription(DiagnosticArray, topics.DIAGNOSTICS.name, lambda m: self.diagnostics.append(m), topics.rclpy_qos(topics.DIAGNOSTICS))

    def on_sensor(self, msg):
        stamp = ns_from_stamp(msg.header.stamp)
        x = odometry_to_state(msg)
        self.samples.append((stamp, x))
        while self.bad_first:
            self.pub.publish(self.bad_first.pop(0)(stamp))
        # Damp roll/pitch/yaw rates around hover: a deterministic function of the reading.
        p, q, r = x[3:6]
        k = 0.05
        forces = [HOVER + k * q - k * r, HOVER - k * p + k * r, HOVER - k * q - k * r, HOVER + k * p + k * r]
        self.pub.publish(forces_to_joint_state(forces, stamp))


def fly(duration=1.0, seed=3, faults="[]", bad_first=None, extra=()):
    with isolated_graph() as graph:
        sim = SimNode(
            context=graph.context,
            parameter_overrides=[
                Parameter("duration_s", value=duration),
                Parameter("seed", value=seed),
                Parameter("faults", value=faults),
                Parameter("linger_s", value=0.0),
                *extra,
            ],
        )
        pilot = Pilot(graph.context, bad_first)
        graph.add(sim, pilot)
        graph.spin_until(lambda: sim.finished, timeout_s=60)
        graph.spin_until(lambda: len(pilot.truth) == len(pilot.samples), timeout_s=5)
        return sim, pilot


def test_lockstep_advances_one_period_per_command_and_is_deterministic():
    sim, pilot = fly(duration=1.0, seed=3)
    stamps = [s for s, _ in pilot.samples]
    assert stamps == [k * 4_000_000 for k in range(251)]  # 250 Hz, t = 0 .. 1 s, none lost or repeated
    assert sim.sim.accepted == 250 and sum(sim.sim.rejected.values()) == 0
    _, again = fly(duration=1.0, seed=3)
    np.testing.assert_array_equal(np.array([x for _, x in pilot.samples]), np.array([x for _, x in again.samples]))
    np.testing.assert_array_equal(np.array(pilot.truth), np.array(again.truth))
    _, other = fly(duration=1.0, seed=4)
    assert not np.array_equal(np.array([x for _, x in pilot.samples]), np.array([x for _, x in other.samples]))
    # Noise on the wire has the configured spread (measured minus truth, roll channel).
    err = np.array([x for _, x in pilot.samples]) - np.array(pilot.truth)
    assert 0.5 * math.sqrt(6e-5) < err[:, 0].std() < 1.5 * math.sqrt(6e-5)


def bad(forces, names=None, dt_ns=0):
    def make(stamp):
        msg = forces_to_joint_state([0.0] * 4, stamp + dt_ns)
        msg.effort = forces
        if names is not None:
            msg.name = names
        return msg

    return make


def test_bad_commands_are_rejected_counted_and_never_reach_the_plant():
    nan = float("nan")
    cases = [
        bad([1.0, nan, 1.0, 1.0]),
        bad([1.0, 1.0, float("inf"), 1.0]),
        bad([1.0, 1.0, 1.0]),
        bad([1.0, -2.0, 1.0, 1.0]),
        bad([5.0] * 4, dt_ns=-4_000_000),  # stamp from the past
        bad([5.0] * 4, dt_ns=4_000_000),  # stamp from the future
        bad([5.0] * 4, names=["rotor1", "rotor2", "rotor3", "rotorX"]),
    ]
    sim, pilot = fly(duration=0.2, bad_first=cases)
    rejected = {r.value: n for r, n in sim.sim.rejected.items() if n}
    assert rejected == {"not_finite": 2, "malformed": 2, "negative": 1, "stale": 1, "future": 1}
    _, clean = fly(duration=0.2)
    # Same trajectory as a flight without the bad commands: none of them reached the plant.
    np.testing.assert_array_equal(np.array(pilot.truth), np.array(clean.truth))
    status = pilot.diagnostics[-1].status[0]
    values = {kv.key: kv.value for kv in status.values}
    assert values["commands_rejected"] == "7" and values["rejected_not_finite"] == "2"
    assert status.level == b"\x01"  # WARN


def test_fault_state_is_published_on_change():
    faults = "[{type: loss_of_motor, motor: 3, intervals: [[0.1, 0.3]]}]"
    sim, pilot = fly(duration=0.5, faults=faults)
    kinds = [(t, c[2][0]) for t, c in pilot.faults]
    assert kinds == [(0, "healthy"), (100_000_000, "loss_of_motor"), (300_000_000, "healthy")]
    assert all(c[0][0] == "healthy" for _, c in pilot.faults)


def test_realtime_mode_holds_the_last_command():
    sim, pilot = fly(duration=0.2, extra=(Parameter("mode", value="realtime"), Parameter("realtime_factor", value=4.0)))
    stamps = [s for s, _ in pilot.samples]
    assert stamps[0] == 0 and stamps[-1] == 200_000_000
    assert sim.sim.accepted >= 1


@pytest.mark.parametrize(
    "param, match",
    [
        (Parameter("faults", value="[{type: loss_of_motor, motor: 7, intervals: [[1, 2]]}]"), r"parameter 'faults'\[0\]: LossOfMotor: motor 7"),
        (Parameter("control_rate_hz", value=300), "whole number of nanoseconds"),
        (Parameter("physics_rate_hz", value=1100), "integer multiple of control_rate_hz"),
        (Parameter("mode", value="fast"), "expected 'lockstep' or 'realtime'"),
        (Parameter("faults", value="[{"), "not valid YAML"),
    ],
)
def test_bad_parameters_give_clear_errors(param, match):
    with isolated_graph() as graph:
        with pytest.raises(ValueError, match=match):
            SimNode(context=graph.context, parameter_overrides=[param])


def test_out_of_range_parameter_is_refused_by_its_descriptor():
    from rclpy.exceptions import InvalidParameterValueException

    with isolated_graph() as graph:
        with pytest.raises(InvalidParameterValueException):
            SimNode(context=graph.context, parameter_overrides=[Parameter("vehicle.mass", value=-1.0)])


def test_runtime_parameter_changes_are_validated():
    with isolated_graph() as graph:
        sim = SimNode(context=graph.context)
        results = sim.set_parameters([Parameter("use_sim_time", value=True)])
        assert not results[0].successful and "use_sim_time must stay false" in results[0].reason
        assert sim.set_parameters([Parameter("realtime_factor", value=2.0)])[0].successful
        assert not sim.set_parameters([Parameter("realtime_factor", value=500.0)])[0].successful  # outside its range
        assert not sim.set_parameters([Parameter("seed", value=9)])[0].successful  # read-only after start


def test_a_sample_waits_while_the_bag_is_more_than_max_recorder_lag_s_behind():
    # A stand-in recorder reports progress by hand: the simulator waits for it to be matched,
    # runs ahead of the bag by at most max_recorder_lag_s (an empty bag counts as at t = 0),
    # holds, and goes on when the bag catches up.
    from rosgraph_msgs.msg import Clock

    from quad_msgs_py.cdr import encode_clock

    lag = 0.1
    with isolated_graph() as graph:
        sim = SimNode(
            context=graph.context,
            parameter_overrides=[
                Parameter("duration_s", value=2.0),
                Parameter("linger_s", value=0.0),
                Parameter("max_recorder_lag_s", value=lag),
            ],
        )
        pilot = Pilot(graph.context)
        graph.add(sim, pilot)
        graph.spin_until(lambda: sim._sub_commands.get_publisher_count() > 0, timeout_s=30)
        waited_until = time.monotonic() + 0.3
        graph.spin_until(lambda waited_until=waited_until: time.monotonic() > waited_until, timeout_s=5)
        assert not sim._started  # no recorder's progress matched yet
        recorder = Node("fake_recorder", context=graph.context)
        progress = recorder.create_publisher(Clock, topics.RECORDER_PROGRESS.name, topics.rclpy_qos(topics.RECORDER_PROGRESS))
        graph.add(recorder)
        for bag_at in (0, 300_000_000, 900_000_000):
            if bag_at:
                progress.publish(encode_clock(bag_at))
            limit = bag_at + round(lag * 1e9)
            graph.spin_until(lambda limit=limit: sim._held and sim.sim.stamp_ns > limit, timeout_s=60)
            assert sim.sim.stamp_ns == limit + sim.sim.period_ns  # the first sample more than the lag ahead
            waited_until = time.monotonic() + 0.3
            graph.spin_until(lambda waited_until=waited_until: time.monotonic() > waited_until, timeout_s=5)
            assert sim._held and sim.sim.stamp_ns == limit + sim.sim.period_ns  # held: nothing moves however long we wait
            assert pilot.samples[-1][0] == sim.sim.stamp_ns  # the held sample is out; the next advance waits
        progress.publish(encode_clock(2_000_000_000))
        graph.spin_until(lambda: sim.finished, timeout_s=60)
        graph.spin_until(lambda: len(pilot.samples) == 501, timeout_s=5)
    assert [s for s, _ in pilot.samples] == [k * 4_000_000 for k in range(501)]  # held, never skipped


def test_a_flood_of_bad_commands_is_counted_but_reported_at_most_once_a_second():
    # 2000 malformed commands on the first sample: every one counted, while /diagnostics gets a
    # status per second of wall time at most (besides the start, one per simulated second and the end).
    started = time.monotonic()
    sim, pilot = fly(duration=0.2, bad_first=[bad([1.0, 1.0, 1.0])] * 2000)
    wall_s = time.monotonic() - started  # a loaded machine takes longer, and may report once more per second
    assert sum(sim.sim.rejected.values()) == 2000
    statuses = [s for m in pilot.diagnostics for s in m.status if s.name == "quad_sim"]
    assert 1 <= len(statuses) <= 3 + math.ceil(wall_s), (len(statuses), wall_s)
    assert {kv.key: kv.value for kv in statuses[-1].values}["rejected_malformed"] == "2000"
