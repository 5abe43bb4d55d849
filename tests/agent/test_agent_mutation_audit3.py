"""Agent and reference agents: documented behaviour a third mutation audit found unchecked.

Hand-made observations of the env's v0 layout and the session's small fitted model keep these
fast; each test checks what a docstring or docs/agent.md says, not incidental numbers.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import NDArray

from icub_collab_env.faithfulness import simulate_demos
from predictor.agent import ObsLayout, ProMPAgent, saturate
from predictor.recognition import IntentionModel

from .conftest import HEIGHTS, MOVED_LAYOUT, reach_obs, to_moved_layout, wrench_release_step

LAY = ObsLayout()


def release(agent: ProMPAgent, k_release: int = 40, size: int = LAY.size) -> NDArray[np.float32]:
    """Guide samples 0..k_release-1, let go at k_release; the action at the release."""
    agent.reset()
    for k in range(k_release):
        assert not np.any(agent.act(reach_obs(k, size=size)))
    return agent.act(reach_obs(k_release, contact=0.0, size=size))


# ---------------------------------------------------------------- the ProMP agent


def test_a_position_only_agent_on_the_sorting_observation_adds_no_turn(
    heights_model: IntentionModel,
) -> None:
    """act on the 35-element observation returns 6 numbers (the angular command too); without
    the quat feature there is no orientation to track, so the turn is zero and the palm
    command is the one of the 31-element observation."""
    plain, wide = ProMPAgent(heights_model), ProMPAgent(heights_model)
    a3 = release(plain)
    a6 = release(wide, size=LAY.size_with_quat)
    assert a3.shape == (3,) and a6.shape == (6,)
    np.testing.assert_array_equal(a6[:3], a3)
    np.testing.assert_array_equal(a6[3:], 0.0)
    later = reach_obs(60, contact=0.0, size=LAY.size_with_quat)
    np.testing.assert_array_equal(wide.act(later)[3:], 0.0)


F0 = np.array([0.0, 0.0, -2.4])


def test_the_wrench_detector_arms_past_1_newton_and_waits_for_0_3_newton(
    heights_model: IntentionModel,
) -> None:
    """docs/agent.md: the person holds once the force has moved more than 1 N from its first
    value, and has let go when it then stays within 0.3 N of it (5 steps)."""
    agent = ProMPAgent(heights_model, release="wrench")
    push = [F0] * 5 + [F0 + [0.0, 0.95, 0.0]] * 10 + [F0] * 10
    assert wrench_release_step(agent, push) is None  # never armed
    push = [F0] * 5 + [F0 + [0.0, 1.05, 0.0]] * 10 + [F0] * 10
    assert wrench_release_step(agent, push) == 19  # armed at 5, the 5th quiet sample is 19
    hold = [F0] * 5 + [F0 + [0.0, 1.05, 0.0]] * 5 + [F0 + [0.0, 0.0, 0.35]] * 10
    assert wrench_release_step(agent, hold) is None  # 0.35 N off: still held
    hold += [F0 + [0.0, 0.0, 0.25]] * 10
    assert wrench_release_step(agent, hold) == 24  # the 5th sample within 0.3 N


def test_reset_restarts_the_wrench_detector(heights_model: IntentionModel) -> None:
    """reset() forgets the episode: the next one needs the full 5 quiet steps again."""
    agent = ProMPAgent(heights_model, release="wrench")
    forces = [F0] * 5 + [F0 + [1.5, 0.0, 0.0]] + [F0 + [0.1, 0.0, 0.0]] * 10
    first = wrench_release_step(agent, forces)
    assert first == 10  # armed at 5 by a single push, the 5th quiet sample is 10
    assert wrench_release_step(agent, forces) == first


def test_an_unfitted_model_is_refused_as_not_fitted() -> None:
    """model must be a fitted IntentionModel: an unfitted one raises the package's
    NotFittedError, not an AttributeError from deep inside."""
    from predictor.promp import NotFittedError

    with pytest.raises(NotFittedError):
        ProMPAgent(IntentionModel())


def test_act_takes_an_array_like_observation(heights_model: IntentionModel) -> None:
    """act(obs) takes an array-like (a list too), and acts as on the array."""
    listed, arrayed = ProMPAgent(heights_model), ProMPAgent(heights_model)
    listed.reset()
    arrayed.reset()
    for k in range(46):
        obs = reach_obs(k, contact=float(k < 40))
        np.testing.assert_array_equal(listed.act(obs.tolist()), arrayed.act(obs))
    assert listed.phase == arrayed.phase == "tracking"
    assert listed.chosen_task == arrayed.chosen_task


@pytest.fixture(scope="module")
def demo() -> dict[str, NDArray[np.float64]]:
    """A held-out demonstration of 'top' (seeds apart from the model's)."""
    return next(d for d in simulate_demos(HEIGHTS, 1, seed=5000) if d["target_name"] == "top")


def release_demo(agent: ProMPAgent, demo: dict[str, NDArray[np.float64]], k_release: int) -> None:
    """Guide the demonstration's samples 0..k_release-1, let go at sample k_release."""
    agent.reset()
    for k in range(k_release + 1):
        obs = np.zeros(LAY.size)
        obs[LAY.time], obs[LAY.palm_pos] = demo["time"][k], demo["hand"][k]
        obs[LAY.contact] = float(k < k_release)
        agent.act(obs)


def test_the_agent_commits_when_the_posterior_passes_the_threshold(
    heights_model: IntentionModel, demo: dict[str, NDArray[np.float64]]
) -> None:
    """docs/agent.md: at the release the agent commits to the task whose posterior passed
    threshold (0.9); with undecided="stall" it stalls when none did."""
    agent = ProMPAgent(heights_model, undecided="stall")
    outcomes = []
    for k_release in range(20, 50, 2):
        release_demo(agent, demo, k_release)
        confidence = float(np.max(agent.recognition_.posterior))
        assert agent.stalled == (confidence < 0.9), (k_release, confidence)
        if not agent.stalled:
            assert agent.chosen_task == agent.recognition_.map_task
        outcomes.append((agent.stalled, confidence))
    assert {stalled for stalled, _ in outcomes} == {True, False}
    assert any(0.8 < c < 0.9 for _, c in outcomes)  # close calls: a tempered rule differs


@pytest.mark.parametrize("name", ["gain", "max_hand_speed"])
def test_a_zero_gain_or_speed_is_refused(heights_model: IntentionModel, name: str) -> None:
    """gain and max_hand_speed must be positive numbers: 0 is refused like a negative one (a
    zero speed would divide the command by zero)."""
    with pytest.raises(ValueError, match=f"{name} must be a positive number, got 0.0"):
        ProMPAgent(heights_model, **{name: 0.0})


def test_saturate_scales_into_the_unit_box_without_turning() -> None:
    """saturate divides by the largest absolute component when it exceeds 1; an empty command
    is returned as it is."""
    np.testing.assert_array_equal(saturate(np.array([0.5, -1.0, 0.2])), [0.5, -1.0, 0.2])
    np.testing.assert_allclose(saturate(np.array([1.0, -4.0, 2.0])), [0.25, -1.0, 0.5])
    assert saturate(np.zeros(0)).shape == (0,)


# ---------------------------------------------------------------- the reference agents


@pytest.mark.parametrize("kwargs", [{"gain": 0.0}, {"max_hand_speed": 0.0}])
def test_the_reference_agents_refuse_a_zero_gain_or_speed(kwargs: dict[str, float]) -> None:
    """ReleaseAgent: max_hand_speed and gain must be > 0, so 0 is refused too."""
    from predictor.references import HoldAgent, OracleAgent

    for cls in (HoldAgent, OracleAgent):
        with pytest.raises(ValueError, match="max_hand_speed and gain must be > 0"):
            cls(**kwargs)
        cls(**{name: 0.5 for name in kwargs})  # any positive value is allowed


def test_the_release_agents_take_an_array_like_observation() -> None:
    """act(obs) takes an array-like (a list too), and acts as on the array."""
    from predictor.references import ExtrapolateAgent, HoldAgent, OracleAgent

    info = {"target_position": [-0.3, 0.1, 0.2], "target_name": "box"}
    for make in (HoldAgent, ExtrapolateAgent, OracleAgent):
        listed, arrayed = make(), make()
        for agent in (listed, arrayed):
            agent.reset()
            if isinstance(agent, OracleAgent):
                agent.observe_info(info)
        for k in range(6):
            obs = reach_obs(k, contact=float(k < 3))
            obs[LAY.palm_vel] = [0.0, 0.0, 0.2]
            np.testing.assert_array_equal(listed.act(obs.tolist()), arrayed.act(obs))
        assert listed.phase == arrayed.phase == "autonomous"


def test_the_oracle_turns_the_palm_to_the_true_orientation() -> None:
    """docs/agent.md: for sorting the oracle also turns to the true orientation (info's
    target_quat), with the world-frame error as the angular command, in [-1, 1]."""
    from predictor.quaternion import quat_error_world
    from predictor.references import OracleAgent

    agent = OracleAgent()
    agent.reset()
    goal_q = np.array([np.cos(0.2), 0.0, 0.0, np.sin(0.2)])  # 0.4 rad about z
    agent.observe_info(
        {"target_position": [-0.3, 0.0, 0.2], "target_name": "box", "target_quat": goal_q}
    )
    assert not np.any(agent.act(reach_obs(0, size=LAY.size_with_quat)))
    omega = agent.act(reach_obs(1, contact=0.0, size=LAY.size_with_quat))[3:]
    error = quat_error_world(goal_q, np.array([1.0, 0.0, 0.0, 0.0]))
    assert np.abs(omega).max() > 0.1 and np.abs(omega).max() <= 1.0
    np.testing.assert_allclose(omega / np.linalg.norm(omega), error / np.linalg.norm(error))


def test_nearest_released_before_any_motion_still_heads_to_a_target() -> None:
    """A release on the first observation (release fraction 0 is allowed) leaves no motion to
    align with: nearest still picks one of the targets and returns an action in [-1, 1]."""
    from predictor.references import NearestAgent

    agent = NearestAgent({"up": [-0.26, -0.1, 0.35], "left": [-0.26, 0.2, 0.05]})
    agent.reset()
    action = agent.act(reach_obs(0, contact=0.0))  # at rest, at the start
    assert agent.chosen_task in ("up", "left")
    assert np.all(np.isfinite(action)) and np.abs(action).max() <= 1.0


def test_the_release_agents_read_the_observation_through_the_layout_they_are_given() -> None:
    """A layout with other indices: fed the same reach there, an agent acts the same."""
    from predictor.references import ExtrapolateAgent, NearestAgent

    moved, remap = MOVED_LAYOUT, to_moved_layout

    targets = {"up": [-0.26, -0.1, 0.35], "left": [-0.26, 0.2, 0.05]}
    for make in (ExtrapolateAgent, lambda **kw: NearestAgent(targets, **kw)):
        plain, other = make(), make(layout=moved)
        assert other.layout is moved
        plain.reset()
        other.reset()
        for k in range(12):
            obs = reach_obs(k, contact=float(k < 8))
            obs[LAY.palm_vel] = [0.0, 0.0, 0.2]
            a = plain.act(obs)
            np.testing.assert_array_equal(other.act(remap(obs)), a)
        assert np.abs(a).max() > 0.1  # moving after the release
        assert other.release_time_ == plain.release_time_ == 0.08


# ---------------------------------------------------------------- the evaluation


def test_make_agent_refuses_a_model_of_other_targets_on_an_env_without_a_spec(
    heights_model: IntentionModel,
) -> None:
    """make_agent raises ValueError (documented) for a model whose tasks are not the env's
    targets, naming the env, also for an env built without gym.make (no spec)."""
    from icub_collab_env.envs.collab_v0 import ICubCollabEnv
    from predictor.evaluation import make_agent

    bare = ICubCollabEnv(task="FLT")
    assert bare.spec is None
    with pytest.raises(ValueError, match="not the targets of ICubCollabEnv"):
        make_agent("promp", bare, model=heights_model)
    bare.close()


def test_evaluate_takes_release_fractions_0_and_1() -> None:
    """Release fractions in [0, 1]: both ends are allowed."""
    from predictor.evaluation import evaluate, make_env

    class Still:
        def predict(
            self, obs: NDArray[np.float64], state: object = None, episode_start: object = None,
            deterministic: bool = True,
        ) -> tuple[NDArray[np.float32], object]:  # fmt: skip
            return np.zeros(3, np.float32), state

    env = make_env("icub_collab_env/FLT-v0", max_episode_steps=2)
    results = evaluate(env, {"still": Still()}, [0.0, 1.0], 1)
    assert sorted(r.release for r in results) == [0.0, 1.0]
    env.close()
