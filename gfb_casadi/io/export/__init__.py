"""``gfb export``: standalone C of a case's model for other tools (docs/numerics.md).

``export_case(case, out_dir)`` builds the case's rotor-bearing system
(:func:`gfb_casadi.case.build.rotor_bearing_system`) and writes into ``out_dir``:

==========================  =============================================================
``gfb_model.c``, ``.h``     CasADi-generated C of the functions below (plain C99, -lm)
``gfb_model.json``          sizes, state/parameter names and scale factors, work-vector
                            sizes, the initial state, collocation data
``gfb_sparsity.json``       each output's CCS pattern ``{nrow, ncol, colind, row}``
``gfb_example.c``           example: f and its Jacobians at the initial state (``%.17g``)
``Makefile``                ``make`` -> ``libgfb_model.so`` and ``gfb_example`` with ``cc``
``README.md``               calling convention, sizes, how to compile
==========================  =============================================================

Exported symbols (stable; ``gfb`` is the ``prefix`` argument), inputs dense, outputs as
CCS nonzeros; ``n`` = n_state, ``n_p`` = 4, ``m`` = ncol:

* ``gfb_f(t, y, p) -> f`` (n, 1): ``dy/dt`` of the dimensionless system
  (:class:`gfb_casadi.models.system.RotorBearingSystem`; t scalar, y (n,), p (n_p,));
* ``gfb_jac_y(t, y, p) -> dfdy`` (n, n), sparse;
* ``gfb_jac_p(t, y, p) -> dfdp`` (n, n_p);  ``gfb_jac_t(t, y, p) -> dfdt`` (n, 1);
* with collocation (cases with a ``continuation`` or ``stability_map`` analysis, or
  ``collocation=True``): ``gfb_coll_residual(tau0, h, T, Y, p) -> R`` (n, m) and
  ``gfb_coll_jac(tau0, h, T, Y, p) -> dRdY (n m, n (m+1)), dRdT (n m, 1), dRdp (n m, n_p)``
  for one interval ``[tau0, tau0 + h]`` of ``dy/dtau = T f(T tau, y, p)`` with basis values
  ``Y`` (n, m+1) (the scheme of :mod:`gfb_casadi.continuation.collocation`);

each with CasADi's companions ``<name>_work``, ``<name>_sparsity_in/out``,
``<name>_n_in/out``, ``<name>_name_in/out``, ``<name>_checkout/release``.

Parameters ``p = [omega_bar, accel_bar, unbalance_factor, load_factor]``; time and speed are
scaled by the system's ``time_scale`` Lambda (1/s). The initial state is
:func:`gfb_casadi.analysis.equilibrium.initial_guess` at the case's first analysis speed
(0 if none), with unbalance and load factors 1 (the rest state if that guess fails,
e.g. a foil bearing at zero speed); ``initial.kind`` in the JSON says which.

Bad output directories (a file, not writable, not empty without ``force``) raise
:class:`ExportError` before anything is written.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import casadi as ca
import numpy as np

from gfb_casadi import __version__, codegen
from gfb_casadi.case import build
from gfb_casadi.io.export import templates as tpl
from gfb_casadi.models.system import PARAM_NAMES
PERIODIC_TYPES = ("continuation", "stability_map")
FORMAT = "gfb_casadi.export"
FORMAT_VERSION = 1


class ExportError(Exception):
    """A bad output directory or a case that cannot be exported; ``str`` is one line."""

    def __init__(self, message: str):
        super().__init__(message)
        self.message = message


@dataclass
class ExportReport:
    """What :func:`export_case` wrote. files: paths in ``out_dir``; functions: exported
    symbol names; nnz: {symbol: [nnz of each output]}; speed: rad/s of the initial state."""
    out_dir: Path
    files: list[Path]
    n_state: int
    n_param: int
    functions: list[str]
    nnz: dict[str, list[int]]
    collocation: bool
    speed: float
    notes: list[str] = field(default_factory=list)


# --------------------------------------------------------------------------- output dir

def check_out_dir(out_dir, force: bool = False) -> Path:
    """The output directory as a Path, or ExportError if it is unusable.

    Usable: does not exist and its nearest existing ancestor is a writable directory, or
    an existing writable directory that is empty (any content when ``force``).
    """
    path = Path(out_dir)
    if path.exists():
        if not path.is_dir():
            raise ExportError(f"--out {out_dir}: exists and is not a directory")
        if not os.access(path, os.W_OK | os.X_OK):
            raise ExportError(f"--out {out_dir}: directory is not writable")
        if not force and any(path.iterdir()):
            raise ExportError(f"--out {out_dir}: directory is not empty "
                              "(use --force to overwrite)")
        return path
    parent = path.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise ExportError(f"--out {out_dir}: cannot create it, {parent.name!r} is not a "
                          "directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ExportError(f"--out {out_dir}: cannot create it, parent directory is not "
                          "writable")
    return path


# --------------------------------------------------------------------------- case -> system

def source_analysis(case):
    """The analysis whose options shape the exported system: the first periodic one,
    else the first ``transient`` or ``equilibrium`` one, else None."""
    for kinds in (PERIODIC_TYPES, ("transient", "equilibrium")):
        for a in case.analyses:
            if a.type in kinds:
                return a
    return None


def _speeds_of(spec) -> list[float]:
    for key in ("speed", "speeds", "speed_range"):
        val = getattr(spec, key, None)
        if val is not None:
            return [float(v) for v in np.atleast_1d(val)]
    return []


def initial_speed(case, spec=None) -> float:
    """rad/s: the source analysis's first speed, else the first analysis speed, else 0."""
    for a in ([spec] if spec is not None else []) + list(case.analyses):
        speeds = _speeds_of(a)
        if speeds:
            return speeds[0]
    return 0.0


