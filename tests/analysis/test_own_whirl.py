"""Modes at their own whirl frequency (``bearing_whirl: modal``, analysis/own_whirl.py).

- Exact: a bearing whose impedance is exactly ``k + c s`` (K, C tabulated constant over
  whirl frequency) gives the eigenvalues of the standard quadratic problem.
- Independent reference: on the thesis rotor with the axial-mean foil (the foil of the
  transient model), the eigenvalues of the nonlinear model (2-D transient film on the same
  mesh, linearised at its equilibrium, no tables) and its threshold speed (largest real
  part through zero, as the ``equilibrium`` analysis).
- Bad input: linear bearings (no frequency dependence) give the synchronous result; a
  whirl frequency outside the tabulated band is an error naming the band.
"""
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from gfb_casadi.analysis import campbell, modal
from gfb_casadi.analysis.equilibrium import linearise, solve_equilibrium, threshold_speed
from gfb_casadi.analysis.rotordynamics import bearings_of
from gfb_casadi.case import build, load_case
from gfb_casadi.models.bearings.coefficients import CoefficientTable
from gfb_casadi.models.rotor import (BearingCoefficients, Disk, Material, ShaftSection,
                                     assemble_rotor, constant_bearing,
                                     system_matrices)
from gfb_casadi.models.system import FoilBearing, RotorBearingSystem
from gfb_casadi.run import RunContext

ROOT = Path(__file__).resolve().parents[2]
STEEL = Material(211e9, 81.2e9, 7810.0)


def _rotor():
    return assemble_rotor([ShaftSection(1.0, 0.05, 0.0, 10, STEEL)],
                          [Disk(5, 32.59, 0.32956, 0.17809)], rayleigh_beta=1e-5)


def _flat_table(k, c, band=(10.0, 1e5)):
    """K, C of an impedance exactly k + c s, tabulated over speed and whirl frequency."""
    speeds, nus = np.linspace(0.0, 2000.0, 5), np.geomspace(*band, 9)
    K = np.broadcast_to(np.asarray(k, float), (5, 9, 2, 2))
    C = np.broadcast_to(np.asarray(c, float), (5, 9, 2, 2))
    return CoefficientTable(speeds, K, C, "bspline", nus, "flat")


def test_frequency_independent_impedance_gives_the_quadratic_eigenvalues():
    """Anisotropic, cross-coupled k + c s at both ends: every own-whirl eigenvalue makes
    the exact dynamic stiffness lambda^2 M + lambda D + K singular (smallest over largest
    singular value <= 1e-16; the continuation term vanishes with K' = C' = 0) and is the
    QZ eigenvalue of the standard problem to 1e-7 relative (QZ's own accuracy on this
    badly scaled pencil: its residual is 1e-14 to 1e-12, the Newton root's 1e-18)."""
    k = np.array([[2e7, 3e6], [-4e6, 3e7]])
    c = np.array([[2e3, 0.0], [0.0, 3e3]])
    t = _flat_table(k, c)
    rot = _rotor()
    flat = [BearingCoefficients(n, lambda s: (k, c), t.at, t.whirl_slope) for n in (0, 10)]
    ref = [constant_bearing(n, k, c) for n in (0, 10)]
    for speed in (0.0, 1500.0):
        own = modal.eigen(rot, flat, speed, 6, "modal")
        exact = modal.eigen(rot, ref, speed, 6)
        assert len(own.eigenvalues) == 6
        m, d, kk = system_matrices(rot, ref, speed)
        for lam in own.eigenvalues:
            sv = np.linalg.svd(lam ** 2 * m + lam * d + kk, compute_uv=False)
            assert sv[-1] <= 1e-16 * sv[0]
        np.testing.assert_allclose(own.eigenvalues, exact.eigenvalues, rtol=1e-7)
        np.testing.assert_allclose(own.forward_fraction, exact.forward_fraction, atol=1e-6)


def test_linear_bearings_give_the_synchronous_result():
    """``whirl="modal"`` on bearings without frequency dependence is the synchronous
    analysis, bit for bit (the same code path)."""
    rot = _rotor()
    ref = [constant_bearing(n, 1e7 * np.eye(2), 1e3 * np.eye(2)) for n in (0, 10)]
    a = modal.eigen(rot, ref, 1000.0, 6, "modal")
    b = modal.eigen(rot, ref, 1000.0, 6)
    assert np.array_equal(a.eigenvalues, b.eigenvalues)
    speeds = np.linspace(0.0, 3000.0, 7)
    ca_ = campbell.campbell(rot, ref, speeds, 4, whirl="modal")
    cb_ = campbell.campbell(rot, ref, speeds, 4)
    assert np.array_equal(ca_.eigenvalues, cb_.eigenvalues, equal_nan=True)


