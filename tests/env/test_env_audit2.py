"""``ICubCollabEnv`` against its class docstring, second audit.

The render rate and the human viewer, the ``obs_slices`` rows, the sorting success test, the
heights start posture, and the orientation reference: the fixed 2017 orientation on the
position-only tasks whatever ``orientation_reference``, the palm's at the release on sorting.
"""

import re
from pathlib import Path

import numpy as np
import pytest
from gymnasium.wrappers import RecordVideo

from icub_collab_env.envs.collab_v0 import ICubCollabEnv, observation_slices
from icub_collab_env.robot import quat_angle


@pytest.mark.parametrize("frame_skip", [1, 5])
def test_videos_play_at_the_control_rate(tmp_path, frame_skip):
    """Starting State: ``dt = 0.01`` s (100 Hz control) whatever ``frame_skip``; Gymnasium's
    ``render_fps`` metadata, which ``RecordVideo`` writes the video at, is that rate, so a
    recorded episode plays in real time."""
    env = ICubCollabEnv(task="FLT", frame_skip=frame_skip, render_mode="rgb_array")
    assert env.dt == pytest.approx(0.01)
    assert env.metadata["render_fps"] == round(1.0 / env.dt) == 100
    assert RecordVideo(env, str(tmp_path / "videos"), disable_logger=True).frames_per_sec == 100


@pytest.mark.parametrize("task", ["heights", "FLT"])
def test_orientation_reference_rule_has_no_effect_on_position_only_tasks(task):
    """Version History, v3: on ``heights`` and ``FLT`` the orientation reference is the fixed
    2017 orientation, so ``orientation_reference`` has no effect, even when the palm turns far
    (more than the 0.5 rad band of ``sorting``) from it."""
    envs = [ICubCollabEnv(task=task, orientation_reference=r) for r in ("project", "reject")]
    out = [env.reset(seed=3, options={"release_time": 0.0}) for env in envs]
    np.testing.assert_array_equal(out[0][0], out[1][0])
    fixed = out[0][1]["target_quat"]
    farthest = 0.0
    for _ in range(120):
        steps = [env.step(np.array([0.3, 0.0, 1.0])) for env in envs]
        np.testing.assert_array_equal(steps[0][0], steps[1][0])
        for env in envs:
            np.testing.assert_array_equal(env._quat_ref, fixed)
        farthest = max(farthest, steps[0][4]["orientation_error"])
    assert farthest > 0.8  # the palm left the 0.5 rad band around the reference


def documented_slices():
    """The rows that the Observation Space section names for ``obs_slices``: name -> slice."""
    doc = ICubCollabEnv.__doc__.split("## Observation Space")[1].split("##")[0]
    text = doc.split("`obs_slices` (on the unwrapped env")[1].split("Read it instead")[0]
    rows = re.findall(r"`(\w+)` \(?(\d+)(?:-(\d+))?", text)
    return {name: slice(int(a), int(b or a) + 1) for name, a, b in rows}


@pytest.mark.parametrize("task", ["heights", "sorting"])
def test_obs_slices_are_the_documented_rows(task):
    """``obs_slices`` names the rows of the Observation Space table, the halves ``force``
    (20-22) and ``torque`` (23-25) of ``wrench`` included; ``palm_quat`` only for sorting."""
    expected = documented_slices()
    assert {"wrench", "force", "torque", "palm_quat"} <= set(expected)
    if task != "sorting":
        del expected["palm_quat"]
    env = ICubCollabEnv(task=task)
    assert env.obs_slices == expected
    assert observation_slices(task == "sorting") == expected


def test_sorting_success_needs_both_the_distance_and_the_orientation():
    """Rewards: ``is_success`` when ``goal_distance <= success_radius`` and, for ``sorting``,
    the orientation error is below ``success_angle_deg``: either test alone is not enough."""
    cases = {(0.03, 180.0): False, (10.0, 180.0): True, (10.0, 1e-3): False}
    for (radius, angle), expected in cases.items():
        env = ICubCollabEnv(task="sorting", success_radius=radius, success_angle_deg=angle)
        _, info = env.reset(seed=0)
        assert info["goal_distance"] > 0.03 and 1e-3 < np.rad2deg(info["orientation_error"]) < 180
        assert info["is_success"] is expected, (radius, angle)
        _, _, _, _, info = env.step(np.zeros(6))
        assert info["is_success"] is expected, (radius, angle)


def test_heights_start_posture_is_the_recorded_start_angles():
    """docs/env.md, Robot model: at the seed-data README's start angles the palm is at the
    mean recorded start point (within 1 mm, as the README's figures to the millimetre), so the
    heights start posture is those angles (clipped to the joint limits at reset)."""
    text = (Path(__file__).resolve().parents[2] / "docs" / "env.md").read_text()
    angles = re.search(r"start angles \(([-\d., ]+)\) degrees", text).group(1)
    recorded = np.deg2rad([float(v) for v in angles.split(",")])
    env = ICubCollabEnv(task="heights", reset_noise_scale=0.0)
    np.testing.assert_array_equal(env.start_qpos, recorded)
    env.arm.set_joint_state(recorded)
    assert np.linalg.norm(env.arm.palm_pos - env.task_spec.start_point) < 1e-3


@pytest.mark.parametrize("rule", ["reject", "project"])
def test_sorting_orientation_reference_starts_from_the_palm_at_the_release(rule):
    """Action Space: the sorting orientation reference integrates the angular command from the
    palm's orientation when the person lets go (not from the one at the grasp: the person has
    turned the hand toward the drop orientation by then)."""
    env = ICubCollabEnv(task="sorting", orientation_reference=rule)
    _, info = env.reset(seed=2, options={"release_fraction": 0.6})
    grasp = env.arm.palm_quat
    while info["phase"] == "guided":  # until the person has let go (in the last step)
        _, _, _, _, info = env.step(np.zeros(6))
    palm = env.arm.palm_quat
    env.step(np.zeros(6))  # the first autonomous step, no rotation commanded
    assert quat_angle(palm, grasp) > 0.3
    np.testing.assert_allclose(env._quat_ref, palm, atol=1e-12)


class FakeViewer:
    """Stands in for MuJoCo's passive viewer (no display in the tests)."""

    def __init__(self, model, data):
        self.model, self.data, self.syncs, self.closed = model, data, 0, False

    def sync(self):
        self.syncs += 1

    def close(self):
        self.closed = True


@pytest.mark.parametrize("variable", ["DISPLAY", "WAYLAND_DISPLAY"])
def test_human_rendering_opens_the_viewer_when_a_display_is_set(monkeypatch, variable):
    """Arguments: ``render_mode="human"`` needs a display (X11 ``DISPLAY``, e.g. from
    ``xvfb-run``, or Wayland): with one, reset opens MuJoCo's passive viewer and every step
    and render updates it; close closes it."""
    from mujoco import viewer

    opened = []

    def launch_passive(model, data):
        opened.append(FakeViewer(model, data))
        return opened[-1]

    monkeypatch.setattr(viewer, "launch_passive", launch_passive)
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setenv(variable, ":99" if variable == "DISPLAY" else "wayland-0")
    env = ICubCollabEnv(task="FLT", render_mode="human")
    env.reset(seed=0)
    assert len(opened) == 1 and opened[0].model is env.model and opened[0].data is env.data
    env.step(np.zeros(3))
    assert env.render() is None
    assert opened[0].syncs == 3 and len(opened) == 1
    env.close()
    assert opened[0].closed
