"""Min-switching (7.12) and relaxed min-switching (7.28) rules."""

import numpy as np
import pytest

from quad_control.switching_rules import lyapunov_values, min_switching, relaxed_min_switching

P1 = np.diag([1.0, 4.0])
P2 = np.diag([4.0, 1.0])


def test_min_switching_is_the_argmin_with_ties_to_the_lowest_index():
    assert min_switching([1.0, 0.1], [P1, P2]) == 0
    assert min_switching([0.1, 1.0], [P1, P2]) == 1
    assert min_switching([1.0, 1.0], [P1, P2]) == 0  # tie
    np.testing.assert_allclose(lyapunov_values([1.0, 2.0], [P1, P2]), [17.0, 8.0])


def test_relaxed_rule_keeps_the_active_index_inside_the_mu_band():
    x = np.array([1.0, 1.05])  # x'P1x = 5.41, x'P2x = 5.1025: mode 1 is the min
    assert min_switching(x, [P1, P2]) == 1
    assert relaxed_min_switching(x, [P1, P2], active=0, mu=1.1) == 0  # 5.41 <= 1.1 * 5.1025
    assert relaxed_min_switching(x, [P1, P2], active=0, mu=1.05) == 1  # 5.41 > 1.05 * 5.1025
    assert relaxed_min_switching(x, [P1, P2], active=1, mu=1.1) == 1


def test_relaxed_rule_does_not_chatter_on_the_switching_surface():
    t = np.linspace(0.0, 1.0, 501)
    along_surface = np.stack([np.ones_like(t), 1.0 + 0.01 * np.sin(60.0 * t)], axis=1)  # crosses |x1| = |x2| 19 times
    away = np.array([[1.0, 0.2], [0.2, 1.0], [1.0, 0.2]])  # then far into each region
    path = np.vstack([along_surface, away])

    def switches(rule):
        active, count = 0, 0
        for x in path:
            new = rule(x, active)
            count += new != active
            active = new
        return count

    assert switches(lambda x, a: min_switching(x, [P1, P2])) >= 19
    assert switches(lambda x, a: relaxed_min_switching(x, [P1, P2], a, 1.2)) == 2  # only the two real changes


@pytest.mark.parametrize("mu", [0.99, float("nan"), float("inf")])
def test_bad_mu_is_refused(mu):
    with pytest.raises(ValueError, match="mu"):
        relaxed_min_switching([1.0, 0.0], [P1, P2], 0, mu)


def test_bad_shapes_and_index_are_refused():
    with pytest.raises(ValueError, match="matrix 1 has shape"):
        min_switching([1.0, 0.0], [P1, np.eye(3)])
    with pytest.raises(ValueError, match="active"):
        relaxed_min_switching([1.0, 0.0], [P1, P2], 2, 1.1)
    with pytest.raises(ValueError, match="at least one matrix"):
        min_switching([1.0, 0.0], [])
