"""The working state of a run, kept so that a run killed at any instant loses at most the
analysis (or branch job) in progress, and never the previous result.

Layout in the output directory, for a case named ``<name>``:

- ``<name>.h5``: the result of the last run that ended; replaced (atomically) only when
  a run ends, so a run that is killed, or a rerun, never destroys it before its
  replacement is complete;
- ``<name>.partial.h5``: everything the running (or killed) run has finished so far,
  republished atomically after each analysis and each branch job;
- ``.<name>.run/``: the run's own records, each written to a temporary file and renamed
  into place (a half-written record is never under its final name): ``meta.json`` (the
  case's ``model_hash``), ``<k>.h5`` per finished analysis (``k`` its position in the
  case), ``<k>.jobs/<i>.h5`` per finished branch job of a sweep, and ``lock`` (held while
  a run works on it; a second run into the same directory is refused).

``gfb run --resume`` continues from ``.<name>.run/`` (or, when a run ended, from
``<name>.h5``: its successful analyses are kept); a run without it starts afresh.
Every file is HDF5 with Fletcher-32 checksums on its datasets (``results.write_dataset``).
"""
from __future__ import annotations

import contextlib
import fcntl
import json
import os
import shutil
import uuid
from datetime import datetime, timezone
from pathlib import Path

import h5py

from gfb_casadi import nexus

from . import results, views

META = {"format": "gfb_casadi.run"}


