"""The one type of linear bearing coefficients: K and C of a bearing tabulated over rotor
speed, with their interpolation, for numpy and for CasADi.

Every analysis that puts a bearing's linear coefficients on the rotor uses
:class:`CoefficientTable`: the modal analyses (numbers, :meth:`CoefficientTable.at`), the
nonlinear system's linear bearings and the linear excited model (CasADi expressions,
:meth:`CoefficientTable.symbolic`). Rotor x, y axes; the force on the shaft is
``-K [x, y] - C [x', y']``; entry ``[i, j]`` is the force i per motion j.

Interpolation (``method``), held constant outside the table's speed range:

- ``"linear"``: piecewise linear (a linear bearing's table, as the case file says);
- ``"bspline"``: cubic B-splines through the table (CasADi's ``interpolant``; linear
  below 4 speeds): the foil bearings' coefficient tables.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

METHODS = ("linear", "bspline")


@dataclass(frozen=True)
class CoefficientTable:
    """speeds (n,) rad/s ascending (n = 1: constant); K (n, 2, 2) N/m; C (n, 2, 2) N s/m;
    method: "linear" | "bspline" (module docstring)."""
    speeds: np.ndarray
    K: np.ndarray
    C: np.ndarray
    method: str = "linear"
    _funs: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self):
        speeds = np.atleast_1d(np.asarray(self.speeds, float))
        K = np.asarray(self.K, float).reshape(-1, 2, 2)
        C = np.asarray(self.C, float).reshape(-1, 2, 2)
        if not len(speeds) == len(K) == len(C):
            raise ValueError("speeds, K and C need the same length")
        if np.any(np.diff(speeds) <= 0):
            raise ValueError("table speeds must be ascending")
        if not (np.all(np.isfinite(K)) and np.all(np.isfinite(C))):
            raise ValueError("coefficient table has non-finite entries")
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {self.method!r}")
        for name, value in (("speeds", speeds), ("K", K), ("C", C)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    def __reduce__(self):                  # pickled without the compiled interpolants
        return CoefficientTable, (self.speeds, self.K, self.C, self.method)

    @classmethod
    def constant(cls, K, C=None) -> "CoefficientTable":
        """Speed-independent (2, 2) stiffness (N/m) and damping (N s/m, default zero)."""
        return cls([0.0], K, np.zeros((2, 2)) if C is None else C)

    @classmethod
    def from_function(cls, coefficients, speeds, method="bspline") -> "CoefficientTable":
        """Tabulate ``coefficients(speed) -> (K, C)`` (SI) at ``speeds`` (rad/s)."""
        pairs = [coefficients(float(s)) for s in speeds]
        return cls(speeds, [k for k, _ in pairs], [c for _, c in pairs], method)

    def resampled(self, speeds, method="bspline") -> "CoefficientTable":
        """This table's values at ``speeds`` (rad/s), interpolated by ``method`` after."""
        return CoefficientTable.from_function(self.at, speeds, method)

    @property
    def is_constant(self) -> bool:
        return len(self.speeds) == 1

    def at(self, speed) -> tuple[np.ndarray, np.ndarray]:
        """(K (2, 2) N/m, C (2, 2) N s/m) at ``speed`` (rad/s, a number)."""
        if self.is_constant:
            return np.array(self.K[0]), np.array(self.C[0])
        if self.method == "linear":
            return tuple(np.array([np.interp(speed, self.speeds, tab.reshape(-1, 4)[:, j])
                                   for j in range(4)]).reshape(2, 2)
                         for tab in (self.K, self.C))
        if "numeric" not in self._funs:
            s = ca.SX.sym("s")
            self._funs["numeric"] = ca.Function("coef", [s], list(self.symbolic(s)))
        K, C = self._funs["numeric"](float(speed))
        return np.array(K), np.array(C)

    def symbolic(self, speed, name: str = "coef"):
        """(K, C) (2, 2) CasADi expressions of ``speed`` (SX or MX, rad/s)."""
        if self.is_constant:
            return ca.DM(self.K[0]), ca.DM(self.C[0])
        sp = self.speeds.tolist()
        s = ca.fmin(ca.fmax(speed, sp[0]), sp[-1])
        if self.method == "linear":
            out = []
            for label, tab in (("K", self.K), ("C", self.C)):
                m = [[ca.interpolant(f"{name}_{label}{i}{j}", "linear", [sp],
                                     tab[:, i, j].tolist())(s) for j in range(2)]
                     for i in range(2)]
                out.append(ca.vertcat(ca.horzcat(*m[0]), ca.horzcat(*m[1])))
            return tuple(out)
        kind = "bspline" if len(sp) >= 4 else "linear"
        out = []
        for label, tab in (("K", self.K), ("C", self.C)):
            lut = ca.interpolant(f"{name}_{label}", kind, [sp],
                                 tab.reshape(len(sp), 4).ravel().tolist())
            v = lut(s)                   # (4,): row-major 2x2 (values: outputs fastest)
            out.append(ca.vertcat(ca.horzcat(v[0], v[1]), ca.horzcat(v[2], v[3])))
        return tuple(out)
