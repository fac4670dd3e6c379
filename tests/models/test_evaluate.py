"""CasADi functions evaluated into numpy arrays (``models/evaluate.py``) give bitwise
the DM results (the same evaluation: dense and sparse outputs, scalar and vector
inputs), and refuse inputs of the wrong size or a sparse input."""
import casadi as ca
import numpy as np
import pytest

from gfb_casadi.models.evaluate import NumpyFunction


def _function():
    x, s = ca.SX.sym("x", 5), ca.SX.sym("s")
    r = ca.vertcat(ca.sin(x[0]) * x[1], x[1] ** 2 + s, x[2] * x[3] - x[4], s * x[4], 0)
    M = ca.reshape(ca.vertcat(x, x * s, x ** 3), 5, 3)          # dense 5 x 3
    return ca.Function("f", [x, s], [r, ca.jacobian(r, x), M])


def test_numpy_outputs_are_bitwise_the_dm_results():
    f = _function()
    nf = NumpyFunction(f)
    x, s = np.array([0.3, -1.2, 2.5, 0.7, 1e-3]), 1.7
    ref = f(x, s)
    out = nf.values(x, s)
    np.testing.assert_array_equal(nf.vector(0, out[0]), np.asarray(ref[0]).ravel())
    J = ref[1]
    assert not J.sparsity().is_dense()                       # a sparse Jacobian
    np.testing.assert_array_equal(nf.csc(1, out[1]).toarray(), J.full())
    assert nf.csc(1, out[1]).nnz == J.nnz()
    np.testing.assert_array_equal(nf.dense(1, out[1]), J.full())
    np.testing.assert_array_equal(nf.dense(2, out[2]), ref[2].full())


def test_bad_inputs_are_refused():
    nf = NumpyFunction(_function())
    with pytest.raises(ValueError, match="needs 5 values"):
        nf.values(np.zeros(4), 1.0)
    with pytest.raises(ValueError, match="takes 2 inputs"):
        nf.values(np.zeros(5))
    y = ca.SX.sym("y", ca.Sparsity.diag(3))
    with pytest.raises(ValueError, match="sparse"):
        NumpyFunction(ca.Function("g", [y], [ca.sum1(ca.sum2(y))]))