def build_case_system(case, spec):
    """The case's RotorBearingSystem, with the source analysis's unbalances
    (``unbalances`` or ``iso_grade``/``service_speed``/``node``)."""
    if case.rotor is None:
        raise ExportError(f"case '{case.name}' has no rotor: nothing to export")
    model = build.rotor_model(case.rotor)
    unbalances = build.unbalances(spec, model) if spec is not None else []
    system = build.rotor_bearing_system(case, model, build.reduced_rotor(case, model), spec,
                                        unbalances)
    system.compiled = False               # export never needs the cached library
    return system


def initial_state(system, speed: float) -> tuple[np.ndarray, str, list[str]]:
    """(y0 (n_state,), kind, notes): the static-equilibrium guess at ``speed`` (rad/s),
    kind ``"equilibrium_guess"``; if that fails (a foil bearing at zero speed has no
    film), the rest state (journals centred, ambient film), kind ``"rest_state"``."""
    from gfb_casadi.analysis.equilibrium import initial_guess
    try:
        y0 = np.asarray(initial_guess(system, speed), float)
        if np.all(np.isfinite(y0)):
            return y0, "equilibrium_guess", []
        why = "not finite"
    except (ArithmeticError, ValueError, np.linalg.LinAlgError, RuntimeError) as err:
        why = f"{type(err).__name__}: {err}"
    return (np.asarray(system.rest_state(), float), "rest_state",
            [f"initial state: the equilibrium guess at {speed:g} rad/s failed ({why}); "
             "using the rest state"])


# --------------------------------------------------------------------------- functions

