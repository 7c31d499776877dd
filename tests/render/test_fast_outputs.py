"""Fast run directories: long lines are decimated before drawing (keeping extrema), timeseries.npz keeps every
value within a millionth of its column's range (exactly with storage "exact") and stores twins once."""

import types
import zipfile

import numpy as np
import pytest

from mjtestbed.errors import ConfigError
from mjtestbed.experiments import results
from mjtestbed.experiments.results import load_timeseries
from mjtestbed.render.plots import MAX_POINTS, decimate_indices, plt, save_figure
from tests import figures


def _series(n, seed=0):
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.normal(size=n)) + 50.0 * np.sin(np.linspace(0, 7, n)), rng


@pytest.mark.parametrize("n", [MAX_POINTS + 1, 40_001, 123_457])
def test_decimation_keeps_ends_and_extrema_within_the_cap(n):
    y, rng = _series(n)
    y[rng.integers(n)] = 1e3                      # a one-sample spike and dip anywhere
    y[rng.integers(n)] = -1e3
    t = np.arange(n) * 1e-3
    for coords in ((t, y), (y,), (y, rng.normal(size=n), np.cos(np.arange(n)))):   # time series, y only, 3-D path
        keep = decimate_indices(*coords)
        assert keep.size <= MAX_POINTS and np.all(np.diff(keep) > 0)
        assert keep[0] == 0 and keep[-1] == n - 1
        for c in coords:
            assert c[keep].min() == c.min() and c[keep].max() == c.max()
    assert np.array_equal(decimate_indices(t, y), decimate_indices(y))      # time is monotone: it adds no samples
    assert decimate_indices(t).size <= MAX_POINTS


def test_short_lines_and_nans():
    assert np.array_equal(decimate_indices(np.ones(MAX_POINTS)), np.arange(MAX_POINTS))
    y, _ = _series(10_000)
    y[:4000] = np.nan
    keep = decimate_indices(y)
    assert keep.size <= MAX_POINTS and np.nanmax(y[keep]) == np.nanmax(y) and np.nanmin(y[keep]) == np.nanmin(y)


def test_a_saved_figure_draws_the_decimated_line_with_the_same_limits(tmp_path):
    n = 40_001
    t = np.linspace(0.0, 40.0, n)
    y, _ = _series(n)
    fig, ax = plt.subplots()
    ax.plot(t, y, label="y")
    ax.step(t, -y, where="post", label="-y")
    ax.set(title="long line", xlabel="t [s]", ylabel="y [m]")
    ax.legend()
    limits = ax.get_ylim()
    with figures.capture() as figs:
        save_figure(fig, tmp_path / "long.png")
    drawn = figs["long.png"].axes[0]
    assert all(ln.y.size <= MAX_POINTS for ln in drawn.lines)
    assert figures.axes_drawing(figs["long.png"], y, -y, x=t) is drawn
    assert figures.axes_drawing(figs["long.png"], y + 1e-3, x=t) is None     # a different series does not match
    assert drawn.line("y").y.max() == y.max() and drawn.line("-y").y.min() == -y.max()
    assert ax.get_ylim() == limits
    figures.check_png(tmp_path / "long.png", figs["long.png"])


def _write(tmp_path, monkeypatch, ts, storage="compact"):
    result = types.SimpleNamespace(timeseries=ts, scenario=None, case=None)
    monkeypatch.setattr(results, "signal_meta", lambda r: {"t": {"units": "s"}})
    results.write_timeseries(tmp_path / "timeseries.npz", result, storage=storage)
    with zipfile.ZipFile(tmp_path / "timeseries.npz") as z:
        assert {i.compress_type for i in z.infolist()} == {zipfile.ZIP_DEFLATED}
    arrays, meta = load_timeseries(tmp_path / "timeseries.npz")
    assert meta == {"t": {"units": "s"}} and list(arrays) == list(ts)
    assert all(arrays[k].dtype == np.asarray(v).dtype and arrays[k].shape == np.asarray(v).shape
               for k, v in ts.items())
    return arrays


def _hard_columns(n=2000):
    """Columns that catch a careless rounding: a large offset with a small range (an altitude in ft), negative
    values, a constant, zeros, a column with inf and NaN, tiny values, and white noise."""
    rng = np.random.default_rng(3)
    t = np.arange(n) * 1e-3
    cols = np.column_stack([85_000.0 + 3.0 * np.sin(t), -2.5 * np.cos(7 * t), np.full(n, 0.3), np.zeros(n),
                            np.where(np.arange(n) % 97 == 0, np.inf, np.sin(t)), 1e-12 * np.sin(3 * t),
                            rng.normal(size=n)])
    cols[5, 4] = np.nan
    cols[6, 4] = -np.inf
    return t, cols


def test_compact_timeseries_keep_every_value_within_a_millionth_of_its_columns_range(tmp_path, monkeypatch):
    t, x = _hard_columns()
    ts = {"t": t, "x": x, "sig/one": x[:, 1:2].copy()}
    arrays = _write(tmp_path, monkeypatch, ts)
    assert arrays["t"].tobytes() == t.tobytes()                     # time is kept exactly
    back = arrays["x"]
    fin = np.isfinite(x)
    assert np.array_equal(np.isfinite(back), fin) and np.array_equal(back[~fin], x[~fin], equal_nan=True)
    for j in range(x.shape[1]):
        col, got = x[fin[:, j], j], back[fin[:, j], j]
        span = col.max() - col.min()
        assert np.max(np.abs(got - col)) <= results.TOLERANCE * span, j
        if span == 0:
            assert got.tobytes() == col.tobytes(), j                # a constant column is exact
    assert np.max(np.abs(back[:, 0] - x[:, 0])) > 0                 # the altitude was rounded, within 6 ft/1e6
    assert np.array_equal(arrays["sig/one"], back[:, 1:2])


