"""Kernels call numpy's own BLAS with numpy's arguments: every product is numpy's ``@`` to the last bit."""

import numpy as np
import pytest

from quad_sim import blas_kernel
from quad_sim.blas_kernel import COL_MAJOR, ROW_MAJOR, dot, gemv, gemv_call


def test_numpy_s_blas_is_bound_on_the_pinned_numpy():
    # The project pins numpy's wheels (bundled scipy-openblas); without the binding every core runs its numpy form.
    assert blas_kernel.AVAILABLE


@pytest.mark.parametrize("shape", [(2, 2), (4, 3), (3, 4), (4, 9), (9, 9), (20, 12), (3, 20)])
def test_products_are_numpy_s_bit_for_bit_in_both_layouts(shape):
    rng = np.random.default_rng(sum(shape))
    m, n = shape
    for _ in range(300):
        a = rng.standard_normal(shape) * 10.0 ** rng.integers(-6, 7, size=shape)  # wide exponent range: rounding shows
        x, w = rng.standard_normal(n), rng.standard_normal(m)
        for layout in (a, np.asfortranarray(a)):
            out, back = np.empty(m), np.empty(n)
            gemv(gemv_call(layout), layout, x, out)
            gemv(gemv_call(layout, transposed=True), layout, w, back)
            assert out.tobytes() == (layout @ x).tobytes()
            assert back.tobytes() == (w @ layout).tobytes()
        assert dot(x, x) == x @ x


def test_a_plain_sum_would_not_be_numpy_s():
    # Why the kernels call numpy's BLAS: its sums are not a left-to-right loop (this test fails if they were).
    rng = np.random.default_rng(7)
    differs = 0
    for _ in range(200):
        a, x = rng.standard_normal((20, 12)), rng.standard_normal(12)
        plain = np.array([sum(p * q for p, q in zip(row, x.tolist())) for row in a.tolist()])
        differs += plain.tobytes() != (a @ x).tobytes()
    assert differs > 100


def test_the_signed_zero_of_numpy_s_dot():
    # numpy adds the BLAS sum to 0.0: a product of -0.0 comes out +0.0, and so must the kernel's
    x, y = np.array([-1.0, -2.0]), np.array([0.0, 0.0])
    assert repr(float(x @ y)) == repr(dot(x, y)) == "0.0"


def test_calls_follow_numpy_s_layout_rules():
    a = np.arange(12.0).reshape(4, 3)
    assert gemv_call(a).tolist() == [COL_MAJOR, 3, 4, 3]
    assert gemv_call(np.asfortranarray(a)).tolist() == [ROW_MAJOR, 3, 4, 4]
    assert gemv_call(a, transposed=True).tolist() == [ROW_MAJOR, 4, 3, 3]
    # numpy multiplies these without dgemv (ddot or its own loop): no call, the cores use numpy
    for other in (np.ones((1, 3)), np.ones((3, 1)), np.ones((0, 3)), np.ones((4, 6))[:, ::2], np.ones((3, 3), dtype=np.float32), np.ones(3)):
        assert gemv_call(other) is None
