"""The README's result tables agree with the committed JSON they are taken from.

Each cell is compared at the precision it is printed with, so that a re-run that changes a
committed file, or an edit of the README, cannot leave the two apart without a failing test.
"""

import importlib.util
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
AGENT = ROOT / "docs" / "results" / "agent"
PREDICTOR = ROOT / "docs" / "results" / "predictor"
NUMBER = re.compile(r"-?\d+(?:\.\d+)?")


def table(header: str) -> list[list[str]]:
    """Cells of the README table whose header row starts with ``header`` (bold removed)."""
    lines = README.splitlines()
    start = [k for k, line in enumerate(lines) if line.startswith(header)]
    assert len(start) == 1, f"expected one README table starting {header!r}, found {len(start)}"
    rows = []
    for line in lines[start[0] + 2 :]:
        if not line.startswith("|"):
            break
        rows.append([c.strip().replace("**", "") for c in line.strip().strip("|").split("|")])
    return rows


def printed(value: float, text: str) -> str:
    """``value`` printed with the decimals of the number in ``text``."""
    decimals = len(text.split(".")[1]) if "." in text else 0
    return f"{value:.{decimals}f}"


def numbers(cell: str) -> list[str]:
    return NUMBER.findall(cell)


def rows_of(path: Path) -> list[dict]:
    return json.loads(path.read_text())


def row(rows: list[dict], **keys) -> dict:
    found = [r for r in rows if all(r.get(k) == v for k, v in keys.items())]
    assert len(found) == 1, f"expected one row with {keys}, found {len(found)}"
    return found[0]


#: README agent-table env -> committed evaluation (the 300-episode runs on v3).
AGENT_FILES = {
    "Heights-v3": "v3/eval300_heights.json",
    "FLT-v3": "v3/eval300_FLT.json",
    "Sorting-v3": "v3/eval_sorting.json",
    "Heights-v2": "v2/eval_heights.json",
    "FLT-v2": "v2/eval_FLT.json",
    "Heights-v1": "v1/eval_heights.json",
    "FLT-v1": "v1/eval_FLT.json",
    "Heights-v0": "v0/eval_Heights.json",
    "FLT-v0": "v0/eval_FLT.json",
}
AGENT_ROWS = table("| env | release | ProMP agent success |")


def test_the_agent_table_covers_every_committed_env():
    assert {r[0] for r in AGENT_ROWS} == set(AGENT_FILES)


@pytest.mark.parametrize("cells", AGENT_ROWS, ids=[f"{r[0]}@{r[1]}" for r in AGENT_ROWS])
def test_agent_table_row(cells):
    env, release, promp, goal, nearest, told, oracle = cells
    rows = rows_of(AGENT / AGENT_FILES[env])
    rel = float(numbers(release)[0]) / 100

    def get(agent, key):
        return row(rows, env=f"icub_collab_env/{env}", agent=agent, release=rel)[key]

    for cell, agent, key in (
        (promp, "promp", "success_pct"),
        (goal, "promp", "goal_err_median_mm"),
        (nearest, "nearest", "success_pct"),
        (told, "promp_true_duration", "success_pct"),
        (oracle, "oracle", "success_pct"),
    ):
        text = numbers(cell)[0]
        assert printed(get(agent, key), text) == text, f"{env} {release} {agent} {key}: {cell}"
    if "orientation" in promp:  # sorting: the median final orientation error
        text = numbers(promp)[1]
        assert printed(get("promp", "orientation_err_median_deg"), text) == text


#: README predictor-table row -> committed seed_eval runs (heights, FLT) and the method.
PREDICTOR_FILES = {
    "2017 pipeline": ("sim_heights_singles.json", "sim_FLT_singles.json", "2017"),
    "white noise": ("sim_heights_poolcv.json", "sim_FLT_poolcv.json", "pool-cv"),
    "fresh v1": ("v1sim_ou_heights_poolcv.json", "v1sim_ou_FLT_poolcv.json", "pool-cv"),
    "fresh v3": ("v3sim_ou_Heights_poolcv.json", "v3sim_ou_FLT_poolcv.json", "pool-cv"),
}
PREDICTOR_ROWS = table("| method | heights, 30 % observed |")


@pytest.mark.parametrize("cells", PREDICTOR_ROWS, ids=[r[0][:20] for r in PREDICTOR_ROWS])
def test_predictor_table_row(cells):
    label = [k for k in PREDICTOR_FILES if k in cells[0]]
    assert len(label) == 1, f"no committed source known for the README row {cells[0]!r}"
    heights, flt, method = PREDICTOR_FILES[label[0]]
    protocols = (("fraction", 0.3), ("window", 0.5))
    for cell, (name, (protocol, observed)) in zip(
        cells[1:], [(heights, p) for p in protocols] + [(flt, p) for p in protocols], strict=True
    ):
        r = row(rows_of(PREDICTOR / name), method=method, protocol=protocol, observed=observed)
        rec, rmse = numbers(cell)
        assert printed(r["recognition_pct"], rec) == rec, f"{name} {protocol}: {cell}"
        assert printed(r["rmse_mm"], rmse) == rmse, f"{name} {protocol}: {cell}"


def _compare_module():
    spec = importlib.util.spec_from_file_location("compare", ROOT / "scripts" / "compare.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


#: README RL-table method -> the committed runs (docs/results/rl/Heights-v0/<folder>).
RL_FOLDERS = {
    "SAC + history window": "sac@200000",
    "PPO + history window": "ppo@1000000",
    "RecurrentPPO (LSTM)": "recurrent_ppo@1000000",
    "PPO without history (lower bound)": "ppo_nohist@1000000",
    "SAC + HER told the goal (upper bound)": "sac_her@200000",
}


def test_rl_table_rows():
    compare = _compare_module()
    env = "icub_collab_env/Heights-v0"
    rl = compare.load_rl(ROOT / "docs" / "results" / "rl", env)
    promp_rows, _ = compare.load_promp(ROOT / "docs" / "results" / "rl", env)
    _, stats = compare.build_table(rl, promp_rows)
    cells_of = {r[0]: r for r in table("| method | training (per seed) |")}
    assert set(cells_of) == {"ProMP agent", *RL_FOLDERS}
    for method, folder in [("ProMP agent", "promp"), *RL_FOLDERS.items()]:
        _, _, success, goal = cells_of[method]
        shown = re.findall(r"(\d+(?:\.\d+)?)(?: ± (\d+))?", success)
        for (mean, std), rel in zip(shown, (0.3, 0.4), strict=True):
            m, s, _ = stats[folder]["success_pct"][rel]
            assert printed(m, mean) == mean, f"{method} success at {rel}: {success}"
            if std:
                assert f"{s:.0f}" == std, f"{method} success spread at {rel}: {success}"
        errs = sorted(round(stats[folder]["goal_err_median_mm"][rel][0]) for rel in (0.3, 0.4))
        want = f"{errs[0]} mm" if errs[0] == errs[1] else f"{errs[0]}-{errs[1]} mm"
        assert goal == want, f"{method} median goal error: {goal}, the runs give {want}"
