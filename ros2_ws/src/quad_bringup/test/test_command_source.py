"""Bring your own controller: the shipped example (examples/cascade_pd.py) flies through the graph.

A scenario with ``controller: external`` names a command source (quad_bringup.command_source):
in-process it is called by the harness, under ``quad run`` it flies in the generic node
quad_bringup.command_source_node under the controller's name, in lockstep, recorded (with the
views) and reported like the thesis's schemes. Bad names are refused at load.
"""

from pathlib import Path

import numpy as np
import pytest
import yaml

from quad_bringup.flight_log import read_flight
from quad_bringup.harness import fly
from quad_bringup.run import main as quad_run
from quad_bringup.scenario import ScenarioError, load_scenario, scenario_from_mapping
from quad_msgs_py import topics

EXAMPLES = Path(__file__).resolve().parents[4] / "examples"
SPEC = "cascade_pd:make_controller"
STATE = {name: i for i, name in enumerate(topics.CONTROL_STATE_FIELDS)}

#: The example reading the thesis's detector: motor 3 lost from 1.0 to 1.2 s. Measured (lockstep,
#: so every run and both kinds of flight give it): the detector declares it at 1.052 s, the
#: example shows controller index 2 from then until the motor is declared back, and the vehicle
#: is not lost (max |pitch| 1.08 rad).
WITH_DETECTOR = {
    "name": "byo_detector",
    "description": "the cascade example reading the detector, motor 3 lost from 1.0 to 1.2 s",
    "duration_s": 2.0,
    "seed": 1,
    "controller": "external",
    "command_source": SPEC,
    "command_source_options": {"reads_decisions": True},
    "reference": [[0, 0, 0, 0], [0.2, 0, 0, 0.3]],
    "faults": [{"type": "loss_of_motor", "motor": 3, "intervals": [[1.0, 1.2]]}],
}


@pytest.fixture
def examples_importable(monkeypatch):
    """examples/ importable here and in every node process a launch starts (PYTHONPATH is inherited)."""
    monkeypatch.syspath_prepend(str(EXAMPLES))
    import os

    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(p for p in (str(EXAMPLES), os.environ.get("PYTHONPATH", "")) if p))


def test_the_example_tracks_a_heave_step_in_process(examples_importable):
    scenario = scenario_from_mapping(
        {
            "name": "byo",
            "duration_s": 4.0,
            "seed": 1,
            "controller": "external",
            "command_source": SPEC,
            "reference": [[0, 0, 0, 0], [0.5, 0, 0, 0.5]],
        },
        "byo",
    )
    assert not scenario.reads_detector and scenario.node_modules["quad_control"] == "quad_bringup.command_source_node"
    log = fly(scenario).log
    assert len(log.t) == 1001  # 4 s at 250 Hz, t = 0 included: every sample answered
    assert log.node_status["quad_control"]["command_source"] == SPEC
    late = log.t >= 3.0
    assert np.all(np.abs(log.truth[late, 11] - 0.5) < 0.05), log.truth[late, 11]  # vz tracks the 0.5 m/s step
    assert np.all(np.abs(log.truth[:, 9:11]) < 0.05)  # and the horizontal velocity stays put
    assert np.all(log.control[log.control_t >= 0.5, STATE["vz_ref"]] == 0.5)  # its state, by name, as recorded
    assert set(log.control[:, STATE["controller"]].tolist()) == {1.0}


