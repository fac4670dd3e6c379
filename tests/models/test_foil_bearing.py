"""Foil bearing linear model (gfb_casadi.models.bearings.foil.static) against derived results.

Bearing of thesis Table 4.1.1 (R = 15 mm, L = 30 mm, c = 31.06 um, chi = pi/2) on coarse
meshes to keep the tests fast.
"""
import numpy as np
import pytest

from gfb_casadi.models.bearings.foil.static import FoilBearing

R, L, C, CHI = 0.015, 0.03, 31.06e-6, np.pi / 2


def bearing(compliance=0.0, n_theta=43, n_z=12, **kw):
    kw.setdefault("loss_factor", 0.1)
    return FoilBearing(R, L, C, CHI, 1e5, 1.8e-5, compliance, n_theta=n_theta, n_z=n_z, **kw)


def first_order_stiffness(lam, n_terms=400):
    """Exact first-order perturbation solution about the centred journal (rigid surface,
    sub-ambient pressure integrated), derived here for the foil with its gap at chi.

    With p = 1 + eps p1, h = 1 + eps h1, (2.2.14) linearises to
        p1_tt + (R/L)^2 p1_zz - Lam p1_t = Lam h1_t,  p1 = 0 on theta = chi, chi + 2pi and
    z = +-1/2. Expand p1 = sum_m a_m(theta) cos(l_m z), l_m = (2m+1) pi, 1 = sum c_m cos(l_m z)
    with c_m = 4 (-1)^m / l_m. For h1 = Re(H e^{i theta}) each a_m solves
        a'' - Lam a' - k^2 a = Lam c_m Re(i H e^{i theta}),  k = (R/L) l_m,
    a = Re(B e^{i theta}) + C1 e^{r+ (theta - chi - 2pi)} + C2 e^{r- (theta - chi)} with
    B = -i Lam c_m H / (1 + k^2 + i Lam), r+- = (Lam +- sqrt(Lam^2 + 4 k^2)) / 2 and C1, C2
    from the two end conditions. The forces F_X = (L/R) int int p1 sin, F_Y = -(L/R) int int
    p1 cos are integrated in closed form. Returns Z = -dF/d(X, Y) (bearing frame): X is
    h1 = sin(theta) (H = -i), Y is h1 = -cos(theta) (H = -1).
    """
    Z = np.zeros((2, 2))
    t0, t1 = CHI, CHI + 2 * np.pi

    def int_exp(r, ref):   # integral of e^{r (t - ref)} e^{i t} over [t0, t1]
        return (np.exp(r * (t1 - ref) + 1j * t1) - np.exp(r * (t0 - ref) + 1j * t0)) / (r + 1j)

    for col, H in enumerate((-1j, -1.0)):
        FX = FY = 0.0
        for m in range(n_terms):
            lm = (2 * m + 1) * np.pi
            cm, zint = 4 * (-1) ** m / lm, 2 * (-1) ** m / lm
            k2 = (R / L * lm) ** 2
            B = -1j * lam * cm * H / (1 + k2 + 1j * lam)
            rp, rm = (lam + np.sqrt(lam ** 2 + 4 * k2)) / 2, (lam - np.sqrt(lam ** 2 + 4 * k2)) / 2
            A0 = (B * np.exp(1j * t0)).real
            M = np.array([[np.exp(-2 * np.pi * rp), 1.0], [1.0, np.exp(2 * np.pi * rm)]])
            C1, C2 = np.linalg.solve(M, [-A0, -A0])
            # int a e^{i t}: particular part Re(B e^{it}) e^{it} -> conj(B)/2 * 2pi (one period)
            I = np.pi * np.conj(B) + C1 * int_exp(rp, t1) + C2 * int_exp(rm, t0)
            FX += zint * I.imag          # int a sin
            FY -= zint * I.real          # -int a cos
        Z[:, col] = -L / R * np.array([FX, FY])
    return Z