class StoreError(Exception):
    """The output directory cannot take this run: ``path`` (``--out`` or a file) and a
    one-line ``message``."""

    def __init__(self, path, message):
        super().__init__(f"{path}: {message}")
        self.path, self.message = str(path), message


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_file(path: Path, mode: str = "h5"):
    """Write ``path`` through a temporary file in the same directory, renamed into place
    (``os.replace``, so a symbolic link at ``path`` is replaced, never written through)
    only when the block ends without an exception. Yields an open h5py.File (mode "h5")
    or the temporary path (mode "path")."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:12]}.tmp")
    try:
        if mode == "h5":
            with h5py.File(tmp, "w-") as f:
                yield f
        else:
            yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
        _fsync_dir(path.parent)
    finally:
        if tmp.exists():
            tmp.unlink()


def readable(path: Path) -> bool:
    """The file is a complete HDF5 file whose datasets all read (checksums verified)."""
    try:
        with h5py.File(path, "r") as f:
            results.verify(f)
        return True
    except (OSError, KeyError, ValueError, RuntimeError):
        return False


class RunStore:
    """The records of one run of ``case`` into ``out_dir`` (module docstring).

    resume: keep the records of an interrupted run, or the successful analyses of the
    last result; force: replace a file at the result path that is not a gfb result.
    Raises StoreError for an unusable output directory or result path.
    """

    def __init__(self, out_dir, case, resume: bool = False, force: bool = False,
                 log=None):
        self.case, self.log = case, log or (lambda msg: None)
        self.out = Path(out_dir)
        self.final = self.out / f"{case.name}.h5"
        self.partial = self.out / f"{case.name}.partial.h5"
        self.dir = self.out / f".{case.name}.run"
        self.hash = results.model_hash(case.text)
        self._index = {a.name: k for k, a in enumerate(case.analyses)}
        self._open = {}
        self._running = {}     # name -> (writer of its records so far, type), in progress
        self._check_paths(force)
        self._lock = self._take_lock()
        self._start(resume)

    # ------------------------------------------------------------------ set-up
    def _check_paths(self, force):
        try:
            self.out.mkdir(parents=True, exist_ok=True)
        except OSError as err:
            raise StoreError("--out", f"cannot create the output directory {self.out}: "
                                      f"{err.strerror or err}") from None
        if not os.access(self.out, os.W_OK | os.X_OK):
            raise StoreError("--out", f"the output directory {self.out} is not writable")
        for path in (self.final, self.partial):
            if path.is_symlink() and not force:
                raise StoreError(path, "is a symbolic link; remove it or use --force "
                                       "(which replaces the link, not its target)")
            if path.is_dir():
                raise StoreError(path, "is a directory; remove it or use another --out")
            if path.exists() and not path.is_symlink() and not force and \
                    not results.is_result_file(path):
                raise StoreError(path, "exists and is not a gfb_casadi result file; "
                                       "remove it or use --force to replace it")
        if self.dir.is_symlink() or (self.dir.exists() and not self.dir.is_dir()):
            raise StoreError(self.dir, "is not a directory of gfb_casadi's")

    def _take_lock(self):
        self.dir.mkdir(exist_ok=True)
        fh = open(os.open(self.dir / "lock", os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW,
                          0o600), "r+")
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            other = fh.read().strip() or "another process"
            fh.close()
            raise StoreError(self.final, f"another gfb run (pid {other}) is writing this "
                                         "case in this directory") from None
        fh.seek(0)
        fh.truncate()
        fh.write(str(os.getpid()))
        fh.flush()
        return fh

    def _start(self, resume):
        meta_path = self.dir / "meta.json"
        kept = sorted(p.name for p in self.dir.iterdir() if p.name not in ("lock",))
        same = False
        if meta_path.exists():
            try:
                same = json.loads(meta_path.read_text()).get("model_hash") == self.hash
            except (OSError, ValueError):
                same = False
        if kept and not (resume and same):
            why = ("it was for another case (model_hash differs)" if resume else
                   "--resume continues it")
            self.log(f"discarding the unfinished run's records in {self.dir} ({why})")
        if not (resume and same):
            for name in kept:
                p = self.dir / name
                shutil.rmtree(p) if p.is_dir() and not p.is_symlink() else p.unlink()
            self.created = datetime.now(timezone.utc).isoformat(timespec="seconds")
            if resume:
                self._seed_from_final()
            with atomic_file(meta_path, "path") as tmp:
                tmp.write_text(json.dumps(dict(META, model_hash=self.hash,
                                               created=self.created)))
        else:
            self.created = json.loads(meta_path.read_text()).get("created")
        for p in self.dir.iterdir():                 # leftovers of a killed write
            if p.name.endswith(".tmp"):
                p.unlink()

    def _seed_from_final(self):
        """--resume after a run that ended: its successful analyses count as done."""
        if not self.final.exists() or not readable(self.final):
            return
        with h5py.File(self.final, "r") as f:
            if f.attrs.get("model_hash") != self.hash:
                raise StoreError("--resume", f"{self.final} was written for a different "
                                             "case (model_hash differs); run without "
                                             "--resume")
            self.created = str(f.attrs.get("created", self.created))
            for name, k in self._index.items():
                if name in f and bool(f[name].attrs.get("success", False)):
                    with atomic_file(self.dir / f"{k}.h5") as out:
                        f.copy(f[name], out, name=name)
                        nexus.drop_scales(out[name])    # records hold none

    # ------------------------------------------------------------------ analyses
    def _path(self, name) -> Path:
        return self.dir / f"{self._index[name]}.h5"

    def done(self, name) -> bool:
        """The analysis finished successfully in this run (or the one resumed)."""
        path = self._path(name)
        if not path.exists():
            return False
        if not readable(path):
            self.log(f"{name}: its record is damaged; it runs again")
            path.unlink()
            return False
        with h5py.File(path, "r") as f:
            return bool(f[name].attrs.get("success", False))

    @contextlib.contextmanager
    def analysis(self, spec):
        """The analysis's group in a new file of its own, committed (atomically) when the
        block ends, whatever the runner recorded (a failed analysis keeps its partial
        datasets); a killed run leaves no record of it."""
        self.forget(spec.name)
        if self._path(spec.name).exists():         # an earlier, unsuccessful record
            self._path(spec.name).unlink()
        try:
            with atomic_file(self._path(spec.name)) as f:
                yield results.analysis_group(f, spec.name, spec.type)
        finally:
            self._running.pop(spec.name, None)    # its record (or nothing) from now on

    def forget(self, name) -> None:
        f = self._open.pop(name, None)
        if f is not None:
            f.close()

    def group(self, name):
        """The finished analysis ``name``'s group, read-only (None if it has none)."""
        if name not in self._index or not self._path(name).exists():
            return None
        if name not in self._open:
            self._open[name] = h5py.File(self._path(name), "r")
        return self._open[name][name]

    def jobs(self, name) -> "JobStore":
        return JobStore(self.dir / f"{self._index[name]}.jobs", self.log)

    # ------------------------------------------------------------------ publishing
    def _assemble(self, f, running=None):
        results.write_root(f, self.case, self.created)
        running = running or {}
        for name, k in self._index.items():
            g = self.group(name)
            if g is not None:
                f.copy(g, f, name=name)
            elif name in running:
                write, type_ = running[name]
                write(results.analysis_group(f, name, type_))
            if name in f:
                # scales are object references, which a copy between files leaves
                # dangling: attached here, in the file that keeps them; then the plots
                nexus.drop_scales(f[name])
                results.finish_group(f[name])
                views.add_view(f[name])
        views.set_root_default(f, list(self._index))

    def publish_partial(self, running=None) -> Path:
        """``<name>.partial.h5`` from the finished records and the records so far of
        every analysis in progress. running: (analysis name, callable(group) writing its
        records so far, type) of the calling one, kept until its record is committed
        (``analysis``), so that the partial files published by the other analyses of a
        concurrent run show it too. Called by one thread at a time (the run lock)."""
        if running is not None:
            self._running[running[0]] = (running[1], running[2])
        with atomic_file(self.partial) as f:
            self._assemble(f, dict(self._running))
        return self.partial

    def publish_final(self) -> Path:
        """``<name>.h5`` from the finished records; the partial file and the records go."""
        with atomic_file(self.final) as f:
            self._assemble(f)
        self.close()
        if self.partial.exists() or self.partial.is_symlink():
            self.partial.unlink()
        shutil.rmtree(self.dir)
        return self.final

    def close(self):
        for name in list(self._open):
            self.forget(name)
        if self._lock is not None:
            self._lock.close()
            self._lock = None


