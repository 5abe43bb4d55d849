"""ProMPAgent (issue 5): observation layout, no use of info, seeded episodes, bad input."""

import inspect

import gymnasium as gym
import numpy as np
import pytest

import icub_collab_env  # noqa: F401
from icub_collab_env.robot import quat_error
from predictor import agent as agent_module
from predictor import references
from predictor.agent import ObsLayout, ProMPAgent, saturate, track_path
from predictor.evaluation import run_episode
from predictor.quaternion import quat_error_world

from .conftest import FLT, HEIGHTS

SORTING = "icub_collab_env/Sorting-v0"


@pytest.mark.parametrize("env_id", [HEIGHTS, SORTING])
def test_obs_layout_matches_env_state(env_id):
    """The named indices read what the env's Observation Space table says they hold."""
    env = gym.make(env_id)
    u = env.unwrapped
    lay = ObsLayout()
    obs, _ = env.reset(seed=3, options={"release_fraction": 0.3})
    zero = np.zeros(env.action_space.shape, np.float32)
    seen_release = False
    for _ in range(150):
        assert lay.check(obs) == (env_id == SORTING)
        np.testing.assert_allclose(obs[lay.palm_pos], u.arm.palm_pos)
        np.testing.assert_allclose(obs[lay.palm_vel], u.arm.palm_velocity()[0])
        np.testing.assert_allclose(obs[lay.wrench], np.clip(u.arm.wrench(), -200, 200))
        assert obs[lay.time] == pytest.approx(u.data.time)
        assert bool(obs[lay.contact]) == u.human.holding(u.data.time)
        if env_id == SORTING:
            q = obs[lay.palm_quat]
            assert abs(abs(q @ u.arm.palm_quat) - 1) < 1e-9
        seen_release |= obs[lay.contact] < 0.5
        obs, *_ = env.step(zero)
    assert seen_release
    env.close()


@pytest.mark.parametrize("env_id", [HEIGHTS, FLT, SORTING])
def test_obs_layout_from_env(env_id):
    """The layout read from the env's obs_slices (through gym.make's wrappers) is the default."""
    env = gym.make(env_id)
    lay = ObsLayout.from_env(env)
    assert lay == ObsLayout()
    assert ObsLayout.from_env(env.unwrapped) == lay
    from predictor.evaluation import make_agent

    assert make_agent("hold", env).layout == lay
    assert make_agent("oracle", env).layout == lay
    # a wrapper that changes the observation is refused, an env without obs_slices too
    flat = gym.wrappers.FlattenObservation(
        gym.wrappers.TransformObservation(
            env,
            lambda o: o[:10],
            gym.spaces.Box(-np.inf, np.inf, (10,), np.float64),
        )
    )
    with pytest.raises(ValueError, match="wrapper"):
        ObsLayout.from_env(flat)
    with pytest.raises(TypeError, match="obs_slices"):
        ObsLayout.from_env(gym.make("CartPole-v1"))
    env.close()


def test_layout_rejects_wrong_shapes():
    lay = ObsLayout()
    with pytest.raises(ValueError, match="shape"):
        lay.check(np.zeros(30))
    obs = np.zeros(31)
    obs[3] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        lay.check(obs)


def _random_unit_quats(rng, n):
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_quat_error_agrees_with_env():
    """The agent's quaternion error and the env's (MuJoCo) one are the same function."""
    # The agent and the reference agents use the one implementation of predictor.quaternion.
    assert agent_module.quat_error_world is quat_error_world
    assert references.quat_error_world is quat_error_world
    rng = np.random.default_rng(0)
    q_des, q = _random_unit_quats(rng, 500), _random_unit_quats(rng, 500)
    # small rotations, the -q hemisphere and identical orientations as well
    near = q_des + 1e-6 * rng.normal(size=q_des.shape)
    near /= np.linalg.norm(near, axis=1, keepdims=True)
    for other in (q, near, -q, q_des):
        for a, b in zip(q_des, other, strict=True):
            np.testing.assert_allclose(quat_error_world(a, b), quat_error(a, b), atol=1e-12)
    # world-frame convention: rotating q by exp(err) in the world frame gives q_des
    a, b = q_des[0], q[0]
    err = quat_error_world(a, b)
    angle = np.linalg.norm(err)
    assert 0 <= angle <= np.pi
    dq = np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * err / angle])
    w1, x1, y1, z1 = dq
    w2, x2, y2, z2 = b
    turned = np.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )
    assert abs(abs(turned @ a) - 1) < 1e-12


def test_saturate_keeps_direction():
    cmd = saturate(np.array([4.0, -2.0, 1.0]))
    np.testing.assert_allclose(cmd, [1.0, -0.5, 0.25])
    np.testing.assert_allclose(saturate(np.array([0.2, 0.1, 0.0])), [0.2, 0.1, 0.0])


