"""What the plots draw, read back from the axes: the data, the ±2σ bands, the labels, legends and
titles that tell what is drawn, the defaults (x, y, z panels, 0.01 s steps), array-like inputs
(issue 4, item 11), and the refusal of dimensions, axes and rows that do not fit. The second
half came from a mutation audit of ``predictor.plotting``."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from synthetic_reaches import GOALS, dataset, reach

from predictor import plotting
from predictor.basis import RBFBasis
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


def _legend(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def test_basis_is_drawn_over_the_phase_into_the_given_axes():
    """``plot_basis`` draws each normalised basis function over the phase z in [0, 1], into the
    given Axes (whose figure it returns), with the phase and phi_i(z) labels and the number of
    basis functions in the title."""
    basis = RBFBasis(n_basis=5)
    fig0, ax = plt.subplots()
    fig = plotting.plot_basis(basis, ax=ax, n_points=11)
    assert fig is fig0 and fig.axes == [ax]
    z = np.linspace(0.0, 1.0, 11)
    lines = ax.get_lines()
    assert len(lines) == 5
    for i, ln in enumerate(lines):
        np.testing.assert_allclose(ln.get_xdata(), z)
        np.testing.assert_allclose(ln.get_ydata(), basis(z)[:, i])
    assert ax.get_xlabel() == "phase z" and ax.get_ylabel() == "phi_i(z)"
    assert "5 normalised" in ax.get_title()
    # a new figure has a single panel
    assert len(plotting.plot_basis(basis).axes) == 1


def test_demonstrations_default_to_x_y_z_at_100_hz_and_name_every_dimension(fitted):
    """The demonstrations are array-like (lists are accepted); by default the x, y and z panels
    are drawn; a demonstration is drawn against its own ``times`` from its first stamp or,
    without ``times``, against its sample index times 0.01 s; the time axis is labelled in
    seconds, and a dimension beyond z without a name is "dim <d>"."""
    demos, _, _, _, _ = fitted
    y = np.asarray(demos["a"][0])
    fig = plotting.plot_demonstrations({"a": [y.tolist()]})
    assert [ax.get_ylabel() for ax in fig.axes] == ["x", "y", "z"]
    for d, ax in enumerate(fig.axes):
        (ln,) = ax.get_lines()
        np.testing.assert_allclose(ln.get_xdata(), np.arange(len(y)) * 0.01)
        np.testing.assert_allclose(ln.get_ydata(), y[:, d])
    assert fig.axes[-1].get_xlabel() == "time (s)"
    at_50_hz = plotting.plot_demonstrations({"a": [y]}, {"a": [1.0 + 0.02 * np.arange(len(y))]})
    np.testing.assert_allclose(
        at_50_hz.axes[0].get_lines()[0].get_xdata(), 0.02 * np.arange(len(y))
    )
    four = {"a": [np.column_stack([y, y[:, 0]])]}
    fig = plotting.plot_demonstrations(four, dims=(0, 3))
    assert [ax.get_ylabel() for ax in fig.axes] == ["x", "dim 3"]


def test_prior_legend_names_each_task(fitted):
    """Each task's prior mean is named in the legend of the first panel."""
    _, _, model, _, _ = fitted
    fig = plotting.plot_prior(model.promps_)
    assert _legend(fig.axes[0]) == list(model.promps_)


