"""Env versions (issue 3): v0, v1, v2 and v3 stay unchanged; the refitted humans conform."""

import sys
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import icub_collab_env
from icub_collab_env.envs.collab_v0 import ORI_LEAD_MAX, ICubCollabEnv
from icub_collab_env.human import (
    STYLES,
    STYLES_V1,
    STYLES_V2,
    ScriptedHuman,
    beta_phase,
    min_jerk,
    planned_path_length,
    skewed_phase,
)
from icub_collab_env.robot import quat_angle
from icub_collab_env.tasks import TASKS

V0_IDS = [eid for eid, _, _ in icub_collab_env.ENV_IDS]
V1_IDS = [eid for eid, _, _ in icub_collab_env.ENV_IDS_V1]
V2_IDS = [eid for eid, _, _ in icub_collab_env.ENV_IDS_V2]
V3_IDS = [eid for eid, _, _ in icub_collab_env.ENV_IDS_V3]

#: Plans drawn by the v0 ids at reset(seed=0) and reset(seed=1) on the committed v0 code:
#: (target index, style, dwell, duration, release time, stop point, bump). They depend only on
#: the generator's draws and a little arithmetic, so they hold across MuJoCo versions.
V0_PLANS = {
    "icub_collab_env/Heights-v0": [
        (2, "careful", 0.03032862002, 0.952514428804, 0.467414444959,
         (-0.313034044898, -0.101056966465, 0.266664548554),
         (0.0233437515, -0.00256567573, 0.004504421534)),
        (1, "careful", 0.094577197586, 1.208810090408, 0.810549224931,
         (-0.318778849151, -0.100354999631, 0.196683534964),
         (-0.012099305194, 7.8071351e-05, -0.004851253054)),
    ],
    "icub_collab_env/FLT-v0": [
        (2, "brisk", 0.000219080014, 0.556938691782, 0.255784770335,
         (-0.302034044898, -0.055056966465, 0.223664548554),
         (0.020035331112, -0.001058982974, 0.00298430543)),
        (1, "brisk", 0.043051465058, 0.716108204311, 0.46719868794,
         (-0.283778849151, -0.233354999631, 0.058683534964),
         (-0.011363293298, 0.000175744138, -0.012138969332)),
    ],
    "icub_collab_env/Sorting-v0": [
        (1, "steady", 0.050410775026, 0.705566243558, 0.374178052758,
         (-0.287034044898, -0.238056966465, 0.056664548554),
         (0.012858612547, 0.00079500572, 0.016397652707)),
        (0, "steady", 0.130721496983, 0.895414881784, 0.661071146868,
         (-0.324778849151, -0.111354999631, 0.070683534964),
         (-0.004936742149, 0.001415091106, -0.006847448685)),
    ],
}  # fmt: skip

#: Rollouts of every v0-v3 id (:func:`rollout_arrays`), recorded on the machine of 2026-12-14
#: by ``python tests/env/test_versions.py --write`` with the env code of commit 2d5e502. Until
#: then SHA-256 digests of the same rollouts pinned each version bit for bit, each measured on
#: the code of its version's commit; they held at 2d5e502 on the machine of 2026-12-13 but not
#: on this one: NumPy and MuJoCo choose their SIMD kernels by CPU, so the last ulp differs.
ROLLOUTS = Path(__file__).parent / "data" / "rollouts.npz"

#: A rollout restarted from a state moved by 1e-13 rad stays within 1e-11 of the original over
#: its 200 steps (every v3 id and Heights-v0, ``docs/results/env/rollout_sensitivity.py``):
#: ulp differences between CPUs do not
#: grow, while any change of the dynamics, the human or the reset moves it by far more.
ROLLOUT_ATOL = 1e-7


