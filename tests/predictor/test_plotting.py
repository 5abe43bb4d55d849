"""Plots run headless and draw something for any number of tasks (issue 4, item 11)."""

import matplotlib

matplotlib.use("Agg")

import numpy as np
from synthetic_reaches import GOALS, dataset, reach

from predictor import plotting
from predictor.recognition import IntentionModel


def test_all_plots(tmp_path):
    import matplotlib.pyplot as plt

    rng = np.random.default_rng(0)
    demos, times = dataset(rng, n=3)
    model = IntentionModel(n_basis=8, noise=1e-6).fit(demos, times)
    t, y = reach(GOALS["a"], 0.8, onset=0.2, rng=rng)
    pred = model.predict(t[:40], y[:40])
    figs = [
        plotting.plot_basis(model.promps_["a"].basis),
        plotting.plot_demonstrations(demos, times),
        plotting.plot_prior(model.promps_),
        plotting.plot_prediction(pred, t[:40], y[:40], t, y),
        plotting.plot_accuracy(
            [
                {
                    "dataset": "d",
                    "method": m,
                    "protocol": "fraction",
                    "observed": o,
                    "recognition_pct": 50 + o * 40,
                    "rmse_mm": 20 - o * 10,
                    "duration_err_pct": 5,
                }
                for m in ("a", "b")
                for o in (0.2, 0.5)
            ],  # fmt: skip
            "d",
        ),
    ]
    for i, fig in enumerate(figs):
        assert fig.axes and any(ax.has_data() for ax in fig.axes)
        fig.savefig(tmp_path / f"fig{i}.png")
        plt.close(fig)
    assert len(list(tmp_path.glob("*.png"))) == 5


def test_recorded_prediction_script(seed_data, tmp_path):
    """scripts/plot_recorded_prediction.py: leave one recording out, draw both figures."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    import pytest

    root = Path(__file__).resolve().parents[2]
    rows = [{"dataset": "heights", "method": m, "protocol": "fraction", "observed": o,
             "recognition_pct": 50.0, "rmse_mm": 30.0, "duration_err_pct": 20.0}
            for m in ("2017", "bayes") for o in (0.2, 0.4)]  # fmt: skip
    acc = tmp_path / "acc.json"
    acc.write_text(json.dumps(rows))
    script = str(root / "scripts" / "plot_recorded_prediction.py")
    cmd = [sys.executable, script, "--data", str(seed_data / "heights"), "--test", "top:3"]
    out = subprocess.run(cmd + ["--out", str(tmp_path), "--accuracy", str(acc)],
                         check=True, capture_output=True, text=True)  # fmt: skip
    assert (tmp_path / "predictor_heights_prediction.png").stat().st_size > 10_000
    assert (tmp_path / "predictor_heights_accuracy.png").stat().st_size > 10_000
    assert "wrote" in out.stdout
    bad = subprocess.run(cmd[:-1] + ["nowhere:0", "--out", str(tmp_path)],
                         capture_output=True, text=True)  # fmt: skip
    assert bad.returncode != 0 and "unknown task 'nowhere'" in bad.stderr
    with pytest.raises(subprocess.CalledProcessError):
        subprocess.run(cmd + ["--observed", "1.5", "--out", str(tmp_path)], check=True,
                       capture_output=True)  # fmt: skip
