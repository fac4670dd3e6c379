"""Equilibrium and the 8 dynamic coefficients of the thesis bearing (Tables 4.1.1, 4.1.3).

W_bar = 0.5 (11.25 N), eta = 0.1, synchronous whirl, mesh 43 x 23; compliances
alpha_f = 0, 1, 5 and bearing numbers 0.5, 1, 2, 5. Thesis normalisation
(K c / (p0 R^2), C c Omega / (p0 R^2)), rotor axes x (horizontal), y (vertical, up).

    python benchmarks/gfb_coefficient_table.py [--couette central|upwind] [--mesh 43x23]
                                               [--foil-model local|axial_mean]
"""
import argparse

import numpy as np

from gfb_casadi.analysis.coefficients import coefficient_table
from gfb_casadi.models.bearings.foil.static import FoilBearing


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--couette", default="central")
    ap.add_argument("--mesh", default="43x23")
    ap.add_argument("--load", type=float, default=0.5)
    ap.add_argument("--foil-model", default="local", help="local (thesis 2.2) | axial_mean")
    args = ap.parse_args()
    nt, nz = map(int, args.mesh.split("x"))
    b = FoilBearing(0.015, 0.03, 31.06e-6, np.pi / 2, 1e5, 1.8e-5, 1.0, 0.1, nt, nz,
                    couette=args.couette, foil_model=args.foil_model)
    lams = [0.5, 1.0, 2.0, 5.0]
    t = coefficient_table(b, args.load, lams, [0.0, 1.0, 5.0])
    print(f"W_bar = {args.load:g}, mesh {nt} x {nz}, couette {args.couette}, "
          f"foil {args.foil_model}; "
          f"speed (rad/s) at Lambda: " + ", ".join(f"{l:g}: {w:.0f}" for l, w in zip(lams, t['speed'])))
    print(f"{'a_f':>3} {'Lam':>4} {'eps':>6} {'att':>6} " +
          " ".join(f"{n:>6}" for n in ("Kxx", "Kxy", "Kyx", "Kyy", "Cxx", "Cxy", "Cyx", "Cyy")))
    for ia, a in enumerate(t["compliance"]):
        for il, lam in enumerate(lams):
            if not t["converged"][ia, il]:
                print(f"{a:3g} {lam:4g}  no equilibrium: {t['messages'][ia, il][:90]}")
                continue
            vals = np.concatenate([t["stiffness"][ia, il].ravel(), t["damping"][ia, il].ravel()])
            print(f"{a:3g} {lam:4g} {t['eccentricity'][ia, il]:6.3f} "
                  f"{np.degrees(t['attitude_angle'][ia, il]):6.2f} " +
                  " ".join(f"{v:6.3f}" for v in vals))


if __name__ == "__main__":
    main()