def rollout_arrays(env_id) -> dict[str, np.ndarray]:
    """Seeded rollouts: random actions after a release, then a full demonstration.

    Every 10th and the last step are kept.

    Returns
    -------
    dict of str to ndarray
        Per seed ``s`` (0: random actions after a release; 7: a full demonstration):
        ``<s>/obs`` (n, obs_dim), ``<s>/reward`` (n,), ``<s>/release_stop`` (4,): the release
        time and the stop point.
    """
    env = make(env_id)
    out = {}
    for seed, opts in ((0, None), (7, {"full_demo": True})):
        obs, info = env.reset(seed=seed, options=opts)
        rng = np.random.default_rng(seed)
        observations, rewards = [obs], [0.0]
        for _ in range(200):
            a = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
            obs, r, term, trunc, info = env.step(a)
            observations.append(obs)
            rewards.append(r)
            if term or trunc:
                break
        keep = sorted(set(range(0, len(rewards), 10)) | {len(rewards) - 1})
        out[f"{seed}/obs"] = np.asarray(observations, dtype=float)[keep]
        out[f"{seed}/reward"] = np.asarray(rewards, dtype=float)[keep]
        out[f"{seed}/release_stop"] = np.r_[info["release_time"], info["stop_point"]]
    return out


def make(env_id, **kw):
    with warnings.catch_warnings():
        # Gymnasium warns that a v0 id "is out of date" once a v1 exists; v0 is kept on purpose.
        warnings.simplefilter("ignore", DeprecationWarning)
        return gym.make(env_id, **kw)


def test_v1_ids_registered_like_v0():
    assert len(V1_IDS) == len(V0_IDS) == 3
    for (e0, t0, s0), (e1, t1, s1) in zip(
        icub_collab_env.ENV_IDS, icub_collab_env.ENV_IDS_V1, strict=True
    ):
        assert e1 == e0.replace("-v0", "-v1") and t1 == t0 and s1 == s0
        spec0, spec1 = gym.spec(e0), gym.spec(e1)
        assert spec1.max_episode_steps == spec0.max_episode_steps == s0
        assert spec1.entry_point == spec0.entry_point
        assert spec1.kwargs == {"task": t1, "human_calibration": "v1"}
        assert spec0.kwargs == {"task": t0}
    assert icub_collab_env.ALL_ENV_IDS == (
        icub_collab_env.ENV_IDS
        + icub_collab_env.ENV_IDS_V1
        + icub_collab_env.ENV_IDS_V2
        + icub_collab_env.ENV_IDS_V3
    )
    assert make(V1_IDS[0]).unwrapped.human.calibration == "v1"
    assert make(V0_IDS[0]).unwrapped.human.calibration == "v0"


@pytest.mark.parametrize("env_id", V0_IDS)
def test_v0_plans_unchanged(env_id):
    env = make(env_id)
    for seed, expected in enumerate(V0_PLANS[env_id]):
        _, info = env.reset(seed=seed)
        p = env.unwrapped.human.plan_
        target, style, dwell, duration, release, stop, bump = expected
        assert info["target_index"] == target and p.style == style
        np.testing.assert_allclose(
            [p.dwell, p.duration, p.release_time, *p.stop, *p.bump],
            [dwell, duration, release, *stop, *bump],
            rtol=1e-9,
            atol=1e-11,
        )
        assert p.skew == 1.0


@pytest.mark.parametrize("env_id", V0_IDS + V1_IDS + V2_IDS + V3_IDS)
def test_rollouts_unchanged(env_id):
    """Seeded rollouts of every version equal the recorded ones within ulp-level noise."""
    with np.load(ROLLOUTS) as data:
        name = env_id.split("/")[1]
        expected = {k.split(":", 1)[1]: data[k] for k in data.files if k.startswith(name + ":")}
    got = rollout_arrays(env_id)
    assert sorted(got) == sorted(expected)
    for key, value in got.items():
        assert value.shape == expected[key].shape, key
        np.testing.assert_allclose(value, expected[key], rtol=0, atol=ROLLOUT_ATOL, err_msg=key)


def test_a_changed_rollout_is_caught():
    """Negative control: a rollout of another version is far outside the tolerance."""
    with np.load(ROLLOUTS) as data:
        v2 = data["Heights-v2:0/obs"]
    v3 = rollout_arrays("icub_collab_env/Heights-v3")["0/obs"]
    assert v2.shape == v3.shape and np.abs(v2 - v3).max() > 1e3 * ROLLOUT_ATOL


