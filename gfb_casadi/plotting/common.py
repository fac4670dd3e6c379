"""What every plotting module shares: a headless pyplot and the PNG naming
``<out_dir>/<case>_<analysis>_<kind>.png`` (the case is the result file's stem)."""
from __future__ import annotations

from pathlib import Path

import h5py


def pyplot():
    import matplotlib
    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg", "cairo"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_path(group: h5py.Group, out_dir, kind: str) -> Path:
    """``<out_dir>/<case>_<analysis>_<kind>.png`` for an analysis group."""
    case = Path(group.file.filename).stem
    return Path(out_dir) / f"{case}_{group.name.strip('/').split('/')[0]}_{kind}.png"


def save(fig, group, out_dir, kind) -> Path:
    path = plot_path(group, out_dir, kind)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    pyplot().close(fig)
    return path


def finish(fig, ax, group, out_dir, kind, xlabel, ylabel, title, legend=8) -> Path:
    """Label the axes, add grid and legend (font size ``legend``), lay out and save."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=legend)
    fig.tight_layout()
    return save(fig, group, out_dir, kind)
