"""The person's wrench is applied at the palm site, as ``mujoco.mj_applyFT`` would apply it.

``ICubArm.apply_palm_wrench`` writes the hand body's ``xfrc_applied`` (which acts at the body's
centre of mass) with the moment of the force about that centre added, so the joint torques it
produces are those of the force acting at the palm point (``l_hand_dh_frame``).
"""

import mujoco
import numpy as np

from icub_collab_env.envs.collab_v0 import ICubCollabEnv


def test_palm_wrench_gives_the_joint_torques_of_a_force_at_the_palm():
    env = ICubCollabEnv(task="heights")
    env.reset(seed=0)
    m, d, arm = env.model, env.data, env.arm
    rng = np.random.default_rng(0)
    for _ in range(5):
        force, torque = rng.normal(0.0, 10.0, 3), rng.normal(0.0, 0.5, 3)
        arm.apply_palm_wrench(force, torque)
        # xfrc_applied acts at the body's centre of mass
        xfrc = d.xfrc_applied[arm.hand_body]
        got = np.zeros(m.nv)
        mujoco.mj_applyFT(m, d, xfrc[:3], xfrc[3:], d.xipos[arm.hand_body], arm.hand_body, got)
        expected = np.zeros(m.nv)
        mujoco.mj_applyFT(m, d, force, torque, arm.palm_pos, arm.hand_body, expected)
        np.testing.assert_allclose(got, expected, atol=1e-10)
        assert np.linalg.norm(expected[arm.vadr]) > 0.1
    arm.clear_palm_wrench()
    assert np.all(d.xfrc_applied == 0.0)
