"""What the env does in each phase, as documented: the person's wrench while held, none after.

While held, the person's spring-damper wrench (computed from the palm state at the start of the
step) is what is applied to the hand and reported in ``info["human_wrench"]``; after the
release nothing is applied and the contact flag is 0. After the release the palm reference
integrates ``action * max_hand_speed`` and stays within 5 cm of the palm.
"""

import numpy as np
import pytest

from icub_collab_env.envs.collab_v0 import ICubCollabEnv


@pytest.mark.parametrize("calibration", ["v0", "v3"])
def test_reported_wrench_is_the_persons_and_vanishes_at_the_release(calibration):
    env = ICubCollabEnv(task="heights", human_calibration=calibration)
    _, info = env.reset(seed=5, options={"target": "top", "release_fraction": 0.5})
    arm, hand = env.arm, env.arm.hand_body
    n_held = 0
    for _ in range(150):
        t = float(env.data.time)
        lin, ang = arm.palm_velocity()
        force, torque = env.human.wrench(t, arm.palm_pos, lin, arm.palm_quat, ang)
        obs, _, _, _, info = env.step(np.ones(3))
        contact = obs[env.obs_slices["contact"]][0]
        assert info["contact"] == (contact == 1.0) == env.human.holding(info["time"])
        if info["contact"]:
            n_held += 1
            np.testing.assert_array_equal(info["human_wrench"], np.concatenate([force, torque]))
            np.testing.assert_array_equal(env.human_wrench, info["human_wrench"])
            np.testing.assert_array_equal(env.data.xfrc_applied[hand, :3], force)
            assert 0.0 < np.linalg.norm(force) <= 30.0 and np.linalg.norm(torque) <= 1.0
        else:
            assert contact == 0.0 and info["phase"] == "autonomous"
            np.testing.assert_array_equal(info["human_wrench"], np.zeros(6))
            np.testing.assert_array_equal(env.data.xfrc_applied, 0.0)
    assert 10 < n_held < 150


def test_the_persons_force_pulls_the_palm_toward_the_desired_point():
    env = ICubCollabEnv(task="FLT", human_kwargs={"tremor_amplitude": 0.0})
    _, info = env.reset(seed=0, options={"target": "left", "full_demo": True})
    cosines = []
    while info["time"] < info["movement_end_time"]:
        t = float(env.data.time)
        desired, _, _ = env.human.desired(t)
        lag = desired - env.arm.palm_pos
        _, _, _, _, info = env.step(np.zeros(3))
        f = info["human_wrench"][:3]
        if np.linalg.norm(lag) > 0.01:
            cosines.append(f @ lag / np.linalg.norm(f) / np.linalg.norm(lag))
    assert len(cosines) > 10 and np.median(cosines) > 0.9


def test_palm_reference_integrates_the_scaled_action_within_5_cm():
    env = ICubCollabEnv(task="heights", max_hand_speed=0.3)
    env.reset(seed=1, options={"release_time": 0.0})
    palm0 = env.arm.palm_pos
    action = np.array([0.5, -1.0, 2.0])  # the z command is clipped to 1
    env.step(action)  # first autonomous step: the reference starts at the palm
    np.testing.assert_allclose(env._pos_ref, palm0 + np.array([0.5, -1.0, 1.0]) * 0.3 * 0.01,
                               atol=1e-12)  # fmt: skip
    leads = []
    for _ in range(100):
        prev = env._pos_ref.copy()
        palm = env.arm.palm_pos
        env.step(np.array([0.0, 0.0, -1.0]))
        lead = float(np.linalg.norm(env._pos_ref - palm))
        leads.append(lead)
        assert lead <= 0.05 + 1e-12
        if lead < 0.05 - 1e-9:  # not projected: moved by the command only
            np.testing.assert_allclose(env._pos_ref - prev, [0.0, 0.0, -0.003], atol=1e-12)
    assert max(leads) == pytest.approx(0.05)  # the arm cannot follow down: the lead binds


def test_observation_is_clipped_to_its_bounds():
    env = ICubCollabEnv(task="heights")
    env.reset(seed=0, options={"release_time": 0.0})
    env.data.qvel[env.arm.vadr] = 100.0  # beyond the 30 rad/s bound
    obs = env._get_obs()
    np.testing.assert_array_equal(obs[env.obs_slices["qvel"]], 30.0)
    assert env.observation_space.contains(obs)
