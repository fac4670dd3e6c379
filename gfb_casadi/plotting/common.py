"""What every plotting module shares: a headless pyplot and the PNG naming
``<out_dir>/<case>_<analysis>_<kind>.png`` (the case named by the file's root attribute
``case_name``, else the file's stem); PNGs are written through a temporary file and
renamed, so a symbolic link in their place is replaced, never written through."""
from __future__ import annotations

import os
import uuid
from pathlib import Path

import h5py


def pyplot():
    import matplotlib
    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg", "cairo"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def case_name(group: h5py.Group) -> str:
    """The case of a result file: its root attribute ``case_name``, else its stem."""
    return str(group.file.attrs.get("case_name", Path(group.file.filename).stem))


def plot_path(group: h5py.Group, out_dir, kind: str) -> Path:
    """``<out_dir>/<case>_<analysis>_<kind>.png`` for an analysis group."""
    name = group.name.strip("/").split("/")[0]
    return Path(out_dir) / f"{case_name(group)}_{name}_{kind}.png"


def save(fig, group, out_dir, kind) -> Path:
    path = plot_path(group, out_dir, kind)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:12]}.tmp")
    try:
        fig.savefig(tmp, dpi=120, format="png")
        os.replace(tmp, path)
    finally:
        pyplot().close(fig)
        if tmp.exists():
            tmp.unlink()
    return path


def finish(fig, ax, group, out_dir, kind, xlabel, ylabel, title, legend=8) -> Path:
    """Label the axes, add grid and legend (font size ``legend``; None: the caller's
    legend), lay out and save."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    if legend is not None:
        ax.legend(fontsize=legend)
    fig.tight_layout()
    return save(fig, group, out_dir, kind)
