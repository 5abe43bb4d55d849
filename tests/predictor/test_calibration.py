"""Posterior temperature: limits, the recognised task kept, the fit, the online commit rule."""

import numpy as np
import pytest
from scipy.special import softmax
from synthetic_reaches import GOALS, dataset, reach

from predictor.calibration import fit_temperature, tempered_log_score, tempered_posterior
from predictor.online import UNDECIDED, IntentionPredictor
from predictor.recognition import IntentionModel

#: two targets 1 cm apart (with 5 % goal scatter between demonstrations): confusable early
NEAR = {"a": [0.1, 0.0, 0.15], "b": [0.1, 0.01, 0.15]}


def near_dataset(rng, n=8):
    demos, times = {}, {}
    for k, g in NEAR.items():
        demos[k], times[k] = [], []
        for _ in range(n):
            goal = np.asarray(g) * (1 + 0.05 * rng.standard_normal(3))
            t, y = reach(goal, np.exp(rng.normal(np.log(0.8), 0.2)), 0.2, rng=rng)
            demos[k].append(y)
            times[k].append(t)
    return demos, times


@pytest.fixture(scope="module")
def near():
    return near_dataset(np.random.default_rng(3))


def test_temperature_one_is_the_model_posterior():
    demos, times = dataset(np.random.default_rng(0))
    model = IntentionModel(n_basis=8, noise=1e-6).fit(demos, times)
    t, y = reach(GOALS["b"], 0.8, onset=0.2, rng=np.random.default_rng(1))
    rec = model.recognise(t[:40], y[:40])
    np.testing.assert_allclose(tempered_posterior(rec.log_evidence, 1.0), rec.posterior, atol=1e-15)
    np.testing.assert_allclose(
        tempered_posterior(rec.log_evidence, 0.3), softmax(0.3 * rec.log_evidence), rtol=1e-12
    )


def test_limits_and_the_map_task_kept():
    ev = np.array([[-1000.0, -1003.0, -1010.0], [-5.0, 2.0, 1.0]])
    for beta in (1e-3, 0.1, 1.0, 10.0):
        post = tempered_posterior(ev, beta)
        np.testing.assert_allclose(post.sum(axis=1), 1.0)
        assert (post.argmax(axis=1) == ev.argmax(axis=1)).all()
    np.testing.assert_allclose(tempered_posterior(ev, 1e-9), 1 / 3, atol=1e-6)  # uniform
    np.testing.assert_allclose(tempered_posterior(ev, 1e3), np.eye(3)[[0, 1]], atol=1e-12)


def test_the_fitted_temperature_maximises_the_inner_log_score(near):
    from predictor.selection import inner_posteriors

    demos, times = near
    params = dict(n_basis=8, noise=1e-8)
    beta = fit_temperature(params, demos, times, n_folds=4)
    ev, truth = inner_posteriors(
        [params], demos, times, 4, (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9), (),
        log_evidence=True,
    )  # fmt: skip
    best = tempered_log_score(ev[:, 0], truth, beta)
    for b in np.geomspace(1e-3, 10, 41):
        assert best >= tempered_log_score(ev[:, 0], truth, b) - 1e-6
    # a noise 200x below the data's makes the posterior over-confident: beta well below 1
    assert beta < 0.2
    assert best > tempered_log_score(ev[:, 0], truth, 1.0)
    assert fit_temperature(params, demos, times, n_folds=4) == beta  # seeded folds


def test_temperature_makes_the_commit_rule_wait(near):
    demos, times = near
    model = IntentionModel(n_basis=8, noise=1e-8).fit(demos, times)
    t, y = reach(NEAR["b"], 0.8, onset=0.2, rng=np.random.default_rng(7))
    runs = {}
    for beta in (1.0, 0.01):
        online = IntentionPredictor(model, threshold=0.9, temperature=beta)
        states = [online.update(tk, yk) for tk, yk in zip(t, y, strict=True)]
        runs[beta] = states
        for s in states:
            np.testing.assert_allclose(
                s.confidence, tempered_posterior(s.recognition.log_evidence, beta).max()
            )
    plain = IntentionPredictor(model, threshold=0.9)
    assert [plain.update(tk, yk).decision for tk, yk in zip(t, y, strict=True)] == [
        s.decision for s in runs[1.0]
    ]
    # same recognitions, a softer confidence: committed later (seeded: sample 54 against 34,
    # after the MAP task has flipped to 'a' and back). A commit rule that ignored the
    # temperature would commit at the same sample.
    first = {
        b: next((i for i, s in enumerate(st) if s.decision != UNDECIDED), len(st))
        for b, st in runs.items()
    }
    assert first[1.0] < first[0.01] < len(t)
    assert runs[0.01][first[0.01] - 1].confidence < 0.9 <= runs[0.01][first[0.01]].confidence
    assert runs[0.01][-1].decision == "b"
    assert all(
        a.recognition.map_task == b.recognition.map_task
        for a, b in zip(runs[1.0], runs[0.01], strict=True)
    )


@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan, np.inf])
def test_bad_temperature(bad):
    with pytest.raises(ValueError, match="temperature must be a finite positive number"):
        tempered_posterior(np.zeros(3), bad)
    demos, times = dataset(np.random.default_rng(0), n=3)
    model = IntentionModel(n_basis=6, noise=1e-6).fit(demos, times)
    with pytest.raises(ValueError, match="temperature"):
        IntentionPredictor(model, temperature=bad)


def test_fit_temperature_bad_input(near):
    demos, times = near
    with pytest.raises(ValueError, match="bounds must satisfy"):
        fit_temperature(dict(n_basis=6), demos, times, bounds=(1.0, 0.5))
    two = {k: v[:2] for k, v in demos.items()}
    two_t = {k: v[:2] for k, v in times.items()}
    with pytest.raises(ValueError, match="no held-out block to score"):
        fit_temperature(dict(n_basis=6), two, two_t, n_folds=2)
