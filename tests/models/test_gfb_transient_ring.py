"""Foil base moved by the ring in the transient GFB model (thesis 2.5.6-2.5.7) and the
ring-excited rotor-bearing system.

Exact checks: zero base is the model without a base, bit for bit; a uniform static base
b is a bearing of clearance c (1 + b) (the model is dimensionless in c); a first-harmonic
base a cos + b sin moving at any rate is the journal displaced by (-a, -b) (film and
foil law see only h and the deflection q - q_r); CasADi derivatives in the new inputs
equal finite differences; the system's base rate is the time derivative of its base; the
forced and the oscillator (2.5.2) forms of a ring-excited point mass on one coarse GFB
have the same Floquet multipliers.
"""
import casadi as ca
import numpy as np
import pytest

from gfb_casadi.models.bearings.foil.transient import TransientGFB
from gfb_casadi.models.bearings.foil.ring import Ring, ring_displacement
from gfb_casadi.models.system import FoilBearing, RotorBearingSystem

N = 16
VARIANTS = {"reduced": dict(model="reduced"),
            "reduced_rigid": dict(model="reduced", compliance=0.0),
            "full": dict(model="full", n_z=3),
            "full_rigid": dict(model="full", n_z=3, compliance=0.0),
            "full_local": dict(model="full", n_z=3, foil_model="local")}


def bearing(**kw):
    args = dict(radius=0.015, length=0.03, clearance=30e-6, foil_start_angle=0.3,
                ambient_pressure=1e5, viscosity=1.8e-5, n_theta=N, compliance=0.8)
    args.update(kw)
    return TransientGFB(**args)


def random_state(m, rng):
    s = m.rest_state()
    s[:m.n_pressure] += 0.3 * rng.random(m.n_pressure)      # gauge > 0 (reduced), p > 1
    s[m.n_pressure:] += 0.05 * rng.standard_normal(m.n_foil)
    return s


def evaluate(fun, *args):
    return [np.asarray(v).ravel() for v in fun(*args)]


def foil_base_field(m, qr):
    """Foil-state layout (n_foil,) of a nodal base qr (n_theta+1,)."""
    if m.rigid_foil:
        return np.zeros(0)
    inner = qr[1:-1]
    return np.repeat(inner, m.n_z) if m.foil_model == "local" else inner


@pytest.mark.parametrize("variant", sorted(VARIANTS))
def test_zero_base_is_bit_identical(variant):
    m = bearing(**VARIANTS[variant])
    rng = np.random.default_rng(1)
    s, j = random_state(m, rng), 0.2 * rng.standard_normal(4)
    z = np.zeros(N + 1)
    a = evaluate(m.function, s, j, 3.0, 0.7)
    b = evaluate(m.function_with_base, s, j, 3.0, 0.7, z, z)
    for u, v in zip(a, b):
        assert np.array_equal(u, v)
    # base None builds the very same expressions as before (no extra operations)
    sx, jx = ca.SX.sym("s", m.n_state), ca.SX.sym("j", 4)
    f = ca.Function("f", [sx, jx], list(m.expressions(sx, jx, 3.0, 0.7)))
    g = ca.Function("g", [sx, jx], list(m.expressions(sx, jx, 3.0, 0.7, None, None)))
    assert f.n_instructions() == g.n_instructions()
    for u, v in zip(evaluate(f, s, j), a):
        assert np.array_equal(u, v)