class JobStore:
    """The finished branch jobs of one sweep: ``<i>.h5`` each, ``i`` the job's position
    in the sweep's grid. A record is complete by construction (atomic rename); a damaged
    one is removed and its job runs again."""

    def __init__(self, path: Path, log):
        self.path, self.log = path, log
        path.mkdir(exist_ok=True)

    def _file(self, i) -> Path:
        return self.path / f"{int(i)}.h5"

    def finished(self) -> list[int]:
        """Grid positions with a readable record, ascending."""
        out = []
        for p in self.path.glob("*.h5"):
            if not p.stem.isdigit():
                continue
            if readable(p):
                out.append(int(p.stem))
            else:
                self.log(f"{self.path.name}/{p.name}: damaged record, its job runs again")
                p.unlink()
        return sorted(out)

    def save(self, i, write) -> None:
        """Record job ``i``: ``write(file)`` fills a new HDF5 file."""
        with atomic_file(self._file(i)) as f:
            write(f)

    def open(self, i) -> h5py.File:
        return h5py.File(self._file(i), "r")

    def clear(self) -> None:
        for p in self.path.glob("*.h5"):
            p.unlink()


@contextlib.contextmanager
def analysis_jobs(ctx, name: str):
    """The run's JobStore of analysis ``name`` (its records survive a kill, for
    ``--resume``), or a temporary one when the runner is called outside a run (ctx
    without a ``store``)."""
    store = getattr(ctx, "store", None)
    if store is not None:
        yield store.jobs(name)
        return
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        yield JobStore(Path(tmp), ctx.log)
