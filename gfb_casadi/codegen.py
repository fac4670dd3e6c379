"""CasADi Functions -> C -> shared library, with a content-hash cache (docs/numerics.md).

``compile_functions(functions, name)`` generates one C file holding the given Functions,
compiles it with ``$GFB_CASADI_CC`` (default ``gcc``) and ``-O2 -shared -fPIC`` into the
cache directory ``$GFB_CASADI_CACHE`` (default ``~/.cache/gfb_casadi/``), keyed by the
SHA-256 of the C source, the compiler, its flags and the CasADi version, and loads the
library with ``casadi.external``. The library is written under a temporary name and
installed by ``os.replace`` (atomic), so concurrent workers never load a half-written
file, and the SHA-256 of its bytes is recorded beside it (``<lib>.sha256``): a library
is loaded only when it matches (a truncated or altered file is rebuilt, never loaded),
and only from a directory and a file that no other user can write (loading a library
runs its code). A cache directory that others can write is not used: the library is
built in a private temporary directory instead, with a warning. If no compiler works,
it warns once and returns the given Functions unchanged (CasADi's virtual machine).

``ode_functions(f, n_nodes)`` builds the model-level functions of an ODE
``f(t, y, p)`` for one time point (f, df/dy, df/dp, df/dt) and their
``.map(n_nodes, "serial")`` versions; ``write_c_source`` writes C source and header to a
directory for other tools (``gfb export``).
"""
from __future__ import annotations

import hashlib
import os
import shlex
import stat
import subprocess
import tempfile
import warnings
from pathlib import Path

import casadi as ca

CFLAGS = ("-O2", "-shared", "-fPIC")
_warned = False


_private_dir = None


def _private(st) -> bool:
    """Owned by this user and writable by nobody else."""
    return st.st_uid == os.getuid() and not st.st_mode & (stat.S_IWGRP | stat.S_IWOTH)


def cache_dir() -> Path:
    """The library cache directory: ``$GFB_CASADI_CACHE`` or ``~/.cache/gfb_casadi``,
    created private (0700); one that another user can write is replaced, for this
    process, by a private temporary directory (with one warning)."""
    global _private_dir
    env = os.environ.get("GFB_CASADI_CACHE")
    path = Path(env) if env else Path.home() / ".cache" / "gfb_casadi"
    try:
        path.mkdir(mode=0o700, parents=True, exist_ok=True)
        if _private(path.lstat()) and not path.is_symlink():
            return path
        why = "is writable by others or not yours"
    except OSError as err:
        why = f"cannot be created ({err.strerror or err})"
    if _private_dir is None:
        _private_dir = Path(tempfile.mkdtemp(prefix="gfb_casadi_cache_"))
        warnings.warn(f"gfb_casadi.codegen: the cache directory {path} {why}; building "
                      f"in {_private_dir} for this run", RuntimeWarning, stacklevel=2)
    return _private_dir


