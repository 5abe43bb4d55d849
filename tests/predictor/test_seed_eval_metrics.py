"""scripts/seed_eval.py: its scores, protocols and rows recomputed from their definitions.

The leave-one-out loop is run with a stand-in model whose predictions have known errors, so
that every number of a row can be recomputed by hand (a mutation audit of the script).
"""

import importlib.util
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from synthetic_reaches import GOALS, reach

_SPEC = importlib.util.spec_from_file_location(
    "seed_eval_metrics", Path(__file__).resolve().parents[2] / "scripts" / "seed_eval.py"
)
seed_eval = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(seed_eval)

U = np.linspace(0.0, 1.0, 50)  # the 50 resampling points of the remainder


def line_record(t0=2.0, n=21, dt=0.25):
    """A straight movement with time stamps exact in binary, starting at ``t0``."""
    t = t0 + dt * np.arange(n)
    pos = np.c_[np.linspace(0.0, 0.2, n), np.linspace(0.1, -0.1, n), np.zeros(n)]
    return SimpleNamespace(time=t, position=pos)


def prediction(times, mean, end_time, task="a"):
    return SimpleNamespace(times=times, mean=mean, end_time=end_time, task=task)


def test_score_is_the_rmse_of_the_resampled_remainder_in_mm():
    """A prediction drifting linearly to 3-4-0 mm off: RMSE 5 mm x rms(u), end point 5 mm."""
    rec = line_record()
    n_obs = 6
    rest_t, rest_y = rec.time[n_obs - 1 :], rec.position[n_obs - 1 :]
    ramp = np.linspace(0.0, 1.0, rest_t.size)[:, None] * np.array([0.003, 0.004, 0.0])
    # extra predicted dimensions (e.g. a wrench) are not scored
    mean = np.c_[rest_y + ramp, np.ones((rest_t.size, 6))]
    rmse, endpoint, dur = seed_eval.score(
        prediction(rest_t, mean, rec.time[-1]), rec.time, rec.position, n_obs
    )
    assert rmse == pytest.approx(5.0 * np.sqrt(np.mean(U**2)))
    assert endpoint == pytest.approx(5.0)
    assert dur == pytest.approx(0.0)


def test_score_starts_the_truth_at_the_last_observed_sample():
    """The exact remainder from the last observed sample on scores zero, whatever its span."""
    rec = line_record()
    for n_obs in (2, 6, 15):
        rest_t, rest_y = rec.time[n_obs - 1 :], rec.position[n_obs - 1 :]
        # the same path on another (wrong) time axis: resampled over its own span, no error
        pred = prediction(rest_t[0] + 1.7 * (rest_t - rest_t[0]), rest_y, rec.time[-1])
        rmse, endpoint, _ = seed_eval.score(pred, rec.time, rec.position, n_obs)
        assert rmse == pytest.approx(0.0, abs=1e-9) and endpoint == pytest.approx(0.0, abs=1e-9)
    # the truth starting one sample later or earlier is not the same path
    n_obs = 6
    shifted = prediction(rec.time[n_obs:], rec.position[n_obs:], rec.time[-1])
    assert seed_eval.score(shifted, rec.time, rec.position, n_obs)[0] > 1.0


def test_duration_error_is_a_percentage_of_the_true_duration():
    """Ending 0.5 s late or early on a 5 s recording (starting at t = 2 s) is 10 %."""
    rec = line_record()  # 2 s .. 7 s
    n_obs = 6
    rest_t, rest_y = rec.time[n_obs - 1 :], rec.position[n_obs - 1 :]
    for end, want in ((7.5, 10.0), (6.5, 10.0), (7.0 + 2.5, 50.0)):
        _, _, dur = seed_eval.score(prediction(rest_t, rest_y, end), rec.time, rec.position, 6)
        assert dur == pytest.approx(want)


def test_n_observed_by_fraction_and_by_window():
    """A fraction rounds to the nearest sample count; a window counts samples up to it."""
    rec = line_record(t0=3.0, n=21, dt=0.25)  # 21 samples, 3 s .. 8 s
    assert seed_eval.n_observed(rec, "fraction", 0.3) == 6  # round(6.3)
    assert seed_eval.n_observed(rec, "fraction", 0.33) == 7  # round(6.93), not truncated
    assert seed_eval.n_observed(rec, "fraction", 0.01) == 2  # at least two samples
    # a window of exactly 1 s after the first sample includes the sample at 1 s: 0..1 s
    assert seed_eval.n_observed(rec, "window", 1.0) == 5
    assert seed_eval.n_observed(rec, "window", 1.1) == 5
    assert seed_eval.n_observed(rec, "window", 0.1) == 2


