"""The shipped layouts (layouts/): every topic and field path they name resolves in a recorded bag.

One short recorded flight (``quad run --in-process``, switched scheme, motor 3 lost: the
detector's and the fault state's statuses are in the bag); each message path of the Foxglove
layout (``/topic.field[index]``, ``[:]{field=="value"}`` filters) and each series name of the
PlotJuggler layout (``/topic/field/...``, ``/topic/<joint name>/<position|effort>`` for the
JointState topics, as PlotJuggler's ROS 2 parser names them) is resolved against the bag's
last message of its topic, deserialized by rosbags: a renamed topic, field or joint fails.
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader

from quad_bringup.run import main as quad_run
from quad_msgs_py.bag import jazzy_typestore

ROOT = Path(__file__).resolve().parents[1]
LAYOUTS = ROOT / "layouts"
#: Foxglove's 3D panel default topics for publishing clicks (the app's, not ours; nothing is published).
PUBLISH_KEYS = {"poseTopic", "pointTopic", "poseEstimateTopic"}

SCENARIO = """\
name: layouts
duration_s: 1.0
seed: 1
controller: switched
faults:
  - type: loss_of_motor
    motor: 3
    intervals: [[0.4, 1.0]]
"""

pytestmark = [pytest.mark.ros]


@pytest.fixture(scope="module")
def last_messages(tmp_path_factory) -> dict:
    """{topic: its last message, deserialized} of a recorded flight."""
    root = tmp_path_factory.mktemp("layouts")
    (root / "layouts.yaml").write_text(SCENARIO)
    assert quad_run([str(root / "layouts.yaml"), "--in-process", "--out", str(root / "run")]) == 0
    last = {}
    with AnyReader([root / "run" / "bag"], default_typestore=jazzy_typestore()) as reader:
        for connection, _, raw in reader.messages():
            last[connection.topic] = (connection, raw)
        return {topic: reader.deserialize(raw, c.msgtype) for topic, (c, raw) in last.items()}


def foxglove_paths() -> set[str]:
    """Every topic or message path the Foxglove layout names."""
    found: set[str] = set()

    def walk(node, key=None):
        if isinstance(node, dict):
            for k, v in node.items():
                if key == "topics" and k.startswith("/"):
                    found.add(k)
                walk(v, k)
        elif isinstance(node, list):
            for v in node:
                walk(v, key)
        elif isinstance(node, str) and node.startswith("/") and key not in PUBLISH_KEYS:
            found.add(node)

    walk(json.loads((LAYOUTS / "quadft.foxglove.json").read_text()))
    return found


_STEP = re.compile(r"""\.(\w+)|\[(\d+)\]|\[:\]\{(\w+)=="([^"]*)"\}""")


def resolve_foxglove(path: str, messages: dict) -> list:
    """The values `path` addresses in the last message of its topic (empty: nothing there)."""
    topic = re.match(r"^/[\w/]+", path).group(0)
    assert topic in messages, f"{path}: topic {topic} not in the bag"
    rest = path[len(topic) :]
    values = [messages[topic]]
    at = 0
    while at < len(rest):
        step = _STEP.match(rest, at)
        assert step, f"{path}: cannot parse {rest[at:]!r}"
        field, index, key, wanted = step.groups()
        if field:
            values = [getattr(v, field) for v in values if hasattr(v, field)]
        elif index:
            values = [v[int(index)] for v in values if len(v) > int(index)]
        else:
            values = [e for v in values for e in v if str(getattr(e, key, None)) == wanted]
        at = step.end()
    return values


def test_every_foxglove_path_resolves_in_a_recorded_bag(last_messages):
    paths = foxglove_paths()
    assert {"/tf", "/rosout", "/diagnostics", "/quad/control/controller.data"} <= paths, paths
    for path in sorted(paths):
        assert resolve_foxglove(path, last_messages), f"{path}: addresses nothing in the bag"


def plotjuggler_series() -> set[str]:
    tree = ET.parse(LAYOUTS / "quadft.plotjuggler.xml")
    return {curve.get("name") for curve in tree.iter("curve")}


def resolve_plotjuggler(series: str, messages: dict) -> bool:
    topic = max((t for t in messages if series.startswith(t + "/")), key=len, default=None)
    assert topic is not None, f"{series}: no topic of the bag is a prefix"
    message, parts = messages[topic], series[len(topic) + 1 :].split("/")
    if hasattr(message, "name") and hasattr(message, "effort"):  # a JointState: /<joint name>/<position|effort>
        joint, field = parts
        names = list(message.name)
        return joint in names and len(getattr(message, field)) > names.index(joint)
    for part in parts:
        if not hasattr(message, part):
            return False
        message = getattr(message, part)
    return isinstance(message, (int, float))


def test_every_plotjuggler_series_resolves_in_a_recorded_bag(last_messages):
    series = plotjuggler_series()
    assert len(series) > 20 and "/quad/control/controller/data" in series
    for name in sorted(series):
        assert resolve_plotjuggler(name, last_messages), f"{name}: addresses nothing in the bag"


def test_the_resolvers_fail_on_a_wrong_name(last_messages):
    assert not resolve_foxglove("/quad/control/velocity_reference.vector.w", last_messages)
    assert not resolve_foxglove('/quad/ground_truth/faults.status[:]{name=="quad_sim/motor5"}', last_messages)
    assert not resolve_plotjuggler("/quad/fdd/residuals/rotor5/effort", last_messages)
    with pytest.raises(AssertionError, match="not in the bag"):
        resolve_foxglove("/quad/control/nothing.data", last_messages)
