"""HDF5 result files (docs/results.md).

One file per case run. Root attributes describe the file; each analysis writes one group
named after it. Every dataset carries ``units`` and ``description`` attributes and a label
on each axis (HDF5 dimension labels); a 1-D coordinate dataset named like an axis label
is attached to it as its dimension scale (``finish_group``), and every analysis group
opens on a default NeXus plot (:mod:`gfb_casadi.nexus`, :mod:`.views`). Numeric datasets
of one or more dimensions carry Fletcher-32 checksums, so that damaged data is reported
(``verify``) instead of read; the run's files are written by :mod:`.store`.
"""
from __future__ import annotations

import functools
import hashlib
import json
from datetime import datetime, timezone
from typing import Sequence

import h5py
import numpy as np

from gfb_casadi import nexus

FORMAT = "gfb_casadi.results"
FORMAT_VERSION = "1.0"


def write_dataset(group: h5py.Group, name: str, data, units: str, description: str,
                  dims: Sequence[str] | None = None, **attrs) -> h5py.Dataset:
    """Write ``data`` as ``group[name]`` with its units and description.

    units: SI unit string ("m", "rad/s", "N/m", "1" for dimensionless).
    dims: a label per axis (HDF5 dimension labels); a label that names a 1-D dataset of
        the same group (a coordinate) gets it attached as the axis's scale by
        ``finish_group``. Default for 1-D data: its own name (a list of values).
    Extra keyword arguments become further attributes.
    """
    arr = np.asarray(data)
    if arr.dtype.kind in "UO":
        arr = np.asarray(arr, dtype=h5py.string_dtype())
    ds = group.create_dataset(name, data=arr, fletcher32=checksummed(arr))
    ds.attrs["units"] = units
    ds.attrs["description"] = description
    if dims is None and arr.ndim == 1:
        dims = [name]
    if dims is not None:
        if arr.ndim != len(dims):
            raise ValueError(f"{name}: {arr.ndim}-D data but dims {list(dims)}")
        nexus.label_dims(ds, dims)
    for key, value in attrs.items():
        ds.attrs[key] = value
    return ds


def checksummed(arr) -> bool:
    """Fletcher-32 goes on numeric datasets of one or more dimensions (HDF5 filters need
    chunks, which scalars cannot have, and do not apply to variable-length strings)."""
    return np.ndim(arr) > 0 and np.asarray(arr).dtype.kind in "biufc"


@functools.lru_cache(maxsize=16)
def model_hash(case_text: str) -> str:
    """SHA-256 of the case's content (the parsed YAML, so comments and layout do not count).
    Cached: every partial file of a run writes it, and parsing the case took 0.05-0.08 s
    of each 0.2-0.3 s publication."""
    import yaml
    try:
        content = json.dumps(yaml.safe_load(case_text), sort_keys=True, default=str)
    except yaml.YAMLError:
        content = case_text
    return hashlib.sha256(content.encode()).hexdigest()


def write_root(f: h5py.File, case, created: str | None = None) -> None:
    """The root attributes of a result file (docs/results.md) for ``case``."""
    import casadi

    from gfb_casadi import __version__
    f.attrs["format"] = FORMAT
    f.attrs["format_version"] = FORMAT_VERSION
    f.attrs["gfb_casadi_version"] = __version__
    f.attrs["casadi_version"] = casadi.__version__
    f.attrs["created"] = created or datetime.now(timezone.utc).isoformat(timespec="seconds")
    f.attrs["case_name"] = case.name
    f.attrs["case_yaml"] = case.text
    f.attrs["model_hash"] = model_hash(case.text)


def is_result_file(path) -> bool:
    """``path`` opens as HDF5 with the root attribute ``format`` of a result file (or of
    a run's partial file)."""
    try:
        with h5py.File(path, "r") as f:
            return f.attrs.get("format") == FORMAT
    except OSError:
        return False


