"""The faithfulness figures against their definitions, computed here from the record files."""

import json
from pathlib import Path

import numpy as np
import pytest

from icub_collab_env import faithfulness as F
from icub_collab_env.records import summarise

ROOT = Path(__file__).resolve().parents[2]


def _hands(folder):
    """Hand positions (columns 11-13) of every record file below ``folder``, read directly."""
    files = sorted(Path(folder).rglob("record*.txt"))
    assert files, folder
    return [np.loadtxt(f, ndmin=2)[:, 10:13] for f in files]


def test_versioned_id_swaps_only_the_version_suffix():
    assert F.versioned_id("icub_collab_env/FLT-v0", "v2") == "icub_collab_env/FLT-v2"
    assert F.versioned_id("icub_collab_env/Heights-v3", "v0") == "icub_collab_env/Heights-v0"
    # a '-v' inside the name is kept: only the last one starts the version
    assert F.versioned_id("ns/my-vision-task-v1", "v0") == "ns/my-vision-task-v0"


@pytest.mark.seed_data
def test_ik_reach_figures_follow_their_definitions(seed_data):
    """Every ``stride``-th sample of the chosen tasks only; the summary figures are those of
    the per-point errors (fractions below 1 cm and 1 mm, maximum, median and 95th percentile)."""
    stride = 200
    res = F.ik_reach(seed_data, stride=stride, tasks=("FLT",))
    hands = _hands(seed_data / "FLT")
    points = np.vstack([h[::stride] for h in hands])
    assert res["n"] == len(points) == sum(-(-len(h) // stride) for h in hands)
    np.testing.assert_array_equal(np.sort(res["z"]), np.sort(points[:, 2]))
    err, deg = res["position_error"], res["orientation_deg"]
    assert err.shape == deg.shape == (res["n"],)
    assert res["within_1cm"] == pytest.approx(np.count_nonzero(err < 0.01) / len(err))
    assert res["within_1mm"] == pytest.approx(np.count_nonzero(err < 0.001) / len(err))
    assert res["max_error_m"] == err.max()
    assert res["orientation_median_deg"] == pytest.approx(np.median(deg))
    assert res["orientation_p95_deg"] == pytest.approx(np.quantile(deg, 0.95))
    # degrees, and not all at the fixed orientation: the figures are not trivially 0
    assert 0.0 < res["orientation_median_deg"] < res["orientation_p95_deg"] < 90.0
    # the recorded positions are reached (docs/env.md: 100 % within 1 cm, max 1.5 mm)
    assert res["within_1cm"] == 1.0 and res["max_error_m"] < 0.002
    # a 1 mm criterion is stricter than a 1 cm one
    assert res["within_1mm"] <= res["within_1cm"]


def _beyond_reach(error, start, direction):
    """A point on the ray ``start + s * direction`` whose IK position error is ``error`` (m)."""
    import mujoco

    from icub_collab_env.model import load_model
    from icub_collab_env.robot import FIXED_QUAT, ICubArm, solve_ik

    model = load_model()
    arm = ICubArm(model, mujoco.MjData(model))
    lo, hi = 0.0, 0.3
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        err = solve_ik(arm, start + mid * direction, FIXED_QUAT)[1]
        lo, hi = (mid, hi) if err < error else (lo, mid)
    return start + hi * direction


def test_ik_reach_thresholds_are_1_cm_and_1_mm(tmp_path):
    """On points beyond reach by 0.5 mm, 1.5 mm, 5 mm and 15 mm: 3 of 4 within 1 cm, 1 within
    1 mm (a record folder written here, in the seed-data layout)."""
    start, out = np.array([-0.283, -0.229, 0.059]), np.array([0.0, -1.0, 0.0])
    points = [_beyond_reach(e, start, out) for e in (0.0005, 0.0015, 0.005, 0.015)]
    rows = [[0.01 * i, *p, *np.zeros(6), *p] for i, p in enumerate(points)]
    folder = tmp_path / "FLT" / "left" / "session"
    folder.mkdir(parents=True)
    np.savetxt(folder / "record0.txt", rows)
    res = F.ik_reach(tmp_path, stride=1, tasks=("FLT",))
    np.testing.assert_allclose(res["position_error"], [0.0005, 0.0015, 0.005, 0.015], atol=2e-4)
    assert res["n"] == 4 and res["within_1cm"] == 0.75 and res["within_1mm"] == 0.25
    assert res["max_error_m"] == pytest.approx(0.015, abs=2e-4)


@pytest.mark.seed_data
def test_success_radius_coverage_is_the_pooled_fraction_within_the_radius(seed_data):
    """Per class: end points at most ``radius`` from the class mean end point; ``all`` pools
    every recorded end point (it is not the mean of the class fractions)."""
    dists = {}
    for task, (_, classes) in F.RECORDED_TASKS.items():
        for cls in classes:
            ends = np.array([h[-1] for h in _hands(seed_data / task / cls)])
            dists[f"{task}/{cls}"] = np.linalg.norm(ends - ends.mean(axis=0), axis=1)
    pooled = np.concatenate(list(dists.values()))
    for radius in (0.01, 0.015):
        cov = F.success_radius_coverage(seed_data, radius=radius)
        assert set(cov) == {*dists, "all"}
        for name, d in dists.items():
            assert cov[name] == pytest.approx(np.mean(d <= radius)), name
        assert cov["all"] == pytest.approx(np.mean(pooled <= radius))
    # the classes differ in size, so the pooled fraction differs from the mean of the classes
    cov = F.success_radius_coverage(seed_data, radius=0.01)
    assert cov["all"] != pytest.approx(np.mean([cov[name] for name in dists]), abs=1e-6)
    # "within" includes the radius itself
    d = dists["FLT/left"]
    edge = float(np.sort(d)[len(d) // 2])
    cov = F.success_radius_coverage(seed_data, radius=edge)
    assert cov["FLT/left"] == pytest.approx(np.count_nonzero(d <= edge) / len(d))
    assert cov["FLT/left"] > np.count_nonzero(d < edge) / len(d)


@pytest.mark.seed_data
def test_compare_summarises_recorded_and_simulated_demos_per_class(seed_data):
    """The recorded column is the class's record files, the simulated one the demos of the
    requested version's env for that target, and the stop figures are their distances."""
    res = F.compare(seed_data, n_per_target=2, seed=7, version="v1")
    assert list(res) == list(F.RECORDED_TASKS)
    for task, (env_id, classes) in F.RECORDED_TASKS.items():
        demos = F.simulate_demos(env_id.replace("-v0", "-v1"), n_per_target=2, seed=7)
        assert list(res[task]) == list(classes)
        for idx, cls in enumerate(classes):
            out = res[task][cls]
            assert out["recorded"] == pytest.approx(summarise(_hands(seed_data / task / cls)))
            sim = [d for d in demos if d["target_index"] == idx]
            assert len(sim) == 2
            assert out["simulated"] == summarise([d["hand"] for d in sim])
            err = [np.linalg.norm(d["hand"][-1] - d["stop_point"]) for d in sim]
            assert out["stop_error_max_m"] == pytest.approx(max(err), abs=1e-12)
            assert out["stop_error_within_3cm"] == np.mean(np.array(err) < 0.03)


#: Committed ``--markdown`` runs whose rows docs/env.md quotes "to the digit".
QUOTED_RUNS = ["faithfulness_v0.json"] + [
    f"faithfulness_{v}_seed{s}.json" for v in ("v1", "v2", "v3") for s in (0, 1000)
]


@pytest.mark.parametrize("name", QUOTED_RUNS)
def test_markdown_table_rows_are_those_of_the_docs(name):
    """docs/env.md: every row of the side-by-side tables is the ``--markdown`` output row."""
    demos = json.loads((ROOT / "docs" / "results" / "env" / name).read_text())["demos"]
    lines = F.markdown_table(demos).splitlines()
    assert len(lines) == 2 + sum(len(c) for c in demos.values())
    header, rule, *rows = lines
    assert header.count("|") == rule.count("|") == 13
    docs = (ROOT / "docs" / "env.md").read_text().splitlines()
    for line in lines:
        assert line in docs, line
    first = demos["heights"]["bottom"]
    assert rows[0].startswith(f"| heights/bottom | {int(first['recorded']['n'])} / 20 | ")


def test_markdown_table_cells():
    """min / median / max per cell, recorded then simulated; path lengths and the end-point
    std in cm."""

    def stats(n, scale, end_std):
        out = {"n": n, "end_std_m": end_std}
        for key, vals in (
            ("duration_s", (0.5, 1.234, 2.0)),
            ("path_length_m", (0.061, 0.0934, 0.2)),
            ("dwell_s", (0.0, 0.25, 0.5)),
            ("straightness", (1.0, 1.1, 3.456)),
        ):
            for stat, v in zip(("min", "median", "max"), vals, strict=True):
                out[f"{key}_{stat}"] = v * scale
        return out

    table = F.markdown_table(
        {"T": {"c": {"recorded": stats(3.0, 1.0, 0.01234), "simulated": stats(2.0, 2.0, 0.005)}}}
    )
    row = table.splitlines()[2]
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells == [
        "T/c", "3 / 2", "0.50 / 1.23 / 2.00", "1.00 / 2.47 / 4.00", "6.1 / 9.3 / 20.0",
        "12.2 / 18.7 / 40.0", "0.00 / 0.25 / 0.50", "0.00 / 0.50 / 1.00", "1.00 / 1.10 / 3.46",
        "2.00 / 2.20 / 6.91", "1.23", "0.50",
    ]  # fmt: skip


@pytest.mark.seed_data
def test_command_line_prints_and_writes_the_figures(seed_data, tmp_path, monkeypatch, capsys):
    """The JSON holds the IK summary without its per-point arrays, the coverage at 3 cm, the
    version and the comparison, with the arguments passed on; --markdown prints the table."""
    calls = {}

    def ik_reach(seed_dir, stride):
        calls["ik"] = (seed_dir, stride)
        return {"n": 2, "within_1cm": 1.0, "position_error": np.zeros(2)}

    def compare(seed_dir, n_per_target, seed, version):
        calls["compare"] = (seed_dir, n_per_target, seed, version)
        return {"heights": {"bottom": {"recorded": {}, "simulated": {}}}}

    monkeypatch.setattr(F, "ik_reach", ik_reach)
    monkeypatch.setattr(F, "compare", compare)
    monkeypatch.setattr(F, "markdown_table", lambda demos: f"TABLE {sorted(demos)}")
    out = tmp_path / "f.json"
    args = ["--seed-data", str(seed_data), "--stride", "7", "--n", "3", "--seed", "11"]
    F.main([*args, "--version", "v2", "--json", str(out)])
    printed = json.loads(capsys.readouterr().out)
    assert json.loads(out.read_text()) == printed
    assert calls == {"ik": (str(seed_data), 7), "compare": (str(seed_data), 3, 11, "v2")}
    assert printed["ik"] == {"n": 2, "within_1cm": 1.0}
    assert printed["success_radius_coverage"] == F.success_radius_coverage(seed_data, 0.03)
    assert printed["version"] == "v2"
    assert printed["demos"] == {"heights": {"bottom": {"recorded": {}, "simulated": {}}}}
    assert out.read_text() == json.dumps(printed, indent=2) + "\n"
    # the defaults: every sample for the IK, 20 demonstrations per target from seed 0, v0
    calls.clear()
    F.main(["--seed-data", str(seed_data), "--markdown"])
    assert capsys.readouterr().out == "TABLE ['heights']\n"
    assert calls == {"ik": (str(seed_data), 1), "compare": (str(seed_data), 20, 0, "v0")}
    calls.clear()
    F.main(["--seed-data", str(seed_data), "--skip-ik"])
    assert "ik" not in calls and "ik" not in json.loads(capsys.readouterr().out)


def test_simulated_demos_are_full_traces_in_target_order():
    """Target-major order, episode k seeded ``seed + k``, the requested style; every trace
    starts at the reset state and goes on until SETTLE_S after the planned movement end; a
    given env is used and left open."""
    import gymnasium as gym

    env = gym.make("icub_collab_env/FLT-v0")
    u = env.unwrapped
    demos = F.simulate_demos("icub_collab_env/FLT-v0", 2, seed=40, style="fast", env=env)
    assert [d["target_index"] for d in demos] == [0, 0, 1, 1, 2, 2]
    assert [d["target_name"] for d in demos] == ["front"] * 2 + ["left"] * 2 + ["top"] * 2
    assert [d["seed"] for d in demos] == list(range(40, 46))
    assert {d["style"] for d in demos} == {"fast"}
    # the env is left open, in the final state of the last demonstration
    last = demos[-1]
    assert last["time"][-1] == pytest.approx(u.data.time)
    np.testing.assert_allclose(last["hand"][-1], u.arm.palm_pos)
    np.testing.assert_allclose(last["qpos"][-1], u.arm.qpos)
    np.testing.assert_allclose(last["qvel"][-1], u.arm.qvel)
    np.testing.assert_allclose(last["quat"][-1], u.arm.palm_quat)
    np.testing.assert_allclose(last["human_wrench"][-1], u.human_wrench)
    np.testing.assert_allclose(last["wrench"][-1], u.arm.wrench())
    for d in demos:
        _, info = env.reset(seed=d["seed"], options={"target": d["target_index"], "style": "fast"})
        n = len(d["time"])
        shapes = dict(hand=3, quat=4, wrench=6, qpos=7, qvel=7, human_wrench=6)
        for key, dim in shapes.items():
            assert d[key].shape == (n, dim), key
        np.testing.assert_allclose(d["hand"][0], u.arm.palm_pos)
        np.testing.assert_allclose(d["qpos"][0], u.arm.qpos)
        np.testing.assert_allclose(d["stop_point"], info["stop_point"])
        assert d["time"][0] == pytest.approx(u.data.time)
        np.testing.assert_allclose(np.diff(d["time"]), 0.01, atol=1e-9)
        end = info["movement_end_time"] + F.SETTLE_S
        assert d["time"][-2] < end - 1e-9 <= d["time"][-1]
    env.reset(seed=1)  # still usable
    env.close()


def test_simulate_demos_closes_only_its_own_env_and_shows_progress_on_request(monkeypatch, capsys):
    """An env given is left open; one made here is closed; ``progress`` shows a tqdm bar."""
    import gymnasium as gym

    closed, real_make = [], gym.make

    def make(env_id):
        env = real_make(env_id)
        env.close = lambda: closed.append(env_id)
        return env

    given = make("icub_collab_env/Heights-v0")
    monkeypatch.setattr(F.gym, "make", make)
    F.simulate_demos("icub_collab_env/Heights-v0", 1, seed=3, env=given)
    assert closed == [] and capsys.readouterr().err == ""
    F.simulate_demos("icub_collab_env/Heights-v0", 1, seed=3, progress=True)
    assert closed == ["icub_collab_env/Heights-v0"]
    err = capsys.readouterr().err
    assert "Heights-v0" in err and "3/3" in err and "demo" in err


@pytest.mark.seed_data
def test_compare_stop_figures_of_known_stopping_errors(seed_data, monkeypatch):
    """Demos stopping 2 cm and 4.5 cm from their stopping points: half within 3 cm, max 4.5 cm."""

    def simulate_demos(env_id, n_per_target, seed=0, progress=False):
        demos = []
        for idx in range(3):
            for miss in (0.02, 0.045):
                hand = np.linspace([0.0, 0.0, 0.0], [miss, 0.3, 0.1], 50)
                demos.append(dict(target_index=idx, hand=hand, stop_point=np.array([0, 0.3, 0.1])))
        return demos

    monkeypatch.setattr(F, "simulate_demos", simulate_demos)
    res = F.compare(seed_data, n_per_target=2)
    for classes in res.values():
        for out in classes.values():
            assert out["stop_error_within_3cm"] == 0.5
            assert out["stop_error_max_m"] == pytest.approx(0.045)
            assert out["simulated"]["n"] == 2
