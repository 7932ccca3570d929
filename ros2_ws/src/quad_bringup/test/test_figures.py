"""Figures of flights (quad_bringup.figures) and ``quad plot``: the series drawn are the recorded ones."""

import dataclasses

import numpy as np
import pytest

from quad_bringup import figures
from quad_bringup.flight_log import FlightLog, FlightLogError, read_flight
from quad_bringup.flight_report import plot_flight
from quad_bringup.plot import FIGURE_NAMES, main

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
HEALTHY = ("healthy",) * 4
MOTOR3_LOST = ("healthy", "healthy", "loss_of_motor", "healthy")


def flight(name, seed, n=60, control=True, decisions=True):
    """A synthetic flight of `n` samples at 250 Hz with motor 3 lost in 0.08-0.16 s."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.004
    truth = rng.normal(scale=0.2, size=(n, 12))
    truth[:, 2] = np.linspace(0.0, 12.0, n)  # spinning: psi wraps when recorded in (-pi, pi]
    truth[:, 2] = np.angle(np.exp(1j * truth[:, 2]))
    state = rng.normal(scale=0.1, size=(n, 10))
    state[:, 7] = np.where((t > 0.09) & (t < 0.18), 2.0, 1.0)  # controller index
    faulty = (t > 0.09) & (t < 0.18)
    return FlightLog(
        t=t,
        truth=truth,
        measured=truth + 0.01,
        rotor_forces=rng.uniform(0, 5, size=(n, 4)),
        command_t=t,
        commands=rng.uniform(0, 5, size=(n, 4)),
        fault_events=((0.0, HEALTHY), (0.08, MOTOR3_LOST), (0.16, HEALTHY)),
        sim_status={"outcome": "completed"},
        counts={},
        control_t=t if control else np.empty(0),
        control=state if control else np.empty((0, 10)),
        decision_t=t if decisions else np.empty(0),
        decisions=np.column_stack([np.zeros(n, bool)] * 2 + [faulty, np.zeros(n, bool)]) if decisions else np.empty((0, 4), bool),
        residual_t=np.empty(0),
        residuals=np.empty((0, 4)),
        node_status={},
        source=f"/data/runs/{name}/bag",
    )


@pytest.fixture
def runs():
    return [flight("switched", 1), flight("healthy_only", 2)]


def lines(fig):
    """Every line of `fig` by label."""
    found = {}
    for ax in fig.axes:
        for line in ax.get_lines():
            assert line.get_label() not in found, f"duplicate label {line.get_label()}"
            found[line.get_label()] = line
    return found


def assert_line(line, x, y):
    np.testing.assert_array_equal(line.get_xdata(), x)
    np.testing.assert_array_equal(line.get_ydata(), y)


def test_run_labels_name_each_flight_by_its_run_directory(runs):
    assert figures.run_labels(runs) == ["switched", "healthy_only"]
    assert figures.run_labels([runs[0], runs[0]]) == ["switched #1", "switched #2"]
    assert figures.run_labels(runs, ["a", "b"]) == ["a", "b"]
    with pytest.raises(ValueError, match="1 labels for 2 flights"):
        figures.run_labels(runs, ["a"])
    with pytest.raises(ValueError, match="no flights"):
        figures.velocity_tracking([])


def test_velocity_tracking_overlays_each_run_against_its_dashed_reference(runs):
    fig = figures.velocity_tracking(runs)
    assert [ax.get_ylabel() for ax in fig.axes] == ["vx [m/s]", "vy [m/s]", "vz [m/s]"]
    assert fig.axes[-1].get_xlabel() == "time [s]"
    found = lines(fig)
    assert len(found) == 2 * 3 * 2
    for log, run in zip(runs, ("switched", "healthy_only")):
        for i, v in enumerate(("vx", "vy", "vz")):
            assert_line(found[f"{run}: {v}"], log.t, log.truth[:, 9 + i])
            assert_line(found[f"{run}: {v}_ref"], log.control_t, log.control[:, i])
            assert found[f"{run}: {v}_ref"].get_linestyle() == "--"
            assert found[f"{run}: {v}"].get_linestyle() == "-"
            assert found[f"{run}: {v}"].get_color() == found[f"{run}: {v}_ref"].get_color()
    assert found["switched: vx"].get_color() != found["healthy_only: vx"].get_color()
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert {"switched: vx", "healthy_only: vx"} <= set(legend)


def test_euler_angles_in_degrees_with_unwrapped_yaw(runs):
    fig = figures.euler_angles(runs)
    assert [ax.get_ylabel() for ax in fig.axes] == ["phi [deg]", "theta [deg]", "psi [deg]"]
    found = lines(fig)
    log = runs[1]
    assert_line(found["healthy_only: phi"], log.t, np.degrees(log.truth[:, 0]))
    assert_line(found["healthy_only: theta_ref"], log.control_t, np.degrees(log.control[:, 4]))
    assert_line(found["healthy_only: psi"], log.t, np.degrees(np.unwrap(log.truth[:, 2])))
    assert found["healthy_only: psi"].get_ydata()[-1] == pytest.approx(np.degrees(12.0))
    assert "healthy_only: psi_ref" not in found  # ILOM: yaw_ref is a rate
    angle = lines(figures.euler_angles(runs, yaw_reference="angle"))
    assert_line(angle["switched: psi_ref"], runs[0].control_t, np.degrees(np.unwrap(runs[0].control[:, 5])))
    with pytest.raises(ValueError, match="yaw_reference"):
        figures.euler_angles(runs, yaw_reference="deg")


def test_yaw_rate_against_the_ilom_rate_reference(runs):
    fig = figures.yaw_rate(runs)
    assert len(fig.axes) == 1 and fig.axes[0].get_ylabel() == "r [deg/s]"
    found = lines(fig)
    assert_line(found["switched: r"], runs[0].t, np.degrees(runs[0].truth[:, 5]))
    assert_line(found["switched: r_ref"], runs[0].control_t, np.degrees(runs[0].control[:, 5]))
    assert found["switched: r_ref"].get_linestyle() == "--"
    assert set(lines(figures.yaw_rate(runs, yaw_reference="angle"))) == {"switched: r", "healthy_only: r"}


def test_each_flight_says_what_its_yaw_reference_is(runs):
    import dataclasses

    iloc = dataclasses.replace(runs[0], node_status={"quad_control": {"yaw_reference": "angle"}})
    mixed = [iloc, runs[1]]  # an ILOC flight (psi_ref) beside an ILOM one (r_ref)
    euler, rate = lines(figures.euler_angles(mixed)), lines(figures.yaw_rate(mixed))
    assert "switched: psi_ref" in euler and "healthy_only: psi_ref" not in euler
    assert "switched: r_ref" not in rate and "healthy_only: r_ref" in rate


def test_rotor_forces_delivered_and_demanded(runs):
    fig = figures.rotor_forces(runs, ["A", "B"])
    assert [ax.get_ylabel() for ax in fig.axes] == ["f1 [N]", "f2 [N]", "f3 [N]", "f4 [N]"]
    found = lines(fig)
    assert len(found) == 2 * 4 * 2
    for i in range(4):
        assert_line(found[f"B: f{i + 1}"], runs[1].t, runs[1].rotor_forces[:, i])
        assert_line(found[f"B: f{i + 1}_cmd"], runs[1].command_t, runs[1].commands[:, i])
        assert found[f"B: f{i + 1}_cmd"].get_linestyle() == "--"


def test_fault_mode_decision_and_controller_index(runs):
    fig = figures.fault_and_controller(runs)
    assert len(fig.axes) == 1 and fig.axes[0].get_ylabel().startswith("M3 mode")  # the faulty motor, found
    found = lines(fig)
    log = runs[0]
    assert_line(found["switched: mode"], [0.0, 0.08, 0.16, log.t[-1]], [1, 2, 1, 1])
    assert_line(found["switched: decision"], log.decision_t, 1.0 + log.decisions[:, 2])
    assert_line(found["switched: controller"], log.control_t, log.control[:, 7])
    assert {found["switched: mode"].get_linestyle(), found["switched: decision"].get_linestyle(), found["switched: controller"].get_linestyle()} == {
        "-",
        "-.",
        ":",
    }
    assert all(line.get_drawstyle() == "steps-post" for line in found.values())
    motor1 = lines(figures.fault_and_controller(runs, motor=1))
    assert_line(motor1["switched: mode"], [0.0, 0.08, 0.16, log.t[-1]], [1, 1, 1, 1])
    np.testing.assert_array_equal(motor1["switched: decision"].get_ydata(), 1.0)
    with pytest.raises(ValueError, match="motor 5"):
        figures.fault_and_controller(runs, motor=5)


def test_effectiveness_profile_panel_fig_7_10(runs):
    k = figures.Effectiveness(np.array([0.0, 0.1]), np.array([[1.0, 1, 1, 1], [1.0, 1, 0.6, 1]]))
    fig = figures.fault_and_controller(runs, effectiveness=[k, k])
    assert len(fig.axes) == 2 and fig.axes[1].get_ylabel() == "M3 effectiveness k3"
    assert_line(lines(fig)["healthy_only: effectiveness"], [0.0, 0.1, runs[1].t[-1]], [1.0, 0.6, 0.6])
    with pytest.raises(ValueError, match="1 effectiveness profiles for 2 flights"):
        figures.fault_and_controller(runs, effectiveness=[k])
    # Only a loss of effectiveness makes the profile worth reading from the bag.
    assert figures.effectiveness_profiles(runs) is None
    loe = dataclasses.replace(runs[0], fault_events=((0.0, HEALTHY), (0.1, ("healthy", "healthy", "loss_of_effectiveness", "healthy"))))
    with pytest.raises(FlightLogError):  # its synthetic bag does not exist
        figures.effectiveness_profiles([loe])


def test_replica_panels_draw_the_recorded_series_in_a_grid(runs):
    """``quad thesis``'s replicas: one panel per quantity, one column per compared flight, the recorded values."""
    a, b = runs
    vz = figures.series(a, "vz", "A") + figures.series(b, "vz", "B", reference=False)
    assert [line.label for line in vz] == ["A", "vz_ref", "B"]  # the common demand once, black dashed
    theta = figures.series(b, "theta", "B")
    expected = [(b.t, np.degrees(b.truth[:, 1])), (b.control_t, np.degrees(b.control[:, figures._CONTROL["pitch_ref"]]))]
    for (t, y), line in zip(expected, theta):
        np.testing.assert_array_equal(line.t, t)
        np.testing.assert_array_equal(line.y, y)
    f3 = figures.series(a, "f3", "A")
    np.testing.assert_array_equal(f3[0].y, a.rotor_forces[:, 2])
    np.testing.assert_array_equal(f3[1].y, a.commands[:, 2])
    fig = figures.replica(
        [("vz", figures.series(a, "vz", "A")), ("vz", figures.series(b, "vz", "B")), ("f3", f3), ("theta", theta)],
        "Fig. 6.19: a caption long enough to be wrapped over two lines of the figure's title, as the thesis's are",
        columns=["(a) without (6.61)", "(b) with (6.61)"],
    )
    assert len(fig.axes) == 4 and [ax.get_title() for ax in fig.axes[:2]] == ["(a) without (6.61)", "(b) with (6.61)"]
    assert [ax.get_ylabel() for ax in fig.axes] == ["z' [m/s]", "z' [m/s]", "f3 [N]", "theta [deg]"]
    found = {line.get_label(): line for line in fig.axes[1].get_lines()}
    assert_line(found["B"], b.t, b.truth[:, 11])
    assert found["vz_ref"].get_linestyle() == "--" and found["vz_ref"].get_color() == "k"
    caption = "Fig. 6.14: heave velocity tracking, intermittent LOC of motor 3, a caption as long as the thesis's longest ones"
    assert fig.get_suptitle() == "Fig. 6.19: a caption long enough to be wrapped over two lines of the figure's title, as the thesis's are"
    assert "\n" in figures.replica([("vz", vz)], caption).get_suptitle()  # one column: wrapped to fit
    with pytest.raises(ValueError, match="3 panels do not fill 2 column"):
        figures.replica([("vz", vz)] * 3, "t", columns=["a", "b"])
    with pytest.raises(ValueError, match="quantity 'speed'"):
        figures.series(a, "speed", "A")