def first_order_impedance(lam, gamma, n_terms=400):
    """Exact impedance of the centred rigid bearing whirling at gamma = nu / Omega, in the
    rotor axes: the first-order problem of first_order_stiffness with the squeeze term
    of (2.2.3), time factor e^{i tau}:
        a'' - Lam a' - (k^2 + 2 i Lam gamma) a = c_m (Lam dh1/dtheta + 2 i Lam gamma h1),
    h1 = sin(theta) (X) or -cos(theta) (Y) written as sums of e^{+-i theta}; homogeneous
    roots r+- = (Lam +- sqrt(Lam^2 + 4 (k^2 + 2 i Lam gamma))) / 2. Returns (K, C) with
    K + i gamma C = -dF/d(motion), rotated to rotor x, y by (2.2.44)."""
    t0, t1 = CHI, CHI + 2 * np.pi
    mu2 = 2j * lam * gamma

    def I(s, ref):              # integral of e^{s (t - ref)} over [t0, t1]
        if abs(s) < 1e-14:
            return t1 - t0
        return (np.exp(s * (t1 - ref)) - np.exp(s * (t0 - ref))) / s

    def int_sin_cos(terms):     # terms: list of (coef, s, ref) of coef e^{s (t - ref)}
        isin = sum(c * (I(s + 1j, ref) * np.exp(1j * ref) - I(s - 1j, ref) * np.exp(-1j * ref)) / 2j
                   for c, s, ref in terms)
        icos = sum(c * (I(s + 1j, ref) * np.exp(1j * ref) + I(s - 1j, ref) * np.exp(-1j * ref)) / 2
                   for c, s, ref in terms)
        return isin, icos

    Z = np.zeros((2, 2), complex)
    # h1 = sum_k H_k e^{i k theta}: X: sin = (e^{i t} - e^{-i t}) / 2i, Y: -cos
    for col, Hk in enumerate(({1: 1 / 2j, -1: -1 / 2j}, {1: -0.5, -1: -0.5})):
        FX = FY = 0.0
        for m in range(n_terms):
            lm = (2 * m + 1) * np.pi
            cm, zint = 4 * (-1) ** m / lm, 2 * (-1) ** m / lm
            q = (R / L * lm) ** 2 + mu2
            terms, a0 = [], 0.0
            for k, H in Hk.items():
                B = cm * H * (1j * lam * k + mu2) / (-k ** 2 - 1j * lam * k - q)
                terms.append((B, 1j * k, 0.0))
                a0 += B * np.exp(1j * k * t0)           # same at t1 (periodic)
            sq = np.sqrt(lam ** 2 + 4 * q)
            rp, rm = (lam + sq) / 2, (lam - sq) / 2
            M = np.array([[np.exp(-2 * np.pi * rp), 1.0], [1.0, np.exp(2 * np.pi * rm)]])
            C1, C2 = np.linalg.solve(M, [-a0, -a0])
            terms += [(C1, rp, t1), (C2, rm, t0)]
            isin, icos = int_sin_cos(terms)
            FX += zint * isin
            FY -= zint * icos
        Z[:, col] = -L / R * np.array([FX, FY])
    T = np.array([[0.0, 1.0], [-1.0, 0.0]])
    Zr = T @ Z @ T.T
    return Zr.real, Zr.imag / gamma


@pytest.mark.parametrize("lam,gamma", [(1.0, 1.0), (2.0, 0.5)])
def test_rigid_centred_dynamic_coefficients_match_first_order_solution(lam, gamma):
    """Unloaded rigid bearing (alpha_f = 0, sub-ambient pressure integrated): the complex
    perturbation solve gives K and C of the exact whirling solution (first_order_impedance)
    to the discretisation error, falling at 2nd order (ratio > 3 on doubling the mesh)."""
    K_a, C_a = first_order_impedance(lam, gamma)
    scale_K, scale_C = np.abs(K_a).max(), np.abs(C_a).max()
    err = []
    for n_theta, n_z in ((43, 12), (86, 24)):
        co = bearing(0.0, n_theta, n_z, subambient_forces="integrate").coefficients(0.0, lam, gamma)
        assert co.success
        err.append((np.abs(co.K - K_a).max() / scale_K, np.abs(co.C - C_a).max() / scale_C))
    assert err[1][0] < 5e-3 and err[1][1] < 5e-3, err
    assert err[0][0] / err[1][0] > 3 and err[0][1] / err[1][1] > 3, err