def test_track_path_feed_forward_and_end():
    t = np.linspace(0, 1, 11)
    pos = np.c_[t * 0.1, 0 * t, 0 * t]
    vel = np.tile([0.1, 0, 0], (11, 1))
    a, _ = track_path(t, pos, vel, 0.5, np.array([0.05, 0, 0]), 10.0, 0.5)
    np.testing.assert_allclose(a, [0.2, 0, 0], atol=1e-12)  # on the path: feed-forward only
    a, i = track_path(t, pos, vel, 2.0, np.array([0.1, 0.01, 0]), 10.0, 0.5)
    np.testing.assert_allclose(a, [0, -0.2, 0], atol=1e-12)  # after the end: hold the goal
    assert i == 10


class PoisonedInfo(gym.Wrapper):
    """Replaces every piece of ``info`` that names the intended target with a wrong one."""

    def _poison(self, info):
        info = dict(info)
        info["target_index"] = (info["target_index"] + 1) % 3
        info["target_name"] = "poison"
        info["target_position"] = np.array([9.0, 9.0, 9.0])
        info["target_sphere"] = np.array([9.0, 9.0, 9.0])
        info["stop_point"] = np.array([9.0, 9.0, 9.0])
        info["release_time"] = -1.0
        info["movement_end_time"] = -1.0
        return info

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        return obs, self._poison(info)

    def step(self, action):
        obs, r, term, trunc, info = self.env.step(action)
        return obs, r, term, trunc, self._poison(info)


def test_agent_never_uses_info(heights_model):
    """Same actions with a poisoned info: the intended target never reaches the agent."""
    sig = inspect.signature(ProMPAgent.act)
    assert list(sig.parameters) == ["self", "obs"]
    assert not getattr(ProMPAgent, "uses_info", False)
    agent = ProMPAgent(heights_model)
    opts = {"target": "top", "release_fraction": 0.4}
    clean = run_episode(gym.make(HEIGHTS), agent, 11, opts, record=True)
    env = PoisonedInfo(gym.make(HEIGHTS))
    poisoned = run_episode(env, agent, 11, opts, record=True)
    np.testing.assert_array_equal(np.array(clean.actions), np.array(poisoned.actions))
    assert clean.chosen == poisoned.chosen


def test_seeded_episode_reaches_target(flt_model):
    env = gym.make(FLT)
    agent = ProMPAgent(flt_model, max_hand_speed=env.unwrapped.max_hand_speed)
    obs, info = env.reset(seed=7, options={"target": "top", "release_fraction": 0.4})
    agent.reset()
    actions = []
    while True:
        action, _ = agent.predict(obs, deterministic=True)
        assert env.action_space.contains(action)
        actions.append(action)
        obs, _, term, trunc, info = env.step(action)
        if term or trunc:
            break
    assert agent.chosen_task == "top" and agent.phase == "tracking"
    assert info["is_success"] and info["goal_distance"] < 0.03
    # zero actions while guided, a real command after the release
    n_guided = int(round(info["release_time"] / env.unwrapped.dt))
    assert not np.any(np.array(actions[: n_guided - 1]))
    assert np.abs(np.array(actions[n_guided + 1 : n_guided + 20])).max() > 0.05


def test_stall_when_undecided(heights_model):
    env = gym.make(HEIGHTS)
    agent = ProMPAgent(heights_model, threshold=1.0, undecided="stall")
    res = run_episode(env, agent, 2, {"target": 1, "release_fraction": 0.2}, record=True)
    assert res.stalled and res.chosen is None and res.recognised is False
    assert not np.any(np.array(res.actions))


def test_a_guidance_longer_than_every_demonstration_stalls(heights_model):
    """No training duration explains the block: the agent stalls instead of raising."""
    lay = ObsLayout()
    longest = heights_model.longest_block()
    n_guided = int(np.ceil(longest / 0.01)) + 20
    for undecided in ("commit", "stall"):
        agent = ProMPAgent(heights_model, undecided=undecided)
        agent.reset()
        obs = np.zeros(lay.size)
        for k in range(n_guided + 5):
            obs[lay.time] = 0.01 * k
            obs[lay.palm_pos] = [-0.26, -0.10 + 1e-3 * k, 0.05]
            obs[lay.contact] = 1.0 if k < n_guided else 0.0
            action = agent.act(obs)
            assert not np.any(action)
        assert agent.stalled and agent.chosen_task is None
        assert agent.predictor.stats().t_last <= longest


def test_a_softening_temperature_makes_the_agent_stall(heights_model):
    env = gym.make(HEIGHTS)
    opts = {"target": 2, "release_fraction": 0.6}
    plain = ProMPAgent(heights_model, undecided="stall", sticky=False)
    soft = ProMPAgent(heights_model, undecided="stall", sticky=False, temperature=1e-6)
    a = run_episode(env, plain, 3, opts)
    b = run_episode(env, soft, 3, opts)
    assert not a.stalled and a.chosen is not None
    assert b.stalled and b.chosen is None  # p ~ uniform: never past the threshold
    assert soft.recognition_.map_task == plain.recognition_.map_task
    with pytest.raises(ValueError, match="temperature"):
        ProMPAgent(heights_model, temperature=0.0)


