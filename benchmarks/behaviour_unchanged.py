"""Compare the result files of two revisions of the code, dataset by dataset.

    python benchmarks/behaviour_unchanged.py [--base REV] [--rtol 1e-12] [--keep DIR]

Extracts revision ``REV`` (default: the commit before the package was laid out by layer,
issue 11) with ``git archive`` into a temporary directory, runs the same cases with it
and with this work tree (``python -m gfb_casadi run CASE --out DIR --quiet --no-plots``,
each with its own tree first on ``PYTHONPATH``), and compares every group, dataset and
attribute of the two result files:

- numeric datasets and attributes: same shape, NaN at the same places, and
  ``|a - b| <= rtol max(|a|, |b|)`` elsewhere (``bit-identical`` counted apart);
- strings, booleans and integers: equal;
- attributes that record when or how long (``created``, ``elapsed``, ``wall_time``) are
  not compared;
- periodic branches ``<analysis>/branches/<k>`` are paired by their (``delta``,
  ``excitation_frequency``), and every ``branch_index`` is compared through that pairing:
  before issue 13 the numbers ``k`` followed the completion order of the sweep's jobs,
  which varies from run to run even with ``--jobs 1``.

Prints one line per case (datasets compared, bit-identical, largest relative difference)
and every mismatch; exits 1 if any. Cases: the linear-bearing rotor, the thesis bearing, and the
``branches_d02`` continuation of Fig 4.3.1 (about 25 s per revision on 2 cores).
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
BASE = "0c7489e"           # the last commit before the layout of issue 11
CASES = [("cases/rotor_linear_bearings.yaml", []), ("cases/thesis_bearing.yaml", []),
         ("cases/thesis_stability_fig431.yaml", ["--only", "branches_d02"])]
VOLATILE = {"created", "elapsed", "wall_time"}


def extract(rev: str, into: Path) -> Path:
    """The tree of ``rev`` unpacked into ``into`` (``git archive``)."""
    archive = into / "tree.tar"
    with open(archive, "wb") as fh:
        subprocess.run(["git", "-C", str(ROOT), "archive", rev], stdout=fh, check=True)
    with tarfile.open(archive) as tar:
        tar.extractall(into / "tree", filter="data")
    return into / "tree"


def run_cases(tree: Path, out: Path) -> dict:
    """Run CASES with the code of ``tree``; {case file: (result path, seconds)}."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    done = {}
    for case, extra in CASES:
        t0 = time.perf_counter()
        cmd = [sys.executable, "-m", "gfb_casadi", "run", str(ROOT / case), "--out",
               str(out), "--quiet", "--no-plots", *extra]
        proc = subprocess.run(cmd, env=env, cwd=tree, capture_output=True, text=True)
        if proc.returncode != 0:
            raise SystemExit(f"{tree}: {case} failed ({proc.returncode}):\n{proc.stderr}")
        done[case] = (out / (Path(case).stem + ".h5"), time.perf_counter() - t0)
    return done


def _relative(a, b) -> float:
    """Largest |a - b| / max(|a|, |b|) over the finite entries (0 where both are 0)."""
    a, b = np.asarray(a), np.asarray(b)
    if a.size == 0:
        return 0.0
    finite = np.isfinite(a) & np.isfinite(b)
    scale = np.maximum(np.abs(a[finite]), np.abs(b[finite]))
    diff = np.abs(a[finite] - b[finite])
    with np.errstate(invalid="ignore", divide="ignore"):
        rel = np.where(scale > 0, diff / np.where(scale > 0, scale, 1.0), 0.0)
    return float(rel.max(initial=0.0))


def compare_values(a, b, rtol) -> tuple[bool, float, bool]:
    """(equal within rtol, largest relative difference, bit-identical)."""
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape:
        return False, np.inf, False
    if a.dtype.kind in "fc" or b.dtype.kind in "fc":
        try:
            a_, b_ = a.astype(complex), b.astype(complex)
        except (TypeError, ValueError):
            return False, np.inf, False
        if not np.array_equal(np.isnan(a_), np.isnan(b_)):
            return False, np.inf, False
        if a.dtype.names is not None:
            return bool(np.array_equal(a, b)), 0.0, bool(np.array_equal(a, b))
        rel = max(_relative(a_.real, b_.real), _relative(a_.imag, b_.imag))
        same = bool(np.array_equal(a_, b_, equal_nan=True))
        return rel <= rtol, rel, same
    same = bool(np.array_equal(a, b))
    return same, 0.0 if same else np.inf, same


def _table_equal(a, b) -> bool:
    """Structured (compound) arrays: field by field, numbers to rounding-free equality."""
    if a.dtype.names != b.dtype.names or a.shape != b.shape:
        return False
    return all(np.array_equal(a[n], b[n]) for n in a.dtype.names)