@pytest.mark.parametrize("variant", ["reduced", "full", "full_local", "reduced_rigid"])
def test_uniform_base_is_a_larger_clearance(variant):
    """Base b: h = (1 + b) h' with h' of clearance c' = c (1 + b): x' = x/(1+b),
    tau' = (1+b)^2 tau, Obar' = Obar/(1+b)^2, alpha' = alpha/(1+b), cf' = cf (1+b)^3,
    foil q = b + (1+b) q'; pressures and forces equal, rates scale by (1+b)^2 and
    (1+b)^3 (foil)."""
    b = 0.15
    kw = VARIANTS[variant]
    A = bearing(**kw)
    B = bearing(**dict(kw, compliance=A.compliance / (1 + b), clearance=A.clearance * (1 + b)))
    rng = np.random.default_rng(2)
    sA, j = random_state(A, rng), np.r_[0.2, -0.3, 0.05, -0.02]
    sB = sA.copy()
    sB[A.n_pressure:] = (sA[A.n_pressure:] - b) / (1 + b)
    ob, cf = 2.5, 0.9
    jB = np.r_[j[:2] / (1 + b), j[2:] / (1 + b) ** 3]
    rA, fA = evaluate(A.function_with_base, sA, j, ob, cf, np.full(N + 1, b), np.zeros(N + 1))
    rB, fB = evaluate(B.function, sB, jB, ob / (1 + b) ** 2, cf * (1 + b) ** 3)
    np.testing.assert_allclose(fA, fB, rtol=1e-11, atol=1e-13)
    npr = A.n_pressure
    np.testing.assert_allclose(rA[:npr], (1 + b) ** 2 * rB[:npr], rtol=1e-10, atol=1e-11)
    np.testing.assert_allclose(rA[npr:], (1 + b) ** 3 * rB[npr:], rtol=1e-10, atol=1e-11)
    if variant == "reduced":                       # the steady states map onto each other
        xy = np.array([0.1, -0.4])
        sb, FB, ok = B.steady_state(xy / (1 + b), ob / (1 + b) ** 2)
        assert ok
        s0 = sb.copy()
        s0[npr:] = b + (1 + b) * sb[npr:]
        rate, F = evaluate(A.function_with_base, s0, np.r_[xy, 0, 0], ob, cf,
                           np.full(N + 1, b), np.zeros(N + 1))
        assert np.max(np.abs(rate)) < 1e-9
        np.testing.assert_allclose(F, FB, rtol=1e-10)


@pytest.mark.parametrize("variant", sorted(VARIANTS))
def test_first_harmonic_base_is_a_journal_displacement(variant):
    """q_r = a cos + b sin (rate a' cos + b' sin) is the journal at (x - a, y - b) with
    velocity (vx - a', vy - b'): the squeeze term of the base enters like the journal's;
    the foil states are the deflection plus the base."""
    m = bearing(**VARIANTS[variant])
    th = m.theta
    a, b, ad, bd = 0.07, -0.12, 0.03, 0.05
    qr, qrt = a * np.cos(th) + b * np.sin(th), ad * np.cos(th) + bd * np.sin(th)
    rng = np.random.default_rng(3)
    w, j = random_state(m, rng), np.r_[0.2, -0.3, 0.04, -0.01]
    sA = w.copy()
    sA[m.n_pressure:] += foil_base_field(m, qr)
    rA, fA = evaluate(m.function_with_base, sA, j, 3.0, 0.7, qr, qrt)
    rB, fB = evaluate(m.function, w, j - np.r_[a, b, ad, bd], 3.0, 0.7)
    np.testing.assert_allclose(fA, fB, rtol=1e-11, atol=1e-13)
    extra = np.zeros(m.n_state)
    extra[m.n_pressure:] = foil_base_field(m, qrt)
    np.testing.assert_allclose(rA, rB + extra, rtol=1e-9, atol=1e-10)


