"""Scripts of the env half (issue 3): record_demos output format, bench_env CLI."""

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


def test_record_demos_script(tmp_path):
    cmd = [sys.executable, str(ROOT / "scripts" / "record_demos.py"), "--out", str(tmp_path)]
    cmd += ["--tasks", "FLT", "--n", "1", "--seed", "3"]
    subprocess.run(cmd, check=True, capture_output=True)
    files = sorted((tmp_path / "FLT").glob("record*.txt"))
    assert len(files) == 3
    for f in files:
        assert np.loadtxt(f).shape[1] == 13
        rec = load_record(f)
        assert 40 < rec.n_samples < 200
        np.testing.assert_allclose(np.diff(rec.time), 0.01, atol=1e-6)
    demos = np.load(tmp_path / "FLT" / "demos.npz")
    assert demos["qpos_1"].shape[1] == 7
    assert (tmp_path / "FLT" / "index.csv").read_text().startswith("k,target,style,seed")


def test_record_demos_class_layout(tmp_path):
    cmd = [sys.executable, str(ROOT / "scripts" / "record_demos.py"), "--out", str(tmp_path)]
    cmd += ["--tasks", "sorting", "--n", "1", "--layout", "classes"]
    subprocess.run(cmd, check=True, capture_output=True)
    for target in ("front", "left"):
        assert len(list((tmp_path / "sorting" / target / "sim").glob("record*.txt"))) == 1


def test_bench_env_help():
    out = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "bench_env.py"), "--help"],
        check=True,
        capture_output=True,
        text=True,
    )
    assert "--json" in out.stdout
