"""Switched controller runtime: (6.61) makes the output continuous at a switch; without it the state is kept."""

import numpy as np
import pytest

from quad_control.gains.design import StateSpace
from quad_control.switched_controller import SwitchedController


def controllers(rng):
    def one():
        a = np.diag(rng.uniform(0.5, 0.95, 4))
        return StateSpace(a, rng.normal(size=(4, 3)), rng.normal(size=(4, 4)), rng.normal(size=(4, 3)), dt=0.004)

    return {"healthy": one(), "faulty": one()}


def test_reinitialisation_is_bumpless():
    rng = np.random.default_rng(0)
    ctl = SwitchedController(controllers(rng), "healthy", reinitialise=True)
    for _ in range(20):
        ctl.step(rng.normal(size=3))
    e = rng.normal(size=3)
    before = ctl.output(e)
    ctl.switch("faulty", e)
    np.testing.assert_allclose(ctl.output(e), before, atol=1e-12)  # eq. (6.60) holds
    assert ctl.switches == 1


def test_without_reinitialisation_the_state_is_shared_and_the_output_jumps():
    rng = np.random.default_rng(1)
    ctl = SwitchedController(controllers(rng), "healthy", reinitialise=False)
    for _ in range(20):
        ctl.step(rng.normal(size=3))
    state = ctl.state.copy()
    e = rng.normal(size=3)
    before = ctl.output(e)
    ctl.switch("faulty", e)
    np.testing.assert_array_equal(ctl.state, state)
    assert np.abs(ctl.output(e) - before).max() > 1e-3


def test_step_is_the_discrete_state_equation():
    rng = np.random.default_rng(2)
    ks = controllers(rng)
    ctl = SwitchedController(ks, "healthy")
    e = rng.normal(size=3)
    u = ctl.step(e)
    k = ks["healthy"]
    np.testing.assert_allclose(u, k.d @ e)
    np.testing.assert_allclose(ctl.state, k.b @ e)


def test_bad_configurations():
    rng = np.random.default_rng(3)
    ks = controllers(rng)
    with pytest.raises(ValueError, match="unknown mode"):
        SwitchedController(ks, "broken")
    continuous = {"a": StateSpace.gain(np.eye(2)), "b": StateSpace.gain(np.eye(2))}
    with pytest.raises(ValueError, match="discrete controllers"):
        SwitchedController(continuous, "a")
    mixed = {"a": ks["healthy"], "b": StateSpace(np.eye(2) * 0.5, np.ones((2, 3)), np.ones((4, 2)), np.zeros((4, 3)), dt=0.004)}
    with pytest.raises(ValueError, match="same order"):
        SwitchedController(mixed, "a", reinitialise=False)
    SwitchedController(mixed, "a", reinitialise=True)  # (6.61) handles different orders
