"""A real ``gfb run`` of a continuation SIGKILLed at 10 random instants, with ``--jobs 1``
and ``--jobs 2``: every file it leaves opens and verifies, the previous result is
untouched, the finished branch jobs are kept (and shown in the partial file), no worker
outlives it, and ``--resume`` completes to the uninterrupted run's results, bit for bit
(``--jobs 1`` and ``--jobs 2`` give the same file). The same, at fewer instants, with the
branch jobs on a Dask cluster (``--scheduler``)."""
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from gfb_casadi.io import results

CASE = """\
name: killme
rotor:
  materials:
    steel: {youngs_modulus: 211.0e9, shear_modulus: 81.2e9, density: 7810.0}
  shaft:
    - {length: 0.5, outer_diameter: 0.05, elements: 2}
    - {length: 0.5, outer_diameter: 0.05, elements: 2}
  disks:
    - {node: 2, mass: 20.0, polar_inertia: 0.20, diametral_inertia: 0.11}
  reduction: {method: guyan, masters: [2]}
bearings:
  - {name: left, node: 0, type: linear, speeds: [0.0, 4000.0],
     stiffness: [[[1.0e7, 0.0], [0.0, 1.2e7]], [[1.0e7, 4.0e6], [-4.0e6, 1.2e7]]],
     damping: [[1.0e3, 0.0], [0.0, 1.0e3]]}
  - {name: right, node: 4, type: linear, speeds: [0.0, 4000.0],
     stiffness: [[[1.0e7, 0.0], [0.0, 1.2e7]], [[1.0e7, 4.0e6], [-4.0e6, 1.2e7]]],
     damping: [[1.0e3, 0.0], [0.0, 1.0e3]]}
analyses:
  - {name: modes, type: modal, speeds: [0.0, 1000.0], modes: 4}
  - {name: cont, type: continuation, speed_range: [200.0, 1200.0],
     excitation_frequencies: [300.0, 400.0, 500.0, 600.0, 700.0, 800.0],
     deltas: [0.3], ds: 150.0, ntst: 10, ncol: 3}
"""
VOLATILE = {"created", "elapsed"}
INSTANTS = 10
N_JOBS = 6              # the continuation's branch jobs (one per Omega_ex)


def gfb(*args, **kw):
    return subprocess.Popen([sys.executable, "-m", "gfb_casadi", *args],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True, **kw)


