"""Plot dispatch by group type and the content of the Campbell and Bode figures."""
import h5py
import numpy as np
import pytest

from gfb_casadi import plotting
from gfb_casadi.plotting import common, periodic, rotor
from gfb_casadi.io.results import analysis_group, write_dataset


@pytest.fixture
def campbell_file(tmp_path):
    path = tmp_path / "mycase.h5"
    speed = np.linspace(0.0, 1000.0, 11)
    freq = np.stack([300.0 - 0.05 * speed, 300.0 + 0.05 * speed], axis=1)
    with h5py.File(path, "w") as f:
        g = analysis_group(f, "camp", "campbell")
        write_dataset(g, "speed", speed, "rad/s", "speed", dims=["speed"])
        write_dataset(g, "damped_frequency", freq, "rad/s", "f", dims=["speed", "mode"])
        write_dataset(g, "log_decrement", np.full((11, 2), 0.1), "1", "d", ["speed", "mode"])
        whirl = np.tile(np.array([-1, 1], dtype=np.int8), (11, 1))
        whirl[0] = 0
        write_dataset(g, "whirl", whirl, "1", "w", dims=["speed", "mode"])
        write_dataset(g, "critical_speeds", [300.0 / 0.95], "rad/s", "c", ["critical_speeds"])
        write_dataset(g, "threshold_speed", np.nan, "rad/s", "t")
        analysis_group(f, "other", "no_such_type")      # a type without a plotter
    return path


def test_campbell_figure_content(campbell_file, tmp_path, monkeypatch):
    figs = []
    record = lambda fig, group, out_dir, kind: (figs.append((kind, fig))  # noqa: E731
                                                or common.plot_path(group, out_dir, kind))
    monkeypatch.setattr(rotor, "save", record)
    monkeypatch.setattr(common, "save", record)
    with h5py.File(campbell_file, "r") as f:
        paths = plotting.plot_group(f["camp"], tmp_path)
        assert plotting.plot_group(f["other"], tmp_path) == []
    assert [p.name for p in paths] == ["mycase_camp_campbell.png", "mycase_camp_stability.png"]
    kind, fig = figs[0]
    ax = fig.axes[0]
    lines = {line.get_label(): line for line in ax.get_lines()}
    # one line per followed mode, through every speed
    np.testing.assert_allclose(lines["mode 1"].get_ydata(), 300.0 - 0.05 * np.linspace(0, 1000, 11))
    np.testing.assert_allclose(lines["mode 2"].get_ydata(), 300.0 + 0.05 * np.linspace(0, 1000, 11))
    # whirl markers on each mode: forward (^) on mode 2 and backward (v) on mode 1 at
    # the 10 spinning speeds, planar (o) on both at speed 0
    marks = [(ln.get_marker(), len(ln.get_xdata()), ln.get_ydata()[-1])
             for ln in ax.get_lines() if ln.get_linestyle() == "None" and len(ln.get_xdata())]
    assert sorted(marks) == sorted([("^", 10, 350.0), ("v", 10, 250.0), ("o", 1, 300.0),
                                    ("o", 1, 300.0), ("x", 1, 300.0 / 0.95)])
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert {"mode 1", "mode 2", "forward whirl", "backward whirl", "planar (no whirl)",
            "synchronous (1x)", "critical speeds"} <= set(legend)
    crit = lines["critical speeds"]
    np.testing.assert_allclose(crit.get_xdata(), [300.0 / 0.95])
    np.testing.assert_allclose(crit.get_ydata(), [300.0 / 0.95])   # on the 1x line
    sync = lines["synchronous (1x)"]
    np.testing.assert_allclose(sync.get_xdata(), sync.get_ydata())


def test_files_written_beside_result_by_default(campbell_file):
    written = plotting.plot_file(campbell_file)
    assert sorted(p.name for p in written) == ["mycase_camp_campbell.png",
                                               "mycase_camp_stability.png"]
    assert all(p.parent == campbell_file.parent and p.stat().st_size > 5000 for p in written)


