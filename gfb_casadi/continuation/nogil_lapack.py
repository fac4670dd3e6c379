"""LAPACK routines called with the GIL released: the banded LU (dgbtrf), its solve
(dgbtrs) and the triangular solve (dtrtrs).

scipy's f2py wrappers of these routines hold the GIL while LAPACK runs (unlike its
dgetrf and dgetrs), so work on two threads would take turns on them:
- the intervals of a factorisation, which run on threads (``pool.threads``): two
  threads did 200 banded solves of a 336-row block of half-bandwidth 15 with 104
  right-hand sides in 0.51 s, one in 0.20 s; through ctypes, 0.29 s on two threads;
- the cyclic elimination (``newton.CyclicLU``) beside the Floquet multipliers: two
  eliminations of a 12-interval, 200-state orbit on two threads took 0.038 s against
  0.018 s for one (its triangular solves held the GIL).
The same LAPACK routines are reached through the C function pointers that
``scipy.linalg.cython_lapack`` exports and called with ctypes (which releases the GIL
during the call). The results are bitwise those of the f2py wrappers. Where an exported
signature is not the expected one (another scipy), the f2py wrappers are used.

``band_factor(ab, kl, ku) -> (lu, piv, info)`` and ``band_solve(lu, piv, kl, ku, b) ->
x``: ab (2 kl + ku + 1, n), LAPACK's band storage (rows 0..kl-1 room for the fill);
b (n, k). ``piv`` is only for ``band_solve`` (its base is the backend's own).
``triangular_solve(a, b, lower, unitdiag) -> (x, info)``: a (n, n) (only its triangle
is read), b (n, k).
"""
from __future__ import annotations

import ctypes
import re

import numpy as np
from scipy.linalg import lapack

_INT = ctypes.POINTER(ctypes.c_int)
_PTR = ctypes.c_void_p
_SIGNATURES = {
    "dgbtrf": ("void (int *, int *, int *, int *, {d} *, int *, int *, int *)",
               (_INT, _INT, _INT, _INT, _PTR, _INT, _PTR, _INT)),
    "dgbtrs": ("void (char *, int *, int *, int *, int *, {d} *, int *, int *, {d} *, "
               "int *, int *)",
               (ctypes.c_char_p, _INT, _INT, _INT, _INT, _PTR, _INT, _PTR, _PTR, _INT,
                _INT)),
    "dtrtrs": ("void (char *, char *, char *, int *, int *, {d} *, int *, {d} *, int *, "
               "int *)",
               (ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p, _INT, _INT, _PTR, _INT,
                _PTR, _INT, _INT)),
}


def _c_routine(name):
    """The ctypes function of cython_lapack's ``name``, or None when it is missing or
    its signature is not the expected one."""
    try:
        from scipy.linalg import cython_lapack
        capsule = cython_lapack.__pyx_capi__[name]
        api = ctypes.pythonapi
        api.PyCapsule_GetName.restype = ctypes.c_char_p
        api.PyCapsule_GetName.argtypes = [ctypes.py_object]
        api.PyCapsule_GetPointer.restype = ctypes.c_void_p
        api.PyCapsule_GetPointer.argtypes = [ctypes.py_object, ctypes.c_char_p]
        label = api.PyCapsule_GetName(capsule)
    except (ImportError, KeyError, AttributeError, ValueError):
        return None
    text, args = _SIGNATURES[name]
    signature = re.sub(r"\b__pyx_t_\w*cython_lapack_d\b", "d", label.decode())
    if signature != text.format(d="d"):
        return None
    return ctypes.CFUNCTYPE(None, *args)(api.PyCapsule_GetPointer(capsule, label))


_GBTRF, _GBTRS = _c_routine("dgbtrf"), _c_routine("dgbtrs")
_TRTRS = _c_routine("dtrtrs")
RELEASES_GIL = _GBTRF is not None and _GBTRS is not None


def _int(v):
    return ctypes.byref(ctypes.c_int(int(v)))


def _check(ok: bool, what: str):
    """The C routines read and write as far as the sizes say: a mismatch is refused
    here (f2py's wrappers check the same)."""
    if not ok:
        raise ValueError(f"nogil_lapack: {what}")


def band_factor(ab, kl: int, ku: int):
    """(lu (2 kl + ku + 1, n) Fortran order, piv (n,), info) of the band matrix ab
    (overwritten when it is a Fortran-ordered float array)."""
    if not RELEASES_GIL:
        return lapack.dgbtrf(ab, kl, ku)
    _check(np.ndim(ab) == 2 and np.shape(ab)[0] == 2 * kl + ku + 1 and kl >= 0 <= ku,
           f"band storage needs 2 kl + ku + 1 = {2 * kl + ku + 1} rows, got "
           f"{np.shape(ab)}")
    lu = np.asfortranarray(ab, dtype=float)
    n = lu.shape[1]
    piv = np.zeros(n, np.intc)
    info = ctypes.c_int(0)
    _GBTRF(_int(n), _int(n), _int(kl), _int(ku), lu.ctypes.data, _int(lu.shape[0]),
           piv.ctypes.data, ctypes.byref(info))
    return lu, piv, info.value


def band_solve(lu, piv, kl: int, ku: int, b):
    """x (n, k) with A x = b, from ``band_factor``'s lu and piv."""
    if not RELEASES_GIL:
        x, info = lapack.dgbtrs(lu, kl, ku, b, piv)
        return x
    _check(lu.ndim == 2 and lu.shape[0] == 2 * kl + ku + 1 and lu.flags.f_contiguous
           and lu.dtype == np.float64 and piv.dtype == np.intc
           and piv.shape == (lu.shape[1],) and np.ndim(b) == 2
           and np.shape(b)[0] == lu.shape[1],
           f"band_solve: lu {lu.shape}, piv {piv.shape}, b {np.shape(b)} do not match")
    x = np.array(b, dtype=float, order="F")
    info = ctypes.c_int(0)
    _GBTRS(b"N", _int(lu.shape[1]), _int(kl), _int(ku), _int(x.shape[1]), lu.ctypes.data,
           _int(lu.shape[0]), piv.ctypes.data, x.ctypes.data, _int(x.shape[0]),
           ctypes.byref(info))
    return x


def triangular_solve(a, b, lower: bool = False, unitdiag: bool = False):
    """(x (n, k), info): x with T x = b, T the lower or upper triangle of a (n, n), with
    a unit diagonal if ``unitdiag``; b (n, k) is not changed."""
    if _TRTRS is None or a.dtype != np.float64 or not a.flags.f_contiguous:
        return lapack.dtrtrs(a, b, lower=int(lower), unitdiag=int(unitdiag))
    _check(a.ndim == 2 and a.shape[0] == a.shape[1] and np.ndim(b) == 2
           and np.shape(b)[0] == a.shape[0],
           f"triangular_solve: a {a.shape} and b {np.shape(b)} do not match")
    x = np.array(b, dtype=float, order="F")
    info = ctypes.c_int(0)
    n = a.shape[0]
    _TRTRS(b"L" if lower else b"U", b"N", b"U" if unitdiag else b"N", _int(n),
           _int(x.shape[1]), a.ctypes.data, _int(max(n, 1)), x.ctypes.data,
           _int(max(n, 1)), ctypes.byref(info))
    return x, info.value
