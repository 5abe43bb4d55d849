"""Scripts of the env half (issue 3): record format, collect_demos --wrench, bench_env refusals
(every script's --help: tests/test_script_help.py)."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from icub_collab_env.records import write_record
from predictor.io import load_record

ROOT = Path(__file__).resolve().parents[2]


def test_record_round_trip(tmp_path):
    t = np.arange(5) * 0.01
    hand = np.random.default_rng(0).normal(size=(5, 3))
    wrench = np.random.default_rng(1).normal(size=(5, 6))
    write_record(tmp_path / "record1.txt", t, hand, wrench)
    raw = np.loadtxt(tmp_path / "record1.txt")
    assert raw.shape == (5, 13)
    rec = load_record(tmp_path / "record1.txt")
    np.testing.assert_allclose(rec.position, hand, atol=1e-6)
    # Columns 2-4: the haptic device frame of the 2017 software.
    np.testing.assert_allclose(raw[:, 1], -(hand[:, 0] + 0.3), atol=2e-6)
    np.testing.assert_allclose(rec.wrench, wrench, atol=1e-6)


def test_collect_demos_person_wrench(tmp_path):
    """``--wrench person`` puts the person's wrench in record columns 5-10 (default: sensor)."""
    script = str(ROOT / "scripts" / "collect_demos.py")
    cmd = [sys.executable, script, "--env", "FLT", "--per-task", "2", "--seed", "3"]
    cmd += ["--wrench", "person", "--out", str(tmp_path), "--no-progress"]
    subprocess.run(cmd, check=True, capture_output=True)
    demos = np.load(tmp_path / "demos.npz")
    index = (tmp_path / "index.csv").read_text().splitlines()
    assert index[0] == "i,target,k,style,seed,samples" and len(index) == 7
    for line in index[1:]:
        i, target, k = line.split(",")[:3]
        rec = load_record(tmp_path / target / f"record{k}.txt")
        assert np.loadtxt(tmp_path / target / f"record{k}.txt").shape[1] == 13
        assert 40 < rec.n_samples < 200
        np.testing.assert_allclose(np.diff(rec.time), 0.01, atol=1e-6)
        np.testing.assert_allclose(rec.position, demos[f"hand_{i}"], atol=1e-6)
        np.testing.assert_allclose(rec.wrench, demos[f"human_wrench_{i}"], atol=1e-5)
        # the sensor wrench (the default) differs: it carries the hand's weight
        assert np.abs(rec.wrench - demos[f"wrench_{i}"]).max() > 1.0
    assert demos["qpos_0"].shape[1] == 7 and demos["stop_point_0"].shape == (3,)
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["wrench"] == "person" and run["n_demos"] == 6
    help_text = subprocess.run(
        [sys.executable, script, "--help"], check=True, capture_output=True, text=True
    ).stdout
    assert "--wrench {person,sensor}" in help_text and "person" in help_text
    res = subprocess.run(
        [sys.executable, script, "--wrench", "robot", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 2 and "invalid choice" in res.stderr


def test_bench_env_refuses_no_steps():
    res = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "bench_env.py"), "--steps", "0"],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 2 and "--steps must be >= 1, got 0" in res.stderr
