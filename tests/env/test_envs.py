"""Invariants of every registered env id (issue 3): conformance, determinism, semantics."""

import ast
import inspect
import pickle
import re
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import icub_collab_env
from icub_collab_env.envs.collab_v0 import ICubCollabEnv

ENV_IDS = [eid for eid, _, _ in icub_collab_env.ENV_IDS]
#: Every registered version (the interface tests run on all of them).
ALL_IDS = [eid for eid, _, _ in icub_collab_env.ALL_ENV_IDS]
TERMS = ("reward_distance", "reward_orientation", "reward_ctrl")


def make(env_id, **kw):
    return gym.make(env_id, **kw)


def rollout(env, seed, n, options=None, action_seed=0):
    obs, info = env.reset(seed=seed, options=options)
    rng = np.random.default_rng(action_seed)
    out = [obs]
    rewards = []
    for _ in range(n):
        a = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        obs, r, term, trunc, info = env.step(a)
        out.append(obs)
        rewards.append(r)
        if term or trunc:
            break
    return np.array(out), np.array(rewards), info


def test_ids_registered_with_time_limit():
    for env_id, _, steps in icub_collab_env.ENV_IDS:
        spec = gym.spec(env_id)
        assert spec.namespace == "icub_collab_env"
        assert spec.max_episode_steps == steps
        assert isinstance(spec.entry_point, str)


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_gymnasium_check_env(env_id):
    env = make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_sb3_check_env(env_id):
    sb3 = pytest.importorskip("stable_baselines3.common.env_checker")
    env = make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3.check_env(env.unwrapped, warn=True)


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_same_seed_same_rollout_bit_for_bit(env_id):
    a_obs, a_rew, a_info = rollout(make(env_id), seed=3, n=150)
    b_obs, b_rew, b_info = rollout(make(env_id), seed=3, n=150)
    assert np.array_equal(a_obs, b_obs) and np.array_equal(a_rew, b_rew)
    assert a_info["release_time"] == b_info["release_time"]


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_initial_states_and_plans_vary_across_seeds(env_id):
    env = make(env_id)
    obs = []
    targets = set()
    releases = set()
    for seed in range(12):
        o, info = env.reset(seed=seed)
        obs.append(o)
        targets.add(info["target_index"])
        releases.add(info["release_time"])
    obs = np.array(obs)
    assert np.all(obs[:, :7].std(axis=0) > 0)
    assert len(targets) == len(env.unwrapped.task_spec.target_names)
    assert len(releases) == 12


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_pickle_round_trip_continues_identically(env_id):
    env = make(env_id)
    env.reset(seed=5)
    for _ in range(40):
        env.step(env.action_space.sample())
    clone = pickle.loads(pickle.dumps(env))
    for _ in range(60):
        a = env.action_space.sample()
        o1, r1, *_ = env.step(a)
        o2, r2, *_ = clone.step(a)
        assert np.array_equal(o1, o2) and r1 == r2


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_observation_in_space_and_reward_is_sum_of_terms(env_id):
    env = make(env_id)
    obs, info = env.reset(seed=1, options={"release_fraction": 0.3})
    assert env.observation_space.contains(obs)
    saw_auto = False
    for _ in range(300):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
        assert r == sum(info[k] for k in TERMS)
        if info["phase"] == "guided":
            assert info["action_ignored"]
        if info["action_ignored"]:
            assert r == 0.0
        else:
            saw_auto = True
            assert info["reward_distance"] == pytest.approx(-info["goal_distance"])
        if term or trunc:
            break
    assert saw_auto


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_info_keys(env_id):
    env = make(env_id)
    _, info = env.reset(seed=0, options={"target": 1})
    for key in (
        "target_index",
        "target_position",
        "release_time",
        "phase",
        "goal_distance",
        "is_success",
        "contact",
        "action_ignored",
    ):
        assert key in info
    assert info["target_index"] == 1 and info["phase"] == "guided" and info["contact"]


