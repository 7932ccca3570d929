"""Figures of recorded flights in the style of the seed's chapter 6.6 and 7.6 plots.

Each builder takes one or more :class:`~quad_bringup.flight_log.FlightLog` and
returns a matplotlib figure with time [s] on x, one panel per component and one
line per flight and series, so that flights overlay for comparison (switched
against healthy-only, with against without re-initialisation). Every line is
labelled ``"<run>: <series>"`` (e.g. ``"run1: vz_ref"``) and drawn in its
flight's colour; references and demands are dashed. Series a flight did not
record (no controller state in an open-loop run, no decisions without a
detector) are left out.

========================  ==================================================  =============================
builder                   content                                             seed figures
========================  ==================================================  =============================
``velocity_tracking``     vx, vy, vz and their references [m/s]               6.14-6.16, 6.19-6.21, 7.11,
                                                                              7.14, 7.17
``euler_angles``          phi, theta, psi and their references [deg]          6.17, 6.23(a-b)
``yaw_rate``              r and the ILOM reference r_ref [deg/s]              6.23(c)
``rotor_forces``          delivered and demanded f1..f4 [N]                   6.18, 6.24, 7.12, 7.13,
                                                                              7.15, 7.16, 7.18
``fault_and_controller``  true mode of the faulty motor, detector decision,   6.13, 6.22, 7.10
                          controller index; its effectiveness if given
========================  ==================================================  =============================

A builder draws into a new :class:`matplotlib.figure.Figure`, or into the
figure or sub-figure passed as ``fig`` (:func:`quad_bringup.flight_report.plot_flight`
composes several). No pyplot state is used, so there is nothing to close and no
display is needed.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure, SubFigure
from rosbags.highlevel import AnyReader

from quad_bringup.flight_log import BAD_MESSAGE_ERRORS, FlightLog, FlightLogError
from quad_msgs_py import topics
from quad_msgs_py.bag import BAG_READ_ERRORS, jazzy_typestore
from quad_msgs_py.conversions import diagnostics_to_motor_conditions

HEALTHY = "healthy"
LOSS_OF_EFFECTIVENESS = "loss_of_effectiveness"
#: Meanings of the control state's ``yaw_ref``: a yaw rate [rad/s] (ILOM) or a yaw angle [rad] (ILOC, chapter 7).
YAW_REFERENCES = ("rate", "angle")

_REFERENCE = {"ls": "--", "lw": 1.0}
_MODE_STYLE = {"mode": {"ls": "-"}, "decision": {"ls": "-.", "lw": 1.0}, "controller": {"ls": ":", "lw": 1.8}}
_CONTROL = {name: i for i, name in enumerate(topics.CONTROL_STATE_FIELDS)}

#: One flight's series: (time [s], values), both empty when the flight did not record it.
XY = tuple[np.ndarray, np.ndarray]
#: Conversion of a recorded column into the plotted unit.
Unit = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Effectiveness:
    """Recorded effectiveness of motors 1..4, at each change of the true fault state.

    Attributes
    ----------
    t : numpy.ndarray, shape (e,)
        Times of the changes [s].
    values : numpy.ndarray, shape (e, 4)
        Effectiveness k_i from then on (1 healthy, 0 no thrust: lost or stuck
        motors are 0); the seed's loss of effectiveness is ``1 - k``.
    """

    t: np.ndarray
    values: np.ndarray


def read_effectiveness(bag: str | Path) -> Effectiveness:
    """Read the true effectiveness profile from a bag's fault-state topic.

    As :func:`~quad_bringup.flight_log.read_flight` does, a connection of another type
    than the contract's and a message that is not a fault state are left out.

    Raises
    ------
    FlightLogError
        Unreadable bag.
    """
    rows: list[tuple[float, list[float]]] = []
    store = jazzy_typestore()
    try:
        with AnyReader([Path(bag)], default_typestore=store) as reader:
            wanted = [c for c in reader.connections if c.topic == topics.FAULT_STATE.name and c.msgtype == topics.FAULT_STATE.type_name]
            for _, stamp, raw in reader.messages(connections=wanted) if wanted else ():  # rosbags reads every connection for []
                try:
                    conditions = diagnostics_to_motor_conditions(store.deserialize_cdr(raw, topics.FAULT_STATE.type_name))
                except BAD_MESSAGE_ERRORS:
                    continue
                rows.append((stamp / 1e9, [k for _, k, _ in conditions]))
    except BAG_READ_ERRORS as exc:
        raise FlightLogError(f"{bag}: cannot read as a rosbag2 bag: {' '.join(str(exc).split())}") from None
    return Effectiveness(np.array([t for t, _ in rows]), np.array([k for _, k in rows], dtype=float).reshape(-1, 4))


def effectiveness_profiles(logs: Sequence[FlightLog]) -> list[Effectiveness] | None:
    """Effectiveness of each flight, read from its bag, if any flight had a loss of effectiveness.

    Returns None otherwise: lost and stuck motors are shown by the fault mode already.
    """
    if not any(LOSS_OF_EFFECTIVENESS in kinds for log in logs for _, kinds in log.fault_events):
        return None
    return [read_effectiveness(log.source) for log in logs]


def run_labels(logs: Sequence[FlightLog], labels: Sequence[str] | None = None) -> list[str]:
    """Legend names of the flights.

    Parameters
    ----------
    logs : sequence of FlightLog
        At least one flight.
    labels : sequence of str, optional
        One name per flight; by default the run directory of a ``quad run`` bag
        (``RUN/bag``), else the bag's own name, numbered where two coincide.

    Raises
    ------
    ValueError
        No flights, or not one label per flight.
    """
    if not logs:
        raise ValueError("no flights to plot")
    if labels is not None:
        if len(labels) != len(logs):
            raise ValueError(f"{len(labels)} labels for {len(logs)} flights")
        return list(labels)
    names = [_bag_name(Path(log.source)) for log in logs]
    counts = Counter(names)
    return [f"{name} #{i + 1}" if counts[name] > 1 else name for i, name in enumerate(names)]


def _bag_name(bag: Path) -> str:
    return bag.parent.name if bag.name == "bag" and bag.parent.name else bag.name


def faulty_motor(logs: Sequence[FlightLog]) -> int:
    """The first motor (1..4) any flight reports not healthy; 1 if none does."""
    for log in logs:
        for _, kinds in log.fault_events:
            for motor, kind in enumerate(kinds, start=1):
                if kind != HEALTHY:
                    return motor
    return 1


def _held(t: Sequence[float], values: Sequence[float], end: float) -> XY:
    """A piecewise-constant signal given at its changes, held until `end` [s] (for ``steps-post``)."""
    if len(t) == 0:
        return np.empty(0), np.empty(0)
    return np.append(t, max(end, t[-1])), np.append(values, values[-1])


def fault_mode(log: FlightLog, motor: int) -> XY:
    """True mode of `motor` (1 fault-free, 2 faulty) at each fault change, held to the end of the flight.

    Returns
    -------
    t, mode : numpy.ndarray
        Change times [s] plus the last sample time, and the mode from each on.
    """
    t = [t for t, _ in log.fault_events]
    mode = [1.0 if kinds[motor - 1] == HEALTHY else 2.0 for _, kinds in log.fault_events]
    return _held(t, mode, _end(log))


def _end(log: FlightLog) -> float:
    """Time of the flight's last sample [s] (0 for an empty flight)."""
    return float(log.t[-1]) if log.t.size else 0.0