def test_n_observed_refuses_blocks_covering_the_whole_movement():
    """Only blocks that leave at least two unseen samples are predictions."""
    rec = line_record(n=21)
    assert seed_eval.n_observed(rec, "fraction", 19 / 21) == 19  # two samples left
    assert seed_eval.n_observed(rec, "fraction", 20 / 21) is None  # one left
    assert seed_eval.n_observed(rec, "fraction", 1.0) is None
    assert seed_eval.n_observed(rec, "window", 4.5) == 19  # 0 .. 4.5 s: 19 samples
    assert seed_eval.n_observed(rec, "window", 4.75) is None


def test_protocols_list_fractions_then_windows():
    """Every observed fraction, then every window, in the order given."""
    assert seed_eval.protocols([0.5, 0.2], [0.8, 0.3]) == [
        ("fraction", 0.5), ("fraction", 0.2), ("window", 0.8), ("window", 0.3),
    ]  # fmt: skip
    assert seed_eval.protocols([], []) == []


class _Rec:
    def __init__(self, tasks):
        self.map_task = tasks


def test_predict_scores_the_mixture_only_when_asked_and_available():
    """The mixture's recognition is its MAP task; without predict_mixture, the MAP prediction."""
    calls = []

    class Model:
        def predict(self, t, y):
            calls.append("map")
            return SimpleNamespace(task="b")

        def predict_mixture(self, t, y):
            assert (len(t), np.shape(y)) == (2, (2, 1))  # times first, then samples
            calls.append("mixture")
            return SimpleNamespace(task="mixture", recognition=_Rec("c"))

    pred, task = seed_eval.predict(Model(), [0, 1], [[0], [1]], mixture=True)
    assert task == "c" and calls == ["mixture"]
    pred, task = seed_eval.predict(Model(), [0, 1], [[0], [1]], mixture=False)
    assert task == "b" and calls == ["mixture", "map"]

    class Baseline:
        def predict(self, t, y):
            return SimpleNamespace(task="a")

    assert seed_eval.predict(Baseline(), [0, 1], [[0], [1]], mixture=True)[1] == "a"


def recordings(n=3):
    """Three tasks of ``n`` reaches, all of different durations (exact time stamps)."""
    rng = np.random.default_rng(0)
    data = {}
    for j, (k, g) in enumerate(GOALS.items()):
        data[k] = []
        for i in range(n):
            t, y = reach(g, 0.5 + 0.125 * (3 * i + j), 0.25, dt=0.0625, rng=rng)
            w = rng.normal(size=(t.size, 6)) * (1 + np.arange(6))
            data[k].append(SimpleNamespace(time=t, position=y, wrench=w))
    return data


class Clock:
    """A stand-in ``time`` module: the stand-in model advances it by known amounts."""

    def __init__(self):
        self.now = 100.0

    def perf_counter(self):
        return self.now


class Oracle:
    """Knows the data: fitted on all recordings but one, it predicts that one's remainder.

    The prediction drifts linearly to ``offset`` (per test), ends ``late`` s after the true
    end, names ``label`` as the task, and lasts ``cost`` s on the clock.
    """

    log: list = []

    def __init__(self, data, clock, design):
        self.data, self.clock, self.design = data, clock, design
        self.noise = 1e-5

    def fit(self, demos, times):
        self.best_params_ = {"onset_threshold": None if len(Oracle.log) % 3 else 0.005}
        self.pool_weights_ = [len(Oracle.log) / 40, 1 - len(Oracle.log) / 40]
        left = []
        for k, recs in self.data.items():
            fitted = [id(y) for y in demos[k]]
            for i, r in enumerate(recs):
                ys = [y for y in demos[k] if len(y) == len(r.position)]
                seen = any(np.array_equal(y[:, :3], r.position) for y in ys)
                if not seen:
                    left.append((k, i))
            assert len(fitted) == len(times[k])
            for y, t in zip(demos[k], times[k], strict=True):
                assert len(y) == len(t)
        assert len(left) == 1, left  # leave-one-out: exactly the test recording is missing
        self.test = left[0]
        Oracle.log.append((self.test, demos, times, np.array(self.noise)))
        return self

    def predict(self, t, y):
        k, i = self.test
        rec = self.data[k][i]
        n = len(t)
        assert np.array_equal(t, rec.time[:n])
        Oracle.log.append(("obs", self.test, np.array(y)))
        offset, late, label, cost = self.design(k, i, n)
        rest_t, rest_y = rec.time[n - 1 :], rec.position[n - 1 :]
        ramp = np.linspace(0.0, 1.0, rest_t.size)[:, None] * np.asarray(offset)
        self.clock.now += cost
        return prediction(rest_t, rest_y + ramp, rec.time[-1] + late, label)