@pytest.mark.parametrize("variant", ["reduced", "full_local"])
def test_base_jacobian_matches_finite_differences(variant):
    m = bearing(**VARIANTS[variant])
    rng = np.random.default_rng(4)
    s, j = random_state(m, rng), np.r_[0.1, -0.3, 0.02, 0.01]
    qr, qrt = 0.05 * rng.standard_normal(N + 1), 0.02 * rng.standard_normal(N + 1)
    S, J = ca.SX.sym("s", m.n_state), ca.SX.sym("j", 4)
    Q, QT = ca.SX.sym("q", N + 1), ca.SX.sym("qt", N + 1)
    out = ca.vertcat(*m.function_with_base(S, J, 3.0, 0.7, Q, QT))
    jac = ca.Function("dbase", [S, J, Q, QT], [ca.jacobian(out, ca.vertcat(Q, QT))])
    Jan = np.asarray(jac(s, j, qr, qrt))
    f = lambda v: np.concatenate(evaluate(m.function_with_base, s, j, 3.0, 0.7,  # noqa: E731
                                          v[:N + 1], v[N + 1:]))
    v0, h = np.r_[qr, qrt], 1e-6
    Jfd = np.column_stack([(f(v0 + h * e) - f(v0 - h * e)) / (2 * h)
                           for e in np.eye(2 * N + 2)])
    np.testing.assert_allclose(Jan, Jfd, rtol=1e-6, atol=1e-7 * np.abs(Jan).max())


def test_ring_displacement_in_sin_cos_matches_the_phase_form():
    ring = Ring(0.016, 0.02, 0.03, 2.0e11)
    th = np.linspace(0.3, 0.3 + 2 * np.pi, 9)
    s, c = ca.SX.sym("s"), ca.SX.sym("c")
    q, dq = ring.displacement_sc(th, s, c, 4e-6)
    fun = ca.Function("q", [s, c], [q, dq])
    for phi in (0.0, 0.9, 4.0):
        ref = ring.displacement(th, phi, 4e-6)
        num = ring.displacement_sc(th, np.sin(phi), np.cos(phi), 4e-6)
        sym = [np.asarray(v).ravel() for v in fun(np.sin(phi), np.cos(phi))]
        for r, u, v in zip(ref, num, sym):
            np.testing.assert_allclose(u, r, rtol=1e-12, atol=1e-22)
            np.testing.assert_allclose(v, r, rtol=1e-12, atol=1e-22)
        # the rate per unit phase is the phase derivative of q_r
        h = 1e-6
        fd = (ring_displacement(th, np.sin(phi + h), np.cos(phi + h), 4e-6, -3e-6, 0.016)[0]
              - ring_displacement(th, np.sin(phi - h), np.cos(phi - h), 4e-6, -3e-6, 0.016)[0]) / (2 * h)
        rate = ring_displacement(th, np.sin(phi), np.cos(phi), 4e-6, -3e-6, 0.016)[1]
        np.testing.assert_allclose(rate, fd, rtol=1e-6, atol=1e-12)


class PointMass:
    """A 1 kg point mass (x, y): the tiniest rotor."""
    M = np.eye(2) * 1.0
    K = np.zeros((2, 2))
    C = np.zeros((2, 2))
    G = np.zeros((2, 2))


RING = Ring(0.016, 0.02, 0.03, 2.0e11)


def excited_system(name, dh=0.1, **kw):
    m = bearing(n_theta=12, compliance=1.0, **kw)
    fb = FoilBearing("gfb", 0, m, ring=RING, dh_over_clearance=dh)
    return RotorBearingSystem(PointMass(), [fb], static_load=np.array([0.0, -9.81]),
                              name=name, compiled=False)


