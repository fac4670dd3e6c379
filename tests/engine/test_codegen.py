"""codegen: compiled model functions equal finite differences; cache hit; fallback."""
import time
import warnings

import casadi as ca
import numpy as np
import pytest

from gfb_casadi import codegen


def _model():
    t = ca.SX.sym("t")
    y = ca.SX.sym("y", 3)
    p = ca.SX.sym("p", 2)
    rhs = ca.vertcat(y[1] * p[0] + ca.sin(y[2]) * ca.cos(2 * t),
                     -p[1] * y[0] ** 3 + ca.exp(-y[1] ** 2),
                     y[0] * y[1] - p[0] * p[1] * ca.sin(t) * y[2])
    return t, y, p, rhs


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("GFB_CASADI_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("GFB_CASADI_CC", raising=False)
    return tmp_path / "cache"


def test_compiled_jacobians_equal_finite_differences(cache):
    t, y, p, rhs = _model()
    funs = codegen.ode_functions(t, y, p, rhs, 4, prefix="fdcheck")
    lib = codegen.compile_functions(funs, "fdcheck")
    assert "External" in str(lib["fdcheck_jac"]) or "external" in repr(
        lib["fdcheck_jac"]).lower()
    rng = np.random.default_rng(1)
    t0, y0, p0 = 0.37, rng.standard_normal(3), rng.standard_normal(2)
    f0, fy, fp, ft = (np.array(v) for v in lib["fdcheck_jac"](t0, y0, p0))
    f = lambda tt, yy, pp: np.array(lib["fdcheck_f"](tt, yy, pp)).ravel()
    h = 1e-6
    fd_y = np.column_stack([(f(t0, y0 + h * e, p0) - f(t0, y0 - h * e, p0)) / (2 * h)
                            for e in np.eye(3)])
    fd_p = np.column_stack([(f(t0, y0, p0 + h * e) - f(t0, y0, p0 - h * e)) / (2 * h)
                            for e in np.eye(2)])
    fd_t = (f(t0 + h, y0, p0) - f(t0 - h, y0, p0)) / (2 * h)
    np.testing.assert_allclose(fy, fd_y, rtol=1e-7, atol=1e-8)
    np.testing.assert_allclose(fp, fd_p, rtol=1e-7, atol=1e-8)
    np.testing.assert_allclose(ft.ravel(), fd_t, rtol=1e-7, atol=1e-8)
    # the mapped version evaluates the same Jacobian at every node
    ts = np.array([[0.1, 0.2, 0.3, 0.4]])
    ys = rng.standard_normal((3, 4))
    _, fy_map, _, _ = lib["fdcheck_jac_map"](ts, ys, p0)
    for k in range(4):
        _, fy_k, _, _ = funs[1](ts[0, k], ys[:, k], p0)
        np.testing.assert_allclose(np.array(fy_map)[:, 3 * k:3 * k + 3], np.array(fy_k),
                                   rtol=1e-14, atol=1e-14)


def test_second_build_hits_cache(cache, monkeypatch):
    t, y, p, rhs = _model()
    funs = codegen.ode_functions(t, y, p, rhs, 8, prefix="cachecheck")
    t0 = time.perf_counter()
    codegen.compile_functions(funs, "cachecheck")
    cold = time.perf_counter() - t0
    libs = sorted(cache.glob("*.so"))
    assert len(libs) == 1
    stamp = libs[0].stat().st_mtime_ns

    def no_compiler(*args, **kwargs):
        raise AssertionError("compiler called on a cache hit")
    monkeypatch.setattr(codegen, "_compile", no_compiler)
    t0 = time.perf_counter()
    lib = codegen.compile_functions(funs, "cachecheck")
    hit = time.perf_counter() - t0
    print(f"cold build {cold:.3f} s, cache hit {hit:.3f} s")
    assert sorted(cache.glob("*.so")) == libs and libs[0].stat().st_mtime_ns == stamp
    np.testing.assert_allclose(np.array(lib["cachecheck_f"](0.2, [1, 2, 3], [0.5, 0.7])),
                               np.array(funs[0](0.2, [1, 2, 3], [0.5, 0.7])), rtol=1e-14)
    # a different model (or compiler flags) gives a different key
    other = codegen.ode_functions(t, y, p, rhs * 2, 8, prefix="cachecheck")
    assert codegen.library_key(codegen.generate_c(other, "x"), ["gcc"]) != \
        codegen.library_key(codegen.generate_c(funs, "x"), ["gcc"])
    assert codegen.library_key("src", ["gcc"]) != codegen.library_key("src", ["gcc", "-g"])


def test_fallback_without_compiler_warns_once(cache, monkeypatch):
    monkeypatch.setenv("GFB_CASADI_CC", "gfb-no-such-compiler")
    monkeypatch.setattr(codegen, "_warned", False)
    t, y, p, rhs = _model()
    funs = codegen.ode_functions(t, y, p, rhs, 2, prefix="fallback")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        lib1 = codegen.compile_functions(funs, "fallback")
        lib2 = codegen.compile_functions(funs, "fallback")
    assert len([w for w in caught if "virtual machine" in str(w.message)]) == 1
    assert lib1["fallback_f"] is funs[0] and lib2["fallback_jac"] is funs[1]
    assert not list(cache.glob("*.so"))


def test_write_c_source_compiles_to_the_same_function(cache, tmp_path):
    t, y, p, rhs = _model()
    funs = codegen.ode_functions(t, y, p, rhs, 3, prefix="exported")
    c_path, h_path = codegen.write_c_source(funs, "exported", tmp_path / "export")
    text = h_path.read_text()
    for fun in funs:
        assert fun.name() in text
    import subprocess
    so = tmp_path / "export" / "exported.so"
    subprocess.run(["gcc", "-O2", "-shared", "-fPIC", str(c_path), "-o", str(so), "-lm"],
                   check=True)
    ext = ca.external("exported_jac", str(so))
    for a, b in zip(ext(0.3, [1, 2, 3], [0.1, 0.2]), funs[1](0.3, [1, 2, 3], [0.1, 0.2])):
        np.testing.assert_allclose(np.array(a), np.array(b), rtol=1e-14)


def test_ode_functions_from_a_casadi_function(cache):
    t, y, p, rhs = _model()
    fun = ca.Function("model", [t, y, p], [rhs], ["t", "y", "p"], ["f"])
    funs = codegen.ode_functions_from(fun, 2)
    ref = codegen.ode_functions(t, y, p, rhs, 2)
    for a, b in zip(funs[1](0.4, [1, 2, 3], [0.3, 0.9]), ref[1](0.4, [1, 2, 3], [0.3, 0.9])):
        np.testing.assert_allclose(np.array(a), np.array(b), rtol=1e-15)