def run_oracle(monkeypatch, data, design, method="onset", observed=(0.5,), windows=(), **kw):
    clock = Clock()
    monkeypatch.setattr(seed_eval, "time", clock)
    monkeypatch.setattr(seed_eval, "make_model", lambda m: Oracle(data, clock, design))
    Oracle.log = []
    return seed_eval.evaluate("toy", data, [method], list(observed), list(windows), **kw)


def design(k, i, n):
    """Per test: an error of i mm (x only) at the end, 0.1 s late for task b, a wrong task for
    the last reach of task c, and (i + 1)^2 / 0.7 ms per prediction."""
    offset = (0.001211 * (i + 1) * (1 + (k == "a")), 0.0, 0.0)
    label = "a" if (k, i) == ("c", 2) else k
    return offset, 0.1 if k == "b" else 0.0, label, (i + 1) ** 2 / 700


def test_a_row_holds_the_means_and_medians_of_the_per_test_scores(monkeypatch):
    """Recognition, RMSE, end point, duration error and time per prediction, by hand."""
    data = recordings()
    (row,) = run_oracle(monkeypatch, data, design)
    rmse, end, dur, ms, right = [], [], [], [], []
    for k, recs in data.items():
        for i, r in enumerate(recs):
            offset, late, label, cost = design(k, i, 0)
            e = 1000 * np.linalg.norm(offset)
            rmse.append(e * np.sqrt(np.mean(U**2)))
            end.append(e)
            dur.append(100 * late / (r.time[-1] - r.time[0]))
            ms.append(1000 * cost)
            right.append(label == k)
    assert row["dataset"] == "toy" and row["method"] == "onset"
    assert row["protocol"] == "fraction" and row["observed"] == 0.5
    assert row["n_tests"] == 9 and row["n_skipped_too_long"] == 0
    assert row["recognition_pct"] == round(100 * np.mean(right), 2) == 88.89
    assert row["rmse_mm"] == round(np.mean(rmse), 2)
    assert row["rmse_median_mm"] == round(np.median(rmse), 2)
    assert row["endpoint_mm"] == round(np.mean(end), 2)
    assert row["endpoint_median_mm"] == round(np.median(end), 2)
    assert row["duration_err_pct"] == round(np.mean(dur), 2)
    assert row["ms_per_prediction"] == round(np.median(ms), 3) == 5.714
    assert row["prediction"] == "map"
    assert row["hyperparameters"] == seed_eval.HYPER_SOURCE
    assert np.mean(rmse) != np.median(rmse) and np.mean(end) != np.median(end)
    assert np.mean(ms) != np.median(ms)
    # the design's scores need their 2nd and 3rd decimals: a rounding to 2 decimals is seen
    for v in (np.mean(rmse), np.median(rmse), np.mean(end), np.median(end), np.mean(dur)):
        assert len({round(v, 1), round(v, 2), round(v, 3)}) == 3, v


