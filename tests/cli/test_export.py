"""gfb export: the exported C, built with plain cc, against the Python model.

Independent references: the system's own CasADi evaluation (virtual machine, not the
exported C), central finite differences, and a numpy collocation residual built here
from Gauss-Legendre points and Lagrange polynomials (not from collocation.py).
"""
from __future__ import annotations

import ctypes
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from gfb_casadi import cli
from gfb_casadi.analysis.equilibrium import initial_guess
from gfb_casadi.case import load_case, parse_case
from gfb_casadi.io.export import PARAM_NAMES, ExportError, export_case
from gfb_casadi.run import RunContext

ROOT = Path(__file__).resolve().parents[2]
LINEAR_CASE = ROOT / "cases" / "rotor_linear_bearings.yaml"
CLEAN_ENV = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "LC_ALL": "C"}
STD_HEADERS = {"math.h", "stdio.h", "stdlib.h", "string.h"}

pytestmark = pytest.mark.skipif(shutil.which("cc") is None or shutil.which("make") is None,
                                reason="needs cc and make")

SMALL_CASE = """\
name: small_periodic
rotor:
  materials:
    steel: {youngs_modulus: 211.0e9, shear_modulus: 81.2e9, density: 7810.0}
  shaft:
    - {length: 0.4, outer_diameter: 0.04, elements: 2, material: steel}
    - {length: 0.4, outer_diameter: 0.04, elements: 2, material: steel}
  disks:
    - {node: 2, mass: 10.0, polar_inertia: 0.08, diametral_inertia: 0.045}
  rayleigh: {alpha: 1.0, beta: 1.0e-5}
  gravity: 9.81
bearings:
  - {name: a, node: 0, type: linear, stiffness: [[1.0e7, 1.0e5], [-2.0e5, 1.2e7]],
     damping: [[1.0e3, 0.0], [0.0, 1.5e3]]}
  - {name: b, node: 4, type: linear, stiffness: [[1.0e7, 0.0], [0.0, 1.2e7]],
     damping: [[1.0e3, 0.0], [0.0, 1.0e3]]}
analyses:
  - {name: orbits, type: continuation, speed: 400.0, speed_range: [400.0, 800.0],
     excitation_frequencies: [100.0], iso_grade: 2.5,
     service_speed: 1000.0, node: 2, ncol: 3}
"""

BEARING_ALONE = """\
name: bearing_alone
bearings:
  - name: gfb1
    type: foil
    geometry: {radius: 0.015, length: 0.03, clearance: 31.06e-6, foil_start_angle: 1.5707963}
    gas: {ambient_pressure: 1.0e5, viscosity: 1.8e-5}
    foil: {compliance: 1.0, loss_factor: 0.1}
    mesh: {n_theta: 12, n_z: 5}
analyses:
  - {name: coeffs, type: coefficients, bearing: gfb1, load: 0.5, bearing_numbers: [1.0]}
"""


# --------------------------------------------------------------------------- helpers

def python_system(case, spec=None):
    """The case's system evaluated by CasADi's virtual machine (no generated C)."""
    ctx = RunContext(case, ".", quiet=True)
    unb = ctx.unbalances(spec) if spec is not None else []
    system = ctx.system(spec, unbalances=unb)
    system.compiled = False
    return system


def vm_jacobians(system):
    """(df/dp, df/dt) Functions of the system in CasADi's virtual machine."""
    t, y, p, rhs, _ = system.symbols
    return (ca.Function("jp", [t, y, p], [ca.jacobian(rhs, p)]),
            ca.Function("jt", [t, y, p], [ca.jacobian(rhs, t)]))


def make(directory: Path, *targets):
    proc = subprocess.run(["make", "-s", *targets], cwd=directory, capture_output=True,
                          text=True, env=CLEAN_ENV)
    assert proc.returncode == 0, proc.stderr