def test_wrench_release_detection(heights_model):
    env = gym.make(HEIGHTS)
    contact = ProMPAgent(heights_model)
    wrench = ProMPAgent(heights_model, release="wrench")
    opts = {"target": 0, "release_fraction": 0.5}
    run_episode(env, contact, 4, opts)
    run_episode(env, wrench, 4, opts)
    assert wrench.release_time_ is not None
    assert 0.0 <= wrench.release_time_ - contact.release_time_ <= 0.15


def test_sb3_style_batch_and_episode_start(heights_model):
    agent = ProMPAgent(heights_model)
    env = gym.make(HEIGHTS)
    obs, _ = env.reset(seed=0)
    action, state = agent.predict(obs[None], state="s", episode_start=np.array([True]))
    assert action.shape == (1, 3) and action.dtype == np.float32 and state == "s"
    with pytest.raises(ValueError, match="batch"):
        agent.predict(np.stack([obs, obs]))


def test_bad_arguments(heights_model):
    with pytest.raises(ValueError, match="undecided"):
        ProMPAgent(heights_model, undecided="maybe")
    with pytest.raises(ValueError, match="release"):
        ProMPAgent(heights_model, release="telepathy")
    with pytest.raises(ValueError, match="dimensions"):
        ProMPAgent(heights_model, features=("position", "wrench"))
    with pytest.raises(ValueError, match="features"):
        ProMPAgent(heights_model, features=("velocity",))
    with pytest.raises(ValueError, match="gain"):
        ProMPAgent(heights_model, gain=-1.0)
    with pytest.raises(TypeError, match="fitted IntentionModel, got NoneType"):
        ProMPAgent(None)
    for kwargs, match in [
        ({"max_hand_speed": float("nan")}, "max_hand_speed must be a positive number"),
        ({"recognise_every": 0}, "recognise_every must be >= 1 and n_points >= 2"),
        ({"n_points": 1}, "recognise_every must be >= 1 and n_points >= 2"),
        ({"end_point": "anywhere"}, "end_point must be one of"),
        ({"end_point": "demos", "goal_points": {"top": [0, 0, 0]}}, "needs goal_points for every"),
        ({"duration_scale": 0.0}, "duration_scale must be > 0, got 0.0"),
    ]:
        with pytest.raises(ValueError, match=match):
            ProMPAgent(heights_model, **kwargs)


def test_true_duration_ceiling_reads_info_and_reaches(flt_model):
    from predictor.evaluation import make_agent

    env = gym.make(FLT)
    agent = make_agent("promp_true_duration", env, model=flt_model)
    assert agent.uses_info
    res = run_episode(env, agent, 7, {"target": "top", "release_fraction": 0.4})
    assert res.chosen == "top" and res.success
    with pytest.raises(RuntimeError, match="observe_info"):
        fresh = make_agent("promp_true_duration", env, model=flt_model)
        run_episode(env, type("NoInfo", (), {"predict": fresh.predict, "reset": fresh.reset})(), 7)


def test_sorting_agent_tracks_orientation():
    """Position + quaternion model: the agent turns the hand to the predicted drop gesture."""
    from icub_collab_env.faithfulness import simulate_demos
    from predictor.recognition import IntentionModel

    from .conftest import PARAMS

    demos = simulate_demos(SORTING, 6, seed=2000)
    names = ["front", "left"]
    ys = {
        n: [np.hstack([d["hand"], d["quat"]]) for d in demos if d["target_name"] == n]
        for n in names
    }
    ts = {n: [d["time"] for d in demos if d["target_name"] == n] for n in names}
    params = dict(PARAMS, noise=[1e-5] * 3 + [1e-4] * 4)
    model = IntentionModel(**params).fit(ys, ts)
    env = gym.make(SORTING)
    agent = ProMPAgent(model, features=("position", "quat"))
    res = run_episode(env, agent, 3, {"target": "left", "release_fraction": 0.4}, record=True)
    assert res.chosen == "left" and res.success
    assert res.orientation_error_deg < 15
    assert np.abs(np.array(res.actions)[:, 3:]).max() > 0.05


def test_true_duration_ceiling_with_arrival_model():
    """With a duration that ends at the arrival, the ceiling predicts the person's true end."""
    from icub_collab_env.faithfulness import SETTLE_S, simulate_demos
    from predictor.evaluation import make_agent
    from predictor.recognition import IntentionModel

    from .conftest import PARAMS

    demos = simulate_demos(FLT, 8, seed=1000)
    names = list(dict.fromkeys(d["target_name"] for d in demos))
    ys = {n: [d["hand"] for d in demos if d["target_name"] == n] for n in names}
    ts = {n: [d["time"] for d in demos if d["target_name"] == n] for n in names}
    model = IntentionModel(**{**PARAMS, "arrival_threshold": 0.01}).fit(ys, ts)
    env = gym.make(FLT)
    agent = make_agent("promp_true_duration", env, model=model)
    for seed, target in ((7, "top"), (8, "left")):
        res = run_episode(env, agent, seed, {"target": target, "release_fraction": 0.4})
        assert res.chosen == target and res.success
        end = env.unwrapped.human.plan_.end_time + SETTLE_S
        # the predicted movement ends where the person's does (within one sample)
        assert abs(agent.prediction_.end_time - end) <= 0.011, (agent.prediction_.end_time, end)
