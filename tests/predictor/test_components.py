"""Speed components per task (``IntentionModel(n_components=...)``)."""

import json

import numpy as np
import pytest
from synthetic_reaches import GOALS, reach

from predictor.online import IntentionPredictor
from predictor.recognition import IntentionModel, logsumexp
from predictor.serialization import load_model, save_model

CFG = dict(n_basis=8, noise=1e-5, n_durations=40)


def two_speed_dataset(rng, n_per_speed=6):
    """Per task, ``n_per_speed`` fast (about 0.5 s) and slow (about 1.2 s) reaches."""
    demos, times, speed = {}, {}, {}
    for k, g in GOALS.items():
        demos[k], times[k], speed[k] = [], [], []
        for fast in [True] * n_per_speed + [False] * n_per_speed:
            dur = (0.5 if fast else 1.2) * np.exp(0.05 * rng.standard_normal())
            goal = np.asarray(g) * (1 + 0.05 * rng.standard_normal(3))
            t, y = reach(goal, dur, 0.2 * (1 + 0.2 * rng.standard_normal()), rng=rng)
            demos[k].append(y)
            times[k].append(t)
            speed[k].append("fast" if fast else "slow")
    return demos, times, speed


@pytest.fixture(scope="module")
def data():
    return two_speed_dataset(np.random.default_rng(3))


def test_one_component_when_too_few_demos(data):
    demos, times, _ = data
    one = IntentionModel(**CFG).fit(demos, times)
    few = IntentionModel(**CFG, n_components=3, min_component_demos=7).fit(demos, times)
    assert few.components_ == few.tasks_ == one.tasks_
    t, y = reach(GOALS["a"], 0.9, onset=0.2, rng=np.random.default_rng(0))
    a, b = one.predict(t[:50], y[:50]), few.predict(t[:50], y[:50])
    np.testing.assert_array_equal(a.recognition.posterior, b.recognition.posterior)
    np.testing.assert_array_equal(a.mean, b.mean)


