"""Switching supervisor: does the observed switching respect the stored dwell-time certificates?

The chapter-6 stability results hold only for switching signals of a class:

- dwell time (seed Theorem 6.4.1): consecutive switches at least ``T_d`` apart;
- average dwell time (Theorem 6.4.2, the ADT condition (6.42)): on every interval ``[tau, t)`` the number
  of switches obeys ``N(tau, t) <= N_0 + (t - tau) / T_a*`` (chatter bound ``N_0``;
  ``N_0 = 1`` makes a dwell time ``T_d`` the special case ``T_a* = T_d``);
- asynchronous switching (Theorem 6.4.2 with the detection delay T_D): the controller
  follows the plant's mode within ``T_D``; a longer mismatch leaves the certified class.

The gain files store ``dwell_time_s``, ``average_dwell_time_s`` and
``detection_delay_s`` under ``certificates`` / ``achieved``; :class:`SwitchingCertificate`
reads them. :class:`SwitchingSupervisor` checks a switching signal online, one
switch at a time (the controller node reports each violation on ``/diagnostics``);
:func:`audit_switching` checks a recorded one, with the true mode when it is known.
The chapter-7 rules pick the gain from the state and are certified for every switching
they produce (Theorems 7.1-7.4): nothing to violate, only switches to count.

The worst interval for (6.64) starts just before one switch and ends just after
another, so checking every pair of switches ``i <= k``
``(k - i + 1) <= N_0 + (t_k - t_i) / T_a*`` is exact.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import Enum

from quad_control.gains.design import Design

#: Chatter bound N_0 used unless the caller says otherwise.
DEFAULT_CHATTER_BOUND = 1.0


class ViolationKind(Enum):
    """Which certified property a switching signal broke."""

    DWELL_TIME = "dwell_time"
    AVERAGE_DWELL_TIME = "average_dwell_time"
    DETECTION_DELAY = "detection_delay"
    #: A switch no certificate covers: from one motor's faulty controller straight to another's.
    UNCERTIFIED_TRANSITION = "uncertified_transition"


@dataclass(frozen=True)
class SwitchingCertificate:
    """What a design certifies about its switching signal.

    Attributes
    ----------
    design : str
        Gain-file name.
    dwell_time_s : float or None
        Minimum dwell time T_d [s], None if not certified.
    average_dwell_time_s : float or None
        Average dwell time T_a* [s], None if not certified.
    detection_delay_s : float or None
        Largest controller/plant mode mismatch T_D [s] the ADT certificate allows.
    chatter_bound : float
        N_0 of (6.64), >= 1.
    state_dependent : bool
        True for a chapter-7 rule (certified for any switching it produces).
    """

    design: str
    dwell_time_s: float | None = None
    average_dwell_time_s: float | None = None
    detection_delay_s: float | None = None
    chatter_bound: float = DEFAULT_CHATTER_BOUND
    state_dependent: bool = False

    def __post_init__(self) -> None:
        for name in ("dwell_time_s", "average_dwell_time_s", "detection_delay_s"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"SwitchingCertificate({self.design}).{name} = {value!r}: expected a time >= 0 s or None")
        if not (math.isfinite(self.chatter_bound) and self.chatter_bound >= 1.0):
            raise ValueError(f"SwitchingCertificate({self.design}).chatter_bound = {self.chatter_bound!r}: expected N_0 >= 1")

    @classmethod
    def from_design(cls, design: Design, chatter_bound: float = DEFAULT_CHATTER_BOUND, state_dependent: bool = False) -> SwitchingCertificate:
        """The certificate stored in a gain file (``certificates``, falling back to ``achieved``)."""

        def number(key: str) -> float | None:
            for table in (design.certificates, design.achieved):
                value = table.get(key) if isinstance(table, Mapping) else None
                if isinstance(value, (int, float)) and not isinstance(value, bool):
                    return float(value)
            return None

        return cls(
            design=design.name,
            dwell_time_s=number("dwell_time_s"),
            average_dwell_time_s=number("average_dwell_time_s"),
            detection_delay_s=number("detection_delay_s"),
            chatter_bound=chatter_bound,
            state_dependent=state_dependent,
        )

    def describe(self) -> str:
        """One line for logs and reports."""
        if self.state_dependent:
            return f"{self.design}: state-dependent rule, certified for any switching it produces"
        parts = [f"T_d = {self.dwell_time_s:g} s" if self.dwell_time_s is not None else "no T_d"]
        parts.append(f"T_a* = {self.average_dwell_time_s:g} s (N_0 = {self.chatter_bound:g})" if self.average_dwell_time_s is not None else "no T_a*")
        if self.detection_delay_s is not None:
            parts.append(f"T_D = {self.detection_delay_s:g} s")
        return f"{self.design}: " + ", ".join(parts)


@dataclass(frozen=True)
class SwitchingViolation:
    """One breach of a certificate.

    Attributes
    ----------
    kind : ViolationKind
    t_s : float
        When it became a breach [s].
    observed, required : float
        The measured quantity and its certified bound (see `message` for which).
    message : str
        Human-readable explanation.
    """

    kind: ViolationKind
    t_s: float
    observed: float
    required: float
    message: str


class SwitchingSupervisor:
    """Online check of switch times against a :class:`SwitchingCertificate`.

    Parameters
    ----------
    certificate : SwitchingCertificate

    Attributes
    ----------
    switch_times : list of float
        Times [s] of the switches seen so far.
    violations : list of SwitchingViolation
    """

    def __init__(self, certificate: SwitchingCertificate) -> None:
        self.certificate = certificate
        self.switch_times: list[float] = []
        self.violations: list[SwitchingViolation] = []
        self._last_mode: object = None

    def observe(self, t_s: float, mode: object) -> tuple[SwitchingViolation, ...]:
        """Record the active mode at `t_s` [s] (non-decreasing); return the violations this sample creates."""
        if self._last_mode is None or mode == self._last_mode:
            self._last_mode = mode
            return ()
        self._last_mode = mode
        return self.switch(t_s)

    def switch(self, t_s: float) -> tuple[SwitchingViolation, ...]:
        """Record a switch at `t_s` [s]; return the violations it creates."""
        if self.switch_times and t_s < self.switch_times[-1]:
            raise ValueError(f"SwitchingSupervisor.switch: t = {t_s} s is before the previous switch at {self.switch_times[-1]} s")
        self.switch_times.append(float(t_s))
        found = () if self.certificate.state_dependent else self._dwell(t_s) + self._average_dwell(t_s)
        self.violations.extend(found)
        return found

    def _dwell(self, t_s: float) -> tuple[SwitchingViolation, ...]:
        required = self.certificate.dwell_time_s
        if required is None or len(self.switch_times) < 2:
            return ()
        gap = t_s - self.switch_times[-2]
        if gap >= required:
            return ()
        return (
            SwitchingViolation(
                ViolationKind.DWELL_TIME,
                t_s,
                gap,
                required,
                f"t = {t_s:.3f} s: switched {gap:.4g} s after the previous switch; certified dwell time T_d = {required:.4g} s",
            ),
        )

    def _average_dwell(self, t_s: float) -> tuple[SwitchingViolation, ...]:
        t_a = self.certificate.average_dwell_time_s
        if t_a is None or t_a <= 0.0:
            return ()
        n0, times = self.certificate.chatter_bound, self.switch_times
        k = len(times) - 1
        # Only the interval ending at this switch is new; report the start that breaks (6.64) most.
        excess, start = max(((k - i + 1) - (n0 + (t_s - times[i]) / t_a), i) for i in range(k + 1))
        if excess <= 1e-9:
            return ()
        count, span = k - start + 1, t_s - times[start]
        allowed = n0 + span / t_a
        return (
            SwitchingViolation(
                ViolationKind.AVERAGE_DWELL_TIME,
                t_s,
                float(count),
                allowed,
                f"t = {t_s:.3f} s: {count} switches in [{times[start]:.3f}, {t_s:.3f}] s; (6.64) allows N_0 + span / T_a* = {allowed:.3g} (T_a* = {t_a:.4g} s)",
            ),
        )


class MotorPairSupervisor:
    """Online check of a chapter-6 loop with a faulty controller per motor.

    Each per-motor design certifies its own pair (healthy, faulty for motor m)
    (:mod:`quad_control.gains.catalogue`): a switch into or out of motor m's faulty
    mode is checked against m's certificate, with m's earlier switches. A switch from
    one motor's faulty controller straight to another's (the detector moved its
    isolation) is in no pair: it is reported as :attr:`ViolationKind.UNCERTIFIED_TRANSITION`
    and counted in the new pair.

    Parameters
    ----------
    certificates : mapping of int to SwitchingCertificate
        By faulty motor (1..4).
    motor : int
        The pair in force at the start (its certificate is :attr:`certificate` until a fault).

    Attributes
    ----------
    violations : list of SwitchingViolation
        Of every pair, in time order.
    """

    def __init__(self, certificates: Mapping[int, SwitchingCertificate], motor: int) -> None:
        if motor not in certificates:
            raise ValueError(f"MotorPairSupervisor: motor {motor!r} has no certificate; motors {sorted(certificates)}")
        self.pairs = {m: SwitchingSupervisor(c) for m, c in certificates.items()}
        self.motor = motor
        self.violations: list[SwitchingViolation] = []

    @property
    def certificate(self) -> SwitchingCertificate:
        """The certificate of the pair in force (the last motor whose faulty mode flew)."""
        return self.pairs[self.motor].certificate

    @property
    def switch_times(self) -> list[float]:
        """Times [s] of every switch so far."""
        return sorted(t for s in self.pairs.values() for t in s.switch_times)

    def switch(self, t_s: float, motor: int, from_motor: int | None = None) -> tuple[SwitchingViolation, ...]:
        """A switch at `t_s` [s] into or out of `motor`'s faulty mode; `from_motor`: it left that motor's faulty mode straight for `motor`'s."""
        found: tuple[SwitchingViolation, ...] = ()
        if from_motor is not None and from_motor != motor:
            found = (
                SwitchingViolation(
                    ViolationKind.UNCERTIFIED_TRANSITION,
                    t_s,
                    float(from_motor),
                    float(motor),
                    f"t = {t_s:.3f} s: switched from the faulty controller of motor {from_motor} straight to motor {motor}'s; no certificate covers it",
                ),
            )
        self.motor = motor
        found += self.pairs[motor].switch(t_s)
        self.violations.extend(found)
        return found