def model_functions(system, prefix: str = "gfb") -> list[ca.Function]:
    """``<prefix>_f``, ``<prefix>_jac_y``, ``<prefix>_jac_p``, ``<prefix>_jac_t``: inputs
    (t, y, p); outputs f (n, 1), df/dy (n, n), df/dp (n, n_p), df/dt (n, 1)."""
    t, y, p, rhs, _ = system.symbols
    io = ["t", "y", "p"]
    return [ca.Function(f"{prefix}_f", [t, y, p], [rhs], io, ["f"]),
            ca.Function(f"{prefix}_jac_y", [t, y, p], [ca.jacobian(rhs, y)], io, ["dfdy"]),
            ca.Function(f"{prefix}_jac_p", [t, y, p], [ca.jacobian(rhs, p)], io, ["dfdp"]),
            ca.Function(f"{prefix}_jac_t", [t, y, p], [ca.jacobian(rhs, t)], io, ["dfdt"])]


def collocation_functions(model: list[ca.Function], ncol: int, scheme: str = "gauss",
                          prefix: str = "gfb"):
    """One-interval collocation residual and its Jacobians (module docstring).

    model: the four functions of :func:`model_functions`. The Jacobians are assembled
    from calls of the model's own Jacobians (``D_kj / h I - T L_kj df/dy(z_k)``), not by
    differentiating the residual graph, which keeps the generated C small.
    Returns ([residual, jacobian], basis), basis the
    :class:`gfb_casadi.continuation.collocation.Basis` used.
    """
    from gfb_casadi.continuation.collocation import Basis
    f, jac_y, jac_p, jac_t = model
    basis = Basis(ncol, scheme)
    m, L, D = ncol, basis.L, basis.D
    n, n_p = f.size1_in(1), f.size1_in(2)
    tau0, h, T = ca.MX.sym("tau0"), ca.MX.sym("h"), ca.MX.sym("T")
    Y, p = ca.MX.sym("Y", n, m + 1), ca.MX.sym("p", n_p)
    yc = ca.mtimes(Y, ca.DM(L.T))                          # (n, m) values at z_k
    dY = ca.mtimes(Y, ca.DM(D.T)) / h                      # (n, m) d/dtau at z_k
    tau = [tau0 + h * float(z) for z in basis.z]
    fk = [f(T * tau[k], yc[:, k], p) for k in range(m)]
    R = dY - T * ca.horzcat(*fk)
    io = ["tau0", "h", "T", "Y", "p"]
    res = ca.Function(f"{prefix}_coll_residual", [tau0, h, T, Y, p], [R], io, ["R"])
    eye = ca.DM.eye(n)
    rows_y, rows_t, rows_p = [], [], []
    for k in range(m):
        args = (T * tau[k], yc[:, k], p)
        Jk = jac_y(*args)
        rows_y.append([(float(D[k, j]) / h) * eye - (T * float(L[k, j])) * Jk
                       for j in range(m + 1)])
        rows_t.append(-fk[k] - T * tau[k] * jac_t(*args))
        rows_p.append(-T * jac_p(*args))
    jac = ca.Function(f"{prefix}_coll_jac", [tau0, h, T, Y, p],
                      [ca.blockcat(rows_y), ca.vertcat(*rows_t), ca.vertcat(*rows_p)],
                      io, ["dRdY", "dRdT", "dRdp"])
    return [res, jac], basis


def ccs(sp: ca.Sparsity) -> dict:
    """A CasADi sparsity as ``{nrow, ncol, nnz, colind, row}`` (explicit CCS, 0-based)."""
    return {"nrow": sp.size1(), "ncol": sp.size2(), "nnz": sp.nnz(),
            "colind": [int(v) for v in sp.colind()], "row": [int(v) for v in sp.row()]}


def work_sizes(header: str, name: str) -> dict:
    """``{sz_arg, sz_res, sz_iw, sz_w}`` of ``name`` from the ``#define``s of the header."""
    out = {}
    for key in ("ARG", "RES", "IW", "W"):
        m = re.search(rf"#define {re.escape(name)}_SZ_{key} (\d+)", header)
        out[f"sz_{key.lower()}"] = int(m.group(1)) if m else None
    return out