def test_mixture_evidence_equals_explicit_components(data):
    """A task's evidence is log sum_c pi_c p(y | c) over models fitted on each group alone."""
    demos, times, speed = data
    model = IntentionModel(**CFG, n_components=2, min_component_demos=5).fit(demos, times)
    assert len(model.components_) == 6
    # the same groups by hand: the quantile split of the log lengths is the speed split here
    lab = {}
    for k in demos:
        for y, t, s in zip(demos[k], times[k], speed[k], strict=True):
            name = f"{k}|{0 if s == 'fast' else 1}"
            lab.setdefault(name, ([], []))
            lab[name][0].append(y)
            lab[name][1].append(t)
    explicit = IntentionModel(**CFG).fit({n: v[0] for n, v in lab.items()},
                                         {n: v[1] for n, v in lab.items()})  # fmt: skip
    # the grid must be the same for the comparison: both are built from all durations
    np.testing.assert_allclose(explicit.grid_, model.grid_)
    rng = np.random.default_rng(1)
    for goal, dur, n in ((GOALS["b"], 0.5, 40), (GOALS["c"], 1.2, 70), (GOALS["a"], 0.8, 30)):
        t, y = reach(goal, dur, onset=0.2, rng=rng)
        rec = model.recognise(t[:n], y[:n])
        ex = explicit.recognise(t[:n], y[:n])
        ev = dict(zip(ex.tasks, ex.log_evidence, strict=True))
        for i, task in enumerate(model.tasks_):
            units = [u for u in model.components_ if model.component_task_[u] == task]
            want = logsumexp(np.array([ev[u] + model.component_log_weight_[u] for u in units]))
            np.testing.assert_allclose(rec.log_evidence[i], want, rtol=1e-10)
            best = max(units, key=lambda u: ev[u])
            assert rec.component(task) == best
            dm = rec.durations[task].duration_mean
            np.testing.assert_allclose(dm, ex.durations[best].duration_mean, rtol=1e-10)
        # the prediction follows the task's most probable component
        pred = model.predict(t[:n], y[:n])
        ref = explicit.predict(t[:n], y[:n], task=rec.component(pred.task))
        assert pred.task == rec.map_task
        np.testing.assert_allclose(pred.mean, ref.mean, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(pred.goal_mean, ref.goal_mean, rtol=1e-9, atol=1e-12)


def test_components_shares_and_speed_split(data):
    demos, times, _ = data
    model = IntentionModel(**CFG, n_components=2, min_component_demos=5).fit(demos, times)
    for task in model.tasks_:
        fast, slow = model.promps_[f"{task}|0"], model.promps_[f"{task}|1"]
        assert fast.durations_.max() < slow.durations_.min()
        np.testing.assert_allclose(model.component_log_weight_[f"{task}|0"], np.log(0.5))
    # a slow reach is explained by the slow component, a fast one by the fast component
    rng = np.random.default_rng(2)
    for dur, comp in ((0.5, "0"), (1.2, "1")):
        t, y = reach(GOALS["c"], dur, onset=0.2, rng=rng)
        n = int(np.searchsorted(t, 0.2 + 0.6 * dur))
        rec = model.recognise(t[:n], y[:n])
        assert rec.map_task == "c"
        assert rec.component("c") == f"c|{comp}"


def test_online_equals_batch_with_components(data):
    demos, times, _ = data
    model = IntentionModel(**CFG, n_components=2, min_component_demos=5).fit(demos, times)
    t, y = reach(GOALS["b"], 1.0, onset=0.2, rng=np.random.default_rng(4))
    online = IntentionPredictor(model)
    for tk, yk in zip(t[:60], y[:60], strict=True):
        state = online.update(tk, yk)
    batch = model.recognise(t[:60], y[:60])
    np.testing.assert_allclose(state.recognition.posterior, batch.posterior, atol=1e-9)
    assert state.recognition.components == batch.components
    a, b = online.predict(), model.predict(t[:60], y[:60])
    np.testing.assert_allclose(a.mean, b.mean, atol=1e-9)


def test_round_trip_with_components_and_version_1(tmp_path, data):
    demos, times, _ = data
    model = IntentionModel(**CFG, n_components=2, min_component_demos=5).fit(demos, times)
    loaded = load_model(save_model(model, tmp_path / "m.npz"))
    assert loaded.components_ == model.components_
    assert loaded.end_dwell_ratio_ == model.end_dwell_ratio_
    t, y = reach(GOALS["a"], 1.1, onset=0.2, rng=np.random.default_rng(5))
    a, b = model.predict(t[:70], y[:70]), loaded.predict(t[:70], y[:70])
    np.testing.assert_allclose(a.recognition.posterior, b.recognition.posterior)
    np.testing.assert_allclose(a.mean, b.mean)
    # a version 1 file (no components: one unit per task) still loads
    one = IntentionModel(**CFG).fit(demos, times)
    raw = dict(np.load(save_model(one, tmp_path / "one.npz"), allow_pickle=False))
    meta = json.loads(str(raw.pop("meta")))
    for key in ("components", "component_tasks", "component_log_weights"):
        meta.pop(key)
    meta["params"].pop("n_components")
    meta["params"].pop("min_component_demos")
    meta["version"] = 1
    raw = {k: v for k, v in raw.items() if not k.endswith(("/start_mean", "/start_cov"))}
    np.savez(tmp_path / "v1.npz", meta=np.array(json.dumps(meta)), **raw)
    old = load_model(tmp_path / "v1.npz")
    assert old.components_ == one.tasks_
    np.testing.assert_array_equal(
        old.predict(t[:70], y[:70]).mean, one.predict(t[:70], y[:70]).mean
    )


@pytest.mark.parametrize(
    "kwargs, match",
    [({"n_components": 0}, "n_components must be an integer >= 1, got 0"),
     ({"n_components": 1.5}, "n_components must be an integer >= 1, got 1.5"),
     ({"min_component_demos": 1}, "min_component_demos must be an integer >= 2, got 1")],
)  # fmt: skip
def test_bad_component_settings(data, kwargs, match):
    demos, times, _ = data
    with pytest.raises(ValueError, match=match):
        IntentionModel(**CFG, **kwargs).fit(demos, times)


def test_adaptive_grid_with_components(data):
    demos, times, _ = data
    model = IntentionModel(**CFG, n_components=2, min_component_demos=5).fit(demos, times)
    t, y = reach(GOALS["c"], 0.9, onset=0.2, rng=np.random.default_rng(6))
    for n in (30, 50, 80):
        a = model.recognise(t[:n], y[:n])
        model.grid_search = "adaptive"
        b = model.recognise(t[:n], y[:n])
        del model.grid_search  # back to the class default
        assert a.components == b.components
        np.testing.assert_allclose(a.posterior, b.posterior, atol=1e-6)


def test_component_names_must_not_clash_with_tasks(data):
    demos, times, _ = data
    demos, times = dict(demos), dict(times)
    demos["a|0"], times["a|0"] = demos["b"], times["b"]
    with pytest.raises(ValueError, match="clash with task names"):
        IntentionModel(**CFG, n_components=2, min_component_demos=5).fit(demos, times)


def test_tied_lengths_still_give_full_components():
    """Recordings of one length (resampled data) are split into equal parts."""
    rng = np.random.default_rng(7)
    demos, times = {}, {}
    for k, g in GOALS.items():
        demos[k], times[k] = [], []
        for _ in range(12):
            t = np.linspace(0.0, 1.5, 151)  # every recording lasts 1.5 s
            dur = np.exp(rng.normal(np.log(0.9), 0.2))
            _, y = reach(np.asarray(g) * (1 + 0.05 * rng.standard_normal(3)), dur, 0.2, rng=rng)
            y = np.vstack([y, np.repeat(y[-1:], 151, axis=0)])[:151]
            demos[k].append(y)
            times[k].append(t)
    model = IntentionModel(**CFG, n_components=3, min_component_demos=4).fit(demos, times)
    for task in model.tasks_:
        units = [u for u in model.components_ if model.component_task_[u] == task]
        assert len(units) == 3
        assert [model.promps_[u].n_demos_ for u in units] == [4, 4, 4]
