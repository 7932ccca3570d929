"""The controller's per-sample loop without ROS: readings paired with the detector's decisions by stamp.

:class:`quad_control.node.ControllerNode` converts messages and hands them to a
:class:`ControllerPipeline`; the ROS-free flight harness feeds the same class with
the simulator's samples and the detector pipeline's decisions, so both fly the
same controller sample for sample.

Decision timing. The controller answers the sample stamped t_k with the
detector's decision on t_{k-1}: the newest one that can exist without putting the
detector on the critical path (the decision on t_k needs the reading of t_k, which
the controller is answering at that moment). The first sample answered has no
decision before it and flies the healthy mode.

- **lockstep** (:attr:`PipelineTiming.LOCKSTEP`): the sample waits until that
  decision is in, so the flight never depends on message arrival order or on the
  machine's load. Simulated time stands still while it waits, so no count of
  samples or seconds can tell a slow detector from a dead one: the detector is
  declared gone by the graph (:meth:`ControllerPipeline.detector_gone`, e.g. the
  node sees its publisher disappear), and the waiting sample is answered by the
  fallback.
- **realtime** (:attr:`PipelineTiming.REALTIME`): the simulator does not wait for
  the controller, so neither does the controller: a sample whose decision is not in
  is answered with the newest decision received (the mode in force), and after
  ``detector_timeout_samples`` samples in a row without their decision the fallback
  flies. Counted in samples, not in wall time.

Fallback: a chapter-6 loop hands the vehicle to its chapter-7 fallback
(:meth:`~quad_control.flight_controller.FlightController.fall_back`), latched for the
rest of the flight; from then on no decision is read.
"""

from __future__ import annotations

from collections.abc import Sequence
from enum import Enum
from typing import NamedTuple

from quad_control.flight_controller import ControlOutput, FlightController

NS_PER_S = 1_000_000_000
#: Readings buffered while the decision they wait for is missing (lockstep never has more than one).
MAX_PENDING = 1000


class PipelineTiming(Enum):
    """How a sample's answer waits for its decision (see the module docstring)."""

    LOCKSTEP = "lockstep"
    REALTIME = "realtime"


class Answer(NamedTuple):
    """The controller's answer to one sensor sample.

    Attributes
    ----------
    stamp_ns : int
        Stamp of the sample answered [ns] (the rotor command carries it).
    output : ControlOutput
        Forces, controller state, mode, switch and certificate violations.
    fallback : str
        Why the fallback began flying at this sample; "" on every other sample.
    """

    stamp_ns: int
    output: ControlOutput
    fallback: str


class ControllerPipeline:
    """Pairs sensor readings with decisions by stamp and runs the :class:`FlightController` (see the module docstring).

    Parameters
    ----------
    controller : FlightController
    period_ns : int
        Sample period [ns].
    reads_decisions : bool
        The inner loop switches on the detector's decisions (chapter 6, mode source ``fdd``).
    timing : PipelineTiming
    detector_timeout_samples : int
        Realtime timing: samples in a row without their decision before the fallback flies.
    """

    def __init__(
        self,
        controller: FlightController,
        *,
        period_ns: int,
        reads_decisions: bool,
        timing: PipelineTiming = PipelineTiming.LOCKSTEP,
        detector_timeout_samples: int = 25,
    ) -> None:
        if period_ns <= 0 or detector_timeout_samples < 1:
            raise ValueError(f"ControllerPipeline: period_ns = {period_ns}, detector_timeout_samples = {detector_timeout_samples}: expected > 0")
        self.controller = controller
        self.period_ns = period_ns
        self.timing = timing
        self._reads = reads_decisions
        self._timeout = detector_timeout_samples
        self._samples: dict[int, Sequence[float]] = {}
        self._decisions: dict[int, tuple[tuple[int, ...], tuple[float, ...] | None]] = {}
        self._held: tuple[tuple[int, ...], tuple[float, ...] | None] = ((), None)  # realtime: the newest decision received, and its stamp
        self._held_ns = -1
        self._missed = 0  # realtime: samples in a row answered without their decision
        self._gone = ""  # why the detector is gone, once it is

    @property
    def reads_decisions(self) -> bool:
        """True while answers wait for (lockstep) or use (realtime) the detector's decisions."""
        return self._reads and self.controller.reads_fault_mode

    @property
    def awaited_decision_ns(self) -> int | None:
        """Lockstep: stamp of the decision the oldest waiting sample needs, None if nothing waits for one."""
        if not self._samples or not self.reads_decisions or self.controller.steps == 0:
            return None
        previous = min(self._samples) - self.period_ns
        return None if previous in self._decisions else previous

    def add_sensor(self, stamp_ns: int, measured: Sequence[float]) -> list[Answer]:
        """Take the reading (12-state) of the sample stamped `stamp_ns` [ns]; return the answers it completes, oldest first."""
        self._samples[stamp_ns] = measured
        if len(self._samples) > MAX_PENDING:
            del self._samples[min(self._samples)]
        return self._drain()

    def add_decision(self, stamp_ns: int, faulty_motors: tuple[int, ...], residuals: tuple[float, ...] | None = None) -> list[Answer]:
        """Take the detector's decision on the sample stamped `stamp_ns` [ns] (motors 1..4 declared faulty, and its residuals d_1..d_4 [N])."""
        if self.reads_decisions:
            decision = (faulty_motors, residuals)
            self._decisions[stamp_ns] = decision
            if len(self._decisions) > MAX_PENDING:
                del self._decisions[min(self._decisions)]
            if stamp_ns > self._held_ns:
                self._held, self._held_ns = decision, stamp_ns
        return self._drain()

    def detector_gone(self, reason: str) -> list[Answer]:
        """The detector has gone (its node exited, its publisher vanished): fall back from the waiting sample on.

        Without a fallback the answers keep waiting (lockstep) or keep the mode in force (realtime).
        """
        if not self._gone:
            self._gone = reason
        return self._drain()

    def _drain(self) -> list[Answer]:
        answers = []
        while self._samples:
            stamp = min(self._samples)
            fallback = ""
            decision: tuple[tuple[int, ...], tuple[float, ...] | None] = ((), None)
            if self.reads_decisions:
                decision_or_none = self._decision_for(stamp)
                if decision_or_none is None:
                    reason = self._gone or self._realtime_timeout()
                    if not (reason and self.controller.fall_back(stamp / NS_PER_S, reason)):
                        if self.timing is PipelineTiming.LOCKSTEP:
                            return answers
                        decision_or_none = self._held
                    else:
                        fallback = reason
                decision = decision_or_none or ((), None)
            answers.append(Answer(stamp, self.controller.step(stamp / NS_PER_S, self._samples.pop(stamp), *decision), fallback))
        return answers

    def _decision_for(self, stamp: int) -> tuple[tuple[int, ...], tuple[float, ...] | None] | None:
        """The decision (faulty motors, residuals) on the sample before `stamp` (popped, older ones dropped); healthy before the first "
        "answer; None while missing."""
        if self.controller.steps == 0:
            return ((), None)
        previous = stamp - self.period_ns
        decisions = self._decisions
        if previous not in decisions:
            return None
        decision = decisions.pop(previous)
        if decisions:
            for old in [s for s in decisions if s < previous]:
                del decisions[old]
        self._missed = 0
        return decision

    def _realtime_timeout(self) -> str:
        """Realtime: count a sample without its decision; the reason to fall back once too many came in a row."""
        if self.timing is not PipelineTiming.REALTIME:
            return ""
        self._missed += 1
        if self._missed < self._timeout:
            return ""
        return f"no detector decision for {self._missed} samples in a row"