def test_prediction_without_truth_from_lists_with_its_labels(fitted):
    """The ground truth is optional and the observations are array-like (lists are accepted):
    without truth the panel holds the observations, the prediction and its end only. Each panel
    names its dimension (by default x, y and z are drawn), the legend tells the curves apart,
    the time axis is in seconds."""
    _, _, model, t, y = fitted
    pred = model.predict(t[:40], y[:40])
    fig = plotting.plot_prediction(pred, t[:40].tolist(), y[:40].tolist(), dims=(1,))
    (ax,) = fig.axes
    observed, mean, end = ax.get_lines()
    np.testing.assert_allclose(observed.get_xdata(), t[:40])
    np.testing.assert_allclose(observed.get_ydata(), y[:40, 1])
    np.testing.assert_allclose(mean.get_ydata(), pred.mean[:, 1])
    np.testing.assert_allclose(end.get_xdata(), [pred.end_time, pred.end_time])
    assert ax.get_ylabel() == "y" and ax.get_xlabel() == "time (s)"
    assert _legend(ax) == ["observed", f"prediction ({pred.task})"]
    fig = plotting.plot_prediction(pred, t[:40], y[:40], t, y)  # by default x, y and z
    assert [ax.get_ylabel() for ax in fig.axes] == ["x", "y", "z"]
    for d, ax in enumerate(fig.axes):
        np.testing.assert_allclose(ax.get_lines()[2].get_ydata(), pred.mean[:, d])
    assert fig.axes[-1].get_xlabel() == "time (s)"  # under the bottom panel
    assert _legend(fig.axes[0]) == ["truth", "observed", f"prediction ({pred.task})"]


def test_accuracy_panels_are_labelled_with_a_legend_and_the_dataset_in_the_title():
    """The three panels are labelled recognition, duration error and RMSE; the methods are in
    the legend; the title names the dataset and the protocol."""
    rows = [
        {"dataset": "FLT", "method": m, "protocol": "window", "observed": o,
         "recognition_pct": 50.0, "rmse_mm": 30.0, "duration_err_pct": 20.0}
        for m in ("bayes", "2017") for o in (0.2, 0.4)
    ]  # fmt: skip
    fig = plotting.plot_accuracy(rows, "FLT", "window")
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["recognition (%)", "duration error (%)", "remainder RMSE (mm)"]
    assert _legend(fig.axes[0]) == ["2017", "bayes"]
    assert fig.get_suptitle() == "FLT: leave-one-out, window protocol"


def _shown(artist):
    """Whether a line or a band can be seen: visible, not fully transparent, and a line has a
    positive width (or markers of a positive size)."""
    alpha = artist.get_alpha()
    if not artist.get_visible() or (alpha is not None and alpha <= 0):
        return False
    if isinstance(artist, matplotlib.lines.Line2D):
        line = artist.get_linewidth() > 0 and artist.get_linestyle() not in ("None", "")
        dots = artist.get_marker() not in ("None", "", None) and artist.get_markersize() > 0
        return line or dots
    return all(rgba[3] > 0 for rgba in artist.get_facecolor())


def test_every_curve_and_band_is_drawn_visibly(fitted):
    """The demonstrations, the means with their ±2σ bands, the observations, the truth and the
    predicted end are drawn so that they can be seen (no zero width or transparency)."""
    demos, times, model, t, y = fitted
    pred = model.predict(t[:40], y[:40])
    figs = [
        plotting.plot_demonstrations(demos, times),
        plotting.plot_prior(model.promps_),
        plotting.plot_prediction(pred, t[:40], y[:40], t, y),
    ]
    for fig in figs:
        for ax in fig.axes:
            assert ax.get_lines() and all(_shown(ln) for ln in ax.get_lines())
            assert all(_shown(band) for band in ax.collections)
    assert all(len(ax.collections) == 1 for ax in figs[2].axes)


def test_a_refused_plot_leaves_no_figure_open(fitted):
    """The refusals come before a figure is made, so none is left open in pyplot."""
    demos, times, model, t, y = fitted
    pred = model.predict(t[:40], y[:40])
    before = plt.get_fignums()
    for call in (
        lambda: plotting.plot_demonstrations(demos, times, dims=(5,)),
        lambda: plotting.plot_prior(model.promps_, dims=(3,)),
        lambda: plotting.plot_prediction(pred, t[:40], y[:40], dims=(3,)),
        lambda: plotting.plot_accuracy([], "heights"),
    ):
        with pytest.raises(ValueError):
            call()
        assert plt.get_fignums() == before