def test_exact_timeseries_read_back_bit_for_bit_and_compact_ones_are_smaller(tmp_path, monkeypatch):
    t, x = _hard_columns(20_000)
    ts = {"t": t, "x": x}
    exact = _write(tmp_path, monkeypatch, ts, storage="exact")
    assert all(exact[k].tobytes() == v.tobytes() for k, v in ts.items())
    size_exact = (tmp_path / "timeseries.npz").stat().st_size
    _write(tmp_path, monkeypatch, ts)
    assert (tmp_path / "timeseries.npz").stat().st_size < 0.6 * size_exact
    with pytest.raises(ConfigError, match="--timeseries: 'lossy' is not allowed; allowed: compact, exact"):
        _write(tmp_path, monkeypatch, ts, storage="lossy")


def test_a_best_legend_moves_to_the_emptiest_corner(tmp_path):
    from mjtestbed.render import plots

    fig, ax = plt.subplots()
    x = np.linspace(0.0, 1.0, 200)
    ax.plot(x, 1.0 - 0.2 * x, label="high")           # fills the top of the axes
    ax.plot(x, 0.8 - 0.1 * x, label="also high")
    ax.set_ylim(0.0, 1.05)
    leg = ax.legend()
    plots._place_best_legends(fig)
    assert leg._loc in (3, 4)                          # lower left or lower right
    plt.close(fig)


def test_a_best_legend_is_placed_from_the_autoscaled_limits_of_a_figure_not_drawn_yet():
    """Before a figure is drawn its axes keep the limits of an empty axes (autoscaling waits for the draw); the
    placement must use the data's limits, here far from 0..1 (with the stale ones every corner counts 0 and the
    first, upper right, would win)."""
    from mjtestbed.render import plots

    fig, ax = plt.subplots()
    t = np.linspace(100.0, 200.0, 400)
    ax.plot(t, 1700.0 + 3.0 * (t - 100.0), label="rises")     # from the lower left into the upper right
    ax.plot(t, 1700.0 + 0.0 * t, label="flat")                # along the bottom
    leg = ax.legend()
    plots._place_best_legends(fig)
    assert leg._loc == 2                                      # upper left: the one empty corner
    plt.close(fig)


def test_a_best_legend_over_data_in_every_corner_gets_room_above_them():
    """A line through all four corners: the y range grows until an upper corner's legend covers no point."""
    from mjtestbed.render import plots
    from tests.figures import legends_over_points

    fig, ax = plt.subplots()
    x = np.linspace(0.0, 1.0, 400)
    ax.plot(x, np.where(np.sin(40 * x) > 0, 1.0, 0.0), label="square")
    ax.plot(x, x, label="ramp")
    ax.legend()
    plots._place_best_legends(fig)
    fig.canvas.draw()
    assert ax.get_legend()._loc in (1, 2) and ax.get_ylim()[1] > 1.2
    assert not legends_over_points(fig)
    plt.close(fig)


def test_twins_and_small_integers_are_stored_once_and_narrow_and_read_back_bit_for_bit(tmp_path, monkeypatch):
    rng = np.random.default_rng(1)
    x = rng.normal(size=(300, 3))
    events = (rng.random((300, 2)) < 0.3).astype(float)
    signed = events.copy()
    signed[5, 0] = -0.0                          # not the bits of 0.0: stored as recorded
    ts = {"t": np.arange(300) * 1e-3, "x": x, "y": x.copy(), "sig/events": events, "sig/signed": signed,
          "sig/count": np.arange(300.0)[:, None] % 7, "sig/nan": np.where(events > 0, np.nan, 1.0)}
    arrays = _write(tmp_path, monkeypatch, ts, storage="exact")
    with np.load(tmp_path / "timeseries.npz") as z:
        stored = {k: z[k] for k in z.files}
    assert "y" not in stored and stored["x"].shape == (8, 900)          # byte planes of 900 values
    assert stored["sig/events"].dtype == np.uint8 and stored["sig/count"].dtype == np.uint8
    for k, v in ts.items():
        assert arrays[k].tobytes() == v.tobytes(), k


def test_a_quadrotor_runs_timeseries_stays_under_10_mb_for_40_s(tmp_path):
    """README's default scenario: compact storage keeps a 40 s run's timeseries.npz under 9 MB (projected from 4 s
    per tick; the whole directory measures 8.4 MB with its figures: benchmarks/bench_timeseries.py), and no value
    moves by more than a millionth of its column's range."""
    from mjtestbed.experiments.registry import get_scenario
    from mjtestbed.experiments.runner import simulate
    from mjtestbed.experiments.scenario import apply_overrides

    result = simulate(apply_overrides(get_scenario("quadrotor-tuned"), ["duration=4"]))
    results.write_timeseries(tmp_path / "timeseries.npz", result)
    per_tick = (tmp_path / "timeseries.npz").stat().st_size / len(result.timeseries["t"])
    assert per_tick * 40_000 < 9e6
    back, _ = load_timeseries(tmp_path / "timeseries.npz")
    for k, v in result.timeseries.items():
        a = np.asarray(v, dtype=float).reshape(len(v), -1)
        span = np.ptp(a, axis=0)
        assert np.all(np.abs(back[k].reshape(a.shape) - a) <= results.TOLERANCE * span), k


def test_an_unknown_timeseries_storage_is_refused_before_the_run(tmp_path):
    import mjtestbed

    with pytest.raises(ConfigError, match="--timeseries: 'float16' is not allowed; allowed: compact, exact"):
        mjtestbed.run("quadrotor-tuned", out=tmp_path / "run", timeseries="float16")
    assert not (tmp_path / "run").exists()
