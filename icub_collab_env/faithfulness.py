"""Measured comparison of the simulation with the recorded 2017 demonstrations.

Used by ``tests/env/test_faithfulness.py``, ``scripts/collect_demos.py`` and the report in
``docs/env.md``. Run ``python -m icub_collab_env.faithfulness --help``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import gymnasium as gym
import mujoco
import numpy as np
from numpy.typing import NDArray

from icub_collab_env.model import load_model
from icub_collab_env.records import RECORD_TAIL_S, load_class, summarise
from icub_collab_env.robot import FIXED_QUAT, ICubArm, solve_ik

if TYPE_CHECKING:
    from icub_collab_env.envs.collab_v0 import ICubCollabEnv

#: Recorded classes per task: (task folder, v0 env id, class names in env target order).
RECORDED_TASKS = {
    "heights": ("icub_collab_env/Heights-v0", ("bottom", "middle", "top")),
    "FLT": ("icub_collab_env/FLT-v0", ("front", "left", "top")),
}


def versioned_id(env_id: str, version: str) -> str:
    """Return the id of another version of a registered env, e.g. ``FLT-v0`` to ``FLT-v1``.

    Parameters
    ----------
    env_id : str
        A registered id ending in ``-v<k>``.
    version : str
        ``"v0"``, ``"v1"``, ...

    Returns
    -------
    str
    """
    return env_id.rsplit("-v", 1)[0] + f"-{version}"


#: Time (s) a simulated demonstration goes on after the planned movement ends, like the person
#: who releases the haptic device's button shortly after stopping.
SETTLE_S = RECORD_TAIL_S


def ik_reach(
    seed_dir: str | Path, stride: int = 10, tasks: tuple[str, ...] = ("heights", "FLT")
) -> dict[str, Any]:
    """Solve the bounded IK for recorded hand positions, position first, fixed orientation second.

    Parameters
    ----------
    seed_dir : str or pathlib.Path
        The seed-data folder.
    stride : int
        Use every ``stride``-th sample of each demonstration.
    tasks : tuple of str
        Task folders to read.

    Returns
    -------
    dict
        ``n``, ``within_1cm`` (fraction), ``max_error_m``, ``orientation_median_deg``,
        ``orientation_p95_deg`` and the per-point arrays ``position_error``,
        ``orientation_deg``, ``z``.
    """
    model = load_model()
    arm = ICubArm(model, mujoco.MjData(model))
    points = []
    for task in tasks:
        for cls in sorted(p for p in (Path(seed_dir) / task).iterdir() if p.is_dir()):
            for traj in load_class(cls):
                points.append(traj[::stride])
    pts = np.vstack(points)
    pos_err = np.empty(len(pts))
    ori = np.empty(len(pts))
    for i, p in enumerate(pts):
        _, pos_err[i], ori[i] = solve_ik(arm, p, FIXED_QUAT)
    ori_deg = np.rad2deg(ori)
    return {
        "n": int(len(pts)),
        "within_1cm": float(np.mean(pos_err < 0.01)),
        "within_1mm": float(np.mean(pos_err < 0.001)),
        "max_error_m": float(pos_err.max()),
        "orientation_median_deg": float(np.median(ori_deg)),
        "orientation_p95_deg": float(np.percentile(ori_deg, 95)),
        "position_error": pos_err,
        "orientation_deg": ori_deg,
        "z": pts[:, 2],
    }


def simulate_demos(
    env_id: str,
    n_per_target: int,
    seed: int = 0,
    progress: bool = False,
    style: str | None = None,
    env: gym.Env | None = None,
) -> list[dict[str, Any]]:
    """Run full guided demonstrations (the person never lets go) and return their traces.

    Parameters
    ----------
    env_id : str
        A registered id.
    n_per_target : int
        Demonstrations per target.
    seed : int
        Seed of the first episode; episode ``k`` uses ``seed + k``.
    progress : bool
        Show a tqdm progress bar.
    style : str, optional
        Person style of every demonstration (default: drawn by the env).
    env : gymnasium.Env, optional
        An env of ``env_id`` to use instead of a new one (left open), e.g. with modified
        person styles.

    Returns
    -------
    list of dict
        Per demonstration: ``target_index``, ``target_name``, ``style``, ``time`` (n,),
        ``hand`` (n, 3), ``quat`` (n, 4), ``wrench`` (n, 6), ``qpos`` (n, 7), ``qvel`` (n, 7),
        ``human_wrench`` (n, 6: the person's force and torque at the palm during the step that
        led to the sample), ``stop_point`` (3,), ``seed``, ``style``.
    """
    own = env is None
    if env is None:
        env = gym.make(env_id)
    u = cast("ICubCollabEnv", env.unwrapped)
    n_targets = len(u.task_spec.target_names)
    jobs = [(t, k) for t in range(n_targets) for k in range(n_per_target)]
    if progress:
        from tqdm import tqdm

        jobs = tqdm(jobs, desc=env_id.split("/")[-1], unit="demo")
    out = []
    for i, (target, _) in enumerate(jobs):
        opts: dict[str, Any] = {"target": target, "full_demo": True}
        if style is not None:
            opts["style"] = style
        _, info = env.reset(seed=seed + i, options=opts)
        rows: dict[str, list] = {k: [] for k in ("time", "hand", "quat", "wrench", "qpos")}
        rows["qvel"], rows["human_wrench"] = [], []

        def record(u: ICubCollabEnv = u, rows: dict[str, list] = rows) -> None:
            rows["time"].append(float(u.data.time))
            rows["hand"].append(u.arm.palm_pos)
            rows["quat"].append(u.arm.palm_quat)
            rows["wrench"].append(u.arm.wrench())
            rows["qpos"].append(u.arm.qpos)
            rows["qvel"].append(u.arm.qvel)
            rows["human_wrench"].append(u.human_wrench)

        record()
        end = info["movement_end_time"] + SETTLE_S
        zero = np.zeros(cast(gym.spaces.Box, env.action_space).shape, dtype=np.float32)
        while info["time"] < end - 1e-9:
            _, _, _, trunc, info = env.step(zero)
            record()
            if trunc:
                break
        demo: dict[str, Any] = {k: np.array(v) for k, v in rows.items()}
        demo.update(
            target_index=info["target_index"],
            target_name=info["target_name"],
            style=info["style"],
            stop_point=info["stop_point"],
            seed=seed + i,
        )
        out.append(demo)
    if own:
        env.close()
    return out


def compare(
    seed_dir: str | Path, n_per_target: int = 20, seed: int = 0, version: str = "v0"
) -> dict[str, Any]:
    """Side-by-side statistics of recorded and simulated demonstrations per class.

    Parameters
    ----------
    seed_dir : str or pathlib.Path
        The seed-data folder.
    n_per_target : int
        Simulated demonstrations per target.
    seed : int
        First seed.
    version : str
        Env version to simulate (``"v0"``: ``Heights-v0`` and ``FLT-v0``; ``"v1"``: the v1 ids).

    Returns
    -------
    dict
        ``{task: {class: {"recorded": stats, "simulated": stats, "stop_error_m": ...}}}``
        with the statistics of :func:`icub_collab_env.records.summarise`.
    """
    result: dict[str, Any] = {}
    for task, (env_id, classes) in RECORDED_TASKS.items():
        demos = simulate_demos(
            versioned_id(env_id, version), n_per_target, seed=seed, progress=True
        )
        result[task] = {}
        for idx, cls in enumerate(classes):
            rec = load_class(Path(seed_dir) / task / cls)
            sim = [d for d in demos if d["target_index"] == idx]
            stop_err = [float(np.linalg.norm(d["hand"][-1] - d["stop_point"])) for d in sim]
            result[task][cls] = {
                "recorded": summarise(rec),
                "simulated": summarise([d["hand"] for d in sim]),
                "stop_error_within_3cm": float(np.mean(np.array(stop_err) < 0.03)),
                "stop_error_max_m": float(np.max(stop_err)),
            }
    return result


def success_radius_coverage(seed_dir: str | Path, radius: float = 0.03) -> dict[str, float]:
    """Fraction of recorded end points within ``radius`` of their class mean end point.

    Parameters
    ----------
    seed_dir : str or pathlib.Path
        The seed-data folder.
    radius : float
        Radius (m).

    Returns
    -------
    dict
        ``{"<task>/<class>": fraction, ..., "all": fraction}``.
    """
    out: dict[str, float] = {}
    hits: list[NDArray[np.bool_]] = []
    for task, (_, classes) in RECORDED_TASKS.items():
        for cls in classes:
            ends = np.array([t[-1] for t in load_class(Path(seed_dir) / task / cls)])
            inside = np.linalg.norm(ends - ends.mean(axis=0), axis=1) <= radius
            out[f"{task}/{cls}"] = float(inside.mean())
            hits.append(inside)
    out["all"] = float(np.concatenate(hits).mean())
    return out


def markdown_table(demos: dict[str, Any]) -> str:
    """Format the output of :func:`compare` as the side-by-side Markdown table of ``docs/env.md``.

    Parameters
    ----------
    demos : dict
        Output of :func:`compare`.

    Returns
    -------
    str
        The table (min / median / max per cell).
    """

    def cell(s: dict[str, float], key: str, scale: float = 1.0, fmt: str = "{:.2f}") -> str:
        vals = (s[f"{key}_min"], s[f"{key}_median"], s[f"{key}_max"])
        return " / ".join(fmt.format(v * scale) for v in vals)

    cols = (
        "class | n rec / sim | duration s, rec | sim | path length cm, rec | sim | "
        "initial dwell s, rec | sim | path / chord, rec | sim | end-point std cm, rec | sim"
    )
    lines = [f"| {cols} |", "|" + "---|" * 12]
    for task, classes in demos.items():
        for cls, s in classes.items():
            r, m = s["recorded"], s["simulated"]
            row = [
                f"{task}/{cls}",
                f"{int(r['n'])} / {int(m['n'])}",
                cell(r, "duration_s"),
                cell(m, "duration_s"),
                cell(r, "path_length_m", 100, "{:.1f}"),
                cell(m, "path_length_m", 100, "{:.1f}"),
                cell(r, "dwell_s"),
                cell(m, "dwell_s"),
                cell(r, "straightness"),
                cell(m, "straightness"),
                f"{r['end_std_m'] * 100:.2f}",
                f"{m['end_std_m'] * 100:.2f}",
            ]
            lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items() if not isinstance(v, np.ndarray)}
    return obj


def main(argv: list[str] | None = None) -> None:
    """Command line: print the faithfulness figures as JSON.

    Parameters
    ----------
    argv : list of str, optional
        Arguments (``sys.argv[1:]`` by default).
    """
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seed-data", default="../shared/seed-data", help="seed-data folder")
    parser.add_argument("--stride", type=int, default=1, help="IK: every n-th recorded sample")
    parser.add_argument("--n", type=int, default=20, help="simulated demos per target")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--version",
        default="v0",
        choices=("v0", "v1", "v2", "v3"),
        help="env version to simulate (default v0)",
    )
    parser.add_argument("--skip-ik", action="store_true")
    parser.add_argument("--json", help="also write the figures to this file")
    parser.add_argument(
        "--markdown", action="store_true", help="print the side-by-side table instead of JSON"
    )
    args = parser.parse_args(argv)
    out: dict[str, Any] = {}
    if not args.skip_ik:
        out["ik"] = _jsonable(ik_reach(args.seed_data, stride=args.stride))
    out["success_radius_coverage"] = success_radius_coverage(args.seed_data)
    out["version"] = args.version
    out["demos"] = compare(
        args.seed_data, n_per_target=args.n, seed=args.seed, version=args.version
    )
    text = json.dumps(out, indent=2)
    print(markdown_table(out["demos"]) if args.markdown else text)
    if args.json:
        Path(args.json).write_text(text + "\n")


if __name__ == "__main__":
    main()