def test_target_by_name_and_observation_excludes_it():
    env = make("icub_collab_env/FLT-v0")
    o1, i1 = env.reset(seed=4, options={"target": "left", "release_fraction": 0.5})
    o2, i2 = env.reset(seed=4, options={"target": "top", "release_fraction": 0.5})
    assert i1["target_name"] == "left" and i2["target_name"] == "top"
    # The start state does not depend on the target: nothing in the observation reveals it.
    assert np.array_equal(o1, o2)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_full_demo_reaches_stopping_point(env_id):
    env = make(env_id)
    for seed in range(4):
        _, info = env.reset(seed=seed, options={"full_demo": True})
        while info["time"] < info["movement_end_time"] + 0.3:
            _, _, _, trunc, info = env.step(np.zeros(env.action_space.shape))
            assert info["phase"] == "guided" and info["contact"]
            if trunc:
                break
        palm = env.unwrapped.arm.palm_pos
        assert np.linalg.norm(palm - info["stop_point"]) < 0.03


def test_release_semantics():
    env = make("icub_collab_env/Heights-v0")
    _, info = env.reset(seed=2, options={"release_fraction": 0.25})
    plan = env.unwrapped.human.plan_
    assert info["release_time"] == pytest.approx(plan.dwell + 0.25 * plan.duration)
    assert info["release_fraction"] == pytest.approx(0.25)
    released = None
    while True:
        obs, _, _, trunc, info = env.step(np.zeros(3))
        if released is not None:
            assert info["phase"] == "autonomous" and not info["action_ignored"]
        if info["phase"] == "autonomous" and released is None:
            # The step in which the person let go: its action was still ignored.
            released = info["time"]
            assert info["action_ignored"]
            assert not info["contact"] and obs[26] == 0.0
            assert np.all(env.unwrapped.data.xfrc_applied == 0.0)
        if trunc:
            break
    assert info["release_time"] <= released < info["release_time"] + env.unwrapped.dt + 1e-9
    _, info = env.reset(seed=2, options={"release_time": 0.5})
    assert info["release_time"] == 0.5
    _, info = env.reset(seed=2, options={"release_fraction": 0.0})
    assert info["release_time"] == pytest.approx(env.unwrapped.human.plan_.dwell)


def test_default_release_fraction_range():
    """Drawn uniformly on the documented ``release_range`` (0.2, 0.6), not just inside it."""
    from scipy.stats import kstest

    env = make("icub_collab_env/Heights-v0")
    fracs = [env.reset(seed=s)[1]["release_fraction"] for s in range(40)]
    assert 0.2 <= min(fracs) and max(fracs) <= 0.6
    # a constant fraction (or a narrower range) would pass the bounds alone
    assert min(fracs) < 0.25 and max(fracs) > 0.55
    assert kstest(fracs, "uniform", args=(0.2, 0.4)).pvalue > 0.05