def test_rows_per_protocol_and_the_observed_block_given_to_the_model(monkeypatch):
    """One row per method and protocol; the model sees the first n_observed samples only."""
    data = recordings()
    rows = run_oracle(monkeypatch, data, design, observed=(0.3, 0.6), windows=(0.5,))
    assert [(r["protocol"], r["observed"]) for r in rows] == [
        ("fraction", 0.3), ("fraction", 0.6), ("window", 0.5),
    ]  # fmt: skip
    seen = [(test, y.shape[0]) for tag, test, y in (e for e in Oracle.log if e[0] == "obs")]
    want = []
    for k, recs in data.items():
        for i, r in enumerate(recs):
            n = r.time.size
            want += [((k, i), int(round(0.3 * n))), ((k, i), int(round(0.6 * n)))]
            want.append(((k, i), int(np.sum(r.time - r.time[0] <= 0.5))))
    assert seen == want
    obs = [e for e in Oracle.log if e[0] == "obs"]
    for _, (k, i), y in obs:
        np.testing.assert_array_equal(y, data[k][i].position[: y.shape[0]])


def test_the_test_recording_never_reaches_the_fit(monkeypatch):
    """Every fold is fitted on all the other recordings, positions and times paired."""
    data = recordings()
    run_oracle(monkeypatch, data, design)
    folds = [e for e in Oracle.log if e[0] != "obs"]
    assert [f[0] for f in folds] == [(k, i) for k in data for i in range(3)]
    for (k, i), demos, times, _ in folds:
        for task, recs in data.items():
            want = [r for j, r in enumerate(recs) if (task, j) != (k, i)]
            assert len(demos[task]) == len(want)
            for y, t, r in zip(demos[task], times[task], want, strict=True):
                np.testing.assert_array_equal(y, r.position)
                np.testing.assert_array_equal(t, r.time)


def test_a_limit_draws_that_many_distinct_tests(monkeypatch):
    """--limit 4 of 9 tests: four distinct tests drawn with the saved limit_seed 0, in order."""
    data = recordings()
    (row,) = run_oracle(monkeypatch, data, design, limit=4)
    folds = [e[0] for e in Oracle.log if e[0] != "obs"]
    assert row["n_tests"] == 4 and len(set(folds)) == 4
    order = [(k, i) for k in data for i in range(3)]
    drawn = np.random.default_rng(0).choice(9, 4, replace=False)
    assert folds == [order[j] for j in sorted(drawn)]
    (row,) = run_oracle(monkeypatch, data, design, limit=8)
    folds = [e[0] for e in Oracle.log if e[0] != "obs"]
    assert row["n_tests"] == 8 and len(set(folds)) == 8  # drawn without replacement
    (row,) = run_oracle(monkeypatch, data, design, limit=9)
    assert row["n_tests"] == 9


def test_only_blocks_longer_than_every_training_recording_are_skipped(monkeypatch):
    """A block lasting exactly the longest training recording is kept (the model accepts it)."""

    def line(n, end=0.1):
        t = 3.0 + 0.0625 * np.arange(n)  # recorded clocks need not start at 0
        y = np.c_[np.linspace(0, end, n), np.zeros((n, 2))]
        return SimpleNamespace(time=t, position=y, wrench=np.zeros((n, 6)))

    # 0.5 s, 0.75 s and 1.25 s recordings: without the long one, the longest lasts 0.75 s
    data = {"a": [line(9), line(9, 0.2)], "b": [line(21)], "c": [line(13)]}
    rows = run_oracle(monkeypatch, data, design, observed=(13 / 21, 14 / 21), windows=(0.7,))
    by = {r["observed"]: r for r in rows}
    # 0.7 s leaves fewer than two samples of the 0.5 and 0.75 s recordings: no test at all
    assert by[0.7]["n_tests"] == 1 and by[0.7]["n_skipped_too_long"] == 0
    # 13 of the long test's 21 samples last 0.75 s: kept; 14 last 0.8125 s: skipped
    assert by[13 / 21]["n_tests"] == 4 and by[13 / 21]["n_skipped_too_long"] == 0
    assert by[14 / 21]["n_tests"] == 3 and by[14 / 21]["n_skipped_too_long"] == 1


def test_the_inner_choice_of_every_fold_is_kept(monkeypatch):
    """select: the member chosen per fold; pool-cv: the onset member's pool weight per fold."""
    data = recordings()
    monkeypatch.setattr(seed_eval, "CHOSEN", {})
    run_oracle(monkeypatch, data, design, method="select")
    run_oracle(monkeypatch, data, design, method="pool-cv")
    # the stand-in's choices follow the number of log entries before each fit (2 per fold)
    starts = [2 * f for f in range(9)]
    assert seed_eval.CHOSEN == {
        "toy": ["start" if n % 3 else "onset" for n in starts],
        "toy pool-cv weight of onset": [f"{n / 40:.2f}" for n in starts],
    }


