"""What the plots draw, read back from the axes: the data, the ±2σ bands, the labels (issue 4,
item 11), and the refusal of dimensions, axes and rows that do not fit."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from synthetic_reaches import GOALS, dataset, reach

from predictor import plotting
from predictor.recognition import IntentionModel


@pytest.fixture(scope="module")
def fitted():
    rng = np.random.default_rng(0)
    demos, times = dataset(rng, n=3)
    model = IntentionModel(n_basis=8, noise=1e-6).fit(demos, times)
    t, y = reach(GOALS["a"], 0.8, onset=0.2, rng=rng)
    return demos, times, model, t, y


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _band(collection, x):
    """Lower and upper edges of a ``fill_between`` band at the abscissae ``x``: the smallest
    and largest ordinate of the polygon's vertices at each (whatever their order)."""
    verts = collection.get_paths()[0].vertices
    at = [verts[verts[:, 0] == xi, 1] for xi in x]
    assert all(v.size for v in at)
    return np.array([v.min() for v in at]), np.array([v.max() for v in at])


def test_prior_draws_each_task_mean_with_a_two_sigma_band(fitted):
    """The line is the ProMP's mean over the phase, the band the mean ± 2 standard deviations."""
    _, _, model, _, _ = fitted
    fig = plotting.plot_prior(model.promps_, n_points=50)
    z = np.linspace(0, 1, 50)
    for d, ax in enumerate(fig.axes):
        assert ax.get_ylabel() == "xyz"[d]
        lines, bands = ax.get_lines(), ax.collections
        assert [ln.get_label() for ln in lines] == list(model.promps_)
        for ln, band, pm in zip(lines, bands, model.promps_.values(), strict=True):
            mean, std = pm.mean_trajectory(z)[:, d], pm.std_trajectory(z)[:, d]
            np.testing.assert_allclose(ln.get_xdata(), z)
            np.testing.assert_allclose(ln.get_ydata(), mean)
            lower, upper = _band(band, z)
            np.testing.assert_allclose(lower, mean - 2 * std)
            np.testing.assert_allclose(upper, mean + 2 * std)
    assert fig.axes[-1].get_xlabel() == "phase z"


def test_demonstrations_are_drawn_from_their_own_start_with_one_label_per_task(fitted):
    """Each demonstration against its own time since its first stamp, in its task's colour;
    only a task's first demonstration enters the legend."""
    demos, times, _, _, _ = fitted
    late = {k: [t + 3.0 for t in v] for k, v in times.items()}  # stamped 3 s later
    fig = plotting.plot_demonstrations(demos, late, dims=(2,), dim_names=["x", "y", "height"])
    (ax,) = fig.axes
    lines = ax.get_lines()
    assert len(lines) == sum(len(v) for v in demos.values())
    drawn = iter(lines)
    for c, (task, ys) in enumerate(demos.items()):
        for i, y in enumerate(ys):
            ln = next(drawn)
            np.testing.assert_allclose(ln.get_xdata(), times[task][i] - times[task][i][0])
            np.testing.assert_allclose(ln.get_ydata(), np.asarray(y)[:, 2])
            label = ln.get_label()
            assert label == task if i == 0 else label.startswith("_")  # "_...": no legend entry
            assert ln.get_color() == f"C{c}"
    assert ax.get_ylabel() == "height"
    assert [t.get_text() for t in ax.get_legend().get_texts()] == list(demos)


def test_prediction_draws_truth_observations_band_end_and_posterior(fitted):
    """Truth, observed samples, the predicted mean with ±2σ, the predicted end and the task
    posterior in the title, for the chosen dimensions only."""
    _, _, model, t, y = fitted
    pred = model.predict(t[:40], y[:40])
    fig = plotting.plot_prediction(pred, t[:40], y[:40], t, y, dims=(0, 2))
    assert len(fig.axes) == 2
    for ax, d in zip(fig.axes, (0, 2), strict=True):
        truth, observed, mean, end = ax.get_lines()
        np.testing.assert_allclose(truth.get_ydata(), y[:, d])
        np.testing.assert_allclose(observed.get_xdata(), t[:40])
        np.testing.assert_allclose(observed.get_ydata(), y[:40, d])
        np.testing.assert_allclose(mean.get_xdata(), pred.times)
        np.testing.assert_allclose(mean.get_ydata(), pred.mean[:, d])
        assert mean.get_label() == f"prediction ({pred.task})"
        lower, upper = _band(ax.collections[0], pred.times)
        np.testing.assert_allclose(lower, pred.mean[:, d] - 2 * pred.std[:, d])
        np.testing.assert_allclose(upper, pred.mean[:, d] + 2 * pred.std[:, d])
        np.testing.assert_allclose(end.get_xdata(), [pred.end_time, pred.end_time])
    rec = pred.recognition
    title = fig.axes[0].get_title()
    for task, p in zip(rec.tasks, rec.posterior, strict=True):
        assert f"{task} {p:.2f}" in title