def _truth(logs: Sequence[FlightLog], column: int, unit: Unit = np.asarray) -> list[XY]:
    """True state `column` (DESIGN.md order) of each flight, in `unit`."""
    return [(log.t, unit(log.truth[:, column])) for log in logs]


def _control(logs: Sequence[FlightLog], field: str, unit: Unit = np.asarray) -> list[XY]:
    """Control-state column `field` of each flight, in `unit` (empty for flights without a controller)."""
    return [(log.control_t, unit(log.control[:, _CONTROL[field]])) for log in logs]


def _unwrapped_degrees(angle: np.ndarray) -> np.ndarray:
    """An angle [rad] as continuous degrees (a spinning vehicle's yaw does not jump by 360)."""
    return np.degrees(np.unwrap(angle))


def _plot_series(ax, names: Sequence[str], series: str, data: Sequence[XY], **style) -> None:
    """Draw `series` of every flight that recorded it, labelled ``"<run>: <series>"``, in the flight's colour.

    `data` holds one (time [s], values) pair per flight; an empty pair leaves that flight out.
    """
    for i, (name, (x, y)) in enumerate(zip(names, data)):
        if len(x):
            ax.plot(x, y, color=f"C{i}", label=f"{name}: {series}", **style)


def _panels(fig: Figure | SubFigure | None, title: str, ylabels: Sequence[str]):
    """One panel per y label, sharing the time axis; returns the figure and its axes."""
    if fig is None:
        fig = Figure(figsize=(8.0, 1.2 + 2.0 * len(ylabels)), layout="constrained")
    axes = fig.subplots(len(ylabels), 1, sharex=True, squeeze=False)[:, 0]
    for ax, ylabel in zip(axes, ylabels):
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    return fig, axes