def test_bode_amplitude_in_micrometres(tmp_path, monkeypatch):
    figs = []
    monkeypatch.setattr(rotor, "save", lambda fig, group, out_dir, kind:
                        figs.append(fig) or common.plot_path(group, out_dir, kind))
    with h5py.File(tmp_path / "c.h5", "w") as f:
        g = analysis_group(f, "u", "unbalance")
        write_dataset(g, "speed", [1.0, 2.0], "rad/s", "s", dims=["speed"])
        write_dataset(g, "output_node", [4], "1", "n", dims=["output_node"])
        amp = np.array([[[2e-6, 1e-6]], [[4e-6, 3e-6]]])
        write_dataset(g, "amplitude", amp, "m", "a", ["speed", "output_node", "direction"])
        write_dataset(g, "phase", np.zeros_like(amp), "rad", "p",
                      ["speed", "output_node", "direction"])
        assert [p.name for p in plotting.plot_group(g, tmp_path)] == ["c_u_bode.png"]
    x_line = figs[0].axes[0].get_lines()[0]
    assert x_line.get_label() == "node 4 x"
    np.testing.assert_allclose(x_line.get_ydata(), [2.0, 4.0])


def test_coefficient_types_dispatch_to_their_plotter(tmp_path, monkeypatch):
    seen = []
    monkeypatch.setitem(plotting.PLOTTERS, "coefficients", lambda group, out_dir:
                        seen.append(("c", group.name)) or ["a"])
    monkeypatch.setitem(plotting.PLOTTERS, "coefficients_excited", lambda group, out_dir:
                        seen.append(("e", group.name)))
    with h5py.File(tmp_path / "c.h5", "w") as f:
        assert plotting.plot_group(analysis_group(f, "k", "coefficients"), tmp_path) == ["a"]
        assert plotting.plot_group(analysis_group(f, "e", "coefficients_excited"),
                                   tmp_path) == []
    assert seen == [("c", "/k"), ("e", "/e")]


def _map_group(f, name, model, deltas, wex, th, base):
    g = analysis_group(f, name, "stability_map")
    write_dataset(g, "excitation_frequency", wex, "rad/s", "w", ["excitation_frequency"])
    write_dataset(g, "delta", deltas, "1", "d", ["delta"])
    write_dataset(g, "threshold_speed", th, "rad/s", "t", ["delta", "excitation_frequency"])
    write_dataset(g, "unexcited_threshold_speed", base, "rad/s", "b")
    g.attrs["model"] = model
    return g


def test_stability_map_compare_normalises_both_maps(tmp_path, monkeypatch):
    figs = []
    monkeypatch.setattr(periodic, "save", lambda fig, group, out_dir, kind:
                        figs.append((kind, fig)) or common.plot_path(group, out_dir, kind))
    wex = np.array([100.0, 200.0, 300.0])
    with h5py.File(tmp_path / "m.h5", "w") as f:
        _map_group(f, "lin", "linear", [0.2, 0.4], wex,
                   np.array([[1.0e4, 1.1e4, 1.0e4], [1.0e4, 1.2e4, 1.0e4]]), 1.0e4)
        nl = _map_group(f, "nl", "nonlinear", [0.4], wex[:2], np.array([[2400.0, 3000.0]]),
                        2000.0)
        nl.attrs["compare_with"] = "lin"
        paths = plotting.plot_group(nl, tmp_path)
    assert [p.name for p in paths] == ["m_nl_stability_map.png", "m_nl_stability_map_compare.png"]
    kind, fig = figs[1]
    lines = [ln for ln in fig.axes[0].get_lines() if ln.get_label().startswith(("linear", "nonl"))]
    by_model = {ln.get_label().split()[0]: ln for ln in lines}
    np.testing.assert_allclose(by_model["nonlinear"].get_ydata(), [1.2, 1.5])
    np.testing.assert_allclose(by_model["linear"].get_ydata(), [1.0, 1.2, 1.0])   # delta 0.4 row
