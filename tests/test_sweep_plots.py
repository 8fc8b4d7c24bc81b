"""Figures of sweeps, on hand-made sweep tables with known values."""

import numpy as np
import pytest

pd = pytest.importorskip("pandas")

from windctl.report.sweep_plots import plot_heatmap, plot_metric_distribution  # noqa: E402


def _grid_frame(failed=None):
    xs, ys = [1.0, 2.0, 3.0, 4.0], [0.5, 1.0, 1.5]
    rows = [{"pitch.K_P": x, "torque.K_P": y,
             "omega_mae": (x - 3.0) ** 2 + y} for x in xs for y in ys]
    df = pd.DataFrame(rows)
    if failed is not None:
        df.loc[failed, "omega_mae"] = np.nan
    df.attrs.update(scenario="high-wind", controller="ip",
                    units={"pitch.K_P": "1/s", "torque.K_P": "1/s",
                           "omega_mae": "rad/s"})
    return df, xs, ys


def test_heatmap_cells_labels_and_marks():
    import matplotlib.pyplot as plt
    df, xs, ys = _grid_frame()
    fig = plot_heatmap(df, "pitch.K_P", "torque.K_P", "omega_mae")
    ax, cax = fig.axes
    mesh = ax.collections[0]
    expected = [[(x - 3.0) ** 2 + y for x in xs] for y in ys]
    np.testing.assert_array_equal(mesh.get_array().reshape(3, 4), expected)
    # cells are centred on the grid values
    np.testing.assert_allclose(mesh.get_coordinates()[0, :, 0],
                               [0.5, 1.5, 2.5, 3.5, 4.5])
    assert ax.get_xlabel() == "pitch.K_P (1/s)"
    assert ax.get_ylabel() == "torque.K_P (1/s)"
    assert cax.get_ylabel() == "ω MAE (rad/s)"
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["min 0.5 at (3, 0.5)", "paper's ip gains (4, 3)"]
    best, paper = ax.lines
    assert (best.get_xdata()[0], best.get_ydata()[0]) == (3.0, 0.5)
    assert (paper.get_xdata()[0], paper.get_ydata()[0]) == (4.0, 3.0)
    plt.close(fig)


def test_heatmap_failed_cells_and_log_axis():
    import matplotlib.pyplot as plt
    df, xs, ys = _grid_frame(failed=[0])
    fig = plot_heatmap(df, "pitch.K_P", "torque.K_P", "omega_mae",
                       marks={"mine": (2.0, 1.0)}, best="max",
                       yscale="log")
    ax = fig.axes[0]
    z = ax.collections[0].get_array()
    assert np.ma.count_masked(z) == 1
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["max 5.5 at (1, 1.5)", "mine (2, 1)",
                      "failed or missing (1)"]
    assert ax.get_yscale() == "log"
    # log-space midpoints of 0.5, 1, 1.5
    np.testing.assert_allclose(
        ax.collections[0].get_coordinates()[1:3, 0, 1],
        [np.sqrt(0.5), np.sqrt(1.5)])
    plt.close(fig)


@pytest.mark.parametrize("kwargs, match", [
    (dict(metric="nope"), "no column 'nope'"),
    (dict(best="mid"), "best must be 'min', 'max' or None"),
    (dict(xscale="symlog"), "'linear' or 'log'"),
])
def test_heatmap_bad_input(kwargs, match):
    df, _, _ = _grid_frame()
    args = dict(x="pitch.K_P", y="torque.K_P", metric="omega_mae")
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        plot_heatmap(df, **args)


def test_heatmap_needs_one_run_per_cell():
    df, _, _ = _grid_frame()
    two = pd.concat([df.assign(dt=0.05), df.assign(dt=0.1)])
    with pytest.raises(ValueError, match=r"several runs on one .*"
                                         r"\(varying: dt\)"):
        plot_heatmap(two, "pitch.K_P", "torque.K_P", "omega_mae")


def _seed_frame():
    rng = np.random.default_rng(1)
    ip = rng.normal(0.3, 0.01, 8)
    pi = rng.normal(0.4, 0.02, 8)
    df = pd.DataFrame({"controller": ["ip"] * 8 + ["pi"] * 8,
                       "seed": list(range(8)) * 2,
                       "omega_mae": np.concatenate([ip, pi])})
    df.loc[15, "omega_mae"] = np.nan            # one failed run
    df.attrs["units"] = {"omega_mae": "rad/s"}
    return df, ip, pi


def test_distribution_boxes_per_group():
    import matplotlib.pyplot as plt
    df, ip, pi = _seed_frame()
    fig = plot_metric_distribution(df, "omega_mae", by="controller")
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == [
        "ip (n=8)", "pi (n=7, 1 failed)"]
    assert ax.get_ylabel() == "ω MAE (rad/s)"
    # the medians drawn are the groups' medians
    medians = [ln.get_ydata()[0] for ln in ax.lines
               if ln.get_color() == "C1"]
    np.testing.assert_allclose(medians, [np.median(ip), np.median(pi[:7])])
    plt.close(fig)


def test_distribution_histograms_count_every_run():
    import matplotlib.pyplot as plt
    df, ip, pi = _seed_frame()
    fig = plot_metric_distribution(df, "omega_mae", by=["controller"],
                                   kind="hist", bins=5)
    ax = fig.axes[0]
    counts = [p.get_path().vertices[:, 1].max() for p in ax.patches]
    assert len(ax.patches) == 2 and max(counts) <= 8
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        "ip (n=8)", "pi (n=7, 1 failed)"]
    assert ax.get_xlabel() == "ω MAE (rad/s)" and ax.get_ylabel() == "runs"
    plt.close(fig)


@pytest.mark.parametrize("kwargs, match", [
    (dict(kind="violin"), "kind must be 'box' or 'hist'"),
    (dict(by="wind"), "no column 'wind'"),
])
def test_distribution_bad_input(kwargs, match):
    df, _, _ = _seed_frame()
    with pytest.raises(ValueError, match=match):
        plot_metric_distribution(df, "omega_mae", **kwargs)


def test_distribution_of_nothing():
    df = pd.DataFrame({"omega_mae": [np.nan, np.nan]})
    with pytest.raises(ValueError, match="no finite value"):
        plot_metric_distribution(df, "omega_mae")