def test_runs_without_controller_state_or_detector_omit_those_series(runs):
    open_loop = flight("feedforward", 3, control=False, decisions=False)
    logs = [runs[0], open_loop]
    velocity = lines(figures.velocity_tracking(logs))
    assert "switched: vz_ref" in velocity and "feedforward: vz" in velocity and "feedforward: vz_ref" not in velocity
    assert "feedforward: phi_ref" not in lines(figures.euler_angles(logs, yaw_reference="angle"))
    assert set(lines(figures.yaw_rate([open_loop]))) == {"feedforward: r"}
    fault = lines(figures.fault_and_controller(logs))
    assert {"feedforward: mode", "switched: decision", "switched: controller"} <= set(fault)
    assert "feedforward: decision" not in fault and "feedforward: controller" not in fault
    no_faults = dataclasses.replace(flight("hover", 4, control=False, decisions=False), fault_events=((0.0, HEALTHY),))
    assert figures.faulty_motor([no_faults]) == 1
    assert_line(lines(figures.fault_and_controller([no_faults]))["hover: mode"], [0.0, no_faults.t[-1]], [1, 1])


def test_figures_render_to_png(runs, tmp_path):
    path = tmp_path / "velocity.png"
    figures.velocity_tracking(runs).savefig(path)
    data = path.read_bytes()
    assert data.startswith(PNG_SIGNATURE) and len(data) > 10_000
    # The per-run overview composes the builders into one figure.
    fig = plot_flight(runs[0], tmp_path / "plots" / "flight.png", "synthetic")
    assert len(fig.axes) == 3 + 3 + 4 + 1
    assert {"switched: vx_ref", "switched: psi", "switched: f3_cmd", "switched: controller"} <= set(lines(fig))
    assert (tmp_path / "plots" / "flight.png").read_bytes().startswith(PNG_SIGNATURE)


