"""Save/load round trip in the pickle-free npz format (issue 4, item 10)."""

import json

import numpy as np
import pytest
from synthetic_reaches import GOALS, dataset, reach

from predictor.promp import ProMP
from predictor.recognition import IntentionModel
from predictor.serialization import load_model, save_model


def test_intention_model_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    demos, times = dataset(rng, n=4)
    model = IntentionModel(n_basis=8, noise=1e-6, arrival_threshold=0.005).fit(demos, times)
    path = save_model(model, tmp_path / "model")
    assert path.suffix == ".npz"
    loaded = load_model(path)
    t, y = reach(GOALS["b"], 0.8, onset=0.2, rng=rng)
    for method in ("bayes", "model"):
        a = model.predict(t[:40], y[:40], method=method)
        b = loaded.predict(t[:40], y[:40], method=method)
        assert a.task == b.task
        np.testing.assert_allclose(a.recognition.posterior, b.recognition.posterior)
        np.testing.assert_allclose(a.mean, b.mean)


def test_promp_round_trip_and_bad_files(tmp_path):
    rng = np.random.default_rng(1)
    demos = [np.c_[np.linspace(0, 1, 30) * (1 + 0.1 * rng.standard_normal())] for _ in range(3)]
    p = ProMP(n_basis=5, layout="2017").fit(demos)
    q = load_model(save_model(p, tmp_path / "p.npz"))
    z = np.linspace(0, 1, 9)
    np.testing.assert_allclose(q.mean_trajectory(z), p.mean_trajectory(z))
    np.testing.assert_allclose(q.cov_trajectory(z), p.cov_trajectory(z))
    # a wrong version is refused with a clear message
    bad = dict(np.load(tmp_path / "p.npz", allow_pickle=False))
    meta = json.loads(str(bad.pop("meta")))
    meta["version"] = 99
    np.savez(tmp_path / "bad.npz", meta=np.array(json.dumps(meta)), **bad)
    with pytest.raises(ValueError, match="version 99"):
        load_model(tmp_path / "bad.npz")
    (tmp_path / "junk.npz").write_text("not a model")
    with pytest.raises(ValueError, match="expected a predictor-model"):
        load_model(tmp_path / "junk.npz")


def test_save_is_all_or_nothing(tmp_path, monkeypatch):
    """An error half way through a save leaves the earlier file as it was, and no partial one."""
    rng = np.random.default_rng(2)
    demos = [np.c_[np.linspace(0, 1, 30) * (1 + 0.1 * rng.standard_normal())] for _ in range(3)]
    first = ProMP(n_basis=5).fit(demos)
    path = save_model(first, tmp_path / "p.npz")
    before = path.read_bytes()
    second = ProMP(n_basis=7).fit(demos)

    def fail_half_way(fh, **arrays):
        fh.write(b"PK\x03\x04 partial")
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez", fail_half_way)
    with pytest.raises(OSError, match="disk full"):
        save_model(second, path)
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.npz"]
    assert load_model(path).basis.n_basis == 5
    # a successful save replaces it whole
    assert load_model(save_model(second, path)).basis.n_basis == 7
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.npz"]