@pytest.mark.parametrize("lam", [1.0, 5.0])
def test_rigid_small_eccentricity_matches_first_order_solution(lam):
    """alpha_f = 0, W_bar = 1e-4 (eps ~ 1e-4): eccentricity and attitude from the exact
    first-order solution (first_order_stiffness) within the discretisation error, which
    must fall at 2nd order for the central scheme (error ratio > 3 on doubling the mesh);
    the Richardson extrapolation of the two meshes must then agree to 5e-4."""
    Z = first_order_stiffness(lam)
    W = 1e-4
    XY = np.linalg.solve(Z, [W, 0.0])
    eps_a, att_a = np.hypot(*XY), np.arctan2(XY[1], XY[0])
    errors = []
    for n_theta, n_z in ((43, 12), (86, 24)):
        b = bearing(0.0, n_theta, n_z, subambient_forces="integrate")
        s = b.static(W, lam)
        assert s.success, s.message
        errors.append((s.eccentricity / eps_a - 1, s.attitude_angle - att_a))
    (e1, a1), (e2, a2) = errors
    assert abs(e2) < 5e-3 and abs(a2) < 2e-3, errors
    assert abs(e1 / e2) > 3 and abs(a1 / a2) > 3, errors
    assert abs((4 * e2 - e1) / 3) < 5e-4 and abs((4 * a2 - a1) / 3) < 5e-4, errors


def test_large_bearing_number_limit_ph_constant():
    """Lam -> oo: (2.2.14) reduces to d(p h)/dtheta = 0, so p h = h(chi) along theta (p = 1
    at the leading edge); the deviation is O(1/Lam) away from the axial edges. Checked at
    the mid-plane for a journal held at eps = 0.4, both schemes: < 3e-3 at Lam = 500 and
    at least six times smaller than at Lam = 50."""
    for scheme in ("central", "upwind"):
        b = bearing(0.0, 43, 12, couette=scheme)
        dev = []
        for lam in (50.0, 500.0):
            s = b.solve_position(0.4, 0.3, lam)
            assert s.success, s.message
            ph = s.pressure[:, 6] * s.film[:, 6]
            dev.append(np.max(np.abs(ph / s.film[0, 6] - 1)))
        assert dev[1] < 3e-3 and dev[0] / dev[1] > 6, (scheme, dev)


def test_load_equations_satisfied_and_frame():
    """(2.2.18)-(2.2.19): the pressure returned, integrated independently with numpy's
    trapezoid rule (sub-ambient part discarded, d -> its smooth_max), carries W_bar upwards
    with no side force, to solver tolerance; the journal sits below the centre."""
    b = bearing(1.0)
    W = 0.5
    s = b.static(W, 1.0)
    assert s.success, s.message
    d = b.clamp_width
    g = 0.5 * ((s.pressure - 1) + np.sqrt((s.pressure - 1) ** 2 + d ** 2))
    g[[0, -1], :] = 0.0     # ambient (Dirichlet) edges carry no load
    g[:, [0, -1]] = 0.0
    th = s.theta[:, None]
    ix = np.trapezoid(np.trapezoid(g * np.cos(th), s.z, axis=1), s.theta)
    iy = np.trapezoid(np.trapezoid(g * np.sin(th), s.z, axis=1), s.theta)
    Fx, Fy = -L / R * ix, -L / R * iy        # force on the journal, rotor x, y
    assert abs(Fy - W) < 1e-9 and abs(Fx) < 1e-9
    assert np.allclose(s.forces, [Fx, Fy], atol=1e-12)
    assert s.journal[1] < 0
    # the film is thinnest in the loaded (lower) half
    i = np.argmin(s.film[:, 6])
    assert np.sin(s.theta[i]) < 0


@pytest.mark.parametrize("compliance,foil_model", [(0.0, "local"), (1.0, "local"),
                                                   (1.0, "axial_mean")])
