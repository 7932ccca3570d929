"""Unrecoverable verdicts: when the detector's decision shows a fault no scheme of the flight is designed to recover.

Pure core of :class:`~quad_control.flight_controller.FlightController`'s verdicts (no ROS).
A verdict names the motors and the reason; the controller declares it once per cause
(its ``unrecoverable`` status, the report's ``unrecoverable`` KPI and ``quad run``'s exit
status 4). Each rule judges what the flight's scheme is designed for, from the detector's
decision (the motors declared faulty) and its residuals d_i [N] (delivered minus commanded
input, :mod:`quad_fdd.observer`):

Chapter 6 (switched H-inf, seed 6.2-6.4), besides the pairs no scheme flies (two adjacent
motors, three or more; :mod:`quad_control.flight_controller`):

- :func:`trim_shortfall`: the faulty-mode trim (:meth:`~quad_control.inner_loop.InnerLoop.trim`)
  puts the faulty motor's delivered force F on it and on its opposite (to balance its
  torque about the other arm) and the rest of the weight on the carrying pair. Each
  carrying rotor must trim within [margin, F_max - margin] of the vehicle model's rotor
  limits [0, F_max]: the trim is its authority one way (a rotor delivers no negative
  force), and the faulty design is linear about that trim. The margin,
  :data:`TRIM_MARGIN_FRACTION` of the hover force, is a reading of issue 13's fault matrix,
  not a certificate: stuck at 1.8 m g/4 the pair trims at ~0.2 N each and the vehicle is
  lost; stuck at the hover force (1.15 N each) it is held. It declares a stuck force above
  1.6 m g/4 (or, in a pair, the pair's forces above 3.2 m g/4).
- :func:`tilt_beyond`: a fault declared while the vehicle is tilted :data:`MAX_FAULTY_TILT_DEG`
  or more: the faulty designs are linearisations about hover (6.2), and no certificate
  covers a recovery from there (a late decision: T_D = 0.5 s of the healthy controller on a
  motor stuck at 0.3 m g/4 tilts the vehicle past 50 deg before the switch).

Chapter 7 (min-switching state feedback on a polytope, seed 7.3-7.5): the design is
certified for a loss of effectiveness k in [k_min, 1] of one motor (the gain file's model:
``faulty_motor``, ``degraded_effectiveness`` = k_min; :class:`Polytope`). The loop reads no
decision; a detector flying beside it (the controller's ``monitor_detector``) tells
:class:`PolytopeJudge` when the fault is outside: another motor, two motors, or the
polytope's motor delivering a fraction of its command outside [k_min, 1] (lost, stuck,
weakened beyond the design).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from quad_control.gains.design import Design
from quad_control.inner_loop import opposite
from quad_sim.params import VehicleParams

#: Least trim [N] of a carrying rotor, as a fraction of the hover force m g / 4 (also kept below F_max); see the module docstring.
TRIM_MARGIN_FRACTION = 0.4
#: Tilt [deg] (|roll| or |pitch|) from which a flight in faulty mode is declared (see the module docstring; a recovered flight
#: of issue 13 peaks below 30 deg, the envelope loses the vehicle at 76.7 deg).
MAX_FAULTY_TILT_DEG = 45.0
_MAX_FAULTY_TILT_RAD = math.radians(MAX_FAULTY_TILT_DEG)
#: Chapter 7: margin on the effectiveness estimate beyond [k_min, 1] before it counts as outside (its noise at the seed's
#: sensor noise is ~0.02; a fault on the polytope's vertex, k = k_min, must not be declared).
EFFECTIVENESS_MARGIN = 0.1
#: Chapter 7: how long [s] a decision must show the fault outside the polytope before the verdict (a decision flickering
#: during isolation, a transient of the estimate, never gives one).
OUTSIDE_FOR_S = 0.05
#: Chapter 7: no effectiveness is read for this long [s] after the decision (the estimate starts from one sample).
SETTLE_S = 0.05
#: Chapter 7: largest misfit of the least-squares effectiveness for a loss of effectiveness (<= 0.09 in issue 13's matrix).
MAX_MISFIT = 0.3
#: Chapter 7: time constant [s] of the low-pass on a faulty motor's command and delivered input (as the chapter-6 estimate's).
ESTIMATE_TIME_CONSTANT_S = 0.05
#: Chapter 7: least low-passed command [N] whose ratio is read as an effectiveness (below it the ratio is noise).
MIN_COMMAND_N = 0.1


@dataclass(frozen=True)
class Verdict:
    """A fault no scheme of the flight recovers.

    Attributes
    ----------
    t_s : float
        When it was declared [s].
    motors : tuple of int
        The motors concerned, ascending.
    reason : str
        Why, in one sentence.
    """

    t_s: float
    motors: tuple[int, ...]
    reason: str

    def describe(self) -> str:
        """``t = 5.092 s: motors 2, 3: ...``: one line for logs and reports."""
        which = "motor" if len(self.motors) == 1 else "motors"
        return f"t = {self.t_s:.3f} s: {which} {', '.join(map(str, self.motors))}: {self.reason}"


# --- chapter 6 -------------------------------------------------------------------------------------


def trim_shortfall(delivered: Mapping[int, float], motor: int, params: VehicleParams, margin_fraction: float = TRIM_MARGIN_FRACTION) -> str | None:
    """Why no faulty-mode trim holds the vehicle with `motor` delivering what it does, or None if one does.

    Parameters
    ----------
    delivered : mapping of int to float
        Delivered-force estimates [N] of the faulty motors (`motor`, and its opposite if faulty too).
    motor : int
        The motor (1..4) whose faulty controller flies.
    params : VehicleParams
        The design model: weight m g [N], rotor limits [N].
    margin_fraction : float
        Least carrying-rotor trim, and least distance below F_max, as a fraction of m g / 4.

    Returns
    -------
    str or None
        One sentence naming the forces and the limit (see the module docstring).
    """
    f_m = float(delivered[motor])
    f_o = float(delivered.get(opposite(motor), f_m))
    carrying = 0.5 * (params.weight - f_m - f_o)  # each rotor of the other pair, at hover (the trim of InnerLoop.trim)
    margin = margin_fraction * params.hover_force
    low, high = params.min_rotor_force + margin, params.max_rotor_force - margin
    if low <= carrying <= high:
        return None
    forces = ", ".join(f"M{m} {f:.2f} N" for m, f in sorted(delivered.items()))
    balance = "with its opposite matching it to balance the torque" if opposite(motor) not in delivered else "with the faulty pair at that"
    bound = f"below the least {low:.2f} N" if carrying < low else f"above the most {high:.2f} N"
    return (
        f"stuck at {forces}: {balance}, the carrying pair lifts the rest of the weight m g = {params.weight:.2f} N at {carrying:.2f} N per rotor, "
        f"{bound} (rotor limits [{params.min_rotor_force:g}, {params.max_rotor_force:g}] N, margin {margin_fraction:g} m g/4): no trim holds the vehicle"
    )


def tilt_beyond(measured: Sequence[float], limit_deg: float = MAX_FAULTY_TILT_DEG) -> float | None:
    """The tilt [deg] (larger of |roll|, |pitch|) of the 12-state `measured` if it is `limit_deg` or more, else None."""
    limit = _MAX_FAULTY_TILT_RAD if limit_deg == MAX_FAULTY_TILT_DEG else math.radians(limit_deg)  # per faulty sample: no conversion
    phi, theta = abs(float(measured[0])), abs(float(measured[1]))
    if phi < limit and theta < limit:
        return None
    return math.degrees(max(phi, theta))


# --- chapter 7 -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Polytope:
    """What a chapter-7 design certifies: a loss of effectiveness k in [min_effectiveness, 1] of `motor` (seed 7.2).

    Attributes
    ----------
    design : str
        Gain file name.
    motor : int
        The motor (1..4) whose effectiveness the polytope's degraded vertex lowers.
    min_effectiveness : float
        k_min, the degraded vertex (``degraded_effectiveness`` of the gain file's model).
    """

    design: str
    motor: int
    min_effectiveness: float

    def __post_init__(self) -> None:
        if self.motor not in (1, 2, 3, 4):
            raise ValueError(f"Polytope {self.design}: faulty_motor = {self.motor!r}, expected 1..4")
        if not (0.0 <= self.min_effectiveness <= 1.0):
            raise ValueError(f"Polytope {self.design}: degraded_effectiveness = {self.min_effectiveness!r}, expected in [0, 1]")

    @classmethod
    def from_design(cls, design: Design) -> Polytope:
        """The polytope of a chapter-7 gain file (its model's ``faulty_motor`` and ``degraded_effectiveness``)."""
        args = design.model_args
        if "degraded_effectiveness" not in args:
            raise ValueError(f"{design.name}: model {design.model!r} has no 'degraded_effectiveness': not a loss-of-effectiveness polytope")
        return cls(design.name, int(args.get("faulty_motor", 3)), float(args["degraded_effectiveness"]))

    def describe(self) -> str:
        """``loss of effectiveness of motor 3, k in [0.5, 1] (ch7_switched_hinf_min)``."""
        return f"loss of effectiveness of motor {self.motor}, k in [{self.min_effectiveness:g}, 1] ({self.design})"


class PolytopeJudge:
    """Chapter 7: which detector decisions show a fault outside the design's :class:`Polytope`; call :meth:`update` every sample.

    The polytope's motor, declared faulty, is inside while it delivers k times its command,
    k in [k_min, 1]. Its commands C and delivered inputs D = C + d are low-passed as
    second moments (time constant :data:`ESTIMATE_TIME_CONSTANT_S`), which give the
    least-squares effectiveness ``k = E[DC] / E[C^2]`` and the misfit
    ``1 - E[DC]^2 / (E[D^2] E[C^2])`` (0 when D follows C in proportion, as any loss of
    effectiveness does; towards 1 for a stuck motor under a moving command). Outside: k
    beyond [k_min, 1] by more than :data:`EFFECTIVENESS_MARGIN`, a misfit above
    :data:`MAX_MISFIT`, or a force delivered with no command; each held :data:`OUTSIDE_FOR_S`
    after :data:`SETTLE_S` of estimate (read from one sample, the first ratio is noise).
    The chapter-7 loop's command moves fast (its gain switches with the state), and the
    observer's residual lags it, so k reads between the true one and 1 (a 30 % loss as
    ~0.9, a 50 % loss as 0.6-0.8, an 80 % loss as ~0.23 in issue 13's matrix): the margin
    keeps the polytope's own vertex inside.

    Parameters
    ----------
    polytope : Polytope
    dt : float
        Sample period [s].
    """

    def __init__(self, polytope: Polytope, dt: float) -> None:
        if not (dt > 0.0 and math.isfinite(dt)):
            raise ValueError(f"PolytopeJudge: dt = {dt!r} s, expected > 0")
        self.polytope = polytope
        self._low, self._high = polytope.min_effectiveness - EFFECTIVENESS_MARGIN, 1.0 + EFFECTIVENESS_MARGIN
        self._settle = round(SETTLE_S / dt)
        self._hold = max(1, round(OUTSIDE_FOR_S / dt))
        self._gain = 1.0 - math.exp(-dt / ESTIMATE_TIME_CONSTANT_S)
        self._faulty: tuple[int, ...] = ()
        self._moments: list[float] | None = None  # E[C], E[D], E[DC], E[C^2], E[D^2] of the polytope's motor while faulty
        self._age = 0  # samples of the current decision
        self._outside = 0  # samples in a row the decision has shown a fault outside the polytope

    def effectiveness(self) -> tuple[float | None, float | None]:
        """(least-squares k, misfit) of the polytope's motor while it alone is declared faulty; None where no command is read."""
        m = self._moments
        if self._faulty != (self.polytope.motor,) or m is None or m[3] < MIN_COMMAND_N**2:
            return None, None
        k = m[2] / m[3]
        return k, (1.0 - m[2] * m[2] / (m[4] * m[3]) if m[4] > 0.0 else 0.0)

    def update(self, faulty: Sequence[int], residuals: Sequence[float] | None, sent: Sequence[float] | None) -> tuple[tuple[int, ...], str] | None:
        """Feed one decision; the (motors, reason) of a fault outside the polytope once it has held, else None.

        Parameters
        ----------
        faulty : sequence of int
            Motors (1..4) the detector declares faulty.
        residuals : sequence of 4 float, optional
            Its residuals d_1..d_4 [N], relative to `sent`.
        sent : sequence of 4 float, optional
            The rotor commands [N] the residuals are relative to.
        """
        faulty = tuple(faulty)
        if faulty != self._faulty:
            self._faulty, self._moments, self._age, self._outside = faulty, None, 0, 0
        if not faulty:
            return None
        self._age += 1
        reason = self._reason(faulty, residuals, sent)
        self._outside = self._outside + 1 if reason else 0
        return (faulty, reason) if reason and self._outside >= self._hold else None

    def _reason(self, faulty: tuple[int, ...], residuals: Sequence[float] | None, sent: Sequence[float] | None) -> str:
        motor = self.polytope.motor
        only = f"the chapter-7 design certifies a {self.polytope.describe()} only"
        if len(faulty) > 1:
            return f"{len(faulty)} motors faulty: {only}"
        if faulty[0] != motor:
            return f"motor {faulty[0]} faulty: {only}"
        if residuals is None or sent is None:
            return ""
        c = float(sent[motor - 1])
        d = max(0.0, c + float(residuals[motor - 1]))  # a rotor delivers no negative force
        sample = (c, d, d * c, c * c, d * d)
        m = self._moments
        if m is None:
            self._moments = list(sample)
        else:
            g = self._gain
            for i, v in enumerate(sample):
                m[i] += g * (v - m[i])
        if self._age <= self._settle:
            return ""
        k, misfit = self.effectiveness()
        m = self._moments
        assert m is not None
        certified = f"outside the effectiveness range [{self.polytope.min_effectiveness:g}, 1] {self.polytope.design} is certified for"
        if k is None:
            if math.sqrt(m[4]) < 2.0 * MIN_COMMAND_N:
                return ""
            return f"motor {motor} delivers {m[1]:.2f} N with no command (stuck), {certified}"
        if misfit is not None and misfit > MAX_MISFIT:
            return f"the force of motor {motor} does not follow its command in proportion (misfit {misfit:.2f}): lost or stuck, {certified}"
        if self._low <= k <= self._high:
            return ""
        what = "lost or stuck low" if k < self._low else "stuck high"
        return f"motor {motor} delivers {k:.2f} of its command ({m[1]:.2f} N of {m[0]:.2f} N): {what}, {certified}"