def test_system_parameters_and_base_rate_consistency():
    m = bearing(n_theta=12, compliance=1.0)
    plain = RotorBearingSystem(PointMass(), [FoilBearing("gfb", 0, m)],
                               static_load=np.array([0.0, -9.81]), compiled=False)
    exc = excited_system("t_ring_sys")
    assert plain.n_param == 4 and exc.n_param == 6
    assert exc.param_names[:4] == plain.param_names
    rng = np.random.default_rng(5)
    y = plain.rest_state()
    y[:4] = [0.1, -0.3, 0.01, 0.02]
    y[4:] += 0.05 * rng.random(len(y) - 4)
    p4 = plain.params(20000.0, 0.0, 0.0, 1.0)
    # amplitude 0: the excited system is the plain one
    np.testing.assert_array_equal(exc.rhs(0.7, y, exc.params(20000.0, 0.0, 0.0, 1.0, 600.0, 0.0)),
                                  plain.rhs(0.7, y, p4))
    with pytest.raises(ValueError):
        plain.params(20000.0, excitation_frequency=600.0)
    # the system's base rate is d(base)/dtau of its base: compare the rhs at the ring's
    # base with the rate from a central difference of the numpy ring over time
    p = exc.params(20000.0, 0.0, 0.0, 1.0, 600.0, 1.0)
    t, w = 3.1, p[4]
    qr = lambda tt: RING.displacement(m.theta, w * tt, 0.1 * m.clearance)[0] / m.clearance  # noqa: E731
    h = 1e-5
    rate = (qr(t + h) - qr(t - h)) / (2 * h)
    journal = np.r_[y[:2], y[2:4]]
    cf = m.foil_damping(20000.0 / m.time_scale)
    ref = evaluate(m.function_with_base, y[4:], journal, 20000.0 / m.time_scale, cf, qr(t), rate)[0]
    np.testing.assert_allclose(exc.rhs(t, y, p)[4:], ref, rtol=1e-7, atol=1e-8 * np.abs(ref).max())


def test_forced_and_oscillator_forms_have_the_same_multipliers():
    from gfb_casadi.analysis.equilibrium import solve_equilibrium
    from gfb_casadi.continuation import solve_periodic
    from gfb_casadi.continuation.bifurcation import nontrivial
    from gfb_casadi.analysis.periodic import model as pm

    sys_ = excited_system("t_ring_osc", dh=0.03)
    speed, wex = 3000.0, 700.0
    eq = solve_equilibrium(sys_, speed)
    assert eq.success
    p = sys_.params(speed, 0.0, 0.0, 1.0, wex, 1.0)
    params = dict(zip(sys_.param_names, p))
    forced = pm.system_problem(sys_, "forced", compile=False)
    period = 2 * np.pi / p[4]
    n_time = 40
    guess = np.repeat(eq.state[None], n_time, axis=0)
    o1 = solve_periodic(forced, guess, params, ntst=32, ncol=4)
    assert o1.success, o1.message
    osc = pm.system_problem(sys_, "oscillator", compile=False)
    ph = 2 * np.pi * np.arange(n_time) / n_time
    g2 = np.hstack([o1.state[np.linspace(0, len(o1.state) - 1, n_time).astype(int)],
                    np.sin(ph)[:, None], np.cos(ph)[:, None]])
    o2 = solve_periodic(osc, g2, params, period=period, ntst=32, ncol=4)
    assert o2.success, o2.message
    assert abs(o2.period - period) < 1e-6 * period
    m1 = np.sort_complex(nontrivial(o1.multipliers, False))
    m2 = nontrivial(o2.multipliers, True)
    # the oscillator adds its own multiplier exp(-4 pi / w) ~ 0 to the forced ones
    big1 = m1[np.abs(m1) > 1e-3]
    big2 = m2[np.abs(m2) > 1e-3]
    assert len(big1) == len(big2) and len(big1) >= 2
    d = np.abs(big1[:, None] - big2[None, :]).min(axis=1)
    assert np.max(d) < 1e-5, (big1, big2)
    # the engine's autonomise (phase time atan2(x_s, x_c) / w) of the forced form agrees too
    from gfb_casadi.continuation.problem import autonomise
    o3 = solve_periodic(autonomise(forced), g2, params, period=period, ntst=32, ncol=4)
    assert o3.success, o3.message
    m3 = nontrivial(o3.multipliers, True)
    big3 = m3[np.abs(m3) > 1e-3]
    assert len(big3) == len(big1)
    assert np.abs(big1[:, None] - big3[None, :]).min(axis=1).max() < 1e-5
    # the excitation moved the orbit: the journal oscillates
    assert np.ptp(o1.state[:, 1]) > 1e-4