def close(a, b, rtol=1e-12, scale=None):
    """|a - b| <= rtol * (|b| + scale) elementwise; scale defaults to max |b|."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = np.max(np.abs(b)) if scale is None else scale
    np.testing.assert_allclose(a, b, rtol=rtol, atol=rtol * scale)


def f_scale(system, t, y, p):
    """Size of the terms summed in f: f can cancel to round-off at an equilibrium, so a
    relative comparison of f is made against its summands (elastic and bearing forces
    without the load, the load alone, and f itself)."""
    p_noload = np.array(p, float)
    p_noload[3] = 0.0
    return max(np.max(np.abs(system.rhs(t, y, p))), np.max(np.abs(system.rhs(t, y, p_noload))),
               np.max(np.abs(system.rhs(t, 0 * y, p))))


def fd_columns(fun, x, step):
    """Central differences of fun (vector) in each entry of x: (len(fun), len(x))."""
    cols = []
    for k in range(len(x)):
        e = np.zeros(len(x))
        e[k] = step * max(1.0, abs(x[k]))
        cols.append((fun(x + e) - fun(x - e)) / (2 * e[k]))
    return np.array(cols).T


class CLib:
    """An exported function called through ctypes: ``lib[name](*inputs) -> dense outputs``."""

    def __init__(self, path: Path):
        self.lib = ctypes.CDLL(str(path))
        self.ip = ctypes.POINTER(ctypes.c_longlong)

    def sparsity(self, name, i):
        fn = getattr(self.lib, f"{name}_sparsity_out")
        fn.restype, fn.argtypes = self.ip, [ctypes.c_longlong]
        s = fn(i)
        nrow, ncol = s[0], s[1]
        if s[2] == 1:                                     # CasADi's compact dense form
            return nrow, ncol, np.arange(ncol + 1) * nrow, np.tile(np.arange(nrow), ncol)
        colind = np.array([s[2 + c] for c in range(ncol + 1)])
        row = np.array([s[3 + ncol + k] for k in range(colind[-1])])
        return nrow, ncol, colind, row

    def work(self, name):
        sz = [ctypes.c_longlong() for _ in range(4)]
        getattr(self.lib, f"{name}_work")(*[ctypes.byref(v) for v in sz])
        return [v.value for v in sz]

    def call(self, name, *inputs):
        n_out = getattr(self.lib, f"{name}_n_out")
        n_out.restype = ctypes.c_longlong
        n_arg, n_res, n_iw, n_w = self.work(name)
        args = [np.ascontiguousarray(np.asarray(a, float).ravel(order="F")) for a in inputs]
        pats = [self.sparsity(name, i) for i in range(n_out())]
        outs = [np.zeros(max(int(pt[2][-1]), 1)) for pt in pats]
        arg = (ctypes.c_void_p * max(n_arg, len(args)))(*[a.ctypes.data for a in args])
        res = (ctypes.c_void_p * max(n_res, len(outs)))(*[o.ctypes.data for o in outs])
        iw, w = np.zeros(max(n_iw, 1), np.int64), np.zeros(max(n_w, 1))
        fn = getattr(self.lib, name)
        fn.restype = ctypes.c_int
        assert fn(arg, res, ctypes.c_void_p(iw.ctypes.data), ctypes.c_void_p(w.ctypes.data),
                  0) == 0
        dense = []
        for (nrow, ncol, colind, row), nz in zip(pats, outs):
            d = np.zeros((nrow, ncol))
            cols = np.repeat(np.arange(ncol), np.diff(colind))
            d[row, cols] = nz[:len(row)]
            dense.append(d)
        return dense


def parse_example(text: str, n: int, n_p: int):
    """Example output lines ``<output> <row> <col> <value>`` -> f (n,), J_y (n,n), J_p."""
    f, jy, jp = np.full(n, np.nan), np.zeros((n, n)), np.zeros((n, n_p))
    seen = {"f": 0, "jac_y": 0, "jac_p": 0}
    for line in text.splitlines():
        if not line or line.startswith("#"):
            continue
        label, r, c, v = line.split()
        r, c, v = int(r), int(c), float(v)
        seen[label] += 1
        if label == "f":
            f[r] = v
        else:
            (jy if label == "jac_y" else jp)[r, c] = v
    return f, jy, jp, seen


# --------------------------------------------------------------------------- fixtures

@pytest.fixture(scope="module")
def linear_case_export(tmp_path_factory):
    out = tmp_path_factory.mktemp("export") / "rotor_linear_bearings"
    case = load_case(LINEAR_CASE)
    report = export_case(case, out)
    make(out)
    model = json.loads((out / "gfb_model.json").read_text())
    return out, case, report, model


# --------------------------------------------------------------------------- tests

def test_example_program_matches_python(linear_case_export):
    out, case, report, model = linear_case_export
    system = python_system(case)
    n = system.n_state
    # plain C: only standard headers, built by the Makefile with cc, run without Python
    for name in ("gfb_model.c", "gfb_model.h", "gfb_example.c"):
        includes = set(re.findall(r'#include\s*[<"]([^>"]+)[>"]', (out / name).read_text()))
        assert includes <= STD_HEADERS | {"gfb_model.h"}, (name, includes)
    proc = subprocess.run([str(out / "gfb_example")], capture_output=True, text=True,
                          env=CLEAN_ENV, cwd=out)
    assert proc.returncode == 0, proc.stderr
    f, jy, jp, seen = parse_example(proc.stdout, n, 4)
    # the initial state: the static-equilibrium guess at the first analysis speed (0)
    speed = case.analyses[0].speeds[0]
    y0, p0 = initial_guess(system, speed), system.params(speed, 0.0, 1.0, 1.0)
    np.testing.assert_array_equal(model["initial"]["y"], y0)
    np.testing.assert_array_equal(model["initial"]["p"], p0)
    close(f, system.rhs(0.0, y0, p0), scale=f_scale(system, 0.0, y0, p0))
    J = system.jacobian(0.0, y0, p0, sparse=True)
    close(jy, J.toarray())
    assert seen["jac_y"] == report.nnz["gfb_jac_y"][0] >= J.nnz
    jp_ref = np.asarray(vm_jacobians(system)[0](0.0, y0, p0))
    close(jp, jp_ref)
    # df/dp also against finite differences of the Python f (exact up to FD error)
    fd = fd_columns(lambda q: system.rhs(0.0, y0, q), p0, 1e-6)
    close(jp, fd, rtol=1e-6)
    assert np.max(np.abs(jp[:, 3])) > 0                     # the load enters


def test_ctypes_library_matches_python(linear_case_export):
    out, case, report, model = linear_case_export
    system = python_system(case)
    n = system.n_state
    lib = CLib(out / "libgfb_model.so")
    jp_vm, jt_vm = vm_jacobians(system)
    rng = np.random.default_rng(7)
    y_moving = np.array(model["initial"]["y"]) + rng.normal(size=n)
    points = [(0.0, np.array(model["initial"]["y"]), np.array(model["initial"]["p"])),
              (0.37, y_moving, system.params(800.0, 50.0, 1.0, 0.7))]
    for t, y, p in points:
        f, = lib.call("gfb_f", [t], y, p)
        close(f[:, 0], system.rhs(t, y, p), scale=f_scale(system, t, y, p))
        jy, = lib.call("gfb_jac_y", [t], y, p)
        close(jy, system.jacobian(t, y, p, sparse=False))
        jp, = lib.call("gfb_jac_p", [t], y, p)
        close(jp, np.asarray(jp_vm(t, y, p)))
        # f is affine in p on linear bearings without unbalance: a large step is exact
        close(jp, fd_columns(lambda q: system.rhs(t, y, q), p, 1e-3), rtol=1e-8)
        jt, = lib.call("gfb_jac_t", [t], y, p)
        close(jt, np.asarray(jt_vm(t, y, p)))
    # names, scales, patterns and work sizes in the JSON agree with Python and with C
    assert model["state_names"] == list(system.state_names)
    assert model["param_names"] == list(PARAM_NAMES)
    np.testing.assert_array_equal(model["state_scale"], system.state_scale)
    lam = system.time_scale
    np.testing.assert_allclose(model["param_scale"], [lam, lam ** 2, 1, 1], rtol=1e-15)
    np.testing.assert_allclose(np.array(model["param_scale"]) * p,
                               [800.0, 50.0, 1.0, 0.7], rtol=1e-14)
    spars = json.loads((out / "gfb_sparsity.json").read_text())
    nrow, ncol, colind, row = lib.sparsity("gfb_jac_y", 0)
    pat = spars["gfb_jac_y"]["dfdy"]
    assert (pat["nrow"], pat["ncol"]) == (nrow, ncol) == (n, n)
    assert pat["colind"] == colind.tolist() and pat["row"] == row.tolist()
    J = system.jacobian(*points[1], sparse=True)
    Jp = np.zeros((n, n), bool)
    Jp[row, np.repeat(np.arange(n), np.diff(colind))] = True
    assert Jp[J.toarray() != 0].all()                      # every nonzero is in the pattern
    for name in report.functions:
        w = model["functions"][name]["work"]
        assert lib.work(name) == [w["sz_arg"], w["sz_res"], w["sz_iw"], w["sz_w"]]


def test_collocation_residual_of_one_interval(tmp_path):
    case = parse_case(SMALL_CASE)
    out = tmp_path / "coll"
    report = export_case(case, out, prefix="rb")               # a non-default prefix
    assert report.collocation and report.speed == 400.0
    assert report.functions == ["rb_f", "rb_jac_y", "rb_jac_p", "rb_jac_t",
                                "rb_coll_residual", "rb_coll_jac"]
    make(out)
    lib = CLib(out / "librb_model.so")
    model = json.loads((out / "rb_model.json").read_text())
    system = python_system(case, case.analyses[0])
    assert system.unbalances                                    # f depends on t
    y0, p0 = np.array(model["initial"]["y"]), np.array(model["initial"]["p"])
    np.testing.assert_array_equal(y0, initial_guess(system, 400.0))
    ex = subprocess.run([str(out / "rb_example")], capture_output=True, text=True,
                        env=CLEAN_ENV, cwd=out)
    assert ex.returncode == 0, ex.stderr
    f, jy, _, _ = parse_example(ex.stdout, system.n_state, 4)
    close(f, system.rhs(0.0, y0, p0), scale=f_scale(system, 0.0, y0, p0))
    close(jy, system.jacobian(0.0, y0, p0, sparse=False))
    n, m = system.n_state, 3
    # independent basis: Gauss-Legendre points, Lagrange polynomials on s_j = j/m
    z = (np.polynomial.legendre.leggauss(m)[0] + 1) / 2
    s = np.arange(m + 1) / m
    L = np.array([[np.prod([(zk - s[i]) / (s[j] - s[i]) for i in range(m + 1) if i != j])
                   for j in range(m + 1)] for zk in z])
    D = np.array([[sum(np.prod([(zk - s[i]) / (s[j] - s[i])
                                for i in range(m + 1) if i not in (j, q)]) / (s[j] - s[q])
                       for q in range(m + 1) if q != j) for j in range(m + 1)] for zk in z])
    np.testing.assert_allclose(model["collocation"]["z"], z, rtol=1e-14)
    np.testing.assert_allclose(model["collocation"]["L"], L, atol=1e-13)
    np.testing.assert_allclose(model["collocation"]["D"], D, atol=1e-12)

    rng = np.random.default_rng(3)
    Y = y0[:, None] + rng.normal(size=(n, m + 1))
    p = system.params(400.0, 0.0, 1.0, 1.0)
    T, tau0, h = 2 * np.pi / p[0], 0.3, 0.05

    def residual(Y, T, p):
        yc, dY = Y @ L.T, Y @ D.T / h
        return np.column_stack([dY[:, k] - T * system.rhs(T * (tau0 + h * z[k]), yc[:, k], p)
                                for k in range(m)])

    R_ref = residual(Y, T, p)
    R, = lib.call("rb_coll_residual", [tau0], [h], [T], Y, p)
    close(R, R_ref)
    dRdY, dRdT, dRdp = lib.call("rb_coll_jac", [tau0], [h], [T], Y, p)
    yc = Y @ L.T
    ref = np.zeros((n * m, n * (m + 1)))
    for k in range(m):
        Jk = system.jacobian(T * (tau0 + h * z[k]), yc[:, k], p, sparse=False)
        for j in range(m + 1):
            ref[k * n:(k + 1) * n, j * n:(j + 1) * n] = D[k, j] / h * np.eye(n) - T * L[k, j] * Jk
    close(dRdY, ref)
    vecR = lambda Yv, Tv, pv: residual(Yv, Tv, pv).ravel(order="F")
    close(dRdT[:, 0], fd_columns(lambda x: vecR(Y, x[0], p), np.array([T]), 1e-6)[:, 0],
          rtol=1e-6)
    close(dRdp, fd_columns(lambda q: vecR(Y, T, q), p, 1e-6), rtol=1e-6)


def test_bad_output_directories(tmp_path):
    case = load_case(LINEAR_CASE)
    full = tmp_path / "full"
    full.mkdir()
    (full / "keep.txt").write_text("user data")
    with pytest.raises(ExportError, match="not empty.*--force"):
        export_case(case, full)
    assert [p.name for p in full.iterdir()] == ["keep.txt"]     # nothing written
    afile = tmp_path / "afile"
    afile.write_text("")
    with pytest.raises(ExportError, match="not a directory"):
        export_case(case, afile)
    with pytest.raises(ExportError, match="cannot create it"):
        export_case(case, afile / "sub")
    assert afile.read_text() == ""
    if os.geteuid() != 0:                                      # root may write anywhere
        locked = tmp_path / "locked"
        locked.mkdir()
        locked.chmod(0o500)
        try:
            with pytest.raises(ExportError, match="not writable"):
                export_case(case, locked / "sub")
        finally:
            locked.chmod(0o700)
    with pytest.raises(ExportError, match="no rotor"):
        export_case(parse_case(BEARING_ALONE), tmp_path / "x")


def test_force_overwrites_and_files_are_relocatable(tmp_path):
    out = tmp_path / "again"
    out.mkdir()
    (out / "README.md").write_text("old")
    (out / "keep.txt").write_text("user data")
    report = export_case(load_case(LINEAR_CASE), out, force=True)
    assert (out / "keep.txt").read_text() == "user data"
    readme = (out / "README.md").read_text()
    model = json.loads((out / "gfb_model.json").read_text())
    for name in report.functions:                              # every symbol documented
        assert f"`{name}`" in readme
        w = model["functions"][name]["work"]
        assert f"| {w['sz_arg']}, {w['sz_res']}, {w['sz_iw']}, {w['sz_w']} |" in readme
    assert report.functions == ["gfb_f", "gfb_jac_y", "gfb_jac_p", "gfb_jac_t"]
    for p in report.files:                                     # no machine paths inside
        text = p.read_text()
        assert str(tmp_path) not in text and str(ROOT) not in text and "/home/" not in text
    assert re.search(r"^CC \?= cc$", (out / "Makefile").read_text(), re.M)


def test_cli_export(tmp_path, capsys):
    out = tmp_path / "cli"
    assert cli.main(["export", str(LINEAR_CASE), "--out", str(out)]) == 0
    assert (out / "gfb_model.c").is_file() and (out / "Makefile").is_file()
    capsys.readouterr()
    assert cli.main(["export", str(LINEAR_CASE), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "not empty" in err and len(err.splitlines()) == 1
    assert cli.main(["export", str(LINEAR_CASE), "--out", str(out), "--force"]) == 0
