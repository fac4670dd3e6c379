"""Reduced vs full natural frequencies of the thesis reference rotor (Table 4.1.2).

Prints, at speed 0 and 1000 rad/s, the first damped natural frequencies (rad/s) of the
full finite-element model on its linear bearings (cases/thesis_rotor_linear.yaml), and
the relative errors of Guyan and Craig-Bampton (component-mode) reduction for two master
sets: A = bearing + disk nodes; B = A plus every other node.

    python benchmarks/reduction_table.py [--modes 8] [--cb-modes 8] [--case PATH]
"""
from __future__ import annotations

import argparse
import pathlib
import time

from gfb_casadi.case import load_case
from gfb_casadi.models.rotor import reduction
from gfb_casadi.models.rotor import (Disk, Material, ShaftSection, assemble_rotor,
                                     constant_bearing)

CASE = pathlib.Path(__file__).resolve().parent.parent / "cases" / "thesis_rotor_linear.yaml"


def rotor_from_case(case):
    """RotorModel and constant linear bearings of a case with linear bearings."""
    r = case.rotor
    sections = [ShaftSection(s.length, s.outer_diameter, s.inner_diameter, s.elements,
                             Material(s.material.youngs_modulus, s.material.shear_modulus,
                                      s.material.density),
                             s.stiffness_outer_diameter, s.stiffness_inner_diameter,
                             s.shear_factor) for s in r.shaft]
    disks = [Disk(d.node, d.mass, d.polar_inertia, d.diametral_inertia) for d in r.disks]
    model = assemble_rotor(sections, disks, r.rayleigh.alpha, r.rayleigh.beta)
    bearings = [constant_bearing(b.node, b.stiffness, b.damping) for b in case.bearings]
    return model, bearings, sorted({d.node for d in r.disks} | {b.node for b in case.bearings})


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default=str(CASE))
    ap.add_argument("--modes", type=int, default=8, help="frequencies per speed")
    ap.add_argument("--cb-modes", type=int, default=8, help="fixed-interface modes")
    args = ap.parse_args(argv)
    model, bearings, key_nodes = rotor_from_case(load_case(args.case))
    every_other = sorted(set(key_nodes) | set(range(0, model.n_node, 2)))
    sets = {"A": key_nodes, "B": every_other}
    print(f"thesis reference rotor: {model.n_node} nodes, {model.ndof} DOFs, "
          f"mass {model.total_mass:.4f} kg")
    for name, nodes in sets.items():
        print(f"masters {name}: nodes {nodes} ({4 * len(nodes)} DOFs)")
    reduced = {}
    for name, nodes in sets.items():
        for method in ("guyan", "component_modes"):
            t0 = time.perf_counter()
            red = reduction.reduce(model, method, nodes, args.cb_modes)
            reduced[(name, method)] = (red, time.perf_counter() - t0)
    for speed in (0.0, 1000.0):
        print(f"\nspeed {speed:g} rad/s: damped natural frequencies (rad/s), relative error "
              f"(reduced - full)/full; CB = component modes with {args.cb_modes} modes")
        head = f"{'mode':>4} {'full':>10}"
        for name in sets:
            head += f" {'Guyan ' + name:>11} {'CB ' + name:>11}"
        print(head)
        errs = {key: reduction.frequency_error(model, red, bearings, speed, args.modes)
                for key, (red, _) in reduced.items()}
        full = next(iter(errs.values())).full
        for i, w in enumerate(full):
            row = f"{i + 1:>4} {w:>10.2f}"
            for name in sets:
                for method in ("guyan", "component_modes"):
                    row += f" {errs[(name, method)].relative_error[i]:>+11.2e}"
            print(row)
    print("\nreduced sizes:", ", ".join(f"{m} {n}: {r.M.shape[0]}" for (n, m), (r, _)
                                         in reduced.items()))


if __name__ == "__main__":
    main()
