"""The quick starts of the README and docs/predictor.md run, and do what their comments say."""

import re
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def python_blocks(path: Path) -> list[str]:
    return re.findall(r"```python\n(.*?)```", path.read_text(), re.S)


def run_block(code: str, monkeypatch) -> dict:
    # the examples name the seed data as ../shared/seed-data: relative to the checkout
    monkeypatch.chdir(ROOT)
    namespace: dict = {"__name__": "doc_example"}
    exec(compile(code, "doc_example", "exec"), namespace)
    return namespace


def test_readme_quick_start(seed_data, monkeypatch):
    ns = run_block(python_blocks(ROOT / "README.md")[0], monkeypatch)
    obs = ns["obs"]
    assert obs.shape == ns["env"].observation_space.shape and np.all(np.isfinite(obs))
    # its comment: "undecided" for 51 samples, then "top"
    online = ns["IntentionPredictor"](ns["model"], threshold=0.9)
    test = ns["test"]
    samples = zip(test.time[:60], test.position[:60], strict=True)
    decisions = [online.update(t, y).decision for t, y in samples]
    assert decisions[:51] == ["undecided"] * 51 and set(decisions[51:]) == {"top"}
    assert ns["state"].decision == "top"
    pred = ns["pred"]
    assert pred.task == "top" and np.all(np.isfinite(pred.mean))
    ns["env"].close()


def test_env_doc_quick_start(monkeypatch):
    ns = run_block(python_blocks(ROOT / "docs" / "env.md")[0], monkeypatch)
    assert ns["info"]["target_name"] == "top" and np.all(np.isfinite(ns["obs"]))
    ns["env"].close()


def test_predictor_doc_quick_start(seed_data, monkeypatch):
    ns = run_block(python_blocks(ROOT / "docs" / "predictor.md")[0], monkeypatch)
    assert ns["pred"].task in ns["data"]
    assert np.isfinite(ns["beta"]) and ns["beta"] > 0
    assert ns["online"].temperature == ns["beta"]