def test_v2_ids_registered_like_v1():
    assert len(V2_IDS) == 3
    for (e1, t1, s1), (e2, t2, s2) in zip(
        icub_collab_env.ENV_IDS_V1, icub_collab_env.ENV_IDS_V2, strict=True
    ):
        assert e2 == e1.replace("-v1", "-v2") and t2 == t1 and s2 == s1
        assert gym.spec(e2).kwargs == {"task": t2, "human_calibration": "v2"}
        assert gym.spec(e2).max_episode_steps == s2
    assert make(V2_IDS[0]).unwrapped.human.styles is STYLES_V2


@pytest.mark.parametrize("env_id", V2_IDS)
def test_v2_plans_share_v1_draws_and_draw_recorded_shapes(env_id):
    """v2 draws the v1 person (style, dwell, stopping point) with its own profile and shape."""
    v2, v1 = make(env_id), make(env_id.replace("-v2", "-v1"))
    spec = v2.unwrapped.task_spec
    for seed in range(8):
        _, i2 = v2.reset(seed=seed)
        _, i1 = v1.reset(seed=seed)
        p2, p1 = v2.unwrapped.human.plan_, v1.unwrapped.human.plan_
        assert i2["target_index"] == i1["target_index"] and p2.style == p1.style
        # the same uniform draw of the dwell, in each version's range
        off = spec.human_v1[i2["target_index"]].dwell_offset_s
        (lo1, hi1), (lo2, hi2) = STYLES_V1[p1.style].dwell_s, STYLES_V2[p2.style].dwell_s
        assert (p2.dwell - off - lo2) / (hi2 - lo2) == pytest.approx(
            (p1.dwell - off - lo1) / (hi1 - lo1), abs=1e-9
        )
        np.testing.assert_array_equal(p2.stop, p1.stop)
        assert p2.profile == STYLES_V2[p2.style].profile and p1.profile is None
        target = spec.human_v1[i2["target_index"]]
        mean, std = np.asarray(target.path_mean), np.asarray(target.path_std)
        drawn = np.stack([p2.bump, p2.bump2])
        assert np.all(np.abs(drawn - mean) <= 6 * std + 1e-12)
        assert p1.bump2 is None


def test_v3_ids_registered_like_v2():
    assert [t for _, t, _ in icub_collab_env.ENV_IDS_V3] == ["heights", "FLT", "sorting"]
    assert len(V3_IDS) == 3
    for e3, t3, s3 in icub_collab_env.ENV_IDS_V3:
        e2 = e3.replace("-v3", "-v2")
        assert gym.spec(e3).kwargs == {"task": t3, "human_calibration": "v3"}
        assert gym.spec(e3).max_episode_steps == gym.spec(e2).max_episode_steps == s3
    latest = {t: e for e, t, _ in icub_collab_env.LATEST_ENV_IDS}
    assert latest == {
        "heights": "icub_collab_env/Heights-v3",
        "FLT": "icub_collab_env/FLT-v3",
        "sorting": "icub_collab_env/Sorting-v3",
    }
    assert icub_collab_env.LATEST_ENV_IDS == icub_collab_env.ENV_IDS_V3
    assert make(V3_IDS[0]).unwrapped.human.styles is STYLES_V2
    # the orientation-reference rule follows the version (v0-v2 keep theirs bit for bit)
    rules = {e: make(e).unwrapped.orientation_reference for e, _, _ in icub_collab_env.ALL_ENV_IDS}
    assert {e for e, r in rules.items() if r == "project"} == set(V3_IDS)
    assert {r for e, r in rules.items() if e not in V3_IDS} == {"reject"}


def _planned_length(plan) -> float:
    return planned_path_length(plan.start, plan.stop, plan.bump, plan.bump2)