def group_members(pgid):
    """Live processes of the process group ``pgid`` (from /proc)."""
    out = []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            fields = Path(f"/proc/{d}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] not in "ZX":
            out.append(int(d))
    return out


def same_results(a: Path, b: Path):
    """Every group, dataset and attribute of two result files equal (bit for bit), but
    the times of the run."""
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        def walk(ga, gb):
            assert set(ga.attrs) - VOLATILE == set(gb.attrs) - VOLATILE, ga.name
            for k in set(ga.attrs) - VOLATILE:
                va, vb = ga.attrs[k], gb.attrs[k]
                assert np.array_equal(va, vb) or (np.asarray(va).dtype.kind == "f" and
                                                  np.array_equal(va, vb, equal_nan=True)), \
                    (ga.name, k)
            assert set(ga) == set(gb), ga.name
            for k in ga:
                if isinstance(ga[k], h5py.Group):
                    walk(ga[k], gb[k])
                else:
                    x, y = ga[k][()], gb[k][()]
                    if getattr(x, "dtype", None) is not None and x.dtype.kind in "fc":
                        assert np.array_equal(x, y, equal_nan=True), ga[k].name
                    else:
                        assert np.array_equal(x, y), ga[k].name
                    walk_attrs = set(ga[k].attrs) - VOLATILE
                    assert walk_attrs == set(gb[k].attrs) - VOLATILE, ga[k].name
        walk(fa, fb)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted run (the first also fills the code-generation cache) and the
    time of a warm run with each number of jobs."""
    root = tmp_path_factory.mktemp("kill")
    (root / "killme.yaml").write_text(CASE)
    durations = {}
    for jobs in ("1", "1", "2"):
        t0 = time.perf_counter()
        proc = gfb("run", str(root / "killme.yaml"), "--out", str(root / f"ref{jobs}"),
                   "--quiet", "--no-plots", "--jobs", jobs)
        assert proc.wait(timeout=300) == 0, proc.stderr.read().decode()
        durations[jobs] = time.perf_counter() - t0
    same_results(root / "ref1" / "killme.h5", root / "ref2" / "killme.h5")
    return root, durations


def kill_then_resume(root, out, run_args, trigger, at, delay):
    """Start ``gfb run`` with ``run_args`` into ``out`` (holding a copy of the reference
    result), SIGKILL it at the instant (``time``: ``at`` s after the start; ``record``:
    ``delay`` s after the ``at``-th branch job's record appeared), check what it left and
    resume it. Returns None if the run ended first, else whether job records were kept."""
    case, ref = root / "killme.yaml", root / "ref1" / "killme.h5"
    out.mkdir()
    shutil.copy(ref, out / "killme.h5")                   # a previous, complete result
    before = (out / "killme.h5").read_bytes()
    args = ["run", str(case), "--out", str(out), "--quiet", "--no-plots", *run_args]
    proc = gfb(*args)
    if trigger == "time":
        time.sleep(at)
    else:
        records = out / ".killme.run"
        while proc.poll() is None and len(list(records.glob("*.jobs/*.h5"))) < at:
            time.sleep(0.002)
        time.sleep(delay)
    if proc.poll() is not None:                           # it ended first: not a kill
        shutil.rmtree(out)
        return None
    os.kill(proc.pid, signal.SIGKILL)                     # the parent only
    proc.wait(timeout=30)
    deadline = time.time() + 10
    while group_members(proc.pid) and time.time() < deadline:
        time.sleep(0.1)
    orphans = group_members(proc.pid)
    if orphans:
        os.killpg(proc.pid, signal.SIGKILL)
    assert not orphans, f"killed ({trigger} {at}): processes {orphans} outlived gfb"
    # the previous result is untouched, unless the run had just replaced it by its own,
    # complete one; every file left opens and verifies
    if (out / "killme.h5").read_bytes() != before:
        same_results(ref, out / "killme.h5")
    for path in out.rglob("*.h5"):
        with h5py.File(path, "r") as f:
            results.verify(f)
    jobs_kept = sorted(p.stem for p in (out / ".killme.run").glob("*.jobs/*.h5"))
    if (out / "killme.partial.h5").exists():
        with h5py.File(out / "killme.partial.h5", "r") as f:
            in_partial = sorted(f["cont/jobs"]) if "cont/jobs" in f else []
        assert in_partial == jobs_kept or len(in_partial) == len(jobs_kept) - 1
    resumed = gfb(*args, "--resume")
    assert resumed.wait(timeout=300) == 0, resumed.stderr.read().decode()
    same_results(ref, out / "killme.h5")
    assert not (out / ".killme.run").exists() and not (out / "killme.partial.h5").exists()
    shutil.rmtree(out)
    return bool(jobs_kept)


def instants(rng, n, duration):
    """Half the instants at random times of a run of ``duration`` s, half a random delay
    after the j-th branch job's record appeared (so that some kills land inside the
    sweep on any machine, however fast or loaded)."""
    half = n // 2
    out = [("time", at, 0.0) for at in np.sort(rng.uniform(0.2, 0.95, half)) * duration]
    out += [("record", int(j), float(d)) for j, d in
            zip(rng.integers(1, N_JOBS, n - half), rng.uniform(0.0, 0.05, n - half))]
    return out


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_sigkill_at_random_instants_then_resume(reference, jobs):
    root, durations = reference
    outcomes = [kill_then_resume(root, root / f"run{jobs}_{k}", ["--jobs", jobs], *when)
                for k, when in enumerate(instants(np.random.default_rng(int(jobs)),
                                                  INSTANTS, durations[jobs]))]
    kills = [o for o in outcomes if o is not None]
    assert len(kills) >= INSTANTS - 2 and sum(kills) >= INSTANTS // 2 - 1


def test_sigkill_with_a_dask_scheduler_then_resume(reference):
    """The same with the branch jobs on a Dask cluster (``--scheduler``); the cluster's
    workers are not gfb's and outlive it by design, the records are the parent's."""
    root, durations = reference
    cluster = subprocess.Popen(
        [sys.executable, "-c", CLUSTER], stdout=subprocess.PIPE, text=True,
        start_new_session=True)
    try:
        address = cluster.stdout.readline().strip()
        assert address.startswith("tcp://"), address
        args = ["--scheduler", address]
        outcomes = [kill_then_resume(root, root / f"dask_{k}", args, *when)
                    for k, when in enumerate(instants(np.random.default_rng(3), 4,
                                                      durations["2"]))]
    finally:
        os.killpg(cluster.pid, signal.SIGKILL)
        cluster.wait(timeout=30)
    kills = [o for o in outcomes if o is not None]
    assert len(kills) >= 3 and sum(kills) >= 1


CLUSTER = """
import time, distributed
with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                              dashboard_address=None) as c:
    print(c.scheduler_address, flush=True)
    while True:
        time.sleep(1)
"""
