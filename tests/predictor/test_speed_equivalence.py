"""The shortened prediction path equals the ProMP.condition reference (issue 4, speed).

``IntentionModel._predict_task`` conditions with the information-form block update directly
(no validation, no Cholesky factor of the posterior) and evaluates the trajectory and the goal
in one call. The prediction must equal the one built from ``ProMP.condition`` and separate
``mean_trajectory`` / ``cov_trajectory`` calls.
"""

import numpy as np
import pytest
from synthetic_reaches import dataset, reach

from predictor.promp import phases_from_times
from predictor.recognition import IntentionModel


def _reference(model, task, t, y, dims, n_points=50):
    """Prediction of ``task`` through ProMP.condition, as before the speed change."""
    tt, yy, obs_dims, _ = model._prepare(t, y, dims)
    est = model.recognise(t, y, dims).durations[task]
    pm = model.promps_[task]
    dur = est.duration_mean
    z_obs = np.minimum(phases_from_times(tt, dur, est.onset), 1.0)
    post = pm.condition(z_obs, yy, dims=obs_dims, noise=model._noise(task))
    dwell = model.end_dwell_ratio_.get(task, 0.0) * dur if model.arrival_threshold else 0.0
    t_end = max(est.onset + dur + dwell, tt[-1])
    z = np.minimum(phases_from_times(np.linspace(tt[-1], t_end, n_points), dur, est.onset), 1.0)
    return model._unshift(
        task,
        post.mean_trajectory(z),
        post.cov_trajectory(z),
        post.mean_trajectory([1.0])[0],
        post.cov_trajectory([1.0])[0],
        y,
        obs_dims,
    )


@pytest.mark.parametrize(
    "kwargs",
    [
        {},
        {"duration_method": "ml"},
        {"onset_threshold": None},
        {"relative_to_start": False, "arrival_threshold": 0.01},
        {"noise": None, "noise_inflation": 3.0},
    ],
)
def test_prediction_equals_condition_reference(kwargs):
    rng = np.random.default_rng(4)
    demos, times = dataset(rng)
    model = IntentionModel(**{"n_basis": 8, "noise": 1e-5, **kwargs}).fit(demos, times)
    for n_obs, dims in ((3, None), (40, None), (90, None), (60, [0, 2])):
        t, y = reach([0.1, 0.0, 0.15], 0.85, 0.2, rng=rng)
        t, y = t[:n_obs] + 0.5, y[:n_obs]
        if dims is not None:
            y = y[:, dims]
        for task in model.tasks_:
            pred = model.predict(t, y, dims=dims, task=task)
            mean, cov, goal, goal_cov = _reference(model, task, t, y, dims)
            scale = np.abs(cov).max()
            np.testing.assert_allclose(pred.mean, mean, rtol=1e-10, atol=1e-14)
            np.testing.assert_allclose(pred.cov, cov, rtol=1e-10, atol=1e-10 * scale)
            np.testing.assert_allclose(pred.goal_mean, goal, rtol=1e-10, atol=1e-14)
            np.testing.assert_allclose(
                pred.goal_cov, goal_cov, rtol=1e-10, atol=1e-10 * np.abs(goal_cov).max()
            )