def _digest(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def verified(lib: Path) -> bool:
    """The cached library is private (ours, not writable by others) and its bytes match
    the SHA-256 recorded when it was built."""
    record = lib.with_name(lib.name + ".sha256")
    try:
        if lib.is_symlink() or not _private(lib.lstat()) or not _private(record.lstat()):
            return False
        return record.read_text().strip() == _digest(lib)
    except OSError:
        return False


def compiler() -> list[str]:
    """The compiler command: ``$GFB_CASADI_CC`` (may hold flags) or ``gcc``."""
    return shlex.split(os.environ.get("GFB_CASADI_CC", "gcc"))


def generate_c(functions: list[ca.Function], name: str, with_header: bool = False,
               directory: str | os.PathLike | None = None) -> str:
    """Generate the C source of ``functions`` as one file ``<name>.c``.

    Returns the C text. With ``directory`` given the file (and header when
    ``with_header``) is written there; otherwise it is generated in a temporary directory.
    """
    opts = {"with_header": with_header, "with_mem": False, "verbose": False}
    gen = ca.CodeGenerator(name + ".c", opts)
    for fun in functions:
        gen.add(fun)
    if directory is None:
        with tempfile.TemporaryDirectory() as tmp:
            gen.generate(str(Path(tmp)) + os.sep)
            return (Path(tmp) / (name + ".c")).read_text()
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    gen.generate(str(directory) + os.sep)
    return (directory / (name + ".c")).read_text()


def library_key(source: str, cc: list[str], flags=CFLAGS) -> str:
    """SHA-256 hex digest of C source + compiler command + flags + CasADi version."""
    h = hashlib.sha256()
    for part in (source, " ".join(cc), " ".join(flags), ca.__version__):
        h.update(part.encode())
        h.update(b"\0")
    return h.hexdigest()


def _compile(source: str, target: Path, cc: list[str]) -> bool:
    """Compile ``source`` into ``target`` (installed by atomic rename). True on success."""
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_c = tempfile.mkstemp(suffix=".c", dir=target.parent)
    tmp_so = tmp_c[:-2] + ".so.tmp"
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(source)
        cmd = cc + list(CFLAGS) + [tmp_c, "-o", tmp_so, "-lm"]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0 or not os.path.exists(tmp_so):
            return False
        os.chmod(tmp_so, 0o700)
        digest = _digest(Path(tmp_so))
        os.replace(tmp_so, target)
        record = target.with_name(target.name + ".sha256")
        tmp_record = Path(tmp_c[:-2] + ".sha256.tmp")
        fd = os.open(tmp_record, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "w") as fh:
            fh.write(digest)
        os.replace(tmp_record, record)
        return True
    except OSError:
        return False
    finally:
        for path in (tmp_c, tmp_so, tmp_c[:-2] + ".sha256.tmp"):
            if os.path.exists(path):
                os.remove(path)


def compile_functions(functions: list[ca.Function], name: str) -> dict[str, ca.Function]:
    """Compile ``functions`` into one cached shared library and load them.

    functions: CasADi Functions with distinct names (named inputs and outputs).
    name: a C identifier used for the file name.
    Returns {function name: loaded casadi.Function}; when no compiler works, the given
    Functions themselves (with one ``warnings.warn`` per process).
    """
    global _warned
    source = generate_c(functions, name)
    cc = compiler()
    key = library_key(source, cc)
    lib = cache_dir() / f"{name}_{key[:24]}.so"
    if (lib.exists() or lib.is_symlink()) and not verified(lib):
        _remove(lib)                              # damaged, altered or not private
    if not lib.exists() and not _compile(source, lib, cc):
        if not _warned:
            warnings.warn(f"gfb_casadi.codegen: compiler {' '.join(cc)!r} failed or is "
                          "missing; using CasADi's virtual machine (slower)", RuntimeWarning,
                          stacklevel=2)
            _warned = True
        return {fun.name(): fun for fun in functions}
    return {fun.name(): ca.external(fun.name(), str(lib)) for fun in functions}


def _remove(lib: Path) -> None:
    for path in (lib, lib.with_name(lib.name + ".sha256")):
        try:
            path.unlink()
        except FileNotFoundError:
            pass


def write_c_source(functions: list[ca.Function], name: str,
                   directory: str | os.PathLike) -> tuple[Path, Path]:
    """Write ``<name>.c`` and ``<name>.h`` for ``functions`` into ``directory``.

    Returns the two paths. The header declares, for every Function, the CasADi
    generated API (``<fun>``, ``<fun>_work``, ``<fun>_sparsity_in/out``, ...).
    """
    generate_c(functions, name, with_header=True, directory=directory)
    directory = Path(directory)
    return directory / (name + ".c"), directory / (name + ".h")


def ode_functions(t: ca.SX, y: ca.SX, p: ca.SX, rhs: ca.SX, n_nodes: int,
                  prefix: str = "ode", forced: bool = True) -> list[ca.Function]:
    """Model-level functions of ``y' = f(t, y, p)`` for one time point, and mapped.

    t: scalar SX symbol (s); y: (n, 1) SX states; p: (n_p, 1) SX parameters;
    rhs: (n, 1) SX expression of (t, y, p).
    Returns Functions with inputs (t, y, p):
      ``<prefix>_f``: f (n, 1);  ``<prefix>_jac``: f (n,1), df/dy (n,n), df/dp (n,n_p)
      and, when ``forced``, df/dt (n, 1);
      ``<prefix>_jac_map``: ``_jac`` mapped over ``n_nodes`` points ("serial"): inputs
      t (1, n_nodes), y (n, n_nodes), p (n_p, 1) broadcast; outputs horizontally
      concatenated (df/dy is (n, n * n_nodes) with the pattern of df/dy repeated).
      ``<prefix>_f_map``: ``_f`` mapped likewise.
    """
    names_in = ["t", "y", "p"]
    f = ca.Function(f"{prefix}_f", [t, y, p], [rhs], names_in, ["f"])
    outs = [rhs, ca.jacobian(rhs, y), ca.jacobian(rhs, p)]
    out_names = ["f", "dfdy", "dfdp"]
    if forced:
        outs.append(ca.jacobian(rhs, t))
        out_names.append("dfdt")
    jac = ca.Function(f"{prefix}_jac", [t, y, p], outs, names_in, out_names)
    jac_map = jac.map(f"{prefix}_jac_map", "serial", n_nodes, [2], [])
    f_map = f.map(f"{prefix}_f_map", "serial", n_nodes, [2], [])
    return [f, jac, f_map, jac_map]


def ode_functions_from(fun: ca.Function, n_nodes: int, prefix: str | None = None,
                       forced: bool = True) -> list[ca.Function]:
    """``ode_functions`` for a CasADi Function ``fun(t, y, p) -> f`` (SX or MX inside)."""
    sym = ca.MX if fun.is_a("MXFunction") else ca.SX
    t = sym.sym("t", fun.size1_in(0), fun.size2_in(0))
    y = sym.sym("y", fun.size1_in(1), fun.size2_in(1))
    p = sym.sym("p", fun.size1_in(2), fun.size2_in(2))
    return ode_functions(t, y, p, fun(t, y, p), n_nodes, prefix or fun.name(), forced)
