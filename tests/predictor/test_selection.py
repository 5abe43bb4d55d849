"""Inner cross-validation picks the configuration that fits the data (issue 4, item 12)."""

import numpy as np
import pytest
from synthetic_reaches import GOALS, dataset, reach

from predictor.promp import NotFittedError
from predictor.selection import SelectedModel, cross_validate


def test_selection_prefers_the_working_configuration():
    rng = np.random.default_rng(0)
    demos, times = dataset(rng, n=6)
    good = dict(n_basis=10, noise=1e-6)
    crippled = dict(n_basis=2, noise=1.0)  # negative control: a model that cannot recognise
    rec_good, _, logp_good = cross_validate(good, demos, times, n_folds=3, with_rmse=False)
    rec_bad, _, logp_bad = cross_validate(crippled, demos, times, n_folds=3, with_rmse=False)
    assert rec_good > rec_bad and logp_good > logp_bad
    sel = SelectedModel([crippled, good], n_folds=3).fit(demos, times)
    assert sel.best_params_ == good
    t, y = reach(GOALS["c"], 0.8, onset=0.2, rng=rng)
    assert sel.predict(t[:40], y[:40]).task == "c"
    with pytest.raises(NotFittedError):
        SelectedModel([good]).predict(t, y)
    with pytest.raises(ValueError, match="at least one"):
        SelectedModel([]).fit(demos, times)


def test_resample_span_spreads_points_over_the_span():
    from predictor.selection import resample_span

    t = np.array([2.0, 2.1, 2.5, 3.0])  # uneven sampling
    y = np.c_[t - 2.0, 3.0 * (t - 2.0)]
    out = resample_span(t, y, n=5)
    u = np.linspace(0.0, 1.0, 5)
    np.testing.assert_allclose(out, np.c_[u, 3 * u], atol=1e-12)  # linear: exact
    # one sample (or no span): its value repeated
    np.testing.assert_array_equal(resample_span(t[:1], y[:1], n=3), np.repeat(y[:1], 3, axis=0))