@pytest.mark.parametrize("env_id", [e for e in V3_IDS if "Sorting" not in e])
def test_v3_keeps_v2_plans_inside_the_recorded_ranges_and_redraws_the_others(env_id):
    """A v3 plan is the v2 plan of the seed when that one lies inside, else a redrawn one."""
    from icub_collab_env.human import V3_PATH_MARGIN_M

    v3, v2 = make(env_id), make(env_id.replace("-v3", "-v2"))
    spec = v3.unwrapped.task_spec
    kept = redrawn = 0
    for seed in range(60):
        opts = {"full_demo": True}
        _, i3 = v3.reset(seed=seed, options=opts)
        _, i2 = v2.reset(seed=seed, options=opts)
        p3, p2 = v3.unwrapped.human.plan_, v2.unwrapped.human.plan_
        assert i3["target_index"] == i2["target_index"] and p3.style == p2.style
        lo, hi = spec.human_v1[i3["target_index"]].path_range_m
        lo, hi = lo + V3_PATH_MARGIN_M[0], hi - V3_PATH_MARGIN_M[1]
        assert lo <= _planned_length(p3) <= hi
        if np.array_equal(p3.stop, p2.stop):
            kept += 1
            np.testing.assert_array_equal(p3.bump, p2.bump)
            np.testing.assert_array_equal(p3.bump2, p2.bump2)
        else:
            redrawn += 1
            # redrawn only when v2's path was outside
            assert not lo <= _planned_length(p2) <= hi
    # most plans are v2's; the others show that the ranges bind (a negative control)
    assert kept >= 40 and redrawn >= 1


def test_v3_sorting_has_no_recorded_ranges_so_plans_are_v2s():
    a = ICubCollabEnv(task="sorting", human_calibration="v3")
    b = ICubCollabEnv(task="sorting", human_calibration="v2")
    for seed in range(6):
        a.reset(seed=seed)
        b.reset(seed=seed)
        pa, pb = a.human.plan_, b.human.plan_
        assert (pa.style, pa.dwell, pa.duration, pa.release_time) == (
            pb.style, pb.dwell, pb.duration, pb.release_time
        )  # fmt: skip
        np.testing.assert_array_equal(pa.stop, pb.stop)
    # so the full demonstrations (where the orientation reference is unused) are v2's too
    v3, v2 = make("icub_collab_env/Sorting-v3"), make("icub_collab_env/Sorting-v2")
    for env in (v3, v2):
        env.reset(seed=7, options={"full_demo": True})
    for _ in range(150):
        a = np.ones(6, np.float32)  # ignored while the person holds the hand
        assert np.array_equal(v3.step(a)[0], v2.step(a)[0])


def test_beta_phase():
    taus = np.linspace(0.0, 1.0, 401)
    for tau in taus:
        s, ds = beta_phase(tau, 3.0, 3.0)
        s0, ds0 = min_jerk(tau)
        assert s == pytest.approx(s0, abs=1e-12) and ds == pytest.approx(ds0, abs=1e-9)
    for a, b in ((2.0, 4.0), (3.5, 2.0)):
        s = np.array([beta_phase(t, a, b)[0] for t in taus])
        ds = np.array([beta_phase(t, a, b)[1] for t in taus])
        assert s[0] == 0.0 and s[-1] == pytest.approx(1.0) and np.all(np.diff(s) >= 0)
        assert ds[0] == 0.0 and ds[-1] == pytest.approx(0.0, abs=1e-9)
        np.testing.assert_allclose(np.gradient(s, taus)[1:-1], ds[1:-1], atol=0.02)
        assert taus[np.argmax(ds)] == pytest.approx((a - 1) / (a + b - 2), abs=0.005)