TINY_CASE = """
name: tiny_ring
rotor:
  materials:
    steel: {youngs_modulus: 211.0e9, shear_modulus: 81.2e9, density: 7810.0}
  shaft:
    - {length: 0.2, outer_diameter: 0.03, inner_diameter: 0.0, elements: 2, material: steel}
  rayleigh: {alpha: 0.0, beta: 0.0}
  gravity: 9.81
bearings:
  - name: gfb1
    type: foil
    node: 0
    geometry: {radius: 0.015, length: 0.03, clearance: 30.0e-6, foil_start_angle: 1.5707963}
    gas: {ambient_pressure: 1.0e5, viscosity: 1.8e-5}
    foil: {compliance: 1.0, loss_factor: 0.1}
    mesh: {n_theta: 10, n_z: 3}
    ring: {inner_radius: 0.02, outer_radius: 0.025, width: 0.03, youngs_modulus: 2.1e11}
  - name: gfb2
    type: foil
    node: 2
    geometry: {radius: 0.015, length: 0.03, clearance: 30.0e-6, foil_start_angle: 1.5707963}
    gas: {ambient_pressure: 1.0e5, viscosity: 1.8e-5}
    foil: {compliance: 1.0, loss_factor: 0.1}
    mesh: {n_theta: 10, n_z: 3}
    ring: {inner_radius: 0.02, outer_radius: 0.025, width: 0.03, youngs_modulus: 2.1e11}
analyses:
  - name: cont
    type: continuation
    model: nonlinear
    form: forced
    speed_range: [2000.0, 2250.0]
    excitation_frequencies: [700.0]
    deltas: [0.02]
    ds: 150.0
    max_steps: 4
    ntst: 10
    ncol: 3
"""


def test_nonlinear_continuation_runs_from_a_case(tmp_path):
    """model: nonlinear end to end on a 3-node shaft on two coarse ringed GFBs: the
    branch is in rad/s with period 2 pi / Omega_ex, it covers the speed range (a branch
    stopped short is a failure), and a ring-less case is refused when it is read."""
    import h5py
    from gfb_casadi.analysis.periodic import runner as periodic
    from gfb_casadi.case import parse_case
    from gfb_casadi.run import RunContext
    case = parse_case(TINY_CASE)
    ctx = RunContext(case, tmp_path, quiet=True)
    with h5py.File(tmp_path / "r.h5", "w") as f:
        g = f.create_group("cont")
        assert periodic.run_continuation(ctx, case.analysis("cont"), g)
        assert g.attrs["model"] == "nonlinear"
        b = g["branches/0"]
        speed = b["parameter"][()]
        assert speed[0] == 2000.0 and len(speed) == 3 and np.all(np.diff(speed) > 0)
        np.testing.assert_allclose(b["period"][()], 2 * np.pi / 700.0, rtol=1e-12)
        assert np.all(b["output_max"][()] > b["output_min"][()])      # the ring moves it
    from gfb_casadi.analysis import AnalysisFailed
    short = parse_case(TINY_CASE.replace("max_steps: 4", "max_steps: 1"))
    with h5py.File(tmp_path / "t.h5", "w") as f:
        with pytest.raises(AnalysisFailed, match="short of the speed range.*max_steps"):
            periodic.run_continuation(RunContext(short, tmp_path, quiet=True),
                                      short.analysis("cont"), f.create_group("cont"))
        assert len(f["cont/branches/0/parameter"]) == 2      # what it computed is kept
    from gfb_casadi.case import CaseError
    with pytest.raises(CaseError, match="model: nonlinear needs a foil bearing with a ring"):
        parse_case(TINY_CASE.replace("    ring: {inner_radius: 0.02, outer_radius: 0.025, "
                                     "width: 0.03, youngs_modulus: 2.1e11}\n", ""))


