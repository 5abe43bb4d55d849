"""scripts/collect_demos.py and scripts/fit_promps.py: what they write, recomputed from inputs.

The simulation is replaced by hand-made demonstrations, so that every file of a collection
and every field of a model description can be checked against what went in (a mutation
audit of the scripts); the fit is a real, small one.
"""

import csv
import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from predictor.io import load_record

from .conftest import HEIGHTS

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts"
sys.path.insert(0, str(SCRIPTS))  # fit_promps imports collect_demos (resolve_env)


def _load(name):
    spec = importlib.util.spec_from_file_location(f"{name}_audit", SCRIPTS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


collect_demos = _load("collect_demos")
fit_promps = _load("fit_promps")

TARGETS = ("bottom", "middle", "top")


def fake_demos(env_id, per_task, seed=0, progress=False):
    """What ``simulate_demos`` returns: per target ``per_task`` reaches, seeds seed + i."""
    out = []
    for i in range(per_task * len(TARGETS)):
        target = i // per_task
        n = 30 + 5 * i
        t = 0.01 * np.arange(n)
        s = np.linspace(0.0, 1.0, n)[:, None]
        goal = np.array([-0.3, 0.1 * target, 0.1 + 0.05 * i])
        out.append(
            {
                "target_index": target, "target_name": TARGETS[target], "style": f"s{i % 2}",
                "seed": seed + i, "time": t, "hand": s * goal,
                "quat": np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)),
                "wrench": np.full((n, 6), 1.0 + i), "human_wrench": np.full((n, 6), -1.5 - i),
                "qpos": np.zeros((n, 7)), "qvel": np.zeros((n, 7)), "stop_point": goal,
            }
        )  # fmt: skip
    return out


@pytest.fixture()
def fake_simulation(monkeypatch):
    calls = []

    def simulate(env_id, per_task, seed=0, progress=False):
        calls.append((env_id, per_task, seed))
        return fake_demos(env_id, per_task, seed)

    monkeypatch.setattr(collect_demos, "simulate_demos", simulate)
    return calls


def test_check_per_task_needs_two_demonstrations_per_target():
    """A ProMP needs two demonstrations: 1 is refused, 2 is fine."""
    collect_demos.check_per_task(2)
    for bad in (1, 0, -3):
        with pytest.raises(ValueError, match=f"per_task must be >= 2.*got {bad}"):
            collect_demos.check_per_task(bad)


def test_resolve_env_takes_ids_and_case_free_short_names():
    """Full ids are kept, short names give the latest version, anything else is refused."""
    assert collect_demos.resolve_env(HEIGHTS) == HEIGHTS
    assert collect_demos.resolve_env("FLT") == collect_demos.resolve_env("flt")
    assert collect_demos.resolve_env("Heights") == "icub_collab_env/Heights-v3"
    with pytest.raises(ValueError, match="unknown env 'Height'"):
        collect_demos.resolve_env("Height")