@pytest.mark.parametrize("task", sorted(TASKS))
def test_v0_is_the_default_construction(task):
    env_id = {t: e for e, t, _ in icub_collab_env.ENV_IDS}[task]
    a = make(env_id).unwrapped
    b = ICubCollabEnv(task=task)
    c = ICubCollabEnv(task=task, human_calibration="v0")
    outs = []
    for env in (a, b, c):
        obs, info = env.reset(seed=11)
        for _ in range(120):
            obs, *_ = env.step(np.full(env.action_space.shape, 0.3))
        outs.append((obs, info["release_time"], env.human.plan_.stop))
    for other in outs[1:]:
        assert np.array_equal(outs[0][0], other[0]) and outs[0][1] == other[1]
        assert np.array_equal(outs[0][2], other[2])


@pytest.mark.parametrize("env_id", V1_IDS)
def test_v1_plans_differ_from_v0_and_stay_in_range(env_id):
    v1 = make(env_id)
    v0 = make(env_id.replace("-v1", "-v0"))
    spec = v1.unwrapped.task_spec
    differ = 0
    for seed in range(10):
        _, i1 = v1.reset(seed=seed)
        _, i0 = v0.reset(seed=seed)
        p = v1.unwrapped.human.plan_
        style = STYLES_V1[p.style]
        assert p.skew == style.skew
        assert style.dwell_s[0] <= p.dwell - spec.human_v1[i1["target_index"]].dwell_offset_s
        bump = spec.human_v1[i1["target_index"]].bump_m
        assert bump[0] - 1e-12 <= np.linalg.norm(p.bump) <= bump[1] + 1e-12
        differ += i1["release_time"] != i0["release_time"]
    assert differ >= 8


@pytest.mark.parametrize("env_id", V1_IDS + V2_IDS)
def test_refitted_full_demos_reach_stopping_point(env_id):
    env = make(env_id)
    for seed in range(3):
        _, info = env.reset(seed=seed, options={"full_demo": True})
        while info["time"] < info["movement_end_time"] + 0.1:
            _, _, _, trunc, info = env.step(np.zeros(env.action_space.shape))
            assert info["contact"]
            if trunc:
                break
        assert np.linalg.norm(env.unwrapped.arm.palm_pos - info["stop_point"]) < 0.03


def test_calibration_arguments_are_checked():
    with pytest.raises(ValueError, match="human_calibration"):
        ICubCollabEnv(task="FLT", human_calibration="v9")
    with pytest.raises(ValueError, match="human_calibration"):
        ICubCollabEnv(task="FLT", human_kwargs={"calibration": "v1"})
    with pytest.raises(ValueError, match="calibration"):
        ScriptedHuman(calibration="v9")
    assert ScriptedHuman().tremor_amplitude == 0.0005 and ScriptedHuman().damping == 25.0
    h1 = ScriptedHuman(calibration="v1")
    assert h1.styles is STYLES_V1 and h1.damping == 40.0 and h1.tremor_amplitude == 0.0001
    assert ScriptedHuman(calibration="v1", damping=30.0).damping == 30.0
    assert set(STYLES_V1) == set(STYLES)


def test_skewed_phase():
    taus = np.linspace(0.0, 1.0, 201)
    for tau in taus:
        assert skewed_phase(tau, 1.0) == min_jerk(tau)
    for k in (1.4, 2.5):
        s = np.array([skewed_phase(t, k)[0] for t in taus])
        ds = np.array([skewed_phase(t, k)[1] for t in taus])
        assert s[0] == 0.0 and s[-1] == pytest.approx(1.0) and np.all(np.diff(s) >= 0)
        np.testing.assert_allclose(np.gradient(s, taus), ds, atol=0.05)
        half = 1 - 0.5 ** (1 / k)
        assert skewed_phase(half, k)[0] == pytest.approx(0.5)
        assert taus[np.argmax(ds)] <= half
        # Earlier onset than minimum jerk: 5 % of the way is reached sooner.
        mj = np.array([min_jerk(t)[0] for t in taus])
        assert np.argmax(s > 0.05) < np.argmax(mj > 0.05)