def test_whirl_outside_the_band_is_an_error_naming_it():
    """A mode at about 280 rad/s on a table from 1000 rad/s: ValueError with the band."""
    k, c = 2e6 * np.eye(2), 1e2 * np.eye(2)
    t = _flat_table(k, c, band=(1000.0, 5000.0))
    rot = _rotor()
    flat = [BearingCoefficients(n, lambda s: (k, c), t.at, t.whirl_slope) for n in (0, 10)]
    with pytest.raises(ValueError, match=r"outside the tabulated band \[1000, 5000\] rad/s"):
        modal.eigen(rot, flat, 100.0, 4, "modal")


# ------------------------------------------------------------- the thesis rotor
SPEEDS = (500.0, 1500.0, 2500.0)
ZETA_MAX = 0.25       # compared modes: the nonlinear model's with damping ratio below


@pytest.fixture(scope="module")
def thesis():
    """cases/thesis_rotor_gfb.yaml with the axial-mean foil: the run context, the
    nonlinear system (2-D transient film on the case's mesh, CasADi's virtual machine),
    the own-whirl bearings over 1500-3000 rad/s... and the modal spec."""
    case = load_case(ROOT / "cases" / "thesis_rotor_gfb.yaml")
    bs = tuple(dataclasses.replace(b, model=dataclasses.replace(b.model,
                                                                foil_model="axial_mean"))
               for b in case.bearings)
    case = dataclasses.replace(case, bearings=bs)
    ctx = RunContext(case, ROOT / "no-output", quiet=True)
    rot, red = ctx.rotor(), ctx.reduced_rotor()
    load = red.T.T @ rot.gravity_load(case.rotor.gravity)
    sysb = [FoilBearing(b.name, b.node, build.transient_bearing(b, "full"))
            for b in build.rotor_bearings(case)]
    system = RotorBearingSystem(red, sysb, static_load=load, name="t_own_whirl",
                                compiled=False)
    return ctx, rot, system


def _whirl_spec(ctx):
    base = next(a for a in ctx.case.analyses if a.type == "campbell")
    return dataclasses.replace(base, bearing_whirl="modal", whirl_points=32)


def test_modes_match_the_linearised_nonlinear_model(thesis):
    """At 500, 1500 and 2500 rad/s every mode of the linearised nonlinear model with
    damping ratio below 0.25 has an own-whirl mode whose damped frequency and log
    decrement are within 2.5 % of its (measured: <= 0.3 % and <= 1.3 %; the synchronous
    coefficients are off by up to 4.6 % and 15 %). The heavily damped first bearing
    mode at 500 rad/s (zeta 0.33) is off by 5.8 % in log decrement, outside the test:
    the first-order continuation of the impedance to sigma / omega = 0.35."""
    ctx, rot, system = thesis
    spec = _whirl_spec(ctx)
    bearings, _ = bearings_of(ctx, spec, rot, np.asarray(SPEEDS), 12)
    for speed in SPEEDS:
        eq = solve_equilibrium(system, speed)
        assert eq.success
        ref = linearise(system, eq, n_modes=6).mode_eigenvalues
        own = modal.eigen(rot, bearings, speed, 10, "modal")
        compared = 0
        for lam in ref[-ref.real / np.abs(ref) < ZETA_MAX]:
            j = int(np.argmin(np.abs(own.eigenvalues - lam)))
            e = own.eigenvalues[j]
            assert abs(e.imag / lam.imag - 1) < 0.025, (speed, lam, e)
            assert abs((e.real / e.imag) / (lam.real / lam.imag) - 1) < 0.025, (speed, lam, e)
            compared += 1
        assert compared >= 4