def branch_keys(f: h5py.File) -> dict:
    """{analysis name: {branch number: (delta, excitation_frequency)}} of a file."""
    out = {}
    for name, g in f.items():
        if isinstance(g, h5py.Group) and "branches" in g:
            out[name] = {int(k): (float(b.attrs.get("delta", np.nan)),
                                  float(b.attrs.get("excitation_frequency", np.nan)))
                         for k, b in g["branches"].items()}
    return out


def _by_key(index, keys):
    """Branch numbers -> their (delta, excitation_frequency) (-1: none)."""
    return [keys.get(int(i), ("none",)) for i in np.atleast_1d(index)]


def compare_files(path_a: Path, path_b: Path, rtol: float) -> dict:
    """{n, identical, worst, problems} over every dataset and attribute of two files."""
    stats = {"n": 0, "identical": 0, "worst": 0.0, "problems": []}

    def keys_of(obj, which):
        return which.get(obj.name.strip("/").split("/")[0], {})

    def attrs(name, oa, ob):
        ka, kb = set(oa.attrs) - VOLATILE, set(ob.attrs) - VOLATILE
        if ka != kb:
            stats["problems"].append(f"{name}: attributes differ: {sorted(ka ^ kb)}")
        for key in sorted(ka & kb):
            if key == "branch_index":
                ok = _by_key(oa.attrs[key], keys_of(oa, keys_a)) == \
                    _by_key(ob.attrs[key], keys_of(ob, keys_b))
                if not ok:
                    stats["problems"].append(f"{name} @branch_index: another branch")
                continue
            ok, rel, _ = compare_values(oa.attrs[key], ob.attrs[key], rtol)
            if not ok:
                stats["problems"].append(f"{name} @{key}: {oa.attrs[key]!r} vs "
                                         f"{ob.attrs[key]!r}")

    def walk(name, ga, gb):
        attrs(name or "/", ga, gb)
        if set(ga) != set(gb):
            stats["problems"].append(f"{name or '/'}: members differ: "
                                     f"{sorted(set(ga) ^ set(gb))}")
        pairs = [(k, k) for k in sorted(set(ga) & set(gb))]
        if name.endswith("/branches"):
            ka, kb = keys_of(ga, keys_a), keys_of(gb, keys_b)
            index_b = {v: k for k, v in kb.items()}
            pairs = [(str(i), str(index_b[key])) for i, key in sorted(ka.items())
                     if key in index_b]
            if len(pairs) != len(ka) or len(ka) != len(kb):
                stats["problems"].append(f"{name}: other branches: {sorted(ka.values())} "
                                         f"vs {sorted(kb.values())}")
        for key_a, key_b in pairs:
            oa, ob, sub = ga[key_a], gb[key_b], f"{name}/{key_a}"
            if isinstance(oa, h5py.Group) and isinstance(ob, h5py.Group):
                walk(sub, oa, ob)
            elif isinstance(oa, h5py.Dataset) and isinstance(ob, h5py.Dataset):
                attrs(sub, oa, ob)
                va, vb = oa[()], ob[()]
                stats["n"] += 1
                if key_a == "branch_index":
                    ok = same = _by_key(va, keys_of(oa, keys_a)) == _by_key(vb, keys_of(
                        ob, keys_b))
                    rel = 0.0 if ok else np.inf
                elif getattr(va, "dtype", None) is not None and va.dtype.names:
                    ok = same = _table_equal(va, vb)
                    rel = 0.0 if ok else np.inf
                else:
                    ok, rel, same = compare_values(va, vb, rtol)
                stats["identical"] += same
                stats["worst"] = max(stats["worst"], rel if np.isfinite(rel) else 0.0)
                if not ok:
                    stats["problems"].append(f"{sub}: differs (largest relative "
                                             f"difference {rel:.3g})")
            else:
                stats["problems"].append(f"{sub}: a group in one file, a dataset in the other")

    with h5py.File(path_a, "r") as fa, h5py.File(path_b, "r") as fb:
        keys_a, keys_b = branch_keys(fa), branch_keys(fb)
        walk("", fa, fb)
    return stats


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", default=BASE, help=f"revision to compare with ({BASE})")
    parser.add_argument("--rtol", type=float, default=1e-12)
    parser.add_argument("--keep", help="keep the result files in this directory")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(args.keep) if args.keep else Path(tmp)
        tmp.mkdir(parents=True, exist_ok=True)
        base_tree = extract(args.base, tmp)
        old = run_cases(base_tree, tmp / "base")
        new = run_cases(ROOT, tmp / "work_tree")
        failed = False
        print(f"base {args.base} against the work tree, rtol {args.rtol:g}")
        for case, _ in CASES:
            s = compare_files(old[case][0], new[case][0], args.rtol)
            failed |= bool(s["problems"])
            print(f"{case}: {s['n']} datasets, {s['identical']} bit-identical, largest "
                  f"relative difference {s['worst']:.3g}; run {old[case][1]:.1f} s -> "
                  f"{new[case][1]:.1f} s; {'OK' if not s['problems'] else 'DIFFERS'}")
            for p in s["problems"]:
                print(f"    {p}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