def test_autonomous_controller_reaches_goal():
    env = make("icub_collab_env/Heights-v0")
    for target in ("bottom", "top"):
        _, info = env.reset(seed=0, options={"target": target, "release_fraction": 0.3})
        u = env.unwrapped
        trunc = False
        while not trunc:
            a = np.zeros(3)
            if info["phase"] == "autonomous":
                a = np.clip((info["target_position"] - u.arm.palm_pos) * 10.0, -1, 1)
            _, _, _, trunc, info = env.step(a)
        assert info["is_success"] and info["goal_distance"] < 0.005


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_no_nan_under_random_and_extreme_actions(env_id):
    env = make(env_id)
    rng = np.random.default_rng(0)
    env.reset(seed=0, options={"release_fraction": 0.0})
    n = env.action_space.shape[0]
    for i in range(2000):
        if i % 400 < 200:
            a = rng.uniform(-3, 3, n)
        else:
            a = np.sign(rng.uniform(-1, 1, n)) * (1.0 if (i // 50) % 2 else -1.0)
        obs, _, term, trunc, _ = env.step(a)
        assert np.all(np.isfinite(obs)) and env.observation_space.contains(obs)
        if term or trunc:
            env.reset(options={"release_fraction": 0.0})
    qvel = env.unwrapped.arm.qvel
    assert np.all(np.abs(qvel) < 30.0)


def test_bad_inputs_raise_clear_errors():
    env = make("icub_collab_env/Heights-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.unwrapped.step(np.array([np.nan, 0.0, 0.0]))
    with pytest.raises(ValueError, match="shape"):
        env.unwrapped.step(np.zeros(4))
    # strings and complex numbers are not commands (numpy would cast them silently)
    for bad in (np.array(["1", "0", "0"]), np.array([1 + 2j, 0, 0]), [None, 0.0, 0.0]):
        with pytest.raises(ValueError, match="real numbers"):
            env.unwrapped.step(bad)
    obs, *_ = env.unwrapped.step([1, 0, 0])  # integer lists are numbers
    assert np.all(np.isfinite(obs))
    with pytest.raises(ValueError, match="bottom"):
        env.reset(options={"target": "sideways"})
    with pytest.raises(ValueError, match="index"):
        env.reset(options={"target": 7})
    for bad in (-0.1, 1.5, float("nan")):
        with pytest.raises(ValueError, match=r"\[0, 1\]"):
            env.reset(options={"release_fraction": bad})
    with pytest.raises(ValueError, match="release_time"):
        env.reset(options={"release_time": -1.0})
    with pytest.raises(ValueError, match="full_demo"):
        env.reset(options={"full_demo": True, "release_fraction": 0.5})
    with pytest.raises(ValueError, match="at most one"):
        env.reset(options={"release_time": 0.5, "release_fraction": 0.5})
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"targte": 0})
    with pytest.raises(ValueError, match="style"):
        env.reset(options={"style": "sloppy"})
    with pytest.raises(ValueError, match="task"):
        ICubCollabEnv(task="stacking")
    with pytest.raises(ValueError, match="render_mode"):
        ICubCollabEnv(render_mode="ascii")


def test_step_needs_a_completed_reset():
    """Stepping before any reset, or after a reset that failed, is refused by name."""
    import gymnasium

    # the unwrapped env: Gymnasium's passive checker cannot follow a first step that raised
    env = make("icub_collab_env/Heights-v3").unwrapped
    with pytest.raises(gymnasium.error.ResetNeeded, match="call reset"):
        env.step(np.zeros(3))
    with pytest.raises(TypeError, match="reset options must be a dict or None, got list"):
        env.reset(seed=0, options=[("target", "top")])
    with pytest.raises(gymnasium.error.ResetNeeded, match="last reset failed"):
        env.step(np.zeros(3))
    env.reset(seed=0)
    obs, *_ = env.step(np.zeros(3))
    assert np.all(np.isfinite(obs))
    # a failed reset ends the episode under way
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"targte": 0})
    with pytest.raises(gymnasium.error.ResetNeeded):
        env.step(np.zeros(3))


def test_out_of_range_actions_are_clipped():
    e1, e2 = make("icub_collab_env/Heights-v0"), make("icub_collab_env/Heights-v0")
    for e in (e1, e2):
        e.reset(seed=0, options={"release_fraction": 0.0})
    for _ in range(50):
        o1, *_ = e1.step(np.array([5.0, -7.0, 2.0]))
        o2, *_ = e2.step(np.array([1.0, -1.0, 1.0]))
    assert np.array_equal(o1, o2)