def test_mixture_rows_are_labelled_except_for_the_2017_baseline(monkeypatch):
    """prediction: mixture for the project's methods, map for the baseline (own prediction)."""
    data = recordings()
    (row,) = run_oracle(monkeypatch, data, design, mixture=True)
    assert row["prediction"] == "mixture"
    (row,) = run_oracle(monkeypatch, data, design, method="2017", mixture=True)
    assert row["prediction"] == "map" and row["hyperparameters"] == "2017 (M = 5, 1e-5)"


def test_wrench_methods_get_the_training_wrench_variance_as_noise(monkeypatch):
    """onset-wrench: positions + wrench fitted and observed, wrench noise = training variance."""
    data = recordings()
    run_oracle(monkeypatch, data, design, method="onset-wrench")
    folds = [e for e in Oracle.log if e[0] != "obs"]
    for (k, i), demos, _, noise in folds:
        train = [r for t, rs in data.items() for j, r in enumerate(rs) if (t, j) != (k, i)]
        var = np.concatenate([r.wrench for r in train]).var(axis=0)
        np.testing.assert_allclose(noise, np.r_[[1e-5] * 3, var])
        assert all(y.shape[1] == 9 for v in demos.values() for y in v)
    for _, (k, i), y in (e for e in Oracle.log if e[0] == "obs"):
        r = data[k][i]
        np.testing.assert_array_equal(y, np.c_[r.position, r.wrench][: y.shape[0]])


def test_make_model_builds_what_the_rows_and_the_docs_describe():
    """2017 is M = 5, 1e-5 (its row label); the wrench method splits recognition/duration."""
    from predictor.baseline import Baseline2017
    from predictor.ensemble import PooledModel
    from predictor.recognition import IntentionModel
    from predictor.selection import SelectedModel

    base = seed_eval.make_model("2017")
    assert isinstance(base, Baseline2017) and (base.n_basis, base.noise) == (5, 1e-5)
    onset = seed_eval.make_model("onset")
    assert isinstance(onset, IntentionModel)
    for key, value in seed_eval.BEST_CANDIDATES[0].items():
        assert getattr(onset, key) == value, key
    wrench = seed_eval.make_model("onset-wrench")
    assert tuple(wrench.recognition_dims) == (0, 1, 2)
    assert tuple(wrench.duration_dims) == (3, 4, 5, 6, 7, 8)
    for key, value in seed_eval.BEST_CANDIDATES[0].items():
        assert getattr(wrench, key) == value, key
    for method in ("mean", "ml", "distance", "model", "bayes"):
        m = seed_eval.make_model(method)
        assert m.duration_method == method
        assert (m.n_basis, m.onset_threshold) == (seed_eval.PAPER["n_basis"], None)
    sel = seed_eval.make_model("select")
    assert isinstance(sel, SelectedModel) and sel.candidates is seed_eval.BEST_CANDIDATES
    assert sel.n_folds == seed_eval.INNER_FOLDS
    assert tuple(sel.fractions) == (0.3,) and tuple(sel.windows) == (0.5,)
    best, cv = seed_eval.make_model("best"), seed_eval.make_model("pool-cv")
    assert isinstance(best, PooledModel) and best.weights != "cv"
    assert cv.weights == "cv" and cv.n_folds == seed_eval.INNER_FOLDS
    with pytest.raises(ValueError, match="unknown method 'magic'"):
        seed_eval.make_model("magic")


def test_the_fixed_hyperparameters_are_the_ones_the_rows_name():
    """HYPER_SOURCE (written in every row) says M = 12, noise 1e-5, onset 5 mm."""
    onset, start = seed_eval.BEST_CANDIDATES
    assert "M = 12, noise 1e-5, onset 5 mm" in seed_eval.HYPER_SOURCE
    assert (onset["n_basis"], onset["noise"], onset["onset_threshold"]) == (12, 1e-5, 0.005)
    assert onset["onset_prior"] and onset["relative_to_start"]
    assert (start["n_basis"], start["noise"], start["onset_threshold"]) == (12, 1e-5, None)
    assert not start["relative_to_start"] and seed_eval.PAPER == start
