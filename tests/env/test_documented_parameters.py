"""The model's and the controllers' parameters are the ones the documentation states.

The numbers are read from docs/env.md ("Robot model", the joint-limit table, "Controllers") and
from the seed-data README (the 2017 recording model's joint limits), not copied here, so the
code and its documentation cannot drift apart unnoticed. Other tests check these parameters
only through the module constants they are built from, or through the recorded rollouts of
``tests/env/test_versions.py``, which say that something changed but not what.
"""

import re
from pathlib import Path

import numpy as np
import pytest

from icub_collab_env import model as M
from icub_collab_env.robot import VELOCITY_LIMITS, CartesianController, CompliantFollower

DOC = Path(__file__).resolve().parents[2] / "docs" / "env.md"


def _doc() -> str:
    return " ".join(DOC.read_text().split())  # line breaks as spaces


def _numbers(text: str) -> list[float]:
    return [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?", text)]


def _find(pattern: str) -> str:
    match = re.search(pattern, _doc())
    assert match, f"docs/env.md no longer says {pattern!r}"
    return match.group(1)


def test_dynamics_are_those_of_docs_env_md(arm):
    """Timestep, armature, friction, damping and torque limits are docs/env.md's "Dynamics"."""
    model = arm.model
    dofs = arm.vadr
    assert model.opt.timestep == pytest.approx(float(_find(r"timestep (\d+) ms")) / 1000)
    armature = _numbers(_find(r"armature \(([^)]*)\) kg m"))
    np.testing.assert_allclose(model.dof_armature[dofs], armature, rtol=1e-12)
    friction = float(_find(r"joint friction loss ([\d.]+) N m"))
    np.testing.assert_allclose(model.dof_frictionloss[dofs], friction, rtol=1e-12)
    damping = float(_find(r"viscous damping of ([\d.]+) N m s/rad"))
    np.testing.assert_allclose(model.dof_damping[dofs], damping, rtol=1e-12)
    limits = _numbers(_find(r"torque limits \(([^)]*)\) N m"))
    np.testing.assert_allclose(arm.torque_limits, limits, rtol=1e-12)
    np.testing.assert_allclose(model.actuator_ctrlrange[arm.act_ids, 0], np.negative(limits))


def _limit_table():
    rows = re.findall(
        r"^\| `(\w+)` \| \[([^]]*)\] \| \[([^]]*)\] \| \[([^]]*)\] \|", DOC.read_text(), re.M
    )
    return {f"l_{name}": [tuple(_numbers(c)) for c in cols] for name, *cols in rows}


def test_joint_limit_table_of_docs_env_md(arm):
    """The URDF, 2017 and applied joint limits are those of docs/env.md's table (to 1 mrad)."""
    table = _limit_table()
    assert sorted(table) == sorted(M.ARM_JOINTS)
    _, meta = M.prepare_urdf(M.urdf_path())
    for i, name in enumerate(M.ARM_JOINTS):
        urdf, recording, applied = table[name]
        np.testing.assert_allclose(meta["urdf_limits"][name], urdf, atol=5e-4)
        np.testing.assert_allclose(M.RECORDING_LIMITS[name], recording, atol=5e-4)
        np.testing.assert_allclose((arm.lower[i], arm.upper[i]), applied, atol=5e-4)


@pytest.mark.seed_data
def test_recording_limits_are_those_of_the_seed_data_readme(seed_data):
    """RECORDING_LIMITS are the recording-model limits that the seed-data README lists."""
    text = " ".join((seed_data / "README.md").read_text().split())
    match = re.search(r"joint limits of the recording model \(rad;.*?\): (.*?\])\.", text)
    assert match, "the seed-data README no longer lists the recording-model limits"
    pairs = re.findall(r"\[(-?[\d.]+), (-?[\d.]+)\]", match.group(1))
    assert len(pairs) == len(M.ARM_JOINTS)
    for name, pair in zip(M.ARM_JOINTS, pairs, strict=True):
        np.testing.assert_allclose(M.RECORDING_LIMITS[name], np.array(pair, dtype=float))


def test_controller_parameters_are_those_of_docs_env_md(arm):
    """Velocity limits, PD frequency, control period and posture spring are docs/env.md's."""
    arm_speed, wrist_speed = _numbers(
        _find(r"joint velocity limits \((\d+ rad/s for the shoulder and elbow, \d+) rad/s")
    )
    expected = [wrist_speed if "wrist" in n else arm_speed for n in M.ARM_JOINTS]
    controller = CartesianController(arm)
    np.testing.assert_array_equal(VELOCITY_LIMITS, expected)
    np.testing.assert_array_equal(controller.velocity_limits, expected)
    omega = float(_find(r"computed-torque joint PD \(ωn = (\d+) rad/s\)"))
    assert controller.kp == pytest.approx(omega**2) and controller.kd == pytest.approx(2 * omega)
    assert controller.dt == pytest.approx(float(_find(r"Each (\d+) ms control step")) / 1000)
    stiffness, damping = _numbers(_find(r"posture spring \(([^)]*)\)"))
    follower = CompliantFollower(arm)
    assert (follower.stiffness, follower.damping) == (stiffness, damping)