def test_rgb_array_rendering():
    env = make("icub_collab_env/Heights-v0", render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    img = env.render()
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8
    assert img.std() > 5.0
    env.close()


def test_human_render_without_display_fails_clearly(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    env = ICubCollabEnv(render_mode="human")
    with pytest.raises(RuntimeError, match="display"):
        env.reset(seed=0)


def _doc_arguments_table():
    doc = ICubCollabEnv.__doc__
    section = doc.split("## Arguments")[1].split("##")[0]
    rows = {}
    for line in section.splitlines():
        m = re.match(r"\s*\| `(\w+)` \| [^|]+ \| `?([^|`]+)`? \|", line)
        if m:
            rows[m.group(1)] = m.group(2).strip()
    return rows


def test_docstring_arguments_match_signature():
    rows = _doc_arguments_table()
    params = inspect.signature(ICubCollabEnv.__init__).parameters
    names = [p for p in params if p != "self"]
    assert list(rows) == names
    for name in names:
        assert ast.literal_eval(rows[name]) == params[name].default, name


def test_docstring_has_gymnasium_sections():
    doc = ICubCollabEnv.__doc__
    order = [
        "## Description",
        "## Action Space",
        "## Observation Space",
        "## Human Force",
        "## Rewards",
        "## Starting State",
        "## Episode End",
        "## Arguments",
        "## Version History",
    ]
    pos = [doc.index(s) for s in order]
    assert pos == sorted(pos)


def test_observation_table_matches_layout():
    for env_id in ENV_IDS:
        env = make(env_id).unwrapped
        n = env.observation_space.shape[0]
        assert n == (35 if env.task_spec.use_orientation else 31)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_obs_slices_match_assembled_observation(env_id):
    """``obs_slices`` names what ``_get_obs`` puts in the observation, for every id."""
    env = make(env_id)
    u = env.unwrapped
    sl = u.obs_slices
    n = env.observation_space.shape[0]
    has_quat = u.task_spec.use_orientation
    assert ("palm_quat" in sl) == has_quat
    # the blocks tile the observation: contiguous, in order, no gap, nothing left over
    blocks = sorted(
        (s for k, s in sl.items() if k not in ("force", "torque")), key=lambda s: s.start
    )
    assert blocks[0].start == 0 and blocks[-1].stop == n
    assert all(a.stop == b.start for a, b in zip(blocks, blocks[1:], strict=False))
    assert (sl["force"].start, sl["torque"].stop) == (sl["wrench"].start, sl["wrench"].stop)
    lo, hi = u.observation_space.low, u.observation_space.high
    np.testing.assert_array_equal(lo[sl["qpos"]], u.arm.lower - 0.1)
    np.testing.assert_array_equal(hi[sl["time"]], [60.0])
    obs, _ = env.reset(seed=4, options={"release_fraction": 0.3})
    zero = np.zeros(env.action_space.shape, np.float32)
    for _ in range(80):
        t = u.data.time
        np.testing.assert_array_equal(obs[sl["qpos"]], u.arm.qpos)
        np.testing.assert_array_equal(obs[sl["qvel"]], u.arm.qvel)
        np.testing.assert_array_equal(obs[sl["palm_pos"]], u.arm.palm_pos)
        np.testing.assert_array_equal(obs[sl["palm_vel"]], u.arm.palm_velocity()[0])
        wrench = np.clip(u.arm.wrench(), -200, 200)
        np.testing.assert_array_equal(
            obs[sl["wrench"]], np.clip(wrench, lo[sl["wrench"]], hi[sl["wrench"]])
        )
        np.testing.assert_array_equal(obs[sl["force"]], obs[sl["wrench"]][:3])
        assert obs[sl["contact"]].tolist() == [1.0 if u.human.holding(t) else 0.0]
        assert obs[sl["time"]].tolist() == [t]
        rel = u.arm.palm_pos - np.asarray(u.task_spec.start_sphere)
        np.testing.assert_array_equal(obs[sl["palm_rel_start"]], np.clip(rel, -1, 1))
        if has_quat:
            np.testing.assert_array_equal(obs[sl["palm_quat"]], u.arm.palm_quat)
        obs, *_ = env.step(zero)
    env.close()


def test_works_with_render_collection():
    from gymnasium.wrappers import RenderCollection

    env = RenderCollection(
        make("icub_collab_env/FLT-v0", render_mode="rgb_array", width=64, height=48)
    )
    env.reset(seed=0)
    for _ in range(3):
        env.step(np.zeros(3, dtype=np.float32))
    frames = env.render()
    assert len(frames) == 4 and frames[0].shape == (48, 64, 3)


def test_record_video(tmp_path):
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    folder = tmp_path / "videos"  # a new folder: RecordVideo warns when it would overwrite one
    venv = RecordVideo(
        make("icub_collab_env/FLT-v0", render_mode="rgb_array", width=64, height=48),
        str(folder),
        episode_trigger=lambda k: True,
    )
    venv.reset(seed=0)
    for _ in range(5):
        venv.step(np.zeros(3, dtype=np.float32))
    venv.close()
    assert list(folder.glob("*.mp4"))


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_actions_ignored_while_guided(env_id):
    e1, e2 = make(env_id), make(env_id)
    _, info = e1.reset(seed=9, options={"release_fraction": 0.5})
    e2.reset(seed=9, options={"release_fraction": 0.5})
    n = e1.action_space.shape
    while True:
        o1, _, _, _, i1 = e1.step(np.ones(n, dtype=np.float32))
        o2, _, _, _, _ = e2.step(-np.ones(n, dtype=np.float32))
        if i1["phase"] != "guided":
            break
        assert np.array_equal(o1, o2)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_no_constant_observation_elements(env_id):
    obs, _, _ = rollout(make(env_id), seed=2, n=400, options={"release_fraction": 0.3})
    assert np.all(obs.std(axis=0) > 0)


def test_palm_bounds_contain_the_whole_workspace():
    import mujoco

    from icub_collab_env.envs import collab_v0

    env = make("icub_collab_env/Heights-v0").unwrapped
    m, d, arm = env.model, mujoco.MjData(env.model), env.arm
    rng = np.random.default_rng(0)
    slack = collab_v0.JOINT_SLACK
    for _ in range(5000):
        d.qpos[arm.qadr] = rng.uniform(arm.lower - slack, arm.upper + slack)
        mujoco.mj_kinematics(m, d)
        p = d.site_xpos[arm.palm_id]
        assert np.all(p > collab_v0.PALM_LOW) and np.all(p < collab_v0.PALM_HIGH)
        assert np.all(np.abs(p - env.task_spec.start_sphere) < 1.0)


def test_gravity_compensated_arm_stays_put_without_a_person():
    still = {"stiffness": 0.0, "damping": 0.0, "rot_stiffness": 0.0, "rot_damping": 0.0}
    env = make("icub_collab_env/Heights-v0", human_kwargs=still)
    env.reset(seed=0, options={"full_demo": True})
    p0 = env.unwrapped.arm.palm_pos
    for _ in range(200):
        _, _, _, _, info = env.step(np.zeros(3))
    assert info["phase"] == "guided"
    assert np.linalg.norm(env.unwrapped.arm.palm_pos - p0) < 0.002


def test_person_force_moves_the_arm():
    env = make("icub_collab_env/Heights-v0")
    _, info = env.reset(seed=0, options={"full_demo": True, "target": "top"})
    p0 = env.unwrapped.arm.palm_pos
    forces = []
    while info["time"] < info["movement_end_time"]:
        _, _, _, _, info = env.step(np.zeros(3))
        forces.append(np.linalg.norm(info["human_wrench"][:3]))
    assert np.linalg.norm(env.unwrapped.arm.palm_pos - p0) > 0.15
    assert 0.5 < max(forces) <= 30.0


def test_full_demo_option_must_be_a_bool():
    """Bug 2: a truthy non-bool (``"False"``) used to turn a full demonstration on."""
    env = make("icub_collab_env/Heights-v3")
    for bad in ("False", "no", 0, 1, 1.0, np.array([True])):
        with pytest.raises(TypeError, match=f"full_demo must be a bool.*got {type(bad).__name__}"):
            env.reset(seed=0, options={"full_demo": bad})
    for value, full in ((True, True), (np.True_, True), (False, False), (np.False_, False),
                        (None, False)):  # fmt: skip
        _, info = env.reset(seed=0, options={"full_demo": value})
        assert (info["release_time"] == np.inf) == full, value
    _, info = env.reset(seed=0)
    assert np.isfinite(info["release_time"])


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"max_hand_speed": float("nan")}, r"max_hand_speed must be a finite number > 0, got nan"),
        ({"max_hand_speed": -1.0}, r"max_hand_speed must be a finite number > 0, got -1.0"),
        ({"max_hand_speed": 0.0}, r"max_hand_speed must be a finite number > 0, got 0.0"),
        ({"max_hand_rot_speed": float("inf")}, r"max_hand_rot_speed .*> 0, got inf"),
        ({"distance_weight": float("nan")}, r"distance_weight must be a finite number >= 0"),
        ({"orientation_weight": -0.1}, r"orientation_weight .*>= 0, got -0.1"),
        ({"ctrl_cost_weight": float("-inf")}, r"ctrl_cost_weight .*>= 0, got -inf"),
        ({"success_radius": 0.0}, r"success_radius must be a finite number > 0, got 0.0"),
        ({"success_angle_deg": float("nan")}, r"success_angle_deg .*> 0, got nan"),
        ({"reset_noise_scale": -1.0}, r"reset_noise_scale .*>= 0, got -1.0"),
        ({"frame_skip": 0}, r"frame_skip must be an integer >= 1, got 0"),
        ({"human_kwargs": {"damping": -100.0}}, r"damping must be a finite number >= 0, got -100"),
        ({"human_kwargs": {"stiffness": float("nan")}}, r"stiffness .*>= 0, got nan"),
        ({"human_kwargs": {"max_force": -1.0}}, r"max_force .*>= 0, got -1.0"),
        ({"human_kwargs": {"tremor_amplitude": -1e-4}}, r"tremor_amplitude .*>= 0"),
        ({"human_kwargs": {"stop_offset_std": float("inf")}}, r"stop_offset_std .*got inf"),
        ({"human_kwargs": {"scatter_std": -0.01}}, r"scatter_std .*>= 0, got -0.01"),
        ({"human_kwargs": {"duration_log_std": float("nan")}}, r"duration_log_std .*got nan"),
        ({"human_kwargs": {"max_torque": -1.0}}, r"max_torque .*>= 0, got -1.0"),
        ({"human_kwargs": {"bump_fraction": (0.2, 0.1)}}, r"bump_fraction .*low <= high"),
    ],
)
def test_constructor_numbers_are_checked(kwargs, match):
    """Bug 3: non-finite or wrong-sign numbers are refused at construction, by name."""
    with pytest.raises(ValueError, match=match):
        ICubCollabEnv(task="sorting", **kwargs)