def test_sorting_v3_orientation_reference_stays_in_band_and_follows_rotation_commands():
    """The audit's lock (bug 1): translate only for 150 steps, then rotate."""
    env = make("icub_collab_env/Sorting-v3")
    u = env.unwrapped
    assert u.orientation_reference == "project"
    env.reset(seed=0, options={"release_time": 0.0})

    def step(action):
        palm = u.arm.palm_quat  # the band is about the palm the step starts from
        env.step(np.array(action, np.float32))
        lead = quat_angle(u._quat_ref, palm)
        assert lead <= ORI_LEAD_MAX + 1e-9
        # the palm turns little in one step, so it stays within the band after it too
        assert quat_angle(u._quat_ref, u.arm.palm_quat) <= ORI_LEAD_MAX + 0.05
        return lead

    leads = [step([0, 0, 1, 0, 0, 0]) for _ in range(150)]
    # the palm drifted far enough for the band to bind
    assert max(leads) > ORI_LEAD_MAX - 1e-6
    for axis in range(3):
        for sign in (-1.0, 1.0):
            q0 = u._quat_ref.copy()
            action = np.zeros(6)
            action[3 + axis] = sign
            for _ in range(20):
                step(action)
            assert quat_angle(q0, u._quat_ref) > 0.05, (axis, sign)


def test_orientation_reference_argument():
    """The rule can be chosen on any calibration; a wrong one is refused by name."""
    env = ICubCollabEnv(task="sorting", human_calibration="v2", orientation_reference="project")
    ref = ICubCollabEnv(task="sorting", human_calibration="v3")
    for e in (env, ref):
        e.reset(seed=3, options={"release_time": 0.0})
    for _ in range(60):  # same person (v3 on sorting is v2), same rule: same rollout
        a = np.array([0, 0, 1, 0.3, 0, 0])
        assert np.array_equal(env.step(a)[0], ref.step(a)[0])
    assert ICubCollabEnv(task="sorting", human_calibration="v3", orientation_reference="reject"
                         ).orientation_reference == "reject"  # fmt: skip
    with pytest.raises(ValueError, match=r"orientation_reference 'clamp'.*'reject', 'project'"):
        ICubCollabEnv(task="sorting", orientation_reference="clamp")


def _locked_explorations(env_id: str, n: int = 20) -> int:
    """Random-sign bang-bang episodes after which turning back toward the palm is ignored.

    Each episode (seed ``s``) releases at once, holds a random sign per action axis for 50 steps
    at a time for 400 steps, then commands the rotation toward the palm for 100 steps. It counts
    as locked when no step of those 100 changed the orientation reference.
    """
    from icub_collab_env.robot import quat_error

    env = make(env_id)
    u = env.unwrapped
    locked = 0
    for s in range(n):
        rng = np.random.default_rng(s)
        env.reset(seed=s, options={"release_time": 0.0})
        for k in range(400):
            if k % 50 == 0:
                sign = rng.choice([-1.0, 1.0], size=6)
            env.step(sign)
        changed = 0
        for _ in range(100):
            e = quat_error(
                u.arm.palm_quat, u._quat_ref
            )  # rotation taking the reference to the palm
            q0 = u._quat_ref.copy()
            env.step(np.concatenate([np.zeros(3), np.clip(e / (np.linalg.norm(e) + 1e-9), -1, 1)]))
            changed += not np.array_equal(q0, u._quat_ref)
        locked += changed == 0
    return locked


def test_sorting_v3_random_exploration_never_locks_the_orientation_reference():
    """The figure of the Version History: 16 of 20 explorations lock Sorting-v2, none v3."""
    assert _locked_explorations("icub_collab_env/Sorting-v3") == 0
    assert _locked_explorations("icub_collab_env/Sorting-v2") == 16


if __name__ == "__main__" and sys.argv[1:] == ["--write"]:
    arrays = {}
    for eid in V0_IDS + V1_IDS + V2_IDS + V3_IDS:
        for key, value in rollout_arrays(eid).items():
            arrays[f"{eid.split('/')[1]}:{key}"] = value
    ROLLOUTS.parent.mkdir(exist_ok=True)
    np.savez_compressed(ROLLOUTS, **arrays)
    print(f"wrote {ROLLOUTS} ({len(arrays)} arrays)")
