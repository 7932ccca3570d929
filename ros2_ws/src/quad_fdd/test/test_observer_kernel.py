"""The observer's compiled correction and prediction are its numpy form bit for bit, over long random sequences."""

import hashlib
import math
from pathlib import Path

import numpy as np
import pytest

from quad_fdd import observer_kernel
from quad_fdd.observer import ActuatorObserver, observer_gain
from quad_sim import rk4_kernel
from quad_sim.params import VehicleParams
from quad_sim.sensors import NoiseSpec

P = VehicleParams()


def pair(params=P, dt=0.004):
    compiled = ActuatorObserver(params, NoiseSpec(), dt)
    readable = ActuatorObserver(params, NoiseSpec(), dt)
    readable._gain_call = None  # the numpy form
    assert observer_kernel.ENABLED and compiled._gain_call is not None
    return compiled, readable


@pytest.mark.parametrize("params", [P, VehicleParams(mass=0.9, inertia_zz=0.02, arm_length=0.3, rotor_time_constant=0.1)])
def test_a_long_random_sequence_gives_the_same_estimates(params):
    compiled, readable = pair(params)
    rng = np.random.default_rng(11)
    for k in range(20000):
        y = rng.normal(0.0, 0.4, 12)
        y[2] = rng.uniform(-3.5, 3.5)  # the yaw innovation wraps both ways
        if k % 500 == 0:
            y[2] = rng.choice([math.pi, -math.pi, 0.0, -0.0])
        assert compiled.correct(y) == readable.correct(y), k
        # demands across the thrust limits, some negative or huge (clipped), one exactly at a limit
        u = rng.uniform(-0.5, 6.0, 4).tolist()
        if k % 7 == 0:
            u[k % 4] = P.max_rotor_force if k % 2 else float("inf")
        compiled.predict(u)
        readable.predict(u)
        assert compiled._z.tobytes() == readable._z.tobytes(), k
        if k % 2000 == 1999:  # restart from a random state now and then (estimates stay in the flight's range)
            x0 = rng.normal(0.0, 0.3, 12)
            compiled.reset(x0)
            readable.reset(x0)


def test_measurements_of_other_types_are_the_same_numbers():
    compiled, readable = pair()
    y = [0.01 * k for k in range(12)]
    frozen = np.array(y)
    frozen.setflags(write=False)  # e.g. a view of a message buffer
    for m in (y, tuple(y), np.array(y), np.array(y * 2)[::2], frozen):  # a list, a tuple, an array, a strided view, read-only
        assert compiled.correct(m) == readable.correct(m)


@pytest.mark.parametrize("command, match", [([1.0, float("nan"), 1.0, 1.0], "finite"), ([1.0, 1.0, 1.0], "finite"), ([1.0] * 5, "finite")])
def test_bad_commands_are_refused_alike_and_leave_the_estimate(command, match):
    for observer in pair():
        before = observer._z.copy()
        with pytest.raises(ValueError, match=match):
            observer.predict(command)
        assert observer._z.tobytes() == before.tobytes()


def test_the_gain_is_solved_once_and_shared_read_only():
    a, b = ActuatorObserver(P, NoiseSpec(), 0.004), ActuatorObserver(P, NoiseSpec(), 0.004)
    assert a.gain is b.gain is observer_gain(P, NoiseSpec(), a.tuning, 0.004)
    assert not a.gain.flags.writeable
    assert ActuatorObserver(P, NoiseSpec(yaw=1e-4), 0.004).gain is not a.gain


def test_the_prediction_s_cache_key_holds_the_integration_s_source_digest():
    # numba's on-disk cache checks only observer_kernel.py's stamp; the prediction calls quad_sim.rk4_kernel's compiled
    # integration, so a change there must change the cache key: the digest of its source is the closure numba hashes.
    digest = hashlib.sha256(Path(rk4_kernel.__file__).read_bytes()).hexdigest()
    assert observer_kernel.DEPENDENCY_DIGEST == digest
    assert [cell.cell_contents for cell in observer_kernel.predict.py_func.__closure__] == [digest]
