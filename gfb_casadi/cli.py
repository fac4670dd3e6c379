"""The ``gfb`` command: argument parsing only; the work is in run.py, io/ and plotting/.

    gfb run CASE.yaml [--out DIR] [--only NAME] [--jobs N] [--scheduler ADDRESS]
                      [--resume] [--force] [--quiet] [--no-plots]
    gfb validate CASE.yaml
    gfb info RESULT.h5
    gfb plot RESULT.h5 [--out DIR]
    gfb export CASE.yaml --out DIR [--force] [--prefix P] [--quiet]
    gfb schema [--markdown]

Every failure is one line ``error: <where>: <message>`` on stderr: exit 2 for bad input
or environment (a case, a path, a damaged result file), before any file is written;
exit 1 when an analysis ran and failed (the others still run and the file records
which). ``--debug`` (any command) adds the traceback of an unexpected error.
"""
from __future__ import annotations

import argparse
import os
import sys
import traceback
from pathlib import Path

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors: one line, exit 2
        self.print_usage(sys.stderr)
        raise _UsageError(message)


class _UsageError(Exception):
    pass


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="gfb", description="Nonlinear dynamics of flexible rotors on gas "
                                             "foil bearings.")
    from gfb_casadi import __version__
    parser.add_argument("--version", action="version", version=f"gfb_casadi {__version__}")
    common = _Parser(add_help=False)
    common.add_argument("--debug", action="store_true",
                        help="show the traceback of an unexpected error")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    add = lambda name, **kw: sub.add_parser(name, parents=[common], **kw)  # noqa: E731
    p = add("run", help="run a case's analyses, write <out>/<name>.h5 and plots")
    p.add_argument("case", help="case file (YAML)")
    p.add_argument("--out", default=".", help="output directory (default: current)")
    p.add_argument("--only", action="append", metavar="NAME",
                   help="run only this analysis (repeatable)")
    p.add_argument("--jobs", type=int, default=1, metavar="N",
                   help="worker processes for sweeps (default 1)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="Dask scheduler, e.g. tcp://host:8786, instead of local workers")
    p.add_argument("--resume", action="store_true",
                   help="continue an interrupted run (or keep the last run's successful "
                        "analyses)")
    p.add_argument("--force", action="store_true",
                   help="replace a file at the result path that is not a gfb result")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument("--no-plots", action="store_true", help="do not write PNG plots")
    p = add("validate", help="check a case file and report the first problem")
    p.add_argument("case")
    p = add("info", help="list the groups and datasets of a result file (checksums "
                         "verified)")
    p.add_argument("result")
    p = add("plot", help="(re)write the PNG plots of a result file")
    p.add_argument("result")
    p.add_argument("--out", help="output directory (default: beside the result file)")
    p = add("export", help="write the generated C of a case's model")
    p.add_argument("case")
    p.add_argument("--out", required=True, help="output directory (new or empty)")
    p.add_argument("--force", action="store_true", help="allow a non-empty --out")
    p.add_argument("--prefix", default="gfb", help="C symbol and file prefix (default gfb)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p = add("schema", help="print the JSON Schema of a case file (for editors)")
    p.add_argument("--markdown", action="store_true",
                   help="print the case-file reference (README section) instead")
    return parser


def _error(message: str) -> int:
    print(f"error: {message}", file=sys.stderr)
    return EXIT_BAD_INPUT


def _run(args) -> int:
    from gfb_casadi.case import load_case
    from gfb_casadi.run import run_case
    if args.jobs < 1:
        return _error(f"--jobs: must be >= 1, got {args.jobs}")
    case = load_case(args.case)
    report = run_case(case, args.out, only=args.only, quiet=args.quiet, jobs=args.jobs,
                      scheduler=args.scheduler, resume=args.resume,
                      plots=not args.no_plots, force=args.force, debug=args.debug)
    if not args.quiet:
        print(f"wrote {report.path}" + (f" and {len(report.plots)} plot(s)"
                                        if report.plots else ""))
    for o in report.outcomes:
        if not o.success:
            print(f"error: analysis {o.name} ({o.type}) failed: {o.message}",
                  file=sys.stderr)
    return EXIT_OK if report.success else EXIT_FAILED


def _validate(args) -> int:
    from gfb_casadi.case import load_case
    case = load_case(args.case)
    rotor = f"{case.rotor.n_node} rotor nodes" if case.rotor is not None else "no rotor"
    print(f"{args.case}: ok: case '{case.name}', {rotor}, "
          f"{len(case.bearings)} bearing(s), analyses: "
          f"{', '.join(f'{a.name} ({a.type})' for a in case.analyses)}")
    return EXIT_OK


def _result_path(path: str) -> Path:
    """A readable gfb result file whose datasets all verify, else CaseError."""
    import h5py

    from gfb_casadi.case import CaseError
    from gfb_casadi.io import results
    p = Path(path)
    if not p.is_file():
        raise CaseError(path, "no such result file")
    if not results.is_result_file(p):
        raise CaseError(path, "not a gfb_casadi result file (or damaged)")
    try:
        with h5py.File(p, "r") as f:
            results.verify(f)
    except OSError as err:
        raise CaseError(path, f"damaged result file: {err}") from None
    return p


def _info(args) -> int:
    from gfb_casadi.io import results
    print(results.summary(_result_path(args.result)))
    return EXIT_OK


def _plot(args) -> int:
    from gfb_casadi import plotting
    from gfb_casadi.case import CaseError
    path = _result_path(args.result)
    try:
        written = plotting.plot_file(path, args.out)
    except plotting.PlotError as err:
        raise CaseError(str(path), str(err)) from None
    for p in written:
        print(p)
    return EXIT_OK


def _export(args) -> int:
    from gfb_casadi.case import load_case
    from gfb_casadi.io.export import ExportError, export_case
    case = load_case(args.case)
    from gfb_casadi.progress import LOGGER
    say = None if args.quiet else (lambda msg: LOGGER.info("[%s] %s", case.name, msg))
    try:
        report = export_case(case, args.out, force=args.force, progress=say,
                             prefix=args.prefix)
    except ExportError as err:
        return _error(str(err))
    for path in report.files:
        print(path)
    return EXIT_OK


def _schema(args) -> int:
    import json

    from gfb_casadi.case import reference
    print(reference.markdown() if args.markdown else
          json.dumps(reference.json_schema(), indent=1))
    return EXIT_OK


COMMANDS = {"run": _run, "validate": _validate, "info": _info, "plot": _plot,
            "export": _export, "schema": _schema}


# Single-threaded BLAS unless the user says otherwise: for these matrix sizes threads
# barely help, and on a shared machine OpenBLAS's default was 10-150x slower (docs/numerics.md).
# Set before numpy is first imported (it is imported only below, on demand).
THREAD_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_WAIT_POLICY": "passive"}


def main(argv=None) -> int:
    for key, value in THREAD_ENV.items():
        os.environ.setdefault(key, value)
    from gfb_casadi.case import CaseError
    try:
        args = build_parser().parse_args(argv)
    except _UsageError as err:
        return _error(str(err))
    except SystemExit as err:   # --help, --version
        return int(err.code or 0)
    from gfb_casadi import progress
    progress.configure(quiet=bool(getattr(args, "quiet", False)))
    try:
        return COMMANDS[args.command](args)
    except CaseError as err:
        return _error(str(err))
    except BrokenPipeError:               # e.g. `gfb info r.h5 | head`
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except KeyboardInterrupt:
        print("error: interrupted (a run's finished work is kept: gfb run --resume "
              "continues it)", file=sys.stderr)
        return 130
    except OSError as err:                # the environment: disk full, permissions
        if args.debug:
            traceback.print_exc()
        where = err.filename or getattr(args, "out", None) or ""
        return _error(f"{where}: {err.strerror or err}" if where else str(err))
    except Exception as err:  # noqa: BLE001 - one line, not a traceback, unless --debug
        if args.debug:
            traceback.print_exc()
        print(f"error: internal error: {type(err).__name__}: {err} (gfb --debug shows the "
              "traceback)", file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":
    raise SystemExit(main())
