"""The one type of linear bearing coefficients: K and C of a bearing tabulated over rotor
speed (and, for a frequency-dependent bearing, over whirl frequency), with their
interpolation, for numpy and for CasADi.

Every analysis that puts a bearing's linear coefficients on the rotor uses
:class:`CoefficientTable`: the modal analyses (numbers, :meth:`CoefficientTable.at`), the
nonlinear system's linear bearings and the linear excited model (CasADi expressions,
:meth:`CoefficientTable.symbolic`). Rotor x, y axes; the force on the shaft is
``-K [x, y] - C [x', y']``; entry ``[i, j]`` is the force i per motion j.

Interpolation (``method``), held constant outside the table's speed range:

- ``"linear"``: piecewise linear (a linear bearing's table, as the case file says);
- ``"bspline"``: cubic B-splines through the table (CasADi's ``interpolant``; linear
  below 4 speeds): the foil bearings' coefficient tables.

Whirl frequency (``whirl_frequencies``, a foil bearing's table for ``bearing_whirl:
modal``): K (n_speed, n_whirl, 2, 2) at each speed and whirl frequency nu of the motion
``Re(X exp(i nu t))``; tensor-product B-splines in (speed, nu). The coefficients of a
real impedance ``Z(i nu) = K + i nu C`` (a real system's ``Z(-i nu) = conj(Z(i nu))``)
are even in nu, so a backward whirl at -nu takes the values at |nu| (its direction is in
the mode's shape). Outside the tabulated whirl band :meth:`CoefficientTable.at` raises
ValueError naming the band: no extrapolation. A table without whirl frequencies is
frequency-independent (a linear bearing, or a foil bearing taken at synchronous whirl).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

METHODS = ("linear", "bspline")


@dataclass(frozen=True)
class CoefficientTable:
    """speeds (n,) rad/s ascending (n = 1: constant); K (n, 2, 2) N/m; C (n, 2, 2) N s/m;
    method: "linear" | "bspline" (module docstring). With whirl_frequencies (n_w,) rad/s
    (> 0, ascending, n_w >= 2): K, C (n, n_w, 2, 2), bspline only; name: the bearing's,
    for error messages."""
    speeds: np.ndarray
    K: np.ndarray
    C: np.ndarray
    method: str = "linear"
    whirl_frequencies: np.ndarray | None = None
    name: str = ""
    _funs: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self):
        speeds = np.atleast_1d(np.asarray(self.speeds, float))
        whirl = self.whirl_frequencies
        shape = (-1, 2, 2) if whirl is None else (len(speeds), len(whirl), 2, 2)
        K = np.asarray(self.K, float).reshape(shape)
        C = np.asarray(self.C, float).reshape(shape)
        if not len(speeds) == len(K) == len(C):
            raise ValueError("speeds, K and C need the same length")
        if np.any(np.diff(speeds) <= 0):
            raise ValueError("table speeds must be ascending")
        if not (np.all(np.isfinite(K)) and np.all(np.isfinite(C))):
            raise ValueError("coefficient table has non-finite entries")
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {self.method!r}")
        values = [("speeds", speeds), ("K", K), ("C", C)]
        if whirl is not None:
            whirl = np.asarray(whirl, float)
            if (whirl.ndim != 1 or len(whirl) < 2 or np.any(np.diff(whirl) <= 0)
                    or not np.all(np.isfinite(whirl)) or whirl[0] <= 0):
                raise ValueError("whirl_frequencies must be >= 2 ascending positive values")
            if self.method != "bspline":
                raise ValueError("a table over whirl frequency is B-spline interpolated")
            values.append(("whirl_frequencies", whirl))
        for name, value in values:
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    def __reduce__(self):                  # pickled without the compiled interpolants
        return CoefficientTable, (self.speeds, self.K, self.C, self.method,
                                  self.whirl_frequencies, self.name)

    @property
    def frequency_dependent(self) -> bool:
        """Tabulated over whirl frequency too?"""
        return self.whirl_frequencies is not None

    @property
    def whirl_band(self) -> tuple[float, float]:
        """(lowest, highest) tabulated whirl frequency, rad/s (frequency-dependent only)."""
        return float(self.whirl_frequencies[0]), float(self.whirl_frequencies[-1])

    def check_whirl(self, whirl) -> float:
        """|whirl| (rad/s) if inside the tabulated band (to 1e-9 relative), else
        ValueError naming the band."""
        lo, hi = self.whirl_band
        nu = abs(float(whirl))
        if not (np.isfinite(nu) and lo * (1 - 1e-9) <= nu <= hi * (1 + 1e-9)):
            who = f" of bearing {self.name}" if self.name else ""
            raise ValueError(f"whirl frequency {nu:.6g} rad/s is outside the tabulated "
                             f"band [{lo:.6g}, {hi:.6g}] rad/s{who} (give a wider "
                             "whirl_band)")
        return min(max(nu, lo), hi)

    @classmethod
    def constant(cls, K, C=None) -> "CoefficientTable":
        """Speed-independent (2, 2) stiffness (N/m) and damping (N s/m, default zero)."""
        return cls([0.0], K, np.zeros((2, 2)) if C is None else C)

    @classmethod
    def from_function(cls, coefficients, speeds, method="bspline",
                      name="") -> "CoefficientTable":
        """Tabulate ``coefficients(speed) -> (K, C)`` (SI) at ``speeds`` (rad/s)."""
        pairs = [coefficients(float(s)) for s in speeds]
        return cls(speeds, [k for k, _ in pairs], [c for _, c in pairs], method, name=name)

    def resampled(self, speeds, method="bspline") -> "CoefficientTable":
        """This table's values at ``speeds`` (rad/s), interpolated by ``method`` after
        (frequency-independent tables)."""
        if self.frequency_dependent:
            raise ValueError("resample a frequency-dependent table with at_whirl_of")
        return CoefficientTable.from_function(self.at, speeds, method, self.name)

    def at_whirl_of(self, whirl_of_speed, speeds) -> "CoefficientTable":
        """The frequency-independent table over ``speeds`` (rad/s) of this table's values
        at the whirl frequency ``whirl_of_speed(speed)`` (rad/s) of each speed."""
        return CoefficientTable.from_function(
            lambda s: self.at(s, whirl_of_speed(s)), speeds, "bspline", self.name)

    @property
    def is_constant(self) -> bool:
        return len(self.speeds) == 1

    def at(self, speed, whirl=None) -> tuple[np.ndarray, np.ndarray]:
        """(K (2, 2) N/m, C (2, 2) N s/m) at ``speed`` (rad/s, a number) and, for a
        frequency-dependent table, at the whirl frequency ``whirl`` (rad/s, signed; its
        sign does not matter, see the module docstring); a frequency-independent table
        ignores ``whirl``."""
        if self.frequency_dependent:
            if whirl is None:
                raise ValueError("a frequency-dependent table needs the whirl frequency")
            return self._at_whirl(speed, self.check_whirl(whirl))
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

    def _at_whirl(self, speed, nu):
        """Tensor-product B-spline value at (speed held in the table's range, nu); a table
        at one speed is interpolated in nu alone."""
        if "whirl" not in self._funs:
            sp, nus = self.speeds.tolist(), self.whirl_frequencies.tolist()
            grid = [sp, nus] if len(sp) > 1 else [nus]
            kind = "bspline" if min(len(g) for g in grid) >= 4 else "linear"
            luts = []
            for label, tab in (("K", self.K), ("C", self.C)):
                # CasADi's grid values: the outputs fastest, then speed, then whirl
                v = np.transpose(tab.reshape(len(sp), len(nus), 4), (1, 0, 2)).ravel()
                luts.append(ca.interpolant(f"coef_{label}w", kind, grid, v.tolist()))
            self._funs["whirl"] = luts
        s = min(max(float(speed), self.speeds[0]), self.speeds[-1])
        x = [s, nu] if len(self.speeds) > 1 else [nu]
        return tuple(np.array(lut(x)).reshape(2, 2) for lut in self._funs["whirl"])

    def whirl_slope(self, speed, whirl) -> tuple[np.ndarray, np.ndarray]:
        """(dK/dnu (2, 2) N s/m, dC/dnu (2, 2) N s^2/m) at ``speed`` and |``whirl``|
        (rad/s, inside the band), the derivatives of the B-splines in nu."""
        nu = self.check_whirl(whirl)
        if "slope" not in self._funs:
            self._at_whirl(self.speeds[0], nu)                  # the interpolants
            dim = 2 if len(self.speeds) > 1 else 1
            x = ca.MX.sym("x", dim)
            self._funs["slope"] = [ca.Function(f"dcoef_{i}", [x], [ca.jacobian(lut(x), x)[:, -1]])
                                   for i, lut in enumerate(self._funs["whirl"])]
        s = min(max(float(speed), self.speeds[0]), self.speeds[-1])
        x = [s, nu] if len(self.speeds) > 1 else [nu]
        return tuple(np.array(f(x)).reshape(2, 2) for f in self._funs["slope"])

    def symbolic(self, speed, name: str = "coef"):
        """(K, C) (2, 2) CasADi expressions of ``speed`` (SX or MX, rad/s); a
        frequency-dependent table is first taken at a whirl (:meth:`at_whirl_of`)."""
        if self.frequency_dependent:
            raise ValueError("a frequency-dependent table has no expression of speed "
                             "alone: take it at a whirl frequency with at_whirl_of")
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