def mode_mismatches(t: Sequence[float], plant_mode: Sequence[int], controller_mode: Sequence[int]) -> tuple[tuple[float, float], ...]:
    """Intervals ``(start, end)`` [s] where the controller's mode differs from the plant's.

    Parameters
    ----------
    t : sequence of float, shape (n,)
        Sample times [s], increasing.
    plant_mode, controller_mode : sequence of int, shape (n,)
        True mode and controller index per sample (same numbering).
    """
    if not (len(t) == len(plant_mode) == len(controller_mode)):
        raise ValueError(f"mode_mismatches: got {len(t)} times, {len(plant_mode)} plant modes, {len(controller_mode)} controller modes")
    spans, start = [], None
    for k, (a, b) in enumerate(zip(plant_mode, controller_mode)):
        if a != b and start is None:
            start = float(t[k])
        elif a == b and start is not None:
            spans.append((start, float(t[k])))
            start = None
    if start is not None:
        spans.append((start, float(t[-1])))
    return tuple(spans)


def audit_switching(
    t: Sequence[float],
    controller_mode: Sequence[int],
    certificate: SwitchingCertificate,
    plant_mode: Sequence[int] | None = None,
) -> tuple[SwitchingViolation, ...]:
    """Check a recorded switching signal: dwell time, (6.64), and the mismatch bound T_D when the true mode is given.

    Parameters
    ----------
    t : sequence of float, shape (n,)
        Sample times [s].
    controller_mode : sequence of int, shape (n,)
        Active controller index per sample.
    certificate : SwitchingCertificate
    plant_mode : sequence of int, optional, shape (n,)
        True mode per sample in the controller's numbering.

    Returns
    -------
    tuple of SwitchingViolation
        In time order.
    """
    if len(t) != len(controller_mode):
        raise ValueError(f"audit_switching: {len(t)} times but {len(controller_mode)} controller modes")
    supervisor = SwitchingSupervisor(certificate)
    for time, mode in zip(t, controller_mode):
        supervisor.observe(float(time), int(mode))
    found = list(supervisor.violations)
    limit = certificate.detection_delay_s
    if plant_mode is not None and limit is not None and not certificate.state_dependent:
        # One sample of slack: the controller can act on a decision one period after the sample it is about.
        slack = float(t[1] - t[0]) if len(t) > 1 else 0.0
        for start, end in mode_mismatches(t, plant_mode, controller_mode):
            if end - start > limit + slack + 1e-9:
                found.append(
                    SwitchingViolation(
                        ViolationKind.DETECTION_DELAY,
                        end,
                        end - start,
                        limit,
                        f"t = {start:.3f}-{end:.3f} s: controller mode differed from the plant's for {end - start:.3f} s; the ADT certificate "
                        f"assumes at most T_D = {limit:.4g} s",
                    )
                )
    return tuple(sorted(found, key=lambda v: v.t_s))
