"""The discretisation formulas are scipy.signal.cont2discrete's, bit for bit; loading a gain file does not import scipy.signal."""

import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.signal import cont2discrete

from quad_control.gains import discretisation as disc
from quad_control.gains.design import StateSpace


def random_system(rng, n, m, p):
    a = rng.normal(size=(n, n)) - 3.0 * np.eye(n)
    return a, rng.normal(size=(n, m)), rng.normal(size=(p, n)), rng.normal(size=(p, m))


@pytest.mark.parametrize("n, m, p", [(1, 1, 1), (3, 3, 4), (6, 4, 3), (8, 2, 5)])
def test_bilinear_and_zoh_are_cont2discrete_bit_for_bit(n, m, p):
    rng = np.random.default_rng(n * 100 + m * 10 + p)
    system = random_system(rng, n, m, p)
    for step in (0.004, 0.02, 0.1):
        for mine, method in ((disc._bilinear(*system, step), "bilinear"), (disc._zoh(*system, step), "zoh")):
            reference = cont2discrete(system, step, method=method)[:4]
            for got, want in zip(mine, reference):
                np.testing.assert_array_equal(got, want)


def test_discretise_with_prewarp_is_cont2discrete_at_the_warped_step():
    rng = np.random.default_rng(5)
    a, b, c, d = random_system(rng, 3, 2, 2)
    dt, wp = 0.004, 300.0
    got = disc.discretise(StateSpace(a, b, c, d), dt, prewarp_rad_s=wp).controller
    want = cont2discrete((a, b, c, d), 2.0 * math.tan(wp * dt / 2.0) / wp, method="bilinear")[:4]
    for key, matrix in zip("abcd", want):
        np.testing.assert_array_equal(getattr(got, key), matrix)


def test_loading_a_gain_file_does_not_import_scipy_signal():
    # scipy.signal costs 0.5-1 s to import; the loader used to pull it in for cont2discrete alone.
    code = (
        "import sys\n"
        "from quad_control.gains.catalogue import load_design\n"
        "for name in ('ch6_ilom_inner', 'ch6_outer_pi', 'ch7_switched_hinf_relaxed_m2'):\n"
        "    load_design(name, None)\n"
        "print('scipy.signal' in sys.modules)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)  # generous: a cold start on a loaded machine
    assert result.stdout.strip() == "False"
