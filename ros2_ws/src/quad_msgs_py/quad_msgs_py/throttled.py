"""A yes/no question re-asked at most once per period of wall time (e.g. "is anyone subscribed?")."""

from __future__ import annotations

import math
import time
from collections.abc import Callable


class Throttled:
    """``check()`` answers `question()`, asked again only once `period_s` of wall time has passed.

    Graph lookups (matched subscriptions) cost a few µs, and the hot paths that
    need them run every control period; a new answer is seen within `period_s`.

    Parameters
    ----------
    question : callable () -> bool
        The lookup.
    period_s : float
        Wall time [s] between lookups (monotonic clock).
    """

    __slots__ = ("_question", "_period_s", "_answer", "_asked_at")

    def __init__(self, question: Callable[[], bool], period_s: float) -> None:
        if not (math.isfinite(period_s) and period_s >= 0.0):
            raise ValueError(f"Throttled: period_s = {period_s!r}, expected a finite time >= 0 s")
        self._question, self._period_s = question, period_s
        self._answer = False
        self._asked_at = -math.inf

    def check(self) -> bool:
        """The latest answer, asking again if it is older than the period."""
        now = time.monotonic()
        if now - self._asked_at >= self._period_s:
            self._answer = bool(self._question())
            self._asked_at = now
        return self._answer
