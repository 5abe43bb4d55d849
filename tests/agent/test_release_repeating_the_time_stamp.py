"""A release on an observation that repeats the last time stamp still recognises the last
guided sample (ProMPAgent docstring: "the last guided sample is always recognised")."""

import numpy as np

from icub_collab_env.faithfulness import simulate_demos
from predictor.agent import ObsLayout, ProMPAgent

from .conftest import HEIGHTS

LAY = ObsLayout()


def test_the_decision_at_a_repeated_time_stamp_does_not_depend_on_recognise_every(
    heights_model,
):
    demo = next(d for d in simulate_demos(HEIGHTS, 1, seed=5000) if d["target_name"] == "top")

    def obs_of(k, contact=1.0):
        obs = np.zeros(LAY.size)
        obs[LAY.time], obs[LAY.palm_pos] = demo["time"][k], demo["hand"][k]
        obs[LAY.contact] = contact
        return obs

    for k_last in (24, 35):  # 25 / 36 guided samples: not a multiple of 10
        agents = [ProMPAgent(heights_model, recognise_every=r, undecided="stall") for r in (1, 10)]
        for agent in agents:
            agent.reset()
            for k in range(k_last + 1):
                agent.act(obs_of(k))
            agent.act(obs_of(k_last, contact=0.0))  # let go, the same time stamp
        every, tenth = agents
        np.testing.assert_allclose(tenth.recognition_.posterior, every.recognition_.posterior)
        assert (tenth.stalled, tenth.chosen_task) == (every.stalled, every.chosen_task)
