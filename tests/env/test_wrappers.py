"""The package's wrappers as Gymnasium wrappers: recreatable from a spec, honest about sorting."""

import gymnasium as gym
import numpy as np
import pytest

import icub_collab_env  # noqa: F401  (registers the ids)
from icub_collab_env.wrappers import GoalConditionedWrapper, HistoryWrapper


@pytest.mark.parametrize(
    "wrapper, kwargs, env_id",
    [
        (HistoryWrapper, {"window": 4, "stride": 3}, "icub_collab_env/Heights-v3"),
        (HistoryWrapper, {"window": 4, "stride": 3}, "icub_collab_env/Sorting-v3"),
        (GoalConditionedWrapper, {"reward_type": "dense"}, "icub_collab_env/FLT-v3"),
    ],
)
def test_wrapped_spec_recreates_the_wrapped_env(wrapper, kwargs, env_id):
    env = wrapper(gym.make(env_id), **kwargs)
    assert isinstance(env, gym.utils.RecordConstructorArgs)
    last = env.spec.additional_wrappers[-1]
    assert last.name == wrapper.__name__ and last.kwargs == kwargs
    again = gym.make(env.spec)
    assert type(again) is wrapper and again.observation_space == env.observation_space
    o1, _ = env.reset(seed=4)
    o2, _ = again.reset(seed=4)
    a = np.full(env.action_space.shape, 0.5, np.float32)
    for _ in range(30):
        o1, r1, *_ = env.step(a)
        o2, r2, *_ = again.step(a)
    for k in o1 if isinstance(o1, dict) else [None]:
        np.testing.assert_array_equal(o1[k] if k else o1, o2[k] if k else o2)
    assert r1 == r2


@pytest.mark.parametrize("env_id", [f"icub_collab_env/Sorting-v{v}" for v in range(4)])
def test_goal_conditioned_wrapper_refuses_sorting(env_id):
    """Sorting success also needs the orientation, so the sparse reward could not match it."""
    with pytest.raises(ValueError, match=r"position-only task .*got task 'sorting'.*is_success"):
        GoalConditionedWrapper(gym.make(env_id))


def test_goal_conditioned_sparse_reward_is_zero_exactly_on_success():
    env = GoalConditionedWrapper(gym.make("icub_collab_env/Heights-v3"))
    env.reset(seed=0, options={"target": "middle", "release_fraction": 0.0})
    seen = set()
    for _ in range(200):
        goal = env.unwrapped._goal - env.unwrapped.arm.palm_pos
        a = np.clip(goal / env.unwrapped.max_hand_speed / env.unwrapped.dt, -1, 1)
        _, r, _, _, info = env.step(a.astype(np.float32))
        assert (r == 0.0) == info["is_success"]
        seen.add(info["is_success"])
    assert seen == {True, False}