def test_campbell_threshold_matches_the_nonlinear_threshold(thesis):
    """The Campbell diagram at the modes' own whirl puts the threshold speed within 5 %
    of the nonlinear model's (largest real part of its linearisation through zero, as the
    equilibrium analysis); on synchronous coefficients it is not in the range at all."""
    ctx, rot, system = thesis
    speeds = np.linspace(2000.0, 3000.0, 5)
    max_re = []
    for s in speeds:
        eq = solve_equilibrium(system, s)
        assert eq.success
        max_re.append(np.max(linearise(system, eq).eigenvalues.real))
    nonlinear = threshold_speed(speeds, np.asarray(max_re))
    assert np.isfinite(nonlinear)
    spec = _whirl_spec(ctx)
    bearings, _ = bearings_of(ctx, spec, rot, speeds, 2 * 6 + 4)
    c = campbell.campbell(rot, bearings, speeds, 6, whirl="modal")
    assert abs(c.threshold_speed / nonlinear - 1) < 0.05, (c.threshold_speed, nonlinear)
    sync = campbell.campbell(rot, ctx.bearing_coefficients(speeds), speeds, 6)
    assert np.isnan(sync.threshold_speed) and not sync.unstable_from_start


def test_case_bearing_whirl_on_linear_bearings_equals_synchronous(tmp_path):
    """A case whose bearings are linear accepts ``bearing_whirl: modal`` and writes the
    synchronous Campbell diagram and modes, value for value; whirl_band without it is an
    input error naming the key."""
    import h5py

    from gfb_casadi.case import CaseError, parse_case
    from gfb_casadi.run import run_case
    text = (ROOT / "cases" / "rotor_linear_bearings.yaml").read_text()
    head = text.split("analyses:")[0]
    case = parse_case(head + """analyses:
  - {name: c_sync, type: campbell, speed_range: [0.0, 2000.0], n_speeds: 9, modes: 4}
  - {name: c_modal, type: campbell, speed_range: [0.0, 2000.0], n_speeds: 9, modes: 4,
     bearing_whirl: modal}
  - {name: m_modal, type: modal, speeds: [0.0, 1000.0], modes: 4, bearing_whirl: modal}
  - {name: m_sync, type: modal, speeds: [0.0, 1000.0], modes: 4}
""")
    report = run_case(case, tmp_path, quiet=True, plots=False)
    assert report.success
    with h5py.File(report.path, "r") as f:
        for a, b in (("c_sync", "c_modal"), ("m_sync", "m_modal")):
            for key in ("eigenvalues", "forward_fraction"):
                assert np.array_equal(f[a][key][()], f[b][key][()], equal_nan=True)
        assert f["c_modal"].attrs["bearing_whirl"] == "modal"
    with pytest.raises(CaseError, match="whirl_band.*only with bearing_whirl: modal"):
        parse_case(head + "analyses:\n  - {name: c, type: campbell, speed_range: [0, 10],"
                          " whirl_band: [1, 2]}\n")


def test_excited_linear_model_unexcited_threshold_is_the_own_whirl_campbell_one(tmp_path):
    """``stability_map`` with ``bearing_whirl: modal``: the excited linear model takes the
    bearings at the critical mode's own whirl, so its unexcited threshold (a Hopf point
    of the continuation, where that mode's sigma = 0 and the continuation term vanishes)
    is the own-whirl Campbell threshold, to the tables' interpolation (measured 0.08 %
    on the shipped case; here within 0.5 %), and far below the synchronous one."""
    import h5py

    from gfb_casadi.case import parse_case
    from gfb_casadi.run import run_case
    text = (ROOT / "cases" / "thesis_stability_fig431_own_whirl.yaml").read_text()
    text = text.replace("mesh: {n_theta: 43, n_z: 23}", "mesh: {n_theta: 24, n_z: 8}")
    head = text.split("\nanalyses:")[0]
    case = parse_case(head + """
analyses:
  - {name: campbell, type: campbell, speed_range: [1500.0, 3500.0], n_speeds: 9, modes: 8,
     bearing_whirl: modal}
  - {name: map, type: stability_map, model: linear, bearing_whirl: modal,
     speed_range: [1500.0, 3500.0], table_points: 9, excitation_frequencies: [450.0],
     deltas: [0.2]}
""")
    assert case.bearings[0].mesh.n_theta == 24
    report = run_case(case, tmp_path, quiet=True, plots=False)
    assert report.success, [o.message for o in report.outcomes]
    with h5py.File(report.path, "r") as f:
        campbell_threshold = float(f["campbell/threshold_speed"][()])
        map_threshold = float(f["map/unexcited_threshold_speed"][()])
        nu = f["map/bearing_whirl_frequency"][()]
    assert 1500.0 < campbell_threshold < 3500.0
    assert abs(map_threshold / campbell_threshold - 1) < 5e-3, (map_threshold,
                                                                 campbell_threshold)
    assert np.all(nu < 1500.0)            # a subsynchronous whirl, not the speed
