"""Sweeps give the same outcomes, in job order, on every executor; failures are kept apart."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gfb_casadi.analysis.sweep import make_executor, run_sweep


def mathieu_spectral_radius(args):
    """Largest Floquet multiplier modulus of x'' + c x' + (a - 2 q cos 2t) x = 0.

    Monodromy over the period pi by direct integration (an independent method; the
    sweep only has to carry it). Raises for a negative damping to exercise failures.
    """
    a, q, c = args
    if c < 0:
        raise ValueError(f"negative damping {c}")

    def rhs(t, y):
        x = y.reshape(2, 2, order="F")  # rows: (x, x'), columns: two fundamental solutions
        dx = np.vstack([x[1], -c * x[1] - (a - 2 * q * np.cos(2 * t)) * x[0]])
        return dx.ravel(order="F")

    sol = solve_ivp(rhs, (0.0, np.pi), np.eye(2).ravel(order="F"), rtol=1e-10, atol=1e-12)
    monodromy = sol.y[:, -1].reshape(2, 2, order="F")
    return float(np.max(np.abs(np.linalg.eigvals(monodromy))))


JOBS = [(a, 0.4, 0.05) for a in np.linspace(0.5, 1.5, 5)]


def test_local_processes_equal_serial():
    serial = run_sweep(mathieu_spectral_radius, JOBS)
    with make_executor(jobs=2) as pool:
        parallel = run_sweep(mathieu_spectral_radius, JOBS, executor=pool)
    assert [o.index for o in parallel] == list(range(len(JOBS)))
    assert all(o.success for o in serial + parallel)
    np.testing.assert_allclose([o.value for o in parallel], [o.value for o in serial], rtol=1e-12)
    # The Mathieu instability tongue at a = 1 (q = 0.4, light damping) is unstable,
    # a = 0.5 and 1.5 are outside it (Abramowitz & Stegun 20.2, stability chart).
    radii = [o.value for o in serial]
    assert radii[2] > 1.0 and radii[0] < 1.0 and radii[4] < 1.0


def test_failed_job_is_reported_and_rest_kept():
    lines = []
    jobs = JOBS[:2] + [(1.0, 0.4, -1.0)] + JOBS[2:3]
    outcomes = run_sweep(mathieu_spectral_radius, jobs, labels=[f"a={j[0]}" for j in jobs],
                         progress=lines.append)
    assert [o.success for o in outcomes] == [True, True, False, True]
    assert "negative damping" in outcomes[2].error and "ValueError" in outcomes[2].traceback
    assert outcomes[3].value == pytest.approx(mathieu_spectral_radius(JOBS[2]), rel=1e-12)
    assert len(lines) == 4 and any("FAILED" in line for line in lines)


def test_on_done_sees_every_outcome_as_it_ends():
    seen = []
    with make_executor(jobs=2) as pool:
        outcomes = run_sweep(mathieu_spectral_radius, JOBS, executor=pool,
                             on_done=seen.append)
    assert sorted(o.index for o in seen) == list(range(len(JOBS)))
    by_index = {o.index: o.value for o in seen}
    assert [by_index[k] for k in range(len(JOBS))] == [o.value for o in outcomes]


def test_dask_local_cluster_equals_local_processes():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        with make_executor(scheduler=cluster.scheduler_address) as executor:
            on_dask = run_sweep(mathieu_spectral_radius, JOBS, executor=executor)
    with make_executor(jobs=2) as pool:
        local = run_sweep(mathieu_spectral_radius, JOBS, executor=pool)
    np.testing.assert_allclose([o.value for o in on_dask], [o.value for o in local], rtol=1e-12)


def test_bad_jobs_argument():
    with pytest.raises(ValueError, match="jobs must be >= 1"):
        with make_executor(jobs=0):
            pass


def add_to_start(args):
    """start + step; raises for a negative step (a failed job)."""
    start, step = args
    if step < 0:
        raise ValueError(f"negative step {step}")
    return start + step


def _start_from(args, outcome):
    """The job's start: its parent's value, 0 after a failed parent."""
    return (outcome.value if outcome.success else 0.0, args[1])


CHAINED = [(0.0, 1.0), (0.0, 10.0), (0.0, 100.0), (0.0, 1000.0), (0.0, -1.0), (0.0, 5.0)]
AFTER = [None, 0, 1, 0, None, 4]            # 0 -> 1 -> 2, 0 -> 3; 4 (fails) -> 5


@pytest.mark.parametrize("workers", [1, 2])
def test_chained_jobs_start_from_their_parents_outcome(workers):
    """A job with a parent gets ``chain(args, parent outcome)`` (a failed parent's too),
    and the sums along each chain are the same on one process and on two workers."""
    with make_executor(jobs=workers) as ex:
        seen = []
        outcomes = run_sweep(add_to_start, CHAINED, executor=ex, after=AFTER,
                             chain=_start_from, on_done=seen.append)
    assert [o.value for o in outcomes[:4]] == [1.0, 11.0, 111.0, 1001.0]
    assert not outcomes[4].success and outcomes[5].value == 5.0
    order = [o.index for o in seen]
    assert sorted(order) == list(range(6))
    for k, parent in enumerate(AFTER):          # each child ended after its parent
        if parent is not None:
            assert order.index(parent) < order.index(k)


def test_bad_chains_are_refused():
    jobs = CHAINED[:3]
    for after, match in (([None, 1, None], "another job"), ([None, 5, None], "another job"),
                         ([2, 0, 1], "cycle"), ([None, 0], "entries")):
        with pytest.raises(ValueError, match=match):
            run_sweep(add_to_start, jobs, after=after, chain=_start_from)
    with pytest.raises(ValueError, match="needs chain"):
        run_sweep(add_to_start, jobs, after=[None, 0, 1])