def _legends(axes) -> None:
    for ax in axes:
        if ax.lines:
            ax.legend(loc="upper right", fontsize=7)


def _check_yaw_reference(yaw_reference: str | None) -> None:
    if yaw_reference is not None and yaw_reference not in YAW_REFERENCES:
        raise ValueError(f"yaw_reference {yaw_reference!r}: expected None or one of {list(YAW_REFERENCES)}")


def yaw_reference_of(log: FlightLog, override: str | None = None) -> str:
    """What `log`'s ``yaw_ref`` is: `override`, else the controller's own status value, else ``"rate"``."""
    if override is not None:
        return override
    return log.node_status.get("quad_control", {}).get("yaw_reference", "rate")


def _yaw_control(logs: Sequence[FlightLog], wanted: str, override: str | None, unit: Unit) -> list[XY]:
    """The ``yaw_ref`` column of the flights whose yaw reference is `wanted` (empty for the others)."""
    empty = (np.empty(0), np.empty(0))
    return [xy if yaw_reference_of(log, override) == wanted else empty for log, xy in zip(logs, _control(logs, "yaw_ref", unit))]


def velocity_tracking(logs: Sequence[FlightLog], labels: Sequence[str] | None = None, *, fig=None):
    """True world velocities vx, vy, vz [m/s] against their references (dashed).

    Parameters
    ----------
    logs : sequence of FlightLog
        Flights to overlay.
    labels : sequence of str, optional
        Their legend names (:func:`run_labels`).
    fig : matplotlib.figure.Figure or SubFigure, optional
        Draw here instead of into a new figure.

    Returns
    -------
    matplotlib.figure.Figure or SubFigure
        Three panels; series ``vx``, ``vx_ref``, ``vy``, ... per flight.
    """
    names = run_labels(logs, labels)
    components = ("vx", "vy", "vz")
    fig, axes = _panels(fig, "World velocity tracking", [f"{c} [m/s]" for c in components])
    for i, (ax, component) in enumerate(zip(axes, components)):
        _plot_series(ax, names, component, _truth(logs, 9 + i))
        _plot_series(ax, names, f"{component}_ref", _control(logs, f"{component}_ref"), **_REFERENCE)
    _legends(axes)
    return fig


def euler_angles(logs: Sequence[FlightLog], labels: Sequence[str] | None = None, *, yaw_reference: str | None = None, fig=None):
    """True Euler angles phi, theta, psi [deg] against the inner-loop references (dashed).

    psi is unwrapped (continuous through +-180 deg).

    Parameters
    ----------
    logs, labels, fig
        As for :func:`velocity_tracking`.
    yaw_reference : {"rate", "angle"}, optional
        What the flights' ``yaw_ref`` is: a rate (ILOM; no psi reference is
        drawn) or an angle (ILOC, chapter 7; drawn as ``psi_ref``). Default: each
        flight's own (:func:`yaw_reference_of`).

    Returns
    -------
    matplotlib.figure.Figure or SubFigure
        Three panels; series ``phi``, ``phi_ref``, ``theta``, ``theta_ref``, ``psi`` (and ``psi_ref``).
    """
    _check_yaw_reference(yaw_reference)
    names = run_labels(logs, labels)
    fig, axes = _panels(fig, "Euler angles", ["phi [deg]", "theta [deg]", "psi [deg]"])
    for i, (sym, ref) in enumerate((("phi", "roll_ref"), ("theta", "pitch_ref"))):
        _plot_series(axes[i], names, sym, _truth(logs, i, np.degrees))
        _plot_series(axes[i], names, f"{sym}_ref", _control(logs, ref, np.degrees), **_REFERENCE)
    _plot_series(axes[2], names, "psi", _truth(logs, 2, _unwrapped_degrees))
    _plot_series(axes[2], names, "psi_ref", _yaw_control(logs, "angle", yaw_reference, _unwrapped_degrees), **_REFERENCE)
    _legends(axes)
    return fig


