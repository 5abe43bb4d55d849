"""scripts/seed_eval.py on synthetic recordings (no seed data needed)."""

import importlib.util
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from synthetic_reaches import GOALS, reach

_SPEC = importlib.util.spec_from_file_location(
    "seed_eval", Path(__file__).resolve().parents[2] / "scripts" / "seed_eval.py"
)
seed_eval = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(seed_eval)


def recordings(rng, n=5):
    data = {}
    for k, g in GOALS.items():
        data[k] = []
        for _ in range(n):
            t, y = reach(np.asarray(g) * (1 + 0.05 * rng.standard_normal(3)),
                         np.exp(rng.normal(np.log(0.8), 0.1)), 0.2, rng=rng)  # fmt: skip
            data[k].append(SimpleNamespace(time=t, position=y, wrench=np.zeros((t.size, 6))))
    return data


def test_a_block_longer_than_every_training_recording_is_skipped():
    data = recordings(np.random.default_rng(0))
    t, y = reach(GOALS["a"], 2.0, 0.2, rng=np.random.default_rng(1))  # far longer than the rest
    data["a"].append(SimpleNamespace(time=t, position=y, wrench=np.zeros((t.size, 6))))
    rows = seed_eval.evaluate("synthetic", data, ["onset"], [0.3, 0.9], [])
    by = {r["observed"]: r for r in rows}
    # 90 % of the long test lasts longer than any other recording: skipped, not a crash
    assert by[0.9]["n_skipped_too_long"] == 1 and by[0.9]["n_tests"] == 15
    assert by[0.3]["n_skipped_too_long"] == 0 and by[0.3]["n_tests"] == 16
    assert by[0.3]["prediction"] == "map"


def test_bad_arguments_stop_before_any_work(tmp_path, capsys):
    import pytest

    for argv, match in [
        (["--observed", "1.5"], "--observed needs numbers in (0, 1]"),
        (["--window-s", "-0.5"], "--window-s needs numbers in (0, inf)"),
        (["--inner-folds", "1"], "--inner-folds must be >= 2"),
        (["--methods", "magic"], "unknown method 'magic'"),
    ]:
        # a missing data folder would fail later: the argument errors come first
        with pytest.raises(SystemExit) as exc:
            seed_eval.main(["--data", str(tmp_path / "none"), *argv])
        assert exc.value.code == 2
        assert match in capsys.readouterr().err
