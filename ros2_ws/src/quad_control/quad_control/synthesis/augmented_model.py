"""Chapter-7 performance weights: the seed's input, state and disturbance weights on the LOE polytope.

The plant (the LOE polytope (7.2), its integral augmentation (7.83)/(7.84)) is
:mod:`quad_control.gains.models`' (``ch7_rotational``, ``ch7_augmented_rotational``); this
module attaches the performance channels of (7.24) to its vertices
(:class:`WeightedPolytope`) and builds the seed's weights.

Readings of the extracted seed text (each is a keyword of the weight builders,
the default being the one that makes the dimensions consistent; the tests show
which reading reproduces the seed's numbers):

- (7.87) prints a 12-row F~_1inf (the 3-row coupling block four times) and a 6-row
  F~_2inf (twice), but z~ = E~ x~ + F~ u + G~ w with the 9x9 E~ of (7.88) needs
  9 rows: the block once per 3 states, i.e. three times (``f_reading="repeat"``).
  ``"pad"`` (two blocks and a zero block, as if F~_2's six rows were complete) is
  the alternative.
- (7.89) "G~_2 = 0.0.5 F~_1": read 0.05 (``g2_factor``), the factor of G~_1.
- (7.5.2) prints H~ = [0.1 0.1 0.5 0 0 0 0.1 0.1 0.5] as a row: read it as one
  disturbance column (9x1, ``h2_disturbance="column"``); ``"diagonal"`` is the
  alternative (nine disturbances).
- (7.92) prints C with 5 columns; the plant has 6 states: C = [I3 0].
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from quad_sim.linearisation import LinearModel

# Rows of the seed's input weights (7.87), (7.92), (7.93): roll torque / L (f4 - f2),
# pitch torque / L (f3 - f1) and total thrust. The yaw-torque direction
# (1, -1, 1, -1) is in the null space: the seed does not penalise it.
COUPLING_BLOCK = np.array([[0.0, -1.0, 0.0, 1.0], [-1.0, 0.0, 1.0, 0.0], [1.0, 1.0, 1.0, 1.0]])
FAULTY_COLUMN_FACTOR = 0.1  # (7.87) F~_2: the faulty motor's column is penalised 10x less
F_READINGS = ("repeat", "pad")
H2_DISTURBANCE_READINGS = ("column", "diagonal")
H2_DISTURBANCE = (0.1, 0.1, 0.5, 0.0, 0.0, 0.0, 0.1, 0.1, 0.5)  # (7.5.2)


def input_weight(copies: int, faulty_motor: int | None = None, reading: str = "repeat") -> np.ndarray:
    """The seed's input weight: the coupling block stacked per 3 states, shape (3 copies, 4).

    Parameters
    ----------
    copies : int
        Number of 3-row blocks (3 for the 9-state model, 2 for the 6-state one).
    faulty_motor : int or None
        If given, that motor's column is scaled by :data:`FAULTY_COLUMN_FACTOR`
        (F~_2 of (7.87), F_2 of (7.93)); the seed's motor 3.
    reading : {"repeat", "pad"}
        ``"repeat"``: every block is the coupling block; ``"pad"``: the last block
        is zero (see the module notes).
    """
    if reading not in F_READINGS:
        raise ValueError(f"f_reading = {reading!r}: expected one of {F_READINGS}")
    block = COUPLING_BLOCK.copy()
    if faulty_motor is not None:
        block[:, faulty_motor - 1] *= FAULTY_COLUMN_FACTOR
    blocks = [block] * copies
    if reading == "pad":
        blocks[-1] = np.zeros_like(block)
    return np.vstack(blocks)


@dataclass(frozen=True)
class WeightedPolytope:
    """The switched polytopic plant (7.1)/(7.24) with its performance channels.

    ``x' = A x + B_j u + H w`` on vertex j; ``z = E_i x + F_i u + G_i w`` under
    controller i; ``y = C x + D w`` (output feedback only).

    Attributes
    ----------
    modes : tuple of str
        Names of the vertices j, which are also the controller indices i.
    a : numpy.ndarray, shape (n, n)
    b : tuple of numpy.ndarray, each (n, m)
        Input matrix per vertex.
    h : numpy.ndarray, shape (n, q)
    e, f, g : tuple of numpy.ndarray
        Per mode i: (p, n), (p, m), (p, q).
    c, d : numpy.ndarray or None
        Measurement (r, n) and its disturbance feedthrough (r, q); None for state feedback.
    """

    modes: tuple[str, ...]
    a: np.ndarray
    b: tuple[np.ndarray, ...]
    h: np.ndarray
    e: tuple[np.ndarray, ...]
    f: tuple[np.ndarray, ...]
    g: tuple[np.ndarray, ...]
    c: np.ndarray | None = None
    d: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = self.a.shape[0]
        count = len(self.modes)
        for name in ("b", "e", "f", "g"):
            if len(getattr(self, name)) != count:
                raise ValueError(f"WeightedPolytope.{name}: {len(getattr(self, name))} matrices for {count} modes")
        m, q, p = self.b[0].shape[1], self.h.shape[1], self.e[0].shape[0]
        expected = {"a": (n, n), "b": (n, m), "h": (n, q), "e": (p, n), "f": (p, m), "g": (p, q)}
        for name, shape in expected.items():
            mats = getattr(self, name)
            for k, mat in enumerate(mats if isinstance(mats, tuple) else (mats,)):
                if mat.shape != shape or not np.all(np.isfinite(mat)):
                    raise ValueError(f"WeightedPolytope.{name}[{k}]: expected finite {shape}, got {mat.shape}")
        if (self.c is None) != (self.d is None):
            raise ValueError("WeightedPolytope: give both c and d (output feedback) or neither")
        if self.c is not None and (self.c.shape[1] != n or self.d.shape != (self.c.shape[0], q)):
            raise ValueError(f"WeightedPolytope: c {self.c.shape} / d {self.d.shape} do not fit n = {n}, q = {q}")

    @property
    def n(self) -> int:
        """Number of plant states."""
        return self.a.shape[0]

    @property
    def m(self) -> int:
        """Number of control inputs."""
        return self.b[0].shape[1]

    @property
    def q(self) -> int:
        """Number of disturbance inputs."""
        return self.h.shape[1]

    @property
    def p(self) -> int:
        """Number of performance outputs."""
        return self.e[0].shape[0]


def weighted_polytope(models: Sequence[LinearModel], modes: Sequence[str], weights: Mapping, measured: bool = False) -> WeightedPolytope:
    """Attach performance weights to the vertex models of a :class:`~quad_control.gains.models.ModeSet`.

    Parameters
    ----------
    models, modes
        The ModeSet's vertex models (common A) and names.
    weights : mapping
        ``h`` (n, q); ``e``, ``f``, ``g`` lists with one matrix per mode; with
        `measured`, also ``d`` (r, q). Nested lists are accepted (a gain file's settings).
    measured : bool
        Output feedback: take C from the models (``y = C x + D w``).
    """
    a = np.asarray(models[0].a, dtype=float)
    for k, model in enumerate(models[1:], 1):
        if not np.allclose(model.a, a, rtol=1e-9, atol=1e-9):
            raise ValueError(f"weighted_polytope: vertex {modes[k]} has a different A; the chapter-7 polytope varies B only")
    as_tuple = lambda key: tuple(np.asarray(mat, dtype=float) for mat in weights[key])  # noqa: E731
    return WeightedPolytope(
        modes=tuple(modes),
        a=a,
        b=tuple(np.asarray(model.b, dtype=float) for model in models),
        h=np.asarray(weights["h"], dtype=float),
        e=as_tuple("e"),
        f=as_tuple("f"),
        g=as_tuple("g"),
        c=np.asarray(models[0].c, dtype=float) if measured else None,
        d=np.asarray(weights["d"], dtype=float) if measured else None,
    )


def seed_hinf_weights(h: np.ndarray, faulty_motor: int, g2_factor: float = 0.05, f_reading: str = "repeat") -> dict:
    """Weights of the switched H-inf state feedback, (7.87)-(7.89), for the 9-state model.

    Parameters
    ----------
    h : numpy.ndarray, shape (9, 4)
        Disturbance matrix; the seed takes H~ = B~_1 (input disturbance on the healthy vertex).
    faulty_motor : int
        Motor whose column F~_2 penalises less.
    g2_factor : float
        The "0.0.5" of (7.89): G~_2 = g2_factor F~_1.
    f_reading : str
        See :func:`input_weight`.
    """
    f1 = 2.0 * input_weight(3, None, f_reading)
    f2 = 2.0 * input_weight(3, faulty_motor, f_reading)
    e1 = np.diag([6.0] * 3 + [0.01] * 3 + [5.0] * 3)  # (7.88)
    e2 = np.diag([1.0] * 3 + [0.01] * 3 + [5.0] * 3)
    return {"h": np.asarray(h, dtype=float), "e": [e1, e2], "f": [f1, f2], "g": [0.05 * f1, g2_factor * f1]}


def seed_h2_weights(faulty_motor: int, disturbance: str = "column", f_reading: str = "repeat") -> dict:
    """Weights of the switched H2 state feedback, (7.90)-(7.91) and the H~ of 7.5.2 (no feedthrough)."""
    if disturbance not in H2_DISTURBANCE_READINGS:
        raise ValueError(f"h2_disturbance = {disturbance!r}: expected one of {H2_DISTURBANCE_READINGS}")
    hinf = seed_hinf_weights(np.zeros((9, 1)), faulty_motor, f_reading=f_reading)
    h = np.array(H2_DISTURBANCE)[:, None] if disturbance == "column" else np.diag(H2_DISTURBANCE)
    f = [0.5 * hinf["f"][0], 0.5 * hinf["f"][1]]
    return {"h": h, "e": hinf["e"], "f": f, "g": [np.zeros((9, h.shape[1]))] * 2}


def seed_output_feedback_weights(h: np.ndarray, faulty_motor: int) -> dict:
    """Weights of the switched H-inf output feedback, (7.92)-(7.93), for the 6-state model.

    `h` (6, 4) is H = B_1; D = 0.1 x the coupling block (3, 4).
    """
    f1 = 0.6 * input_weight(2)
    f2 = 0.5 * input_weight(2, faulty_motor)
    e1 = np.diag([8.3] * 3 + [0.01] * 3)
    e2 = np.diag([8.0] * 3 + [0.01] * 3)
    return {"h": np.asarray(h, dtype=float), "e": [e1, e2], "f": [f1, f2], "g": [0.85 * f1, 0.65 * f1], "d": 0.1 * COUPLING_BLOCK}


def with_thrust_row_weight(weights: Mapping, faulty_motor: int, factor: float | Sequence[float | None] | None) -> dict:
    """The weights with the faulty motor's entry of every thrust row of F set to `factor` x the other motors' entry.

    A tuning of ours, not the seed's: (7.87) penalises the faulty motor's column 10x less
    (:data:`FAULTY_COLUMN_FACTOR`) in F~_2 only, thrust rows included, so a gain that restores
    the pitch torque of a loss of effectiveness partly by lowering the opposite rotor loses lift
    (the healthy-mode weights: 14-19 % at LOE 0.4-0.5; F~_2's: 1.5 % for the H-inf design). A
    smaller factor on the thrust rows makes the gain restore the torque with the faulty rotor,
    which keeps the lift. The pitch and roll rows are left as the seed's.

    Parameters
    ----------
    weights : mapping
        ``f`` (list of (3 k, 4) input weights, one per mode) and the other weight matrices.
    faulty_motor : int
        1..4.
    factor : float, sequence or None
        >= 0, for every mode; or one entry per mode (None keeps that mode's seed weight);
        None returns the seed's weights unchanged.
    """
    out = dict(weights)
    count = len(weights["f"])
    factors = [factor] * count if factor is None or isinstance(factor, (int, float)) else list(factor)
    if len(factors) != count:
        raise ValueError(f"thrust_row_faulty_factor = {factor!r}: expected a value or one per mode ({count})")
    for value in factors:
        if value is not None and (isinstance(value, bool) or not (np.isfinite(value) and value >= 0.0)):
            raise ValueError(f"thrust_row_faulty_factor = {factor!r}: expected values >= 0 or None")
    other = 0 if faulty_motor != 1 else 1
    scaled = []
    for f, value in zip(weights["f"], factors):
        f = np.array(f, dtype=float)
        if value is not None:
            rows = np.arange(2, f.shape[0], 3)  # the thrust row of each 3-row block (COUPLING_BLOCK)
            f[rows, faulty_motor - 1] = value * f[rows, other]
        scaled.append(f)
    out["f"] = scaled
    return out


def merge_spec(defaults: Mapping, spec: Mapping | None, design: str) -> dict:
    """A design's settings: `defaults` overridden by `spec`; unknown keys are an error naming the allowed ones."""
    spec = dict(spec or {})
    unknown = sorted(set(spec) - set(defaults))
    if unknown:
        raise ValueError(f"{design}: unknown setting(s) {unknown}; expected some of {sorted(defaults)}")
    merged = {key: spec.get(key, value) for key, value in defaults.items()}
    for key in ("gamma_grid", "epsilon_grid"):
        if key in merged:
            merged[key] = [float(x) for x in merged[key]]
    return merged