def test_constructor_non_numbers_are_refused_by_type():
    for kwargs, match in (
        ({"frame_skip": 2.7}, r"frame_skip must be an integer >= 1, got float 2.7"),
        ({"frame_skip": True}, r"frame_skip must be an integer >= 1, got bool"),
        ({"max_hand_speed": "0.5"}, r"max_hand_speed must be a finite number > 0, got str"),
        ({"human_kwargs": {"damping": None, "stiffness": "400"}}, r"stiffness .*got str"),
    ):
        with pytest.raises(TypeError, match=match):
            ICubCollabEnv(task="heights", **kwargs)
    # numpy scalars and integers are numbers
    env = ICubCollabEnv(frame_skip=np.int64(5), max_hand_speed=np.float32(0.5), success_radius=1)
    assert env.frame_skip == 5 and env.max_hand_speed == 0.5 and env.success_radius == 1.0


def test_instability_raises_instead_of_continuing_from_a_reset_sim(tmp_path, monkeypatch):
    """Bug 3: MuJoCo's bad-acceleration warning (it resets the sim itself) is an error."""
    monkeypatch.chdir(tmp_path)  # MuJoCo writes the warning to MUJOCO_LOG.TXT in the cwd
    stiff = {"max_force": 1e6, "stiffness": 1e5, "damping": 0.0}
    env = make("icub_collab_env/Heights-v3", human_kwargs=stiff).unwrapped
    env.reset(seed=0, options={"full_demo": True})
    with pytest.raises(RuntimeError, match=r"unstable.*mjWARN_BADQACC.*reset\(\)"):
        for _ in range(200):
            _, _, _, _, info = env.step(np.zeros(3))
            assert info["time"] > 0.0  # the clock never goes back before the error
    with pytest.raises(gym.error.ResetNeeded, match="unstable"):
        env.step(np.zeros(3))
    env.reset(seed=1)  # a reset starts a new episode
    assert np.all(np.isfinite(env.step(np.zeros(3))[0]))


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_every_id_constructs_with_its_defaults_and_the_checks(env_id):
    env = make(env_id).unwrapped
    assert env.frame_skip == 5 and env.max_hand_speed == 0.5 and env.success_radius == 0.03
    assert env.orientation_reference == ("project" if env_id.endswith("-v3") else "reject")


def test_target_option_skips_its_draw_so_the_person_changes():
    """Documented in the reset options: the same seed with ``target`` is another person."""
    env = make("icub_collab_env/Heights-v3")
    obs0, info0 = env.reset(seed=0)
    obs1, info1 = env.reset(seed=0, options={"target": info0["target_name"]})
    assert info1["target_index"] == info0["target_index"]
    assert not np.array_equal(obs0, obs1)  # another start point
    assert not np.array_equal(info0["stop_point"], info1["stop_point"])