def test_stiffness_equals_static_force_derivative_at_zero_whirl(compliance, foil_model):
    """gamma -> 0 (and eta = 0: real foil stiffness): K = -dF/d(x, y) of the static forces,
    from central differences of solve_position (journal moved by +-1e-4 c in rotor x, y)."""
    b = bearing(compliance, loss_factor=0.0, foil_model=foil_model)
    lam, W = 2.0, 0.5
    s = b.static(W, lam)
    co = b.coefficients(W, lam, whirl_ratio=1e-7, static=s)
    X0, Y0 = s.eccentricity * np.cos(s.attitude_angle), s.eccentricity * np.sin(s.attitude_angle)
    xy0 = np.array([Y0, -X0])            # rotor x = Y, y = -X
    K_fd = np.zeros((2, 2))
    h = 1e-4
    for k in range(2):
        F = []
        for sgn in (1, -1):
            x, y = xy0 + sgn * h * np.eye(2)[k]
            X, Y = -y, x
            sp = b.solve_position(np.hypot(X, Y), np.arctan2(Y, X), lam)
            assert sp.success
            F.append(sp.forces)
        K_fd[:, k] = -(F[0] - F[1]) / (2 * h)
    assert np.allclose(co.K, K_fd, rtol=1e-5, atol=1e-6 * np.abs(K_fd).max()), (co.K, K_fd)


def test_clamp_width_halved_changes_little():
    """The smooth clamp d -> d/2 from the default d = 5e-4 changes eps, attitude and the 8
    coefficients by < 1e-3 relative (to the largest coefficient of each matrix). (From
    d = 1e-3 the change of C is 1.2e-3, hence the default 5e-4; the change falls like
    d^1.3.)"""
    out = []
    for d in (5e-4, 2.5e-4):
        b = bearing(1.0, clamp_width=d)
        co = b.coefficients(0.5, 1.0)
        assert co.success
        out.append(co)
    a, b_ = out
    assert abs(a.static.eccentricity / b_.static.eccentricity - 1) < 1e-3
    assert abs(a.static.attitude_angle - b_.static.attitude_angle) < 1e-3
    for M1, M2 in ((a.K, b_.K), (a.C, b_.C)):
        assert np.max(np.abs(M1 - M2)) < 1e-3 * np.max(np.abs(M2))


@pytest.mark.parametrize("foil_model", ["local", "axial_mean"])
def test_casadi_jacobian_matches_finite_differences(foil_model):
    b = bearing(1.0, n_theta=12, n_z=4, foil_model=foil_model)
    s = b.static(0.3, 1.0)
    u = s.unknowns.copy() + 0.01 * np.sin(np.arange(s.unknowns.size))
    base = np.zeros(13)
    J = b._jacobian(u, 1.0, 0.3, base).toarray()
    Jfd = np.zeros_like(J)
    for k in range(u.size):
        e = np.zeros(u.size)
        e[k] = 1e-6
        Jfd[:, k] = (b._evaluate(u + e, 1.0, 0.3, base)[0] - b._evaluate(u - e, 1.0, 0.3, base)[0]) / 2e-6
    assert np.max(np.abs(J - Jfd)) < 1e-7 * np.max(np.abs(J))


def test_bad_input_raises():
    with pytest.raises(ValueError, match="clearance"):
        FoilBearing(R, L, 0.0, CHI, 1e5, 1.8e-5, 1.0, 0.1, 43, 23)
    with pytest.raises(ValueError, match="compliance"):
        FoilBearing(R, L, C, CHI, 1e5, 1.8e-5, -1.0, 0.1, 43, 23)
    with pytest.raises(ValueError, match="too coarse"):
        FoilBearing(R, L, C, CHI, 1e5, 1.8e-5, 1.0, 0.1, 6, 23)
    b = bearing(0.0, 12, 4)
    with pytest.raises(ValueError, match="load"):
        b.static(-0.5, 1.0)
    with pytest.raises(ValueError, match="bearing number"):
        b.static(0.5, 0.0)


def test_failures_are_reported_not_silent():
    """Too large a load (W_bar = 20 at Lam = 0.5: the film closes) and too few Newton
    iterations come back with success False and a message, never silently."""
    b = bearing(0.0, 24, 6)
    s = b.static(20.0, 0.5)
    assert not s.success and "cannot carry" in s.message
    co = b.coefficients(20.0, 0.5, static=s)
    assert not co.success and np.all(np.isnan(co.K))
    s = b.static(0.5, 1.0, max_iter=1)
    assert not s.success and s.message