def _rows():
    rows = []
    for method, base in (("bayes", 60.0), ("2017", 40.0)):
        for obs in (0.5, 0.2, 0.3):  # out of order on purpose
            rows.append(
                {"dataset": "heights", "method": method, "protocol": "fraction",
                 "observed": obs, "recognition_pct": base + 10 * obs,
                 "rmse_mm": 30 - 10 * obs, "duration_err_pct": 5 + obs}
            )  # fmt: skip
    rows.append(dict(rows[0], dataset="FLT", recognition_pct=99.0))
    rows.append(dict(rows[0], protocol="window", observed=0.8))
    return rows


def test_accuracy_draws_one_sorted_curve_per_method_from_the_chosen_rows_only():
    """Rows of other datasets and protocols are left out; each method's points are sorted by
    the observed part, in the recognition, duration-error and RMSE panels."""
    fig = plotting.plot_accuracy(_rows(), "heights")
    keys = ("recognition_pct", "duration_err_pct", "rmse_mm")
    for ax, key in zip(fig.axes, keys, strict=True):
        curves = {ln.get_label(): ln for ln in ax.get_lines()}
        assert sorted(curves) == ["2017", "bayes"]
        for method, base in (("bayes", 60.0), ("2017", 40.0)):
            x = [0.2, 0.3, 0.5]
            want = {
                "recognition_pct": [base + 10 * o for o in x],
                "duration_err_pct": [5 + o for o in x],
                "rmse_mm": [30 - 10 * o for o in x],
            }[key]
            np.testing.assert_allclose(curves[method].get_xdata(), x)
            np.testing.assert_allclose(curves[method].get_ydata(), want)
        assert ax.get_xlabel() == "observed fraction"
    window = plotting.plot_accuracy(_rows(), "heights", "window")
    assert window.axes[0].get_xlabel() == "observed window (s)"
    np.testing.assert_allclose(window.axes[0].get_lines()[0].get_xdata(), [0.8])


def test_accuracy_refuses_an_unknown_protocol_or_dataset():
    with pytest.raises(ValueError, match="protocol must be 'fraction' or 'window', got 'time'"):
        plotting.plot_accuracy(_rows(), "heights", "time")
    with pytest.raises(ValueError, match=r"no row has dataset 'sorting'.*\('FLT', 'fraction'\)"):
        plotting.plot_accuracy(_rows(), "sorting")
    with pytest.raises(ValueError, match="no row has dataset 'FLT' and protocol 'window'"):
        plotting.plot_accuracy(_rows(), "FLT", "window")


def test_dimensions_and_axes_that_do_not_fit_are_refused(fitted):
    demos, times, model, t, y = fitted
    pred = model.predict(t[:40], y[:40])
    with pytest.raises(ValueError, match=r"dims must be indices in \[0, 3\) of the ProMP 'a'"):
        plotting.plot_prior(model.promps_, dims=(0, 3))
    with pytest.raises(ValueError, match=r"in \[0, 3\) of the prediction, got \[-1\]"):
        plotting.plot_prediction(pred, t[:40], y[:40], dims=(-1,))
    with pytest.raises(ValueError, match=r"of the demonstration 'a'\[0\], got \[5\]"):
        plotting.plot_demonstrations(demos, times, dims=(5,))
    with pytest.raises(ValueError, match=r"got \[\]"):
        plotting.plot_prior(model.promps_, dims=())
    _, two = plt.subplots(2, 1)
    with pytest.raises(ValueError, match="expected 3 axes .* got 2"):
        plotting.plot_prior(model.promps_, axes=two)
    fig = plotting.plot_prior(model.promps_, dims=(0, 1), axes=two)
    assert fig is two[0].figure and all(ax.has_data() for ax in two)