@pytest.mark.ros
@pytest.mark.multiprocess
def test_the_example_reading_the_detector_flies_multiprocess_recorded_and_reported(examples_importable, tmp_path):
    path = tmp_path / "byo_detector.yaml"
    path.write_text(yaml.safe_dump(WITH_DETECTOR))
    scenario = load_scenario(path)
    assert scenario.reads_detector  # the source reads decisions: the detector flies
    in_process = fly(scenario).log

    assert quad_run([str(path), "--out", str(tmp_path / "run")]) == 0
    report = yaml.safe_load((tmp_path / "run" / "report.json").read_text())
    assert report["kpis"]["outcome"] == "completed"
    assert all(stream["lost"] == 0 for stream in report["streams"]), report["streams"]
    assert "controller: external (command source cascade_pd:make_controller)" in (tmp_path / "run" / "report.md").read_text()
    bag = read_flight(tmp_path / "run" / "bag")
    assert np.array_equal(bag.control, in_process.control)  # lockstep: the two kinds of flight fly the same
    index = bag.control[:, STATE["controller"]]
    assert set(index.tolist()) == {1.0, 2.0}
    assert abs(bag.control_t[np.argmax(index == 2.0)] - 1.052) < 1e-9  # the sample after the detector's decision

    # The recorder node wrote the views; the mcap packages (mcap + mcap-ros2-support, as Foxglove
    # reads a bag) decode them: /tf is the true pose, the controller index is addressable by name.
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    decoded: dict[str, list] = {}
    (mcap,) = (tmp_path / "run" / "bag").glob("*.mcap")
    with mcap.open("rb") as f:
        for _, channel, message, ros in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages(
            topics=[topics.TF.name, topics.CONTROLLER_INDEX.name, topics.TRUE_VELOCITY.name]
        ):
            decoded.setdefault(channel.topic, []).append((message.log_time, ros))
    tf = decoded[topics.TF.name]
    assert len(tf) == len(bag.t) == 501
    (transform,) = tf[-1][1].transforms
    assert (transform.header.frame_id, transform.child_frame_id) == (topics.WORLD_FRAME, topics.BODY_FRAME)
    assert tf[-1][0] == 2_000_000_000 and transform.header.stamp.sec == 2
    t = transform.transform.translation
    assert np.allclose([t.x, t.y, t.z], bag.truth[-1, 6:9], rtol=0, atol=1e-12)
    v = decoded[topics.TRUE_VELOCITY.name][-1][1].vector
    assert np.allclose([v.x, v.y, v.z], bag.truth[-1, 9:12], rtol=0, atol=1e-12)
    assert [ros.data for _, ros in decoded[topics.CONTROLLER_INDEX.name]] == index.astype(int).tolist()


@pytest.mark.parametrize(
    "spec, options, message",
    [
        ("cascade_pd", {}, "expected 'package.module:callable'"),
        ("no_such_module_here:make", {}, "cannot import no_such_module_here"),
        ("cascade_pd:nope", {}, "has no attribute 'nope'"),
        ("cascade_pd:Gains.velocity", {}, "is not callable"),
        (SPEC, {"bogus_gain": 1.0}, "the factory raised TypeError"),
        (SPEC, {"reads_decisions": "yes"}, "the factory raised ValueError"),
        ("cascade_pd:Gains", {}, "which lacks ['add_sensor', 'add_decision', 'detector_gone', 'reads_decisions (bool)']"),
    ],
)
def test_a_bad_command_source_is_refused_at_load_naming_the_file_and_the_key(examples_importable, tmp_path, spec, options, message):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({"name": "bad", "controller": "external", "command_source": spec, "command_source_options": options}))
    with pytest.raises(ScenarioError) as caught:
        load_scenario(path)
    text = str(caught.value)
    assert str(path) in text and "'command_source'" in text and message in text, text
    assert "\n" not in text


def test_command_source_keys_need_the_external_controller(tmp_path):
    path = tmp_path / "stray.yaml"
    path.write_text(yaml.safe_dump({"name": "stray", "controller": "switched", "command_source": SPEC}))
    with pytest.raises(ScenarioError, match=r"key\(s\) \['command_source'\]: only with 'controller: external'"):
        load_scenario(path)
    path.write_text(yaml.safe_dump({"name": "none", "controller": "external"}))
    with pytest.raises(ScenarioError, match="'controller: external' needs one"):
        load_scenario(path)


