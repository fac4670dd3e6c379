"""Mesh convergence of the GFB linear model: both Couette schemes, 43 x 23 up to 4x finer.

Thesis bearing (Table 4.1.1), W_bar = 0.5, eta = 0.1, synchronous whirl. Prints, per
operating point, eccentricity, attitude angle (deg) and the 8 coefficients (thesis
normalisation, rotor x/y axes), and the largest change of the coefficients relative to
the finest central-scheme result (scaled by the largest coefficient of each matrix).

    python benchmarks/gfb_mesh_convergence.py [--levels 3] [--points 1:2,0:5]
"""
import argparse
import time

import numpy as np

from gfb_casadi.models.bearings.foil.static import FoilBearing


def run(alpha, lam, n_theta, n_z, scheme):
    b = FoilBearing(0.015, 0.03, 31.06e-6, np.pi / 2, 1e5, 1.8e-5, alpha, 0.1, n_theta, n_z,
                    couette=scheme)
    t = time.perf_counter()
    c = b.coefficients(0.5, lam)
    return c, time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--levels", type=int, default=3, help="meshes 43x23 * 2^k, k < levels")
    ap.add_argument("--points", default="1:2,0:5", help="alpha_f:Lambda pairs")
    args = ap.parse_args()
    meshes = [(43 * 2 ** k, 23 * 2 ** k) for k in range(args.levels)]
    for pt in args.points.split(","):
        alpha, lam = map(float, pt.split(":"))
        print(f"\nalpha_f = {alpha:g}, Lambda = {lam:g}, W_bar = 0.5")
        print(f"{'mesh':>9} {'scheme':>7} {'eps':>7} {'att':>6} " +
              " ".join(f"{n:>7}" for n in ("Kxx", "Kxy", "Kyx", "Kyy", "Cxx", "Cxy", "Cyx", "Cyy"))
              + f" {'dK':>8} {'dC':>8} {'t/s':>6}")
        rows = []
        for scheme in ("upwind", "central"):
            for nt, nz in meshes:
                c, dt = run(alpha, lam, nt, nz, scheme)
                rows.append((scheme, nt, nz, c, dt))
        ref = [r for r in rows if r[0] == "central"][-1][3]
        for scheme, nt, nz, c, dt in rows:
            s = c.static
            dK = np.max(np.abs(c.K - ref.K)) / np.max(np.abs(ref.K))
            dC = np.max(np.abs(c.C - ref.C)) / np.max(np.abs(ref.C))
            print(f"{nt:>4}x{nz:<4} {scheme:>7} {s.eccentricity:7.4f} "
                  f"{np.degrees(s.attitude_angle):6.2f} " +
                  " ".join(f"{v:7.4f}" for v in np.concatenate([c.K.ravel(), c.C.ravel()]))
                  + f" {dK:8.1e} {dC:8.1e} {dt:6.1f}" + ("" if c.success else "  FAILED"))


if __name__ == "__main__":
    main()
