"""HDF5 dimension scales and NeXus NXdata groups, so that h5 viewers (h5web, silx view,
HDFView) label the axes of every dataset and open each group on a plot.

Shared infrastructure, used by the engine's branch files and by the result files.

- Dimension scales (the HDF5 Dimension Scales specification, through h5py's ``dims``):
  each axis of a dataset carries a label (``label_dims``); a 1-D dataset of the same
  group named like the label, or like the label + ``_names`` (a list of names), and of
  the axis's length is made a scale and attached to it (``attach_scales``). Scales are
  object references, which HDF5 does not carry over when a group is copied to another
  file: attach them in the file that keeps the data.
- NXdata (NeXus base class): a subgroup with ``NX_class = "NXdata"``, ``signal``,
  ``auxiliary_signals``, ``axes`` and ``<axis>_indices``, whose fields are hard links to the
  group's datasets (``curves``), or 1-D columns of its 2-D datasets copied out, since a
  NeXus curve plot needs 1-D signals.
- ``default``: the attribute chain from the file root (NXroot) through an analysis group
  (NXentry) to an NXdata group, which viewers follow to show a plot when a file or group
  is opened (``set_default``).
"""
from __future__ import annotations

from typing import Iterable, Sequence

import h5py
import numpy as np


def label_dims(ds: h5py.Dataset, dims: Sequence[str]) -> None:
    """Name each axis of ``ds`` (``dims``: one label per axis)."""
    if ds.ndim != len(dims):
        raise ValueError(f"{ds.name}: {ds.ndim}-D data but dims {list(dims)}")
    for axis, label in enumerate(dims):
        ds.dims[axis].label = str(label)


def dims_of(ds: h5py.Dataset) -> list[str]:
    """The axis labels of ``ds`` ("" where an axis has none)."""
    return [ds.dims[axis].label for axis in range(ds.ndim)]


def attach_scales(group: h5py.Group) -> int:
    """Make each 1-D dataset of ``group`` that names an axis of another dataset there
    (label ``x``: a dataset ``x`` or ``x_names`` of the axis's length) a dimension scale,
    and attach it to those axes. Returns the number of attachments."""
    datasets = {k: v for k, v in group.items() if isinstance(v, h5py.Dataset)}
    n = 0
    for name, ds in datasets.items():
        for axis, label in enumerate(dims_of(ds)):
            scale = datasets.get(label)
            if scale is None or scale.ndim != 1:           # e.g. 'state' is the data
                scale = datasets.get(f"{label}_names")
            if (scale is None or scale.ndim != 1 or scale.shape[0] != ds.shape[axis]
                    or scale == ds or ds.is_scale):
                continue
            if not scale.is_scale:
                scale.make_scale(label)
            if not any(s == scale for s in ds.dims[axis].values()):
                ds.dims[axis].attach_scale(scale)
                n += 1
    return n


SCALE_ATTRS = ("DIMENSION_LIST", "REFERENCE_LIST", "CLASS", "NAME")


def drop_scales(group: h5py.Group) -> None:
    """Remove the dimension-scale attributes (object references, left dangling when a
    group was copied from another file) of every dataset below ``group``; the axis
    labels stay."""
    def visit(_, obj):
        if isinstance(obj, h5py.Dataset):
            for key in SCALE_ATTRS:
                if key in obj.attrs:
                    del obj.attrs[key]
    group.visititems(visit)


def curves(group: h5py.Group, name: str, axis, signals: Iterable[tuple],
           title: str, axis_long_name: str | None = None) -> h5py.Group:
    """An NXdata subgroup ``group/name`` of 1-D curves against one axis.

    axis: the name of a 1-D dataset of ``group`` (hard-linked), or (name, values, units)
        written into the NXdata group.
    signals: (field, data, long_name) per curve, the first the NeXus ``signal``, the
        others ``auxiliary_signals``; ``data`` is the name of a 1-D dataset of ``group``
        (hard-linked) or a pair (values (n,), units) written into the NXdata group.
    title: the plot's title. axis_long_name: the axis label (default: the axis dataset's
        name and units). Labels (``long_name``) carry the units, as viewers show them.
    """
    if name in group:
        del group[name]
    nx = group.create_group(name)
    nx.attrs["NX_class"] = "NXdata"
    nx.attrs["title"] = title
    if isinstance(axis, str):
        x = nx[axis] = group[axis]
        axis_name = axis
    else:
        axis_name, values, units = axis
        x = nx.create_dataset(axis_name, data=np.asarray(values, float))
        x.attrs["units"] = units
    units = _text(x.attrs.get("units", ""))
    x.attrs["long_name"] = axis_long_name or (f"{axis_name} ({units})" if units else axis_name)
    names = []
    for field, data, long_name in signals:
        if isinstance(data, str):
            nx[field] = group[data]
        else:
            values, units = data
            values = np.asarray(values)
            if values.shape != (x.shape[0],):
                raise ValueError(f"{field}: {values.shape} values for an axis of {x.shape[0]}")
            nx.create_dataset(field, data=values).attrs["units"] = units
        nx[field].attrs["long_name"] = long_name
        names.append(field)
    if not names:
        raise ValueError(f"{name}: no signal")
    nx.attrs["signal"] = names[0]
    if len(names) > 1:
        nx.attrs["auxiliary_signals"] = names[1:]
    nx.attrs["axes"] = [axis_name]
    nx.attrs[f"{axis_name}_indices"] = 0
    return nx


def _text(value) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


def set_default(parent: h5py.Group, child: str, nx_class: str | None = None) -> None:
    """``parent.attrs["default"] = child`` (a name or relative path); with ``nx_class``
    also the parent's NeXus class (NXroot, NXentry, NXsubentry, NXcollection)."""
    if child not in parent:
        raise KeyError(f"{parent.name}: no {child!r} to make the default")
    parent.attrs["default"] = child
    if nx_class is not None:
        parent.attrs["NX_class"] = nx_class
