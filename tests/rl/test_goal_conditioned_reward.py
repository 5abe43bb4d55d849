"""The goal-conditioned wrapper's reward, as documented: 0 exactly where the env counts a success.

The env's success test is ``goal_distance <= success_radius`` (inclusive), so the sparse reward
is ``0`` at the radius itself and ``-1`` beyond; the dense one is ``-distance``.
"""

import gymnasium as gym
import numpy as np
import pytest

import icub_collab_env  # noqa: F401  (registers the ids)
from icub_collab_env.wrappers import GoalConditionedWrapper


@pytest.mark.parametrize("radius", [0.03, 0.05])
def test_sparse_reward_is_zero_up_to_and_at_the_success_radius(radius):
    env = GoalConditionedWrapper(gym.make("icub_collab_env/Heights-v3", success_radius=radius))
    assert env.success_radius == radius
    ag = np.zeros((4, 3))
    dg = np.zeros((4, 3))
    dg[:, 1] = [0.0, radius, np.nextafter(radius, 1.0), 2 * radius]
    np.testing.assert_array_equal(env.compute_reward(ag, dg, None), [0.0, 0.0, -1.0, -1.0])
    dense = GoalConditionedWrapper(
        gym.make("icub_collab_env/Heights-v3", success_radius=radius), reward_type="dense"
    )
    r = dense.compute_reward(ag, dg, None)
    assert r.dtype == np.float32
    np.testing.assert_allclose(r, -dg[:, 1], rtol=1e-6)
