"""Start a graph of nodes, one OS process each, isolate it, supervise it, stop it cleanly.

Like ``ros2 launch`` without a ROS install: each node runs as
``python -m MODULE --ros-args --params-file FILE`` with a leased
``ROS_DOMAIN_ID`` and localhost-only discovery, in its own process group, its
output captured to ``logs/<node>.log``. The run ends when the *primary* node
(the simulator) exits; then every other node gets SIGINT, SIGTERM and, as a last
resort, SIGKILL, so nothing is left behind.

A node that ends before the primary is noted (:class:`NodeExit`). If it is
*essential* (every node by default), the flight cannot go on: the launch stops every
node and reports it as aborted by that node (:attr:`LaunchResult.aborted`); a
non-essential node's end is only noted and the flight continues (the detector of a
flight whose controller has a detector-free fallback). The primary exiting with a
non-zero status aborts the launch the same way. The wall-clock limit ends the
launch as :attr:`LaunchResult.timed_out`. Only a graph that cannot start (a node
failing before the graph is connected) raises :class:`LaunchError`.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import yaml

from quad_msgs_py.isolation import isolated_environment, lease_domain_id

_STOP_GRACE_S = 5.0  # per escalation step (SIGINT, then SIGTERM, then SIGKILL)
# How long the nodes may take to connect before the simulator starts: each imports rclpy,
# numpy and Numba and loads gain files (~2-5 s each here), several at once on a loaded
# machine. It bounds the start-up only; --timeout bounds the flight.
CONNECT_TIMEOUT_S = 120.0


_PR_SET_PDEATHSIG = 1


def die_with_parent() -> None:
    """In the child before exec: get SIGTERM if the launcher dies, even by SIGKILL.

    Without it a launcher killed hard leaves its nodes running on a domain id that
    is then free to lease again, where they would talk to the next graph.
    """
    import ctypes

    ctypes.CDLL("libc.so.6", use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)


class LaunchError(RuntimeError):
    """A node failed; the message names it and points at its log."""


def _start_node(node: NodeSpec):
    """What the child runs before exec: :func:`die_with_parent`, then the node's CPUs and scheduling policy.

    Set here, before the node's first thread exists, so that Fast DDS's threads inherit them.
    """

    def preexec() -> None:
        die_with_parent()
        if node.cpus:
            os.sched_setaffinity(0, node.cpus)
        if node.batch_scheduling:
            os.sched_setscheduler(0, os.SCHED_BATCH, os.sched_param(0))

    return preexec


def pinned(nodes: list[NodeSpec]) -> list[NodeSpec]:
    """`nodes` placed for a lockstep flight on a machine with two CPUs or more, all under ``SCHED_BATCH``.

    The simulator and the command source (controller or feedforward) never compute at the
    same time, so they share CPU 0 and hand each sample over without crossing cores; the
    detector, which works while the simulator does, gets CPU 1; any other node (the
    recorder) CPU 2 if there is one, else CPU 1. Batch scheduling keeps a woken reader from
    preempting a node in the middle of its publish. Measured on 2 cores: +10-30 % real-time
    factor, host noise of the same order (bench/README.md).

    Raises
    ------
    LaunchError
        This process may use fewer than two CPUs.
    """
    available = sorted(os.sched_getaffinity(0))
    if len(available) < 2:
        raise LaunchError(f"pinning needs two CPUs or more; this process may use {available}")
    first, second = available[0], available[1]
    other = available[2] if len(available) > 2 else second
    place = {"quad_sim": first, "quad_control": first, "feedforward": first, "quad_fdd": second}
    return [replace(n, cpus=(place.get(n.name, other),), batch_scheduling=True) for n in nodes]


@dataclass(frozen=True)
class NodeSpec:
    """One node process.

    Attributes
    ----------
    name : str
        Node name (also the key of its parameters in the params file).
    module : str
        Python module run with ``-m``.
    parameters : dict
        Its ``ros__parameters``.
    ready_file : str
        If set, the primary node starts only once this file exists (the node
        creates it when it is connected, e.g. the recorder once it has matched
        every publisher it must not miss).
    start_file : str
        The primary only: if set, its process is started with the others (it loads while they
        do) and the launcher creates this file once every ready file exists; the node must not
        begin before (the simulator's ``start_file`` parameter). Unset: the process itself is
        started only then.
    finishes_itself : bool
        After the primary exits, let this node exit by itself (up to a grace time)
        before it is signalled, e.g. the recorder draining its last messages.
    cpus : tuple of int
        CPUs the process (every thread of it) may run on; empty for any.
    batch_scheduling : bool
        Run it under ``SCHED_BATCH``: a thread it wakes does not preempt it (see :func:`pinned`).
    essential : bool
        Its ending before the primary aborts the flight (True), or is only noted (False).
    """

    name: str
    module: str
    parameters: dict = field(default_factory=dict)
    ready_file: str = ""
    start_file: str = ""
    finishes_itself: bool = False
    cpus: tuple[int, ...] = ()
    batch_scheduling: bool = False
    essential: bool = True


def write_node_params(run_dir: Path, node: NodeSpec) -> Path:
    """Write `node`'s parameter file ``run_dir/params/<name>.yaml`` (ROS 2 params-file layout); returns its path."""
    path = Path(run_dir) / "params" / f"{node.name}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump({node.name: {"ros__parameters": node.parameters}}, sort_keys=True))
    return path


@dataclass(frozen=True)
class NodeExit:
    """A node that ended before the primary.

    Attributes
    ----------
    node : str
    status : int
        Its exit status; negative: killed by that signal.
    wall_s : float
        Wall time [s] from the launch's start.
    """

    node: str
    status: int
    wall_s: float

    def describe(self) -> str:
        """E.g. ``"quad_fdd exited with status -9 (SIGKILL)"``."""
        if self.status < 0:
            try:
                name = signal.Signals(-self.status).name
            except ValueError:
                name = f"signal {-self.status}"
            return f"{self.node} exited with status {self.status} ({name})"
        return f"{self.node} exited with status {self.status}"


@dataclass
class LaunchResult:
    """How a launch ended.

    Attributes
    ----------
    exit_codes : dict of str to int
        Every node's exit status after the stop.
    wall_s : float
        Wall time of the whole launch [s].
    domain_id : int
    interrupted : bool
        SIGINT / SIGTERM stopped it.
    exits : tuple of NodeExit
        Nodes that ended before the primary, in order (the aborting one included).
    aborted : NodeExit or None
        The essential node (or the primary, with a non-zero status) whose end stopped the flight.
    timed_out : bool
        The wall-clock limit stopped it.
    """

    exit_codes: dict[str, int]
    wall_s: float
    domain_id: int
    interrupted: bool = False
    exits: tuple[NodeExit, ...] = ()
    aborted: NodeExit | None = None
    timed_out: bool = False

    @property
    def flew_to_the_end(self) -> bool:
        """The primary ended by itself with status 0."""
        return not (self.interrupted or self.aborted is not None or self.timed_out)


class Launch:
    """A running graph; use :meth:`run` (or start/wait/stop) from the main thread."""

    def __init__(self, nodes: list[NodeSpec], primary: str, run_dir: Path, timeout_s: float) -> None:
        if primary not in {n.name for n in nodes}:
            raise ValueError(f"primary node {primary!r} is not among {[n.name for n in nodes]}")
        self.nodes = nodes
        self.primary = primary
        self.run_dir = Path(run_dir)
        self.timeout_s = timeout_s
        self.processes: dict[str, subprocess.Popen] = {}
        self._lease = None
        self._stop_signal: int | None = None
        self._t0 = time.monotonic()
        self.exits: list[NodeExit] = []
        self.aborted: NodeExit | None = None
        self.timed_out = False

    @property
    def domain_id(self) -> int | None:
        """The ``ROS_DOMAIN_ID`` the graph flies on, once :meth:`start` has leased it (None before)."""
        return None if self._lease is None else self._lease.domain_id

    def start(self) -> None:
        """Lease a domain and start every node."""
        self._lease = lease_domain_id()
        env = isolated_environment(self._lease.domain_id)
        logs = self.run_dir / "logs"
        logs.mkdir(parents=True, exist_ok=True)
        start_file = next(n.start_file for n in self.nodes if n.name == self.primary)
        if start_file:
            Path(start_file).unlink(missing_ok=True)  # a previous launch's
        for node in sorted(self.nodes, key=lambda n: n.name == self.primary):  # the primary last
            if node.name == self.primary and not start_file:
                self._await_ready()
            params = write_node_params(self.run_dir, node)
            log = open(logs / f"{node.name}.log", "wb")
            cmd = [sys.executable, "-m", node.module, "--ros-args", "-r", f"__node:={node.name}", "--params-file", str(params)]
            self.processes[node.name] = subprocess.Popen(
                cmd,
                env=env,
                stdin=subprocess.DEVNULL,
                stdout=log,
                stderr=subprocess.STDOUT,
                start_new_session=True,
                preexec_fn=_start_node(node),
            )
            log.close()
        if start_file:
            self._await_ready()
            if self._stop_signal is None:
                Path(start_file).touch()

    def _await_ready(self) -> None:
        """Wait for every node's ready file (a node that dies meanwhile fails the launch)."""
        deadline = time.monotonic() + CONNECT_TIMEOUT_S
        pending = [n for n in self.nodes if n.ready_file]
        while pending and self._stop_signal is None:
            pending = [n for n in pending if not Path(n.ready_file).exists()]
            for name, proc in self.processes.items():
                if proc.poll() is not None:
                    raise LaunchError(self._failure(name, f"exited with status {proc.returncode} before the graph was connected"))
            if time.monotonic() > deadline:
                raise LaunchError(
                    f"node(s) {[n.name for n in pending]} not connected within {CONNECT_TIMEOUT_S:.0f} s (see their logs in {self.run_dir / 'logs'})"
                )
            time.sleep(0.02)

    def wait(self) -> None:
        """Block until the primary exits, an essential node ends, time runs out or a signal arrives (see the module docstring)."""
        deadline = time.monotonic() + self.timeout_s
        primary = self.processes[self.primary]
        specs = {n.name: n for n in self.nodes}
        noted: set[str] = set()
        while primary.poll() is None and self._stop_signal is None:
            for name, proc in self.processes.items():
                ended = proc.poll()
                if name == self.primary or ended is None or name in noted:
                    continue
                noted.add(name)
                if specs[name].finishes_itself and ended == 0:
                    continue
                self.exits.append(NodeExit(name, ended, time.monotonic() - self._t0))
                if specs[name].essential:
                    self.aborted = self.exits[-1]
                    return
            if time.monotonic() > deadline:
                self.timed_out = True
                return
            time.sleep(0.05)
        if self._stop_signal is None and primary.returncode != 0:
            self.exits.append(NodeExit(self.primary, primary.returncode, time.monotonic() - self._t0))
            self.aborted = self.exits[-1]

    def stop(self) -> dict[str, int]:
        """Stop every process still running (SIGINT, SIGTERM, SIGKILL), release the domain.

        Nodes that finish by themselves get a grace time first, unless the launch
        was interrupted or failed. A node whose ``closing_file`` parameter names a
        file that exists (the recorder, while it closes its bag) is never signalled
        then: each step first waits for that file to go, up to a generous bound
        (then it says so and goes on).
        """
        primary = self.processes.get(self.primary)
        if self._stop_signal is None and self.aborted is None and not self.timed_out and primary is not None and primary.poll() == 0:
            draining = [self.processes[n.name] for n in self.nodes if n.finishes_itself and n.name in self.processes]
            deadline = time.monotonic() + _STOP_GRACE_S
            while time.monotonic() < deadline and any(p.poll() is None for p in draining):
                time.sleep(0.02)
        # -- closing nodes (recorder): bounded wait before any signal; a close takes well under a
        # second, the bound is for a recorder stuck in it (a full disk), which SIGKILL then ends.
        close_wait_s = 120.0
        closing_files = {n.name: Path(n.parameters["closing_file"]) for n in self.nodes if n.parameters.get("closing_file") and n.name in self.processes}

        def closing() -> list[str]:
            return [name for name, f in closing_files.items() if self.processes[name].poll() is None and f.exists()]

        def await_closes() -> None:
            deadline = time.monotonic() + close_wait_s
            while closing() and time.monotonic() < deadline:
                time.sleep(0.02)
            for name in closing():
                marker = closing_files.pop(name)  # waited for once: from now on it is stopped like the others
                print(
                    f"launcher: node '{name}' still closing after {close_wait_s:.0f} s ({marker} exists); stopping it anyway (see {self._log(name)})",
                    file=sys.stderr,
                )

        # -- end of the closing-node wait
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            await_closes()
            running = [p for p in self.processes.values() if p.poll() is None]
            if not running:
                break
            for proc in running:
                try:
                    os.killpg(proc.pid, sig)  # its own session: reaches its children too
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + _STOP_GRACE_S
            while time.monotonic() < deadline and any(p.poll() is None for p in running):
                time.sleep(0.02)
        for proc in self.processes.values():
            proc.wait()
        if self._lease is not None:
            self._lease.release()
            self._lease = None
        return {name: proc.returncode for name, proc in self.processes.items()}

    def run(self) -> LaunchResult:
        """start + wait + stop, turning SIGINT/SIGTERM of this process into a clean stop."""
        self._t0 = t0 = time.monotonic()
        previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}

        def on_signal(signum, _frame):
            self._stop_signal = signum

        for s in previous:
            signal.signal(s, on_signal)
        try:
            self.start()
            domain = self._lease.domain_id
            self.wait()
        finally:
            codes = self.stop()
            for s, handler in previous.items():
                signal.signal(s, handler)
        return LaunchResult(
            codes,
            time.monotonic() - t0,
            domain,
            interrupted=self._stop_signal is not None,
            exits=tuple(self.exits),
            aborted=self.aborted,
            timed_out=self.timed_out,
        )

    def _log(self, name: str) -> Path:
        return self.run_dir / "logs" / f"{name}.log"

    def _failure(self, name: str, what: str) -> str:
        tail = ""
        try:
            tail = "\n    ".join(self._log(name).read_text(errors="replace").strip().splitlines()[-8:])
        except OSError:
            pass
        return f"node '{name}' {what}; log {self._log(name)}:\n    {tail}"