def test_plot_cli_rejects_a_missing_bag_and_bad_options(tmp_path, capsys):
    assert main([str(tmp_path / "missing")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("quad plot: ") and "missing" in err and err.count("\n") == 1
    for argv in ([str(tmp_path), "--figures", "velocity,bogus"], [str(tmp_path), str(tmp_path), "--labels", "one"]):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
    assert "bogus" in capsys.readouterr().err


@pytest.mark.ros
@pytest.mark.multiprocess
@pytest.mark.timeout(60)
def test_quad_plot_on_a_recorded_switched_flight(tmp_path, capsys):
    import yaml

    from quad_bringup.run import main as run

    scenario = {
        "name": "plot_smoke",
        "controller": "switched",
        "duration_s": 3.0,
        "seed": 2,
        "reference": [[0, 0, 0, 0], [0.5, 0, 0, 0.3]],
        "faults": [{"type": "loss_of_motor", "motor": 3, "intervals": [[1.0, 2.0]]}],
    }
    (tmp_path / "scenario.yaml").write_text(yaml.safe_dump(scenario))
    assert run([str(tmp_path / "scenario.yaml"), "--out", str(tmp_path / "run")]) == 0
    bag = tmp_path / "run" / "bag"
    capsys.readouterr()
    assert main([str(bag), str(bag), "--labels", "first", "second"]) == 0
    written = capsys.readouterr().out.split()
    assert written == [str(tmp_path / "run" / "plots" / f"{name}.png") for name in FIGURE_NAMES]
    assert all(open(p, "rb").read(8) == PNG_SIGNATURE for p in written)
    # What the CLI drew is the recorded data (whether or not the controller records its state).
    log = read_flight(bag)
    velocity = lines(figures.velocity_tracking([log]))
    assert_line(velocity["run: vz"], log.t, log.truth[:, 11])
    assert ("run: vz_ref" in velocity) == (log.control.shape[0] > 0)
    fault = lines(figures.fault_and_controller([log]))
    assert_line(fault["run: mode"], [0.0, 1.0, 2.0, 3.0], [1, 2, 1, 1])
    assert "run: decision" in fault  # the detector ran
    k = figures.read_effectiveness(bag)
    np.testing.assert_array_equal(k.t, [0.0, 1.0, 2.0])
    np.testing.assert_array_equal(k.values[:, 2], [1.0, 0.0, 1.0])
