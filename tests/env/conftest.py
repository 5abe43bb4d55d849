"""Env tests: the real iCub arm model, shared by the robot-layer tests."""

import mujoco
import pytest

from icub_collab_env import model as M
from icub_collab_env.robot import ICubArm


@pytest.fixture(scope="module")
def arm() -> ICubArm:
    """The arm on the built model with fresh data (one per test module: tests move it)."""
    model = M.load_model()
    return ICubArm(model, mujoco.MjData(model))