def yaw_rate(logs: Sequence[FlightLog], labels: Sequence[str] | None = None, *, yaw_reference: str | None = None, fig=None):
    """Body yaw rate r [deg/s] against the ILOM reference r_ref (dashed; seed Fig. 6.23(c)).

    Parameters
    ----------
    logs, labels, fig
        As for :func:`velocity_tracking`.
    yaw_reference : {"rate", "angle"}, optional
        As for :func:`euler_angles`: ``r_ref`` is drawn only for ``"rate"``.

    Returns
    -------
    matplotlib.figure.Figure or SubFigure
        One panel; series ``r`` (and ``r_ref``) per flight.
    """
    _check_yaw_reference(yaw_reference)
    names = run_labels(logs, labels)
    fig, axes = _panels(fig, "Yaw rate", ["r [deg/s]"])
    _plot_series(axes[0], names, "r", _truth(logs, 5, np.degrees))
    _plot_series(axes[0], names, "r_ref", _yaw_control(logs, "rate", yaw_reference, np.degrees), **_REFERENCE)
    _legends(axes)
    return fig


def rotor_forces(logs: Sequence[FlightLog], labels: Sequence[str] | None = None, *, fig=None):
    """Delivered rotor forces f1..f4 [N] and the controller's demands (dashed).

    Parameters
    ----------
    logs, labels, fig
        As for :func:`velocity_tracking`.

    Returns
    -------
    matplotlib.figure.Figure or SubFigure
        Four panels; series ``f1``, ``f1_cmd``, ... per flight.
    """
    names = run_labels(logs, labels)
    fig, axes = _panels(fig, "Rotor forces (dashed: demanded)", [f"f{i + 1} [N]" for i in range(4)])
    for i, ax in enumerate(axes):
        _plot_series(ax, names, f"f{i + 1}", [(log.t, log.rotor_forces[:, i]) for log in logs])
        _plot_series(ax, names, f"f{i + 1}_cmd", [(log.command_t, log.commands[:, i]) for log in logs], **_REFERENCE)
    _legends(axes)
    return fig


def fault_and_controller(
    logs: Sequence[FlightLog],
    labels: Sequence[str] | None = None,
    *,
    motor: int | None = None,
    effectiveness: Sequence[Effectiveness] | None = None,
    fig=None,
):
    """True fault mode of a motor, the detector's decision on it and the active controller index.

    Modes and indices are 1 (fault-free / healthy controller) or 2 (faulty /
    degraded), as in the seed's Figs. 6.13 and 6.22: the mode solid, the
    decision dash-dotted, the controller index dotted. With `effectiveness`, a
    second panel shows the motor's effectiveness profile (Fig. 7.10).

    Parameters
    ----------
    logs, labels, fig
        As for :func:`velocity_tracking`.
    motor : int, optional
        Motor 1..4; by default :func:`faulty_motor`.
    effectiveness : sequence of Effectiveness, optional
        One per flight (:func:`effectiveness_profiles`).

    Returns
    -------
    matplotlib.figure.Figure or SubFigure
        One or two panels; series ``mode``, ``decision``, ``controller`` (and ``effectiveness``) per flight.

    Raises
    ------
    ValueError
        `motor` outside 1..4, or not one effectiveness profile per flight.
    """
    names = run_labels(logs, labels)
    motor = faulty_motor(logs) if motor is None else motor
    if motor not in (1, 2, 3, 4):
        raise ValueError(f"motor {motor}: expected 1..4")
    if effectiveness is not None and len(effectiveness) != len(logs):
        raise ValueError(f"{len(effectiveness)} effectiveness profiles for {len(logs)} flights")
    ylabels = [f"M{motor} mode, controller index"] + ([f"M{motor} effectiveness k{motor}"] if effectiveness is not None else [])
    fig, axes = _panels(fig, f"Fault of motor {motor} and controller index (1 fault-free, 2 faulty)", ylabels)
    series = {
        "mode": [fault_mode(log, motor) for log in logs],
        "decision": [(log.decision_t, 1.0 + log.decisions[:, motor - 1]) for log in logs],
        "controller": _control(logs, "controller"),
    }
    for name, data in series.items():
        _plot_series(axes[0], names, name, data, drawstyle="steps-post", **_MODE_STYLE[name])
    axes[0].set_yticks([1, 2])
    axes[0].set_ylim(0.8, 2.2)
    if effectiveness is not None:
        held = [_held(k.t, k.values[:, motor - 1], _end(log)) for log, k in zip(logs, effectiveness)]
        _plot_series(axes[1], names, "effectiveness", held, drawstyle="steps-post")
        axes[1].set_ylim(-0.05, 1.05)
    _legends(axes)
    return fig