def test_a_collection_writes_each_demonstration_where_its_index_says(
    tmp_path, fake_simulation, monkeypatch
):
    """Records per target counted from 1, the chosen wrench, the npz, index.csv and run.json."""
    from types import SimpleNamespace

    ticks = iter([10.0, 12.5])  # the collection lasts 2.5 s
    monkeypatch.setattr(collect_demos, "time", SimpleNamespace(perf_counter=lambda: next(ticks)))
    out = tmp_path / "demos"
    summary = collect_demos.collect(HEIGHTS, 2, 7, out, progress=False, wrench="person")
    assert fake_simulation == [(HEIGHTS, 2, 7)]
    demos = fake_demos(HEIGHTS, 2, 7)
    with open(out / "index.csv", newline="") as fh:
        index = list(csv.DictReader(fh))
    assert [(r["i"], r["target"], r["k"]) for r in index] == [
        (str(i), TARGETS[i // 2], str(i % 2 + 1)) for i in range(6)
    ]
    arrays = np.load(out / "demos.npz")
    for r in index:
        i, d = int(r["i"]), demos[int(r["i"])]
        assert (r["style"], int(r["seed"]), int(r["samples"])) == (
            d["style"],
            7 + i,
            len(d["time"]),
        )
        rec = load_record(out / r["target"] / f"record{r['k']}.txt")
        np.testing.assert_allclose(rec.time, d["time"], atol=1e-6)
        np.testing.assert_allclose(rec.position, d["hand"], atol=1e-6)
        np.testing.assert_allclose(rec.wrench, d["human_wrench"], atol=1e-6)  # --wrench person
        for key in ("time", "hand", "quat", "wrench", "human_wrench", "qpos", "qvel"):
            np.testing.assert_array_equal(arrays[f"{key}_{i}"], d[key])
        np.testing.assert_array_equal(arrays[f"stop_point_{i}"], d["stop_point"])
        assert int(arrays[f"target_index_{i}"]) == d["target_index"]
    run = json.loads((out / "run.json").read_text())
    assert run == {**summary, "argv": run["argv"]}
    assert (run["script"], run["env"], run["per_task"], run["seed"]) == (
        "collect_demos.py", HEIGHTS, 2, 7,
    )  # fmt: skip
    assert run["wrench"] == "person" and run["n_demos"] == 6 and run["wall_s"] == 2.5
    assert run["targets"] == dict.fromkeys(TARGETS, 2)
    ticks = iter([0.0, 1.0])
    collect_demos.collect(HEIGHTS, 2, 0, tmp_path / "sensor", progress=False)
    rec = load_record(tmp_path / "sensor" / "top" / "record2.txt")
    np.testing.assert_allclose(rec.wrench, fake_demos(HEIGHTS, 2)[5]["wrench"], atol=1e-6)


def test_bad_collections_are_refused_before_any_simulation(tmp_path, fake_simulation):
    """An unknown wrench, one demonstration per target or a file as --out: nothing is run."""
    (tmp_path / "file").write_text("x")
    for kwargs, match in [
        (dict(per_task=2, out=tmp_path / "a", wrench="robot"), "wrench must be one of"),
        (dict(per_task=1, out=tmp_path / "b"), "per_task must be >= 2"),
        (dict(per_task=2, out=tmp_path / "file"), "expects a folder, got the file"),
    ]:
        with pytest.raises(ValueError, match=match):
            collect_demos.collect(HEIGHTS, seed=0, progress=False, **kwargs)
    assert fake_simulation == [] and not (tmp_path / "a").exists()


def earlier_collection(out, script="collect_demos.py", listed=("top/record1.txt",)):
    for rel in listed:
        (out / rel).parent.mkdir(parents=True, exist_ok=True)
        (out / rel).write_text("0 0 0\n")
    (out / "run.json").write_text(json.dumps({"script": script}))
    rows = [["i", "target", "k"]] + [
        [i, Path(rel).parent.name, Path(rel).stem.removeprefix("record")]
        for i, rel in enumerate(listed)
    ]
    with open(out / "index.csv", "w", newline="") as fh:
        csv.writer(fh).writerows(rows)
    (out / "demos.npz").write_bytes(b"")


def test_clear_previous_removes_only_an_earlier_collections_files(tmp_path):
    """Its records, run.json, index.csv, demos.npz and emptied folders go; other files stay."""
    out = tmp_path / "d"
    collect_demos.clear_previous(out)  # a new folder: nothing to do
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    collect_demos.clear_previous(out)  # no recording, no mark: nothing to do
    earlier_collection(out, listed=("top/record1.txt", "top/record2.txt", "left/record1.txt"))
    (out / "left" / "photo.png").write_bytes(b"png")
    collect_demos.clear_previous(out)
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*")) == [
        "left", "left/photo.png", "notes.txt",
    ]  # fmt: skip


@pytest.mark.parametrize(
    "spoil",
    [
        "foreign_record",  # a record the index does not list
        "other_script",  # a run.json of another script
        "no_index",  # run.json without index.csv
        "bad_json",  # run.json is not JSON
        "json_list",  # run.json is JSON but no object
        "marks_only",  # a stray demos.npz, no run.json
    ],
)
def test_clear_previous_refuses_what_it_did_not_write_and_removes_nothing(tmp_path, spoil):
    """Any sign that the folder is not (only) an earlier collection: refused, left untouched."""
    out = tmp_path / "d"
    out.mkdir()
    if spoil == "marks_only":
        (out / "demos.npz").write_bytes(b"")
    else:
        earlier_collection(out, "plot.py" if spoil == "other_script" else "collect_demos.py")
    if spoil == "foreign_record":
        (out / "top" / "record9.txt").write_text("1 2 3\n")
    elif spoil == "no_index":
        (out / "index.csv").unlink()
    elif spoil == "bad_json":
        (out / "run.json").write_text("{not json")
    elif spoil == "json_list":
        (out / "run.json").write_text("[1, 2]")
    before = sorted((p.relative_to(out).as_posix(), p.read_bytes()) for p in out.rglob("*.*"))
    with pytest.raises(ValueError, match="not an earlier collect_demos.py run") as exc:
        collect_demos.clear_previous(out)
    if spoil == "foreign_record":  # the example named is the record it did not write
        assert "record9.txt" in str(exc.value)
    after = sorted((p.relative_to(out).as_posix(), p.read_bytes()) for p in out.rglob("*.*"))
    assert after == before


def test_features_of_stacks_the_columns_in_the_requested_order():
    """position (3), wrench (6) and quat (4) columns, in the order given; bad names refused."""
    from types import SimpleNamespace

    rec = SimpleNamespace(
        position=np.full((4, 3), 1.0), wrench=np.full((4, 6), 2.0),
        orientation=np.full((4, 4), 3.0), source="r.txt",
    )  # fmt: skip
    got = fit_promps.features_of(rec, ["wrench", "quat", "position"])
    np.testing.assert_array_equal(got[0], [2.0] * 6 + [3.0] * 4 + [1.0] * 3)
    assert fit_promps.features_of(rec, ["position"]).shape == (4, 3)
    with pytest.raises(ValueError, match="unknown feature 'speed'"):
        fit_promps.features_of(rec, ["position", "speed"])
    rec.orientation = None
    with pytest.raises(ValueError, match="'quat' needs orientations; r.txt has none"):
        fit_promps.features_of(rec, ["quat"])


def test_from_npz_groups_the_full_states_by_target_in_index_order(tmp_path, fake_simulation):
    """Columns of the requested features, one list per target, the index's order."""
    out = tmp_path / "demos"
    collect_demos.collect(HEIGHTS, 2, 0, out, progress=False)
    demos, times = fit_promps.from_npz(out, ["position", "quat", "wrench"])
    made = fake_demos(HEIGHTS, 2)
    assert list(demos) == list(TARGETS)
    for j, target in enumerate(TARGETS):
        for k in range(2):
            d = made[2 * j + k]
            np.testing.assert_array_equal(
                demos[target][k], np.c_[d["hand"], d["quat"], d["wrench"]]
            )
            np.testing.assert_array_equal(times[target][k], d["time"])


def test_fit_describes_the_model_it_saves(tmp_path, fake_simulation):
    """Tasks, demonstrations per task, mean end points, seed and env of the collection."""
    from predictor.serialization import load_model

    data, model = tmp_path / "demos", tmp_path / "models" / "heights" / "m.npz"
    collect_demos.collect(HEIGHTS, 3, 11, data, progress=False)
    desc = fit_promps.fit(data, model, config=fit_promps.DEFAULT_CONFIG)
    assert json.loads(model.with_suffix(".json").read_text()) == {**desc, "argv": desc["argv"]}
    made = fake_demos(HEIGHTS, 3, 11)
    assert desc["env"] == HEIGHTS and desc["data_seed"] == 11  # from run.json
    assert desc["tasks"] == list(TARGETS) and desc["n_demos"] == dict.fromkeys(TARGETS, 3)
    assert desc["features"] == ["position"] and desc["data"] == str(data)
    assert desc["model"] == str(model) and desc["script"] == "fit_promps.py"
    for j, target in enumerate(TARGETS):
        ends = [made[3 * j + k]["hand"][-1] for k in range(3)]
        np.testing.assert_allclose(desc["goal_points"][target], np.mean(ends, axis=0), atol=1e-6)
    loaded = load_model(model)
    assert (
        list(loaded.tasks_) == list(TARGETS) and loaded.n_basis == desc["model_params"]["n_basis"]
    )
    # the same folder without run.json: no seed is claimed, the env is the one given
    (data / "run.json").unlink()
    again = fit_promps.fit(data, tmp_path / "m2.npz", "icub_collab_env/FLT-v0", None)
    assert again["data_seed"] is None and again["env"] == "icub_collab_env/FLT-v0"


def test_fit_reads_the_features_of_its_config_section(tmp_path, fake_simulation):
    """Wrench features from the records; orientations only from the collection's demos.npz."""
    import yaml

    data = tmp_path / "demos"
    collect_demos.collect(HEIGHTS, 2, 0, data, progress=False)
    made = fake_demos(HEIGHTS, 2)
    for features, dims in ((["position", "wrench"], 9), (["position", "quat"], 7)):
        config = tmp_path / f"{features[1]}.yaml"
        section = {"features": features, "model": {"n_basis": 4, "noise": 1e-4}}
        config.write_text(yaml.safe_dump({HEIGHTS: section}))
        desc = fit_promps.fit(data, tmp_path / f"{features[1]}.npz", config=config)
        assert desc["features"] == features
        for j, target in enumerate(TARGETS):  # end points: positions only
            ends = [made[2 * j + k]["hand"][-1] for k in range(2)]
            np.testing.assert_allclose(desc["goal_points"][target], np.mean(ends, axis=0))
        from predictor.serialization import load_model

        assert load_model(tmp_path / f"{features[1]}.npz").n_dims_ == dims
    (data / "demos.npz").unlink()  # records only: they hold no orientation
    with pytest.raises(ValueError, match="'quat' needs orientations"):
        fit_promps.fit(data, tmp_path / "q.npz", config=tmp_path / "quat.yaml")