@pytest.mark.parametrize("workers", [False, True], ids=["in-process", "shared-workers"])
def test_nonlinear_map_unexcited_threshold_is_the_equilibrium_hopf(tmp_path, workers):
    """The nonlinear stability map's unexcited threshold (Neimark-Sacker of the forced
    orbit at delta = 0 from the collocation Floquet multipliers, refined by Brent) equals
    the Hopf speed of the static equilibrium, found independently from the eigenvalues
    of the linearised system (max Re = 0 by brentq), and the modes written at the
    threshold are the equilibrium's there; so is the threshold with the rings held at
    their mean deformation when that deformation is zero. Both as a sequential run does
    it and with the run's shared workers (``gfb run --jobs 2``: the branch jobs and the
    mean-ring thresholds in two worker processes)."""
    import contextlib
    import h5py
    from gfb_casadi.analysis.sweep import make_executor
    from scipy.optimize import brentq
    from gfb_casadi.analysis.periodic import model as pm, runner as periodic
    from gfb_casadi.analysis.equilibrium import linearise, solve_equilibrium
    from gfb_casadi.case import parse_case
    from gfb_casadi.run import RunContext
    text = TINY_CASE[:TINY_CASE.index("analyses:")].replace(
        "mesh: {n_theta: 10, n_z: 3}", "mesh: {n_theta: 12, n_z: 4}") + """analyses:
  - name: map
    type: stability_map
    model: nonlinear
    speed_range: [1500.0, 2100.0]
    excitation_frequencies: [700.0]
    deltas: [0.0, 0.02]
    ds: 150.0
    ntst: 12
    ncol: 4
    campbell_speed_range: [1000.0, 3000.0]
    campbell_points: 5
"""
    case = parse_case(text)

    class Shared(RunContext):            # the executor a concurrent run's schedule shares
        executor = None
    ctx = (Shared if workers else RunContext)(case, tmp_path, quiet=True)
    submitted = []
    with h5py.File(tmp_path / "m.h5", "w") as f, \
            (make_executor(jobs=2) if workers else contextlib.nullcontext()) as pool:
        if workers:
            real = pool.submit
            pool.submit = lambda fn, *a, **k: submitted.append(fn.__name__) or \
                real(fn, *a, **k)
            ctx.executor = pool
        g = f.create_group("map")
        periodic.run_stability_map(ctx, case.analysis("map"), g)
        base = float(g["unexcited_threshold_speed"][()])
        freq = g["damped_frequency_at_threshold"][()]
        mean_ring = g["mean_ring_threshold_speed"][()]
        assert g["threshold_speed"].shape == (2, 1) and g.attrs["model"] == "nonlinear"
        # delta 0: the excited job is the unexcited one
        assert g["threshold_speed"][0, 0] == pytest.approx(base, rel=1e-9)
    system = pm.build_model(pm.nonlinear_model_data(ctx, case.analysis("map"))).system

    def max_real(speed):
        eq = solve_equilibrium(system, speed)
        A = system.jacobian(0.0, eq.state, system.params(speed, 0, 0, 1), sparse=False)
        return float(np.linalg.eigvals(A).real.max())
    hopf = brentq(max_real, 1500.0, 2000.0, xtol=1e-6)
    assert base == pytest.approx(hopf, rel=1e-6)
    # the rings held at their mean deformation with dh/c = 0: the plain bearing again
    # (scan and Brent on the rotor modes' growth, against the map's Neimark-Sacker)
    assert mean_ring[0] == pytest.approx(hopf, rel=1e-6)
    # with the shared workers the mean-ring thresholds ran there, one job per delta
    assert submitted.count("mean_ring_threshold") == (2 if workers else 0)
    assert np.isfinite(mean_ring[1]) and mean_ring[1] != mean_ring[0]
    lin = linearise(system, solve_equilibrium(system, hopf))
    np.testing.assert_allclose(freq, lin.damped_frequency[:len(freq)], rtol=1e-5)
