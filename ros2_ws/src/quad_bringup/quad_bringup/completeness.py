"""Is every sample in the bag? Per-sample streams counted against the simulator's own sample count.

The simulator publishes N samples (its final ``/diagnostics`` status says
``samples``); each per-sample stream of the graph carries one message per sample:
``/clock``, the sensors, the ground truth and the delivered forces (simulator), the
rotor commands and the controller state (controller), the decisions and the
residuals (detector). A stream of a node that ended during the flight (the
detector, when a fallback took over from it) is short by design: it is reported as
ended, not as lost.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from quad_bringup.flight_log import FlightLog
from quad_msgs_py import topics

#: The per-sample topics each node publishes.
PUBLISHED: Mapping[str, tuple[topics.Topic, ...]] = {
    "quad_sim": (topics.CLOCK, topics.SENSORS, topics.GROUND_TRUTH, topics.ROTOR_FORCES),
    "quad_control": (topics.ROTOR_COMMANDS, topics.CONTROL_STATE),
    "feedforward": (topics.ROTOR_COMMANDS,),
    "quad_fdd": (topics.FDD_DECISION, topics.FDD_RESIDUALS),
}


@dataclass(frozen=True)
class StreamCount:
    """One per-sample stream of a bag.

    Attributes
    ----------
    topic : str
    publisher : str
        The node publishing it.
    expected : int
        Samples the simulator published.
    recorded : int
        Messages the bag holds for it (foreign and broken ones left out).
    ended : bool
        Its publisher ended during the flight: a shortfall is its end, not a loss.
    """

    topic: str
    publisher: str
    expected: int
    recorded: int
    ended: bool

    @property
    def lost(self) -> int:
        """Samples missing from a stream whose publisher flew to the end (0 otherwise)."""
        return 0 if self.ended else max(0, self.expected - self.recorded)

    def describe(self) -> str:
        """One line, e.g. ``/quad/fdd/residuals: 31148 of 31251 samples (103 lost)``."""
        text = f"{self.topic}: {self.recorded} of {self.expected} samples"
        if self.ended and self.recorded < self.expected:
            return f"{text} ({self.publisher} ended during the flight)"
        return f"{text} ({self.lost} lost)" if self.lost else text


def stream_counts(log: FlightLog, nodes: Iterable[str], ended: Iterable[str] = ()) -> tuple[StreamCount, ...]:
    """Every per-sample stream of the graph's `nodes`, counted in `log`.

    Parameters
    ----------
    log : FlightLog
        Read from the bag (its ``counts`` and ``rejected``, and the simulator's final status).
    nodes : iterable of str
        The graph's nodes (names of :data:`PUBLISHED`; others publish no per-sample stream).
    ended : iterable of str
        Nodes that ended during the flight.

    Returns
    -------
    tuple of StreamCount
        The expected count is the simulator's ``samples`` status value, or the number of
        ground-truth samples when the bag lacks the final status.
    """
    expected = _expected_samples(log)
    gone = set(ended)
    out = []
    for node in nodes:
        for topic in PUBLISHED.get(node, ()):
            recorded = log.counts.get(topic.name, 0) - log.rejected.get(topic.name, 0)
            out.append(StreamCount(topic.name, node, expected, max(0, recorded), node in gone))
    return tuple(out)


def _expected_samples(log: FlightLog) -> int:
    try:
        return int(log.sim_status["samples"])
    except (KeyError, ValueError):
        return int(log.t.size)


def losses(counts: Iterable[StreamCount]) -> tuple[StreamCount, ...]:
    """The streams that lost samples."""
    return tuple(c for c in counts if c.lost)