def verify(f: h5py.File) -> int:
    """Read every dataset of ``f`` (checksums verified); raise OSError naming the first
    damaged one. Returns the number of datasets."""
    names = []
    f.visititems(lambda n, obj: names.append(n) if isinstance(obj, h5py.Dataset) else None)
    for n in names:
        try:
            f[n][()]
        except (OSError, ValueError, RuntimeError) as err:
            raise OSError(f"dataset /{n} is damaged: {err}") from None
    return len(names)


def finish_group(group: h5py.Group) -> None:
    """Attach the dimension scales of ``group`` and of every subgroup (``nexus.attach_scales``)."""
    nexus.attach_scales(group)
    for sub in group.values():
        if isinstance(sub, h5py.Group) and sub.attrs.get("NX_class") != "NXdata":
            finish_group(sub)


def analysis_group(f: h5py.File, name: str, type_: str, replace: bool = True) -> h5py.Group:
    """The group of one analysis, with attribute ``type`` so ``gfb plot`` can dispatch."""
    if name in f and replace:
        del f[name]
    group = f.require_group(name)
    group.attrs["type"] = type_
    return group


def _attr(value):
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.ndarray):
        return [_attr(v) for v in value.tolist()]
    if isinstance(value, np.generic):
        return value.item()
    return value


def contents(path) -> dict:
    """The file's structure: ``{"attrs": {...}, "groups": {name: {"attrs", "datasets"}}}``.

    Each dataset entry is ``{"shape", "dtype", "units", "description", "dims"}``;
    datasets of subgroups are listed by their path relative to the analysis group. The
    NeXus plot groups (NXdata: links and copies for viewers) are left out.
    """
    out = {"attrs": {}, "groups": {}}
    with h5py.File(path, "r") as f:
        if f.attrs.get("format") != FORMAT:
            raise ValueError(f"{path}: not a gfb_casadi result file")
        out["attrs"] = {k: _attr(v) for k, v in f.attrs.items()}
        for name, group in f.items():
            if isinstance(group, h5py.Group):
                out["groups"][name] = {
                    "attrs": {k: _attr(v) for k, v in group.attrs.items()},
                    "datasets": dict(_datasets(group, ""))}
    return out


def _datasets(group: h5py.Group, prefix: str):
    """(path relative to the walk's start, description) of the datasets below ``group``,
    NXdata groups skipped, in name order."""
    for key, obj in group.items():
        if isinstance(obj, h5py.Dataset):
            yield prefix + key, {"shape": obj.shape, "dtype": str(obj.dtype),
                                 "units": _attr(obj.attrs.get("units", "")),
                                 "description": _attr(obj.attrs.get("description", "")),
                                 "dims": nexus.dims_of(obj)}
        elif obj.attrs.get("NX_class") != "NXdata":
            yield from _datasets(obj, f"{prefix}{key}/")


def summary(path) -> str:
    """Text for ``gfb info``: root attributes, then each analysis group and its datasets."""
    info = contents(path)
    a = info["attrs"]
    lines = [f"{path}",
             f"  format {a.get('format')} {a.get('format_version')}, gfb_casadi "
             f"{a.get('gfb_casadi_version')}, casadi {a.get('casadi_version')}",
             f"  created {a.get('created')}, model_hash {str(a.get('model_hash'))[:16]}"]
    for name, g in info["groups"].items():
        ga = g["attrs"]
        state = {True: "ok", False: "FAILED"}.get(ga.get("success"), "incomplete")
        elapsed = f", {ga['elapsed']:.2f} s" if "elapsed" in ga else ""
        lines.append(f"/{name}  (type {ga.get('type', '?')}, {state}{elapsed})")
        for dname, d in g["datasets"].items():
            shape = "x".join(str(n) for n in d["shape"]) or "scalar"
            dims = f" [{', '.join(d['dims'])}]" if d["dims"] else ""
            lines.append(f"    {dname:<28} {shape:<12} {d['dtype']:<10} {d['units']:<8}"
                         f"{dims}  {d['description']}")
    return "\n".join(lines)