def describe(fun: ca.Function, header: str) -> dict:
    """JSON entry of an exported function: inputs, outputs (shape, nnz), work sizes."""
    return {"inputs": [{"name": fun.name_in(i), "shape": list(fun.size_in(i))}
                       for i in range(fun.n_in())],
            "outputs": [{"name": fun.name_out(i), "shape": list(fun.size_out(i)),
                         "nnz": fun.nnz_out(i)} for i in range(fun.n_out())],
            "work": work_sizes(header, fun.name())}


# --------------------------------------------------------------------------- text files

def _c_list(values, per_line: int = 4) -> str:
    """Doubles as C initialisers that read back exactly (Python's shortest repr)."""
    vals = [repr(float(v)) for v in values]
    lines = [", ".join(vals[i:i + per_line]) for i in range(0, len(vals), per_line)]
    return ",\n".join("    " + ln for ln in lines) if lines else "    0.0"


def _function_table(funcs: list[ca.Function], info: dict) -> str:
    rows = ["| symbol | inputs | outputs (shape, nnz) | sz_arg, sz_res, sz_iw, sz_w |",
            "|---|---|---|---|"]
    for fun in funcs:
        d = info[fun.name()]
        ins = ", ".join(f"`{i['name']}` {i['shape'][0]}x{i['shape'][1]}" for i in d["inputs"])
        outs = ", ".join(f"`{o['name']}` {o['shape'][0]}x{o['shape'][1]} ({o['nnz']})"
                         for o in d["outputs"])
        w = d["work"]
        rows.append(f"| `{fun.name()}` | {ins} | {outs} | "
                    f"{w['sz_arg']}, {w['sz_res']}, {w['sz_iw']}, {w['sz_w']} |")
    return "\n".join(rows)


def _periodic_options(spec) -> tuple[int, str]:
    """(ncol, scheme) of the exported collocation: the periodic analysis's, or 4, Gauss."""
    if spec is None or spec.type not in PERIODIC_TYPES:
        return 4, "gauss"
    return spec.ncol, spec.scheme


# --------------------------------------------------------------------------- entry

def _install(staging: Path, out: Path, names) -> list[Path]:
    """Move the files written in ``staging`` into ``out`` by rename: a symbolic link in
    ``out`` under one of their names is replaced, never written through."""
    files = []
    for name in names:
        os.replace(staging / name, out / name)
        files.append(out / name)
    return files