@pytest.mark.ros
@pytest.mark.multiprocess
def test_the_example_launcher_script_flies_and_scores_the_example(tmp_path):
    import os
    import subprocess
    import sys

    from quad_bringup.launcher import die_with_parent

    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (str(EXAMPLES), os.environ.get("PYTHONPATH", "")) if p)}
    # Bound for a loaded machine (~20 s idle); nothing in the flight depends on it.
    result = subprocess.run(
        [sys.executable, str(EXAMPLES / "launch_cascade_pd.py"), str(tmp_path / "run")],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        preexec_fn=die_with_parent,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    assert "quad_control (quad_bringup.command_source_node)" in result.stdout
    assert "outcome: completed after 6 s simulated" in result.stdout
    assert read_flight(tmp_path / "run" / "bag").t.size == 1501  # 6 s at 250 Hz, t = 0 included


@pytest.mark.multiprocess
@pytest.mark.slow
@pytest.mark.timeout(600)  # a one-worker Dask cluster and two 1 s flights; a hang fails, never stalls
def test_a_command_source_is_a_campaign_axis_beside_the_thesis_scheme(examples_importable, tmp_path):
    import pyarrow.parquet as pq

    from quad_bringup.campaign.engine import run_campaign
    from quad_bringup.campaign.spec import load_spec

    spec = {
        "name": "byo_axis",
        "base": "default",
        "set": {"duration_s": 1.0, "reference": [[0, 0, 0, 0], [0.2, 0, 0, 0.3]], "faults": []},
        "axes": [
            {
                "name": "scheme",
                "points": [
                    {"label": "ch6", "set": {"controller": "switched"}},
                    {
                        "label": "cascade_pd",
                        "set": {
                            "controller": "external",
                            "command_source": SPEC,
                            "inner_design": None,
                            "reinitialise": None,
                            "detector": None,
                            "controller_options": None,
                        },
                    },
                ],
            }
        ],
    }
    path = tmp_path / "byo_axis.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    result = run_campaign(load_spec(path), tmp_path / "campaign", workers=1, progress=False)  # the worker inherits PYTHONPATH
    rows = {r["axis.scheme"]: r for r in pq.read_table(tmp_path / "campaign" / "campaign.parquet").to_pylist()}
    assert result.by_status == {"flown": 2}, rows
    assert rows["ch6"]["outcome"] == rows["cascade_pd"]["outcome"] == "completed"
    assert rows["ch6"]["vz_rms_m_s"] != rows["cascade_pd"]["vz_rms_m_s"]  # two controllers flew, scored alike


def test_a_campaign_flies_an_edited_command_source_again(tmp_path, monkeypatch):
    # The resume key (campaign.identity.flight_key) covers the source of the module the
    # scenario names: an edited controller is never answered by a stale row.
    from quad_bringup.campaign.identity import flight_key

    monkeypatch.syspath_prepend(str(tmp_path))
    module = tmp_path / "my_byo_controller.py"
    module.write_text("def make(parameters):\n    raise NotImplementedError\n")
    scenario = {"controller": "external", "command_source": "my_byo_controller:make", "seed": 1}
    kpi = {"band_m_s": 0.1, "hold_s": 1.0}
    first = flight_key(scenario, kpi, "code")
    assert flight_key(scenario, kpi, "code") == first
    module.write_text("def make(parameters):\n    raise NotImplementedError  # edited\n")
    assert flight_key(scenario, kpi, "code") != first


def test_the_key_covers_the_helpers_a_command_source_imports_and_its_whole_package(tmp_path, monkeypatch):
    # An edit of a helper the controller imports (a sibling module, a module of its package, a
    # relative import, an import inside a function) flies it again; an unrelated file, an
    # installed package or the packages the code digest covers do not enter its key.
    from quad_bringup.campaign.identity import flight_key
    from quad_bringup.command_source import source_files

    monkeypatch.syspath_prepend(str(tmp_path))
    files = {
        "byo_helpers.py": "GAIN = 1.0\n",
        "byo_unrelated.py": "X = 1\n",
        "byo_pkg/__init__.py": "",
        "byo_pkg/control.py": "import numpy as np\nimport quad_control.pipeline\nimport byo_helpers\nfrom . import law\n\n"
        "def make(parameters):\n    from byo_pkg.lazy import LATER\n    raise NotImplementedError\n",
        "byo_pkg/law.py": "from .tuning import K\n",
        "byo_pkg/tuning.py": "K = 2.0\n",
        "byo_pkg/lazy.py": "LATER = 3\n",
        "byo_pkg/data/table.py": "TABLE = [1, 2]  # read by name (importlib), never imported by a statement\n",
    }
    for name, text in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    spec = "byo_pkg.control:make"
    modules = [name for name, _ in source_files(spec, covered=("quad_control",))]
    assert modules == ["byo_helpers", "byo_pkg", "byo_pkg.control", "byo_pkg.data.table", "byo_pkg.law", "byo_pkg.lazy", "byo_pkg.tuning"], modules
    scenario = {"controller": "external", "command_source": spec, "seed": 1}
    kpi = {"band_m_s": 0.1, "hold_s": 1.0}
    key = flight_key(scenario, kpi, "code")
    (tmp_path / "byo_unrelated.py").write_text("X = 2\n")
    assert flight_key(scenario, kpi, "code") == key
    for name in ("byo_helpers.py", "byo_pkg/tuning.py", "byo_pkg/lazy.py", "byo_pkg/data/table.py"):
        (tmp_path / name).write_text((tmp_path / name).read_text() + "# edited\n")
        assert flight_key(scenario, kpi, "code") != key, name
        key = flight_key(scenario, kpi, "code")
