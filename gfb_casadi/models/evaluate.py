"""CasADi functions evaluated straight into numpy arrays.

Converting a CasADi ``DM`` result to numpy goes through a Python list of its entries
(``DM.full``, ``DM.sparse``): 0.46 ms for a dense 94 x 94 Jacobian, against 0.07 ms for
the call that made it. ``Function.buffer`` instead lets the function write each
output's nonzeros into a numpy array (the call then takes 0.03 ms), and the arrays
below are made from those with the output's sparsity, read once. The values are
bitwise those of the DM results (the same evaluation, no arithmetic on the way).
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp


class NumpyFunction:
    """``function`` (a casadi.Function with dense inputs) called with numpy inputs.

    ``values(*args)``: the nonzeros of each output, (nnz,) in CasADi's column-major
    order; ``dense(k, v)``: output k as an (n_row, n_col) array from its nonzeros v;
    ``vector(k, v)``: the same flattened (an output of one column or row);
    ``csc(k, v)``: output k as a scipy CSC matrix. A buffer is made per call (5 us), so
    that calls from several threads do not share one.
    """

    def __init__(self, function):
        self.function = function
        self._in = [function.sparsity_in(i) for i in range(function.n_in())]
        for i, s in enumerate(self._in):
            if not s.is_dense():
                raise ValueError(f"{function.name()}: input {i} is sparse; NumpyFunction "
                                 "takes dense inputs")
        self._out = [function.sparsity_out(i) for i in range(function.n_out())]
        self._rows = [np.asarray(s.row(), np.int32) for s in self._out]
        self._colind = [np.asarray(s.colind(), np.int32) for s in self._out]

    def values(self, *args) -> list:
        if len(args) != len(self._in):
            raise ValueError(f"{self.function.name()} takes {len(self._in)} inputs, "
                             f"got {len(args)}")
        ins = []
        for i, (a, s) in enumerate(zip(args, self._in)):
            v = np.ascontiguousarray(np.asarray(a, float).ravel(order="F"))
            if v.size != s.numel():
                raise ValueError(f"{self.function.name()}: input {i} needs {s.numel()} "
                                 f"values, got {v.size}")
            ins.append(v)
        outs = [np.empty(s.nnz()) for s in self._out]
        buf, evaluate = self.function.buffer()
        for i, v in enumerate(ins):
            buf.set_arg(i, memoryview(v))
        for i, v in enumerate(outs):
            buf.set_res(i, memoryview(v))
        evaluate()
        return outs

    def dense(self, k: int, values) -> np.ndarray:
        s = self._out[k]
        if s.is_dense():
            return values.reshape(s.shape, order="F")
        return self.csc(k, values).toarray()

    def vector(self, k: int, values) -> np.ndarray:
        return self.dense(k, values).ravel()

    def csc(self, k: int, values) -> sp.csc_matrix:
        return sp.csc_matrix((values, self._rows[k], self._colind[k]),
                             shape=self._out[k].shape)