def export_case(case, out_dir, force: bool = False,
                progress: Callable[[str], None] | None = None, prefix: str = "gfb",
                collocation: bool | None = None) -> ExportReport:
    """Write the standalone C model of ``case`` (a :class:`gfb_casadi.case.Case`) into
    ``out_dir`` (files and symbols in the module docstring).

    force: allow a non-empty directory (files of the same name are overwritten);
    progress: called with one-line messages; prefix: C identifier starting the symbol and
    file names; collocation: export the collocation functions (None: when the case has a
    periodic analysis). Raises ExportError before writing anything.
    """
    say = progress or (lambda msg: None)
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", prefix):
        raise ExportError(f"prefix {prefix!r}: must be a C identifier")
    out = check_out_dir(out_dir, force)
    spec = source_analysis(case)
    system = build_case_system(case, spec)
    speed = initial_speed(case, spec)
    say(f"system: {system.n_state} states, {len(system.bearings)} bearing(s); "
        f"initial state at {speed:g} rad/s")
    y0, kind, notes = initial_state(system, speed)
    for note in notes:
        say(note)
    p0 = system.params(speed, 0.0, 1.0, 1.0)
    funcs = model_functions(system, prefix)
    if collocation is None:
        collocation = spec is not None and spec.type in PERIODIC_TYPES
    basis = None
    if collocation:
        ncol, scheme = _periodic_options(spec)
        coll, basis = collocation_functions(funcs, ncol, scheme, prefix)
        funcs = funcs + coll
    base = f"{prefix}_model"
    try:
        out.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=".gfb_export_", dir=out))
        say(f"generating C for {', '.join(f.name() for f in funcs)}")
        c_path, h_path = codegen.write_c_source(funcs, base, staging)
    except OSError as err:
        raise ExportError(f"--out {out_dir}: cannot write: {err.strerror or err}") from None
    header = h_path.read_text()
    info = {f.name(): describe(f, header) for f in funcs}
    lam = system.time_scale
    model = {
        "format": FORMAT, "format_version": FORMAT_VERSION,
        "gfb_casadi_version": __version__, "casadi_version": ca.__version__,
        "case": case.name, "prefix": prefix, "source_files": [c_path.name, h_path.name],
        "casadi_real": "double", "casadi_int": "long long int",
        "n_state": system.n_state, "n_param": len(PARAM_NAMES),
        "state_names": list(system.state_names),
        "state_scale": [float(v) for v in system.state_scale],
        "param_names": list(PARAM_NAMES),
        "param_scale": [lam, lam ** 2, 1.0, 1.0],
        "param_units": ["rad/s", "rad/s^2", "1", "1"],
        "time_scale": lam, "length_scale": system.length_scale,
        "force_scale": system.force_scale,
        "initial": {"kind": kind, "speed": speed, "t": 0.0, "y": [float(v) for v in y0],
                    "p": [float(v) for v in p0]},
        "functions": info,
        "collocation": None if basis is None else {
            "scheme": basis.scheme, "ncol": basis.m, "s": basis.s.tolist(),
            "z": basis.z.tolist(), "L": basis.L.tolist(), "D": basis.D.tolist()},
    }
    sparsity = {f.name(): {f.name_out(i): ccs(f.sparsity_out(i)) for i in range(f.n_out())}
                for f in funcs}
    safe_name = re.sub(r"[^A-Za-z0-9_.+-]", "_", case.name)     # for C strings, make
    common = dict(CASE=safe_name, PREFIX=prefix, BASE=base, N_STATE=system.n_state,
                  N_PARAM=len(PARAM_NAMES),
                  INITIAL=(f"the static-equilibrium guess at {speed:g} rad/s"
                           if kind == "equilibrium_guess" else
                           f"the rest state at {speed:g} rad/s (no equilibrium guess)"))
    texts = {
        f"{prefix}_model.json": json.dumps(model, indent=1) + "\n",
        f"{prefix}_sparsity.json": json.dumps(sparsity) + "\n",
        f"{prefix}_example.c": tpl.fill(tpl.EXAMPLE_C, T0="0.0", Y0=_c_list(y0),
                                        P0=_c_list(p0).strip(), **common),
        "Makefile": tpl.fill(tpl.MAKEFILE, **common),
        "README.md": tpl.fill(
            tpl.README, VERSION=__version__, CASADI_VERSION=ca.__version__,
            TIME_SCALE=f"{lam:.10g}", PARAM_NAMES=", ".join(PARAM_NAMES),
            FUNCTIONS=_function_table(funcs, info),
            COLLOCATION=(tpl.fill(tpl.COLLOCATION, SCHEME=basis.scheme.capitalize()
                                  .replace("Gauss", "Gauss-Legendre")
                                  .replace("Radau", "Radau IIA"), NCOL=basis.m)
                         if basis is not None else tpl.NO_COLLOCATION), **common),
    }
    try:
        for name, text in texts.items():
            (staging / name).write_text(text)
        files = _install(staging, out, [c_path.name, h_path.name, *texts])
    except OSError as err:
        raise ExportError(f"--out {out_dir}: cannot write: {err.strerror or err}") from None
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    say(f"wrote {len(files)} files to {out}")
    return ExportReport(out, files, system.n_state, len(PARAM_NAMES),
                        [f.name() for f in funcs],
                        {f.name(): [f.nnz_out(i) for i in range(f.n_out())] for f in funcs},
                        bool(collocation), float(speed), notes)
