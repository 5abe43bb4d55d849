"""Env tests: the real iCub arm model, shared by the robot-layer tests, and edited URDFs."""

import xml.etree.ElementTree as ET

import mujoco
import pytest

from icub_collab_env import model as M
from icub_collab_env.robot import ICubArm


@pytest.fixture(scope="module")
def arm() -> ICubArm:
    """The arm on the built model with fresh data (one per test module: tests move it)."""
    model = M.load_model()
    return ICubArm(model, mujoco.MjData(model))


@pytest.fixture
def edited_urdf(tmp_path):
    """A function ``edit -> path``: the prepared (mesh paths resolved) URDF, changed in place by
    ``edit(root)`` and written to a file of ``tmp_path``."""

    def write(edit):
        text, _ = M.prepare_urdf(M.urdf_path())
        root = ET.fromstring(text)
        edit(root)
        path = tmp_path / "model.urdf"
        path.write_text(ET.tostring(root, encoding="unicode"))
        return path

    return write
