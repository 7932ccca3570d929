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
``replica``               the panels of one thesis figure: any of the series  6.13-6.24, 7.10-7.18
                          of :func:`series` of several flights, one panel per   (``quad thesis``)
                          quantity, optionally one column per flight ((a)/(b))
========================  ==================================================  =============================

A builder draws into a new :class:`matplotlib.figure.Figure`, or into the
figure or sub-figure passed as ``fig`` (:func:`quad_bringup.flight_report.plot_flight`
composes several). No pyplot state is used, so there is nothing to close and no
display is needed.
"""

from __future__ import annotations

import textwrap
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
    """True state `column` (the state order of quad_msgs_py/README.md, Conventions) of each flight, in `unit`."""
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


# --- replicas of the thesis's figures (``quad thesis``) ---------------------------------------------

#: Quantities :func:`series` draws: name -> (y label, unit conversion of the recorded value).
_QUANTITIES = {
    "vx": "x' [m/s]",
    "vy": "y' [m/s]",
    "vz": "z' [m/s]",
    "phi": "phi [deg]",
    "theta": "theta [deg]",
    "psi": "psi [deg]",
    "r": "r [deg/s]",
    "f1": "f1 [N]",
    "f2": "f2 [N]",
    "f3": "f3 [N]",
    "f4": "f4 [N]",
    "index": "mode, controller index",
    "loe": "loss of effectiveness",
}


@dataclass(frozen=True)
class Series:
    """One line of a replica panel.

    Attributes
    ----------
    label : str
        Legend text.
    t, y : numpy.ndarray
        Time [s] and values, in the panel's unit.
    style : str
        ``"solid"``; ``"dashed"`` (a reference common to every flight: black), ``"reference"`` (one
        flight's reference or demand: dashed, thin, in that flight's colour), ``"dotted"`` (controller
        index, steps) or ``"steps"``.
    """

    label: str
    t: np.ndarray
    y: np.ndarray
    style: str = "solid"


def quantity_label(name: str) -> str:
    """The y label of quantity `name` (:data:`_QUANTITIES`)."""
    if name not in _QUANTITIES:
        raise ValueError(f"quantity {name!r}: expected one of {list(_QUANTITIES)}")
    return _QUANTITIES[name]


def series(log: FlightLog, name: str, label: str, *, reference: bool = True) -> list[Series]:
    """The lines of quantity `name` for one flight: its value and, where the controller has one (and
    `reference`), its reference or demand, drawn dashed after it.

    ``vx``/``vy``/``vz`` [m/s] with ``*_ref`` dashed; ``phi``/``theta`` [deg] with their
    references; ``psi`` [deg] unwrapped (its reference for a yaw-angle loop); ``r``
    [deg/s] with ``r_ref`` for a yaw-rate (ILOM) loop; ``f1``..``f4`` delivered [N] with
    the demand dashed; ``index``: the true mode of the faulty motor (1 fault-free, 2
    faulty; solid steps) and the controller index (dotted steps).
    """
    lines = _series(log, name, label)
    return lines if reference else [line for line in lines if line.style != "dashed"]


def _series(log: FlightLog, name: str, label: str) -> list[Series]:
    quantity_label(name)
    if name in ("vx", "vy", "vz"):
        i = "xyz".index(name[1])
        return [Series(label, log.t, log.truth[:, 9 + i]), Series(f"{name}_ref", log.control_t, log.control[:, _CONTROL[f"{name}_ref"]], "dashed")]
    if name in ("phi", "theta"):
        i, ref = (0, "roll_ref") if name == "phi" else (1, "pitch_ref")
        return [
            Series(label, log.t, np.degrees(log.truth[:, i])),
            Series(f"{label}: {name}_ref", log.control_t, np.degrees(log.control[:, _CONTROL[ref]]), "reference"),
        ]
    if name == "psi":
        out = [Series(label, log.t, _unwrapped_degrees(log.truth[:, 2]))]
        if yaw_reference_of(log) == "angle" and log.control.size:
            out.append(Series(f"{label}: psi_ref", log.control_t, _unwrapped_degrees(log.control[:, _CONTROL["yaw_ref"]]), "reference"))
        return out
    if name == "r":
        out = [Series(label, log.t, np.degrees(log.truth[:, 5]))]
        if yaw_reference_of(log) == "rate" and log.control.size:
            out.append(Series(f"{label}: r_ref", log.control_t, np.degrees(log.control[:, _CONTROL["yaw_ref"]]), "reference"))
        return out
    if name in ("f1", "f2", "f3", "f4"):
        i = int(name[1]) - 1
        return [Series(label, log.t, log.rotor_forces[:, i]), Series(f"{label}: demand", log.command_t, log.commands[:, i], "reference")]
    if name == "index":
        t, mode = fault_mode(log, faulty_motor([log]))
        return [Series(f"{label}: mode", t, mode, "steps"), Series(f"{label}: controller", log.control_t, log.control[:, _CONTROL["controller"]], "dotted")]
    raise ValueError(f"quantity {name!r} has no flight series; give its values directly")


def replica(
    panels: Sequence[tuple[str, Sequence[Series]]],
    title: str,
    *,
    columns: Sequence[str] | None = None,
    xlim: tuple[float, float] | None = None,
    fig=None,
):
    """A thesis figure: one row per quantity, each panel the given series (legend in the panel).

    Parameters
    ----------
    panels : sequence of (str, sequence of Series)
        Per panel its quantity (:data:`_QUANTITIES`, for the y label) and lines; with
        `columns`, the panels fill the grid row by row.
    title : str
        The figure's title (the thesis's caption, shortened).
    columns : sequence of str, optional
        Column titles, e.g. ``["(a) without (6.61)", "(b) with (6.61)"]``.
    xlim : (float, float), optional
        Time range [s] of every panel.
    fig : Figure or SubFigure, optional

    Returns
    -------
    matplotlib.figure.Figure or SubFigure
    """
    ncol = len(columns) if columns else 1
    if not panels or len(panels) % ncol:
        raise ValueError(f"replica: {len(panels)} panels do not fill {ncol} column(s)")
    nrow = len(panels) // ncol
    if fig is None:
        fig = Figure(figsize=(6.0 * ncol + 1.0, 1.0 + 2.2 * nrow), layout="constrained")
    axes = fig.subplots(nrow, ncol, sharex=True, squeeze=False)
    styles = {
        "solid": {"ls": "-", "lw": 1.2},
        "dashed": {"ls": "--", "lw": 1.0, "color": "k"},
        "reference": {"ls": "--", "lw": 0.8},
        "dotted": {"ls": ":", "lw": 1.8, "drawstyle": "steps-post"},
        "steps": {"ls": "-", "lw": 1.2, "drawstyle": "steps-post"},
    }
    for k, (quantity, lines) in enumerate(panels):
        ax = axes[k // ncol, k % ncol]
        ax.set_ylabel(quantity_label(quantity))
        ax.grid(True, alpha=0.3)
        colour = 0
        for line in lines:
            if not len(line.t):
                continue
            style = dict(styles[line.style])
            if line.style == "reference":  # the flight drawn just before it
                style["color"] = f"C{max(colour - 1, 0)}"
            elif line.style != "dashed":
                style["color"] = f"C{colour}"
                colour += 1
            ax.plot(line.t, line.y, label=line.label, **style)
        if quantity == "index":
            ax.set_yticks([1, 2])
            ax.set_ylim(0.8, 2.2)
        if xlim is not None:
            ax.set_xlim(*xlim)
        if ax.lines:
            ax.legend(loc="best", fontsize=7)
    for j, name in enumerate(columns or ()):
        axes[0, j].set_title(name)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle("\n".join(textwrap.wrap(title, width=90 * ncol)), fontsize=10)  # the thesis's captions are long
    return fig
