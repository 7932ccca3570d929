"""Plots and a short report of one flight (the flight-data issue extends both)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from quad_bringup.flight_log import FlightLog

_AXES = ("roll", "pitch", "yaw")


def plot_flight(log: FlightLog, path: Path, title: str):
    """Euler angles, body rates, world velocities and rotor forces against time; returns the figure."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    deg = np.degrees
    for i, name in enumerate(_AXES):
        axes[0].plot(log.t, deg(log.truth[:, i]), label=name)
    axes[0].set_ylabel("attitude [deg]")
    for i, name in enumerate(("p", "q", "r")):
        axes[1].plot(log.t, log.truth[:, 3 + i], label=name)
    axes[1].set_ylabel("body rate [rad/s]")
    for i, name in enumerate(("vx", "vy", "vz")):
        axes[2].plot(log.t, log.measured[:, 9 + i], alpha=0.35, lw=0.6)
        axes[2].plot(log.t, log.truth[:, 9 + i], label=name)
    axes[2].set_ylabel("velocity [m/s]\n(thin: measured)")
    for i in range(4):
        axes[3].plot(log.t, log.rotor_forces[:, i], label=f"f{i + 1}")
    axes[3].set_ylabel("rotor force [N]")
    axes[3].set_xlabel("time [s]")
    for t, kinds in log.fault_events[1:]:
        for ax in axes:
            ax.axvline(t, color="k", ls=":", lw=0.8)
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", fontsize=8, ncol=4)
    axes[0].set_title(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return fig


def flight_summary(log: FlightLog) -> dict:
    """Headline numbers of a flight."""
    return {
        "outcome": log.sim_status.get("outcome", "unknown"),
        "simulated_s": float(log.t[-1]) if log.t.size else 0.0,
        "samples": int(log.t.size),
        "commands_rejected": int(log.sim_status.get("commands_rejected", 0)),
        "max_abs_roll_deg": float(np.degrees(np.abs(log.truth[:, 0]).max())),
        "max_abs_pitch_deg": float(np.degrees(np.abs(log.truth[:, 1]).max())),
        "final_velocity_m_s": [float(v) for v in log.truth[-1, 9:12]],
        "final_position_m": [float(v) for v in log.truth[-1, 6:9]],
        "fault_events": [{"t_s": t, "motors": list(k)} for t, k in log.fault_events],
        "messages": log.counts,
    }


def write_report(summary: dict, scenario_name: str, notes: list[str], md_path: Path, json_path: Path) -> None:
    """Markdown and JSON report of one flight."""
    json_path.write_text(json.dumps({"scenario": scenario_name, "notes": notes, **summary}, indent=2) + "\n")
    lines = [f"# Flight report: {scenario_name}", ""]
    lines += [f"> {n}" for n in notes] + [""]
    lines += ["| quantity | value |", "|---|---|"]
    for key in ("outcome", "simulated_s", "samples", "commands_rejected", "max_abs_roll_deg", "max_abs_pitch_deg", "final_velocity_m_s", "final_position_m"):
        value = summary[key]
        text = ", ".join(f"{v:.4g}" for v in value) if isinstance(value, list) else (f"{value:.4g}" if isinstance(value, float) else str(value))
        lines.append(f"| {key} | {text} |")
    lines += ["", "Fault events (motor 1..4 condition):", ""]
    lines += [f"- t = {e['t_s']:.3f} s: {', '.join(e['motors'])}" for e in summary["fault_events"]]
    lines += ["", "Messages per topic:", ""] + [f"- `{k}`: {v}" for k, v in summary["messages"].items()]
    md_path.write_text("\n".join(lines) + "\n")
