"""Version 0 of the iCub collaborative reaching environment."""

from __future__ import annotations

import functools
import os
from collections.abc import Mapping
from typing import Any, cast

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from icub_collab_env.human import CALIBRATIONS, STYLES, HumanPlan, ScriptedHuman, check_number
from icub_collab_env.model import ARM_JOINTS, BuildOptions, Marker, load_model
from icub_collab_env.robot import (
    FIXED_QUAT,
    START_QPOS,
    CartesianController,
    CompliantFollower,
    ICubArm,
    move_palm,
    quat_angle,
    solve_ik,
)
from icub_collab_env.tasks import TASKS, TaskSpec

#: Bounds of the observed quantities (honest: the values are clipped to them, and the physics
#: keeps them well inside in practice).
QVEL_MAX = 30.0  # rad/s
PALM_LOW = np.array([-0.5, -0.6, -0.35])
PALM_HIGH = np.array([0.45, 0.3, 0.65])
PALM_VEL_MAX = 5.0  # m/s
FORCE_MAX = 200.0  # N
TORQUE_MAX = 20.0  # N m
JOINT_SLACK = 0.1  # rad beyond the (soft) joint limits
TIME_MAX = 60.0  # s; the observed time saturates there
ORI_LEAD_MAX = 0.5  # rad; the orientation reference stays this close to the palm (sorting)

#: Rules for the orientation reference of ``sorting`` (argument ``orientation_reference``):
#: ``"reject"`` (v0-v2) drops a rotation command that would take the reference more than
#: ``ORI_LEAD_MAX`` from the palm; ``"project"`` (v3) projects the reference back onto that
#: band along the geodesic from the palm at every autonomous step.
ORIENTATION_REFERENCES = ("reject", "project")

#: Blocks of the observation vector, in the order ``ICubCollabEnv._get_obs`` concatenates them:
#: (name, length). ``palm_quat`` is present only for tasks with an orientation (``sorting``).
OBS_BLOCKS: tuple[tuple[str, int], ...] = (
    ("qpos", 7),
    ("qvel", 7),
    ("palm_pos", 3),
    ("palm_vel", 3),
    ("wrench", 6),
    ("contact", 1),
    ("time", 1),
    ("palm_rel_start", 3),
    ("palm_quat", 4),
)


def observation_slices(use_orientation: bool) -> dict[str, slice]:
    """Named slices of the v0 observation (the rows of the Observation Space table).

    Parameters
    ----------
    use_orientation : bool
        Whether the observation ends with the palm quaternion (``sorting``).

    Returns
    -------
    dict of str to slice
        ``qpos``, ``qvel``, ``palm_pos``, ``palm_vel``, ``wrench`` (and its halves ``force``
        and ``torque``), ``contact``, ``time``, ``palm_rel_start`` and, with the orientation,
        ``palm_quat``; ``contact`` and ``time`` are slices of length 1.
    """
    out, start = {}, 0
    for name, n in OBS_BLOCKS:
        if name == "palm_quat" and not use_orientation:
            continue
        out[name] = slice(start, start + n)
        start += n
    w = out["wrench"].start
    out["force"], out["torque"] = slice(w, w + 3), slice(w + 3, w + 6)
    return out


@functools.cache
def _start_qpos(task: str) -> tuple[float, ...]:
    """Joint angles that put the palm at the task's mean start point with the fixed orientation."""
    spec = TASKS[task]
    model = load_model(_build_options(spec))
    arm = ICubArm(model, mujoco.MjData(model))
    arm.set_joint_state(START_QPOS)
    if np.linalg.norm(arm.palm_pos - np.array(spec.start_point)) < 1e-3:
        return tuple(START_QPOS)
    q, _, _ = solve_ik(arm, np.array(spec.start_point), FIXED_QUAT, orientation_weight=0.05)
    return tuple(q)


def _build_options(spec: TaskSpec) -> BuildOptions:
    markers = [Marker("start_sphere", spec.start_sphere, (0.2, 0.4, 0.9, 0.45))]
    for name, pos in zip(spec.target_names, spec.spheres, strict=True):
        markers.append(Marker(f"target_{name}", pos, (0.9, 0.25, 0.2, 0.45)))
    return BuildOptions(markers=tuple(markers))


class ICubCollabEnv(gym.Env):
    """
    ## Description

    A person takes the iCub's left hand and guides it physically toward one of several targets,
    lets go mid-reach, and the robot must finish the movement to the intended target on its own
    (Dermy et al., 2017). The arm is the official iCub model (`icub-models`, iCubErzelli02,
    real masses and inertias), torso locked, seven left-arm joints, built at run time and
    cached. Positions are in the iCub root frame (x backward, y to the robot's right, z up, m).

    While the person holds the hand the robot is a compliant follower (gravity compensated,
    low friction; the arm follows the person's force) and the agent's actions are ignored. After
    the release a Cartesian controller moves the palm as the agent commands: differential
    inverse kinematics, position first and the hand orientation as a secondary objective (the
    2017 fixed orientation, or the commanded one in `sorting`), joint-limit avoidance, joint
    velocity limits and motor torque limits. The agent never observes the intended target.

    Tasks (`task` argument): `heights` (targets bottom, middle, top), `FLT` (front, left, top),
    `sorting` (bins front and left, each with its own drop orientation).

    ## Action Space

    `Box(-1, 1, (3,), float32)`; `(6,)` for `sorting`. Ignored during the guided phase.

    | Num | Action | Min | Max | Scaling | Unit |
    |-----|--------|-----|-----|---------|------|
    | 0-2 | palm reference velocity, x y z (root frame) | -1 | 1 | `max_hand_speed` | m/s |
    | 3-5 | palm angular velocity (`sorting`) | -1 | 1 | `max_hand_rot_speed` | rad/s |

    The palm reference integrates the command and stays within 5 cm of the actual palm (a
    longer lead is projected back onto the 5 cm sphere). The `sorting` orientation reference
    integrates the angular command and stays within 0.5 rad of the palm orientation
    (`orientation_reference`): from v3 on (`"project"`) it is projected back to 0.5 rad along
    the geodesic from the palm at every autonomous step, with or without a rotation command;
    in v0-v2 (`"reject"`) a rotation that would leave the band is dropped, and nothing
    re-clamps the reference while the palm drifts, so it can end up outside the band and then
    ignore every rotation command (Version History, v3). Actions outside the box are clipped;
    NaN raises `ValueError`.

    ## Observation Space

    `Box(float64)`, 31 elements (35 for `sorting`):

    | Num | Observation | Min | Max | Name (MJCF) | Unit |
    |-----|-------------|-----|-----|-------------|------|
    | 0-6 | joint angles | limit - 0.1 | limit + 0.1 | `l_shoulder_pitch` ... `l_wrist_yaw` | rad |
    | 7-13 | joint velocities | -30 | 30 | same joints | rad/s |
    | 14-16 | palm position | (-0.5, -0.6, -0.35) | (0.45, 0.3, 0.65) | `l_hand_dh_frame` | m |
    | 17-19 | palm linear velocity | -5 | 5 | `l_hand_dh_frame` | m/s |
    | 20-22 | wrist force (hand frame) | -200 | 200 | sensor `wrist_force` | N |
    | 23-25 | wrist torque (hand frame) | -20 | 20 | sensor `wrist_torque` | N m |
    | 26 | contact flag (skin contact of the person) | 0 | 1 | | |
    | 27 | time since the start (saturates at 60 s) | 0 | 60 | | s |
    | 28-30 | palm position relative to the start sphere | -1 | 1 | site `start_sphere` | m |
    | 31-34 | palm quaternion w x y z (`sorting` only) | -1 | 1 | `l_hand_dh_frame` | |

    `obs_slices` (on the unwrapped env, a `dict[str, slice]`) names the rows: `qpos` (0-6),
    `qvel` (7-13), `palm_pos` (14-16), `palm_vel` (17-19), `wrench` (20-25, with its halves
    `force` 20-22 and `torque` 23-25), `contact` (26), `time` (27), `palm_rel_start` (28-30)
    and, for `sorting` only, `palm_quat` (31-34). Read it instead of hard-coding indices, e.g.
    `obs[env.unwrapped.obs_slices["palm_pos"]]`; `contact` and `time` are slices of length 1.

    Excluded: the intended target, the person's plan and the release time (the agent must infer
    the target from the guided part of the movement). The wrist wrench is what a sensor between
    forearm and hand measures: the person's wrench while held, plus the hand's weight (2.4 N)
    and inertia.

    `info` (ground truth, never observed): `target_index`, `target_name`, `target_position`
    (the goal point), `target_sphere`, `target_quat`, `stop_point` (this person's stopping
    point), `release_time`, `release_fraction`, `movement_end_time`, `style`, `phase`
    (`"guided"` or `"autonomous"`), `contact`, `human_wrench` (force and torque the person
    applied in the step), `action_ignored`, `goal_distance`, `orientation_error` (rad, to
    `target_quat`), `is_success`, `time`, and the reward terms.

    ## Human Force

    A scripted person (`icub_collab_env.human.ScriptedHuman`, seeded from `np_random`) grasps
    the hand at the start (contact flag 1) and pulls the palm with a spring-damper (400 N/m,
    25 N s/m, saturated at 30 N) toward a desired point. The point waits for an initial dwell,
    then follows a minimum-jerk profile on a curved path (a half-sine lateral bump of 2-15 % of
    the distance, in a random direction) to a person-specific stopping point: the target's
    recorded mean end point plus Gaussian person and episode offsets (0.6 cm and 0.5 cm per
    axis), with an 8-12 Hz tremor of at most 0.5 mm per axis. The person also turns the hand
    toward the goal orientation (1 N m/rad, saturated at 1 N m): the 2017 fixed orientation, or
    the drop gesture in `sorting`.

    | style | tasks | median movement (s) | planned dwell (s) |
    |-------|-------|---------------------|-------------------|
    | `fast` | heights | 0.55 | 0.02-0.12 |
    | `steady` | heights, sorting | 1.0 | 0.05-0.2 |
    | `careful` | heights, sorting | 1.35 | 0.03-0.15 |
    | `slow` | heights | 2.2 | 0.05-0.25 |
    | `brisk` | FLT, sorting | 0.7 (distance / 15 cm)^0.5 | 0-0.08 |

    Each episode draws a style uniformly from the task's styles and multiplies the duration by a
    log-normal factor (log std 0.15; 0.22 for `slow`). The person lets go at a fraction of the
    movement drawn uniformly from `release_range` (default 20-60 %), or as given in
    `reset(options=...)`;
    afterwards the force is zero and the contact flag drops. `human_kwargs` overrides the
    `ScriptedHuman` parameters (stiffness, damping, saturation, offsets, bump, tremor). The
    figures above are calibration v0; the v1 ids use `human_calibration="v1"` (Version History),
    where the per-target scatter and bump of `TaskSpec.human_v1` replace the offsets and the
    bump fraction, the v2 ids `human_calibration="v2"`, which adds the recorded speed
    profiles and path shapes, and the v3 ids `human_calibration="v3"`, which keeps the v2
    person within the recorded ranges (on `sorting`, which has no recorded ranges, it is the
    v2 person).

    ## Rewards

    `reward = reward_distance + reward_orientation + reward_ctrl`, each term in `info`, all zero
    while the person holds the hand (the agent's action has no effect then):

    - `reward_distance = -distance_weight * goal_distance`, where `goal_distance` (m) is the
      distance from the palm to the intended target's goal point (its nominal stopping point);
    - `reward_orientation = -orientation_weight * orientation_error` (rad, `sorting` only);
    - `reward_ctrl = -ctrl_cost_weight * |action|^2`.

    `info["is_success"]` is true when `goal_distance <= success_radius` (and, for `sorting`,
    the orientation error is below `success_angle_deg`). The default 3 cm radius is about twice
    the recorded end-point scatter (1 cm per axis, 1.7 cm root-mean-square in 3D): 96 % of the
    recorded end points lie within 3 cm of their class mean.

    ## Starting State

    The arm starts at rest with the palm at a start point drawn around the task's mean recorded
    start point with the recorded per-axis spread (std about 1.0, 0.6, 0.6 cm in x, y, z) in the
    2017 orientation: the joint angles that reach the mean start point, plus uniform noise of
    `reset_noise_scale` rad per joint (which varies the elbow posture), then moved to the drawn
    start point.
    The target is drawn uniformly. `dt = 0.01` s (100 Hz control, `frame_skip` physics substeps,
    2 ms each at the default 5, implicit-fast integrator).

    `reset(options=...)` accepts `target` (index or name), `release_fraction` (in [0, 1]),
    `release_time` (s, >= 0), `full_demo` (a `bool` or numpy bool, None meaning False: the
    person never lets go; anything else raises `TypeError`) and `style` (a name of the style
    table; a style of another task is allowed, e.g. a `slow` person on `FLT`).
    Giving `target` (or `release_fraction`) skips that random draw, so the generator's later
    draws shift and the same seed then gives a different person than without the option: with
    `target`, another start point, style, timing and stopping point; with `release_fraction`
    (drawn just before the tremor), another tremor.

    ## Episode End

    - Termination: never (reaching the goal is not a terminal state; the score is the goal error
      at the end).
    - Truncation: by the registered time limit, `max_episode_steps` (500 for `Heights-v0`, 300
      for `FLT-v0`, 400 for `Sorting-v0`; the same for every version).
    - An unstable simulation (MuJoCo's `mjWARN_BADQACC`: MuJoCo then resets the simulation
      to t = 0 itself) raises `RuntimeError` from `step` instead of continuing from the reset
      state; the episode is over and the next `step` needs a `reset()`. No finite action does
      this with the default arguments; extreme `human_kwargs` (e.g. stiffness 1e5 N/m with no
      damping) can.

    ## Arguments

    | Parameter | Type | Default | Description |
    |-----------|------|---------|-------------|
    | `task` | str | `"heights"` | `"heights"`, `"FLT"` or `"sorting"` |
    | `render_mode` | str or None | `None` | `"rgb_array"` or `"human"` |
    | `frame_skip` | int | `5` | physics substeps per step |
    | `max_hand_speed` | float | `0.5` | m/s at action 1 |
    | `max_hand_rot_speed` | float | `2.0` | rad/s at action 1 (`sorting`) |
    | `distance_weight` | float | `1.0` | weight of `reward_distance` |
    | `orientation_weight` | float | `0.1` | weight of `reward_orientation` |
    | `ctrl_cost_weight` | float | `0.0` | weight of `reward_ctrl` |
    | `success_radius` | float | `0.03` | m |
    | `success_angle_deg` | float | `20.0` | degrees (`sorting`) |
    | `release_range` | tuple | `(0.2, 0.6)` | default release fractions |
    | `reset_noise_scale` | float | `0.01` | rad |
    | `human_kwargs` | dict or None | `None` | passed to `ScriptedHuman` |
    | `human_calibration` | str | `"v0"` | `"v0"`, `"v1"`, `"v2"` or `"v3"` (Version History) |
    | `orientation_reference` | str or None | `None` | `"project"`, `"reject"`; None: by version |
    | `width` | int | `640` | render width |
    | `height` | int | `480` | render height |
    | `camera_name` | str | `"side"` | render camera |

    `orientation_reference` is the `sorting` orientation reference's rule (Action Space); None
    means the version's: `"reject"` for `human_calibration` v0-v2, `"project"` for v3.

    The numbers are checked at construction: `frame_skip` an integer >= 1; `max_hand_speed`,
    `max_hand_rot_speed`, `success_radius` and `success_angle_deg` finite and > 0; the
    weights and `reset_noise_scale` finite and >= 0 (`ScriptedHuman` checks the
    `human_kwargs` numbers, finite and >= 0). A wrong one raises `ValueError` (`TypeError`
    for a non-number) naming the argument, what was expected and what came.

    `render_mode="human"` needs a display (`xvfb-run` on a headless machine). Headless,
    Gymnasium's `check_env` needs `skip_render_check=True`, since it opens every declared
    render mode, `"human"` included.

    ```python
    import gymnasium as gym
    import icub_collab_env  # registers the ids

    env = gym.make("icub_collab_env/Heights-v0", render_mode="rgb_array")
    obs, info = env.reset(seed=0, options={"target": "top", "release_fraction": 0.4})
    ```

    ## Version History

    - v3 (`Heights-v3`, `FLT-v3`, `Sorting-v3`; `human_calibration="v3"`). Spaces, reward
      and time limits are v2's. What changed, and why:
      - Heights-v3 and FLT-v3, the v2 person kept within the recorded support: after the v2
        draws, the stopping point and path shape are redrawn while the planned path length
        lies outside the recorded range of the class (`TargetHuman.path_range_m`, less 3 / 6 mm
        at the lower / upper end for what the follower adds), and the dwell and duration while
        the planned 5 mm onset or the planned recording length lies outside the recorded dwell
        or duration range (`dwell_range_s`, `duration_range_s`). So a v3 episode whose first
        draw lies inside (68-95 % of them, depending on the class) is the v2 episode of the
        same seed. Why: in v2 a few simulated extremes fell outside the recorded ones
        (heights/bottom shortest path 6.2 cm against 6.9, FLT/left longest 23.4 against 22.2,
        heights/middle longest dwell 0.45 s against 0.42; `docs/env.md`, "v3").
      - Sorting-v3, the orientation reference kept within its band (`orientation_reference`
        defaults to `"project"` for calibration v3): a rotated reference more than 0.5 rad from
        the palm is moved back to 0.5 rad along the geodesic from the palm, and so is a
        reference the palm has drifted away from, at every autonomous step, with or without a
        rotation command. Why: in v0-v2 such a rotation was dropped instead, and nothing
        re-clamped the reference when the position task turned the palm, so the reference
        could lock outside the band (after a pure vertical command, for instance) and
        ignore every rotation command until the palm happened to come back: after 4 s of
        random-sign bang-bang exploration, 16 of 20 Sorting-v2 episodes ignored 1 s of
        commands turning back toward the palm, and no Sorting-v3 episode did
        (`tests/env/test_versions.py`). No sorting person was recorded, so the Sorting-v3
        person is the v2 person of the same seed, and its full demonstrations are Sorting-v2's
        (the reference is only used after the release).
      - Why an argument and not a calibration: the rule belongs to the robot's controller, not
        to the person, so it is its own constructor argument, whose default follows
        `human_calibration` (the version) so that the v0-v2 ids keep their rule bit for bit
        and the v3 ids get the fixed one; it can be set either way on any calibration. On
        `heights` and `FLT` it has no effect (their orientation reference is the fixed 2017
        orientation), so Heights-v3 and FLT-v3 roll out as before Sorting-v3 existed.
    - v2 (`Heights-v2`, `FLT-v2`, `Sorting-v2`; `human_calibration="v2"`): the v1 person with the
      speed profile and the path shape refitted to what a recogniser sees in the first 20-40 %
      of a recording. Everything else (durations, dwell, stopping point, robot, spaces, reward,
      time limits) is v1's, and the same seed draws the same style, dwell quantile and stopping
      point as v1. What changed, and why:
      - speed profile: a Beta(a, b) profile per style (`human.beta_phase`; minimum jerk is
        (3, 3)), fitted with `scripts/fit_human_v2.py` to the times at which the recorded person
        the style stands for covers 10, 50 and 90 % of the way and to their initial dwell. v1's
        warp covered half the way too early for the slower people (17-19 % of the movement time
        against 27-30 % recorded), so at a 30 % observation v1 bottom and top demonstrations
        had covered twice the recorded share of the path;
      - path shape: the class's mean recorded deviation from the straight line, two harmonics
        per axis with their recorded spread (`TargetHuman.path_mean`, `path_std`; heights
        bottom first rises about 1.6 cm and bends 1.1 cm to the right, FLT left dips 1.9 cm),
        instead of v1's randomly oriented bump, whose mean shape is zero, so that the early
        direction of motion is the recorded one (heights bottom 40-50° above the horizontal at
        20-30 % of the recording, as recorded, against 2-14° in v1);
      - `slow`: log std 0.17, planned dwell 0.05-0.15 s (its gentler start delays the onset);
      - measured effect (`docs/env.md`, "v2"): ProMPs learned from the recorded people succeed
        in 62 / 73 % of Heights-v2 episodes at 30 / 40 % release (v1 47 / 58 %, v0 58 / 64 %),
        and ProMPs learned in Heights-v2 recognise the recorded people in 56 / 70 % of cases
        (v1 44 / 67 %, v0 56 / 73 %).
    - v1 (`Heights-v1`, `FLT-v1`, `Sorting-v1`; `human_calibration="v1"`): the scripted person
      refitted to the recorded 2017 demonstrations, so that the durations, path lengths, initial
      dwell and end-point scatter of simulated full demonstrations lie within the recorded
      ranges (in v0, 17 of the 54 min / median / max values fell outside, see `docs/env.md`).
      Robot, spaces, reward, start distribution and time limits are those of v0. What changed,
      and why:
      - slower people reach their peak speed earlier and approach the target slowly (phase
        `human.skewed_phase`, exponent 1.4 / 1.8 / 2.5 for `steady` / `careful` / `slow`), as
        recorded: the slowest person covers half the way in the first third of the recording, so
        the initial dwell stays under 0.45 s at the middle and top heights (v0: up to 0.8 s);
      - duration spread per style (log std 0.06-0.18, truncated at 2 std) and per-target duration
        factors; `fast` grows with distance; FLT dwell 0-0.08 s plus 0.04 s at the front target;
        heights bottom dwell plus 0.06 s (all recorded people wait longer there);
      - stopping point: the recorded per-axis end-point std of each class (v0: 0.78 cm per axis
        everywhere, too little at FLT left), correlated with the start point as recorded;
      - path bump: an absolute amplitude range per target (e.g. 1.6-3.4 cm at heights bottom,
        0-0.8 cm at FLT top) instead of 2-15 % of the distance, so short reaches wander like the
        recorded ones (path / chord median 1.35 against 1.34 recorded; v0 1.14);
      - grasp damping 40 N s/m (v0 25) and tremor at most 0.1 mm (v0 0.5 mm): the recorded hand
        stopped without wobble and its straight paths have path / chord down to 1.01.
    - v0: initial version (first release), kept bit for bit: the committed RL results and
      evaluations were made on it.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 100}

    def __init__(
        self,
        task: str = "heights",
        render_mode: str | None = None,
        frame_skip: int = 5,
        max_hand_speed: float = 0.5,
        max_hand_rot_speed: float = 2.0,
        distance_weight: float = 1.0,
        orientation_weight: float = 0.1,
        ctrl_cost_weight: float = 0.0,
        success_radius: float = 0.03,
        success_angle_deg: float = 20.0,
        release_range: tuple[float, float] = (0.2, 0.6),
        reset_noise_scale: float = 0.01,
        human_kwargs: dict[str, Any] | None = None,
        human_calibration: str = "v0",
        orientation_reference: str | None = None,
        width: int = 640,
        height: int = 480,
        camera_name: str = "side",
    ):
        if task not in TASKS:
            raise ValueError(f"unknown task {task!r}; expected one of {tuple(TASKS)}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"unknown render_mode {render_mode!r}; expected None or one of "
                f"{self.metadata['render_modes']}"
            )
        if isinstance(frame_skip, bool) or not isinstance(frame_skip, (int, np.integer)):
            raise TypeError(
                f"frame_skip must be an integer >= 1, got {type(frame_skip).__name__} "
                f"{frame_skip!r}"
            )
        if frame_skip < 1:
            raise ValueError(f"frame_skip must be an integer >= 1, got {frame_skip}")
        lo, hi = (float(v) for v in release_range)
        if not 0.0 <= lo <= hi <= 1.0:
            raise ValueError(
                f"release_range must satisfy 0 <= low <= high <= 1, got {release_range}"
            )
        self.task = task
        self.task_spec = TASKS[task]
        self.render_mode = render_mode
        self.frame_skip = int(frame_skip)
        self.max_hand_speed = check_number("max_hand_speed", max_hand_speed, positive=True)
        self.max_hand_rot_speed = check_number(
            "max_hand_rot_speed", max_hand_rot_speed, positive=True
        )
        self.distance_weight = check_number("distance_weight", distance_weight)
        self.orientation_weight = check_number("orientation_weight", orientation_weight)
        self.ctrl_cost_weight = check_number("ctrl_cost_weight", ctrl_cost_weight)
        self.success_radius = check_number("success_radius", success_radius, positive=True)
        self.success_angle_deg = check_number("success_angle_deg", success_angle_deg, positive=True)
        self.release_range = (lo, hi)
        self.reset_noise_scale = check_number("reset_noise_scale", reset_noise_scale)
        self.human_kwargs = dict(human_kwargs or {})
        if human_calibration not in CALIBRATIONS:
            raise ValueError(
                f"unknown human_calibration {human_calibration!r}; expected one of "
                f"{tuple(CALIBRATIONS)}"
            )
        if "calibration" in self.human_kwargs:
            raise ValueError("give the calibration as human_calibration, not in human_kwargs")
        self.human_calibration = human_calibration
        if orientation_reference is None:
            # the rule of the version: v0-v2 keep their rule bit for bit, v3 fixes it
            old = human_calibration in ("v0", "v1", "v2")
            orientation_reference = "reject" if old else "project"
        if orientation_reference not in ORIENTATION_REFERENCES:
            raise ValueError(
                f"unknown orientation_reference {orientation_reference!r}; expected None or one "
                f"of {ORIENTATION_REFERENCES}"
            )
        self.orientation_reference = orientation_reference
        self.width, self.height, self.camera_name = int(width), int(height), camera_name

        self.model = load_model(_build_options(self.task_spec))
        self.model.opt.timestep = 0.01 / self.frame_skip
        self.data = mujoco.MjData(self.model)
        self.arm = ICubArm(self.model, self.data)
        self.dt = self.model.opt.timestep * self.frame_skip
        self.controller = CartesianController(self.arm, dt=self.dt)
        self.start_qpos = np.array(_start_qpos(task))
        self.follower = CompliantFollower(self.arm, posture=self.start_qpos)
        self.human = ScriptedHuman(calibration=human_calibration, **self.human_kwargs)
        self._start_sphere = np.array(self.task_spec.start_sphere)
        self._use_ori = self.task_spec.use_orientation

        n_act = 6 if self._use_ori else 3
        self.action_space = spaces.Box(-1.0, 1.0, (n_act,), dtype=np.float32)
        low = np.concatenate(
            [
                self.arm.lower - JOINT_SLACK,
                -QVEL_MAX * np.ones(7),
                PALM_LOW,
                -PALM_VEL_MAX * np.ones(3),
                -FORCE_MAX * np.ones(3),
                -TORQUE_MAX * np.ones(3),
                [0.0, 0.0],
                -np.ones(3),
            ]
        )
        high = np.concatenate(
            [
                self.arm.upper + JOINT_SLACK,
                QVEL_MAX * np.ones(7),
                PALM_HIGH,
                PALM_VEL_MAX * np.ones(3),
                FORCE_MAX * np.ones(3),
                TORQUE_MAX * np.ones(3),
                [1.0, TIME_MAX],
                np.ones(3),
            ]
        )
        if self._use_ori:
            low = np.concatenate([low, -np.ones(4)])
            high = np.concatenate([high, np.ones(4)])
        self.observation_space = spaces.Box(low, high, dtype=np.float64)
        self._obs_low, self._obs_high = low, high
        #: Named slices of the observation (see the Observation Space section).
        self.obs_slices: dict[str, slice] = observation_slices(self._use_ori)
        if max(sl.stop for sl in self.obs_slices.values()) != low.size:
            raise RuntimeError("observation_slices disagrees with the observation bounds")

        self._renderer: mujoco.Renderer | None = None
        self._viewer: mujoco.viewer.Handle | None = None
        self._target = 0
        self._released_at: float | None = None
        self._human_wrench = np.zeros(6)
        self._pos_ref = np.zeros(3)
        self._quat_ref = FIXED_QUAT.copy()
        self._episode_started = False  # set by a reset that completed

    # ------------------------------------------------------------------------------------------
    @property
    def joint_names(self) -> tuple[str, ...]:
        """Names of the observed joints, in observation order."""
        return ARM_JOINTS

    @property
    def human_wrench(self) -> NDArray[np.float64]:
        """Force (N) and torque (N m) the person applied at the palm in the last step, (6,)."""
        return self._human_wrench.copy()

    def _parse_options(self, options: dict[str, Any] | None) -> dict[str, Any]:
        allowed = {"target", "release_fraction", "release_time", "full_demo", "style"}
        if options is not None and not isinstance(options, Mapping):
            raise TypeError(f"reset options must be a dict or None, got {type(options).__name__}")
        options = dict(options or {})
        unknown = set(options) - allowed
        if unknown:
            raise ValueError(
                f"unknown reset option(s) {sorted(unknown)}; expected {sorted(allowed)}"
            )
        out: dict[str, Any] = {}
        if options.get("target") is not None:
            out["target"] = self.task_spec.target_index(options["target"])
        frac = options.get("release_fraction")
        if frac is not None:
            frac = float(frac)
            if not 0.0 <= frac <= 1.0 or np.isnan(frac):
                raise ValueError(f"release_fraction must be in [0, 1], got {frac}")
            out["release_fraction"] = frac
        rt = options.get("release_time")
        if rt is not None:
            rt = float(rt)
            if not rt >= 0.0:
                raise ValueError(f"release_time must be a time >= 0 s, got {rt}")
            out["release_time"] = rt
        if frac is not None and rt is not None:
            raise ValueError("give at most one of release_fraction and release_time")
        full_demo = options.get("full_demo")
        if full_demo is not None and not isinstance(full_demo, (bool, np.bool_)):
            raise TypeError(
                f"full_demo must be a bool (or None for False), got {type(full_demo).__name__} "
                f"{full_demo!r}"
            )
        out["full_demo"] = bool(full_demo)
        if out["full_demo"] and (frac is not None or rt is not None):
            raise ValueError(
                "full_demo=True (the person never lets go) excludes release_fraction and "
                "release_time"
            )
        style = options.get("style")
        if style is not None and style not in STYLES:
            raise ValueError(f"unknown style {style!r}; expected one of {tuple(STYLES)}")
        out["style"] = style
        return out

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float64], dict[str, Any]]:
        """Start an episode: the person grasps the hand at the start point.

        Parameters
        ----------
        seed : int, optional
            Seed of ``np_random``.
        options : dict, optional
            ``target``, ``release_fraction``, ``release_time``, ``full_demo``, ``style``.

        Returns
        -------
        observation : numpy.ndarray
        info : dict
        """
        self._episode_started = False
        super().reset(seed=seed)
        opts = self._parse_options(options)
        rng = self.np_random
        spec = self.task_spec
        n = len(spec.target_names)
        self._target = opts["target"] if "target" in opts else int(rng.integers(n))
        mujoco.mj_resetData(self.model, self.data)
        noise = rng.uniform(-self.reset_noise_scale, self.reset_noise_scale, 7)
        q0 = np.clip(self.start_qpos + noise, self.arm.lower, self.arm.upper)
        self.arm.set_joint_state(q0)
        # Start point scattered like the recorded ones, hand in the 2017 orientation.
        v1 = self.human_calibration != "v0" and spec.human_v1 is not None
        start_z = rng.normal(0.0, 1.0, 3)
        start = np.array(spec.start_point) + start_z * np.array(spec.start_std)
        move_palm(self.arm, start, FIXED_QUAT)
        self._goal = np.array(spec.goals[self._target])
        self._goal_quat = np.array(spec.goal_quats[self._target])
        styles = (opts["style"],) if opts["style"] else spec.styles
        self.human.plan(
            rng,
            start=self.arm.palm_pos,
            nominal_stop=self._goal,
            quat_start=self.arm.palm_quat,
            quat_goal=self._goal_quat,
            styles=styles,
            release_fraction=opts.get("release_fraction"),
            release_time=opts.get("release_time"),
            full_demo=opts["full_demo"],
            release_range=self.release_range,
            target=spec.human_v1[self._target] if v1 and spec.human_v1 is not None else None,
            start_z=start_z if v1 else None,
        )
        self._released_at = None
        self._human_wrench = np.zeros(6)
        self._pos_ref = self.arm.palm_pos
        self._quat_ref = self.arm.palm_quat
        info = self._get_info(self._zero_terms(), action_ignored=True)
        self._episode_started = True
        if self.render_mode == "human":
            self.render()
        return self._get_obs(), info

    def _zero_terms(self) -> dict[str, float]:
        return {"reward_distance": 0.0, "reward_orientation": 0.0, "reward_ctrl": 0.0}

    def step(
        self, action: NDArray[np.float32]
    ) -> tuple[NDArray[np.float64], float, bool, bool, dict[str, Any]]:
        """Advance 10 ms: the person guides the hand, or the controller follows the action.

        Parameters
        ----------
        action : array-like, shape (3,) or (6,)
            Palm velocity command in [-1, 1] (clipped).

        Returns
        -------
        observation, reward, terminated, truncated, info
            Gymnasium step tuple; ``terminated`` and ``truncated`` are always False (the time
            limit comes from registration).

        Raises
        ------
        ValueError
            If the action has the wrong shape, is not real numbers (strings, complex or
            objects) or contains NaN or inf.
        gymnasium.error.ResetNeeded
            If no reset has completed yet.
        """
        if not self._episode_started:
            raise gym.error.ResetNeeded(
                "call reset() before step(): no episode has started (or the last reset failed, "
                "or the simulation went unstable)"
            )
        raw = np.asarray(action)
        if raw.dtype.kind not in "biuf":
            raise ValueError(f"action must be real numbers, got dtype {raw.dtype} ({action!r})")
        a = raw.astype(np.float64)
        if a.shape != self.action_space.shape:
            raise ValueError(
                f"expected an action of shape {self.action_space.shape}, got {a.shape}"
            )
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite (no NaN or inf), got {a}")
        a = np.clip(a, -1.0, 1.0)
        arm, data = self.arm, self.data
        t = float(data.time)
        ignored = self.human.holding(t)
        if ignored:
            lin, ang = arm.palm_velocity()
            force, torque = self.human.wrench(t, arm.palm_pos, lin, arm.palm_quat, ang)
            arm.apply_palm_wrench(force, torque)
            self._human_wrench = np.concatenate([force, torque])
            self.follower.step()
        else:
            if self._released_at is None:
                self._released_at = t
                arm.clear_palm_wrench()
                self._pos_ref = arm.palm_pos
                self._quat_ref = self._goal_quat.copy() if not self._use_ori else arm.palm_quat
            palm = arm.palm_pos
            ref = self._pos_ref + a[:3] * self.max_hand_speed * self.dt
            lead = ref - palm
            ln = float(np.linalg.norm(lead))
            if ln > 0.05:
                ref = palm + lead * (0.05 / ln)
            self._pos_ref = ref
            if self._use_ori:
                self._quat_ref = self._integrate_world(self._quat_ref, a[3:6])
            self.controller.step(self._pos_ref, self._quat_ref)
        bad_qacc = data.warning[mujoco.mjtWarning.mjWARN_BADQACC]
        n_bad = int(bad_qacc.number)
        mujoco.mj_step(self.model, self.data, nstep=self.frame_skip)
        if int(bad_qacc.number) > n_bad:
            # MuJoCo has reset the simulation to qpos0 at t = 0: the episode cannot continue.
            self._episode_started = False
            raise RuntimeError(
                f"MuJoCo simulation unstable at t = {t:.2f} s (bad joint acceleration, "
                f"mjWARN_BADQACC, at DoF {int(bad_qacc.lastinfo)}): MuJoCo reset the "
                "simulation, so the episode is lost. Expected stable dynamics; check the "
                "constructor arguments (frame_skip, human_kwargs stiffness / damping / "
                "max_force). Call reset() to start a new episode."
            )
        if not self.human.holding(float(data.time)):
            arm.clear_palm_wrench()  # the person let go at the end of this step
            self._human_wrench = np.zeros(6)
        mujoco.mj_forward(self.model, self.data)
        if ignored:
            terms = self._zero_terms()
        else:
            terms = self._get_rew(a)
        reward = float(sum(terms.values()))
        info = self._get_info(terms, action_ignored=ignored)
        if self.render_mode == "human":
            self.render()
        return self._get_obs(), reward, False, False, info

    def _integrate_world(
        self, quat: NDArray[np.float64], a: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """The orientation reference after a step of the angular command ``a`` (world frame).

        The reference is kept within ``ORI_LEAD_MAX`` of the palm by ``orientation_reference``:
        ``"reject"`` (v0-v2) keeps ``quat`` when the rotated reference would leave the band
        (and never revisits a zero command); ``"project"`` (v3) moves the rotated reference,
        or ``quat`` itself for a zero command, back onto the band along the geodesic from
        the palm, so the palm drifting away cannot leave the reference outside.
        """
        omega = a * self.max_hand_rot_speed * self.dt
        angle = float(np.linalg.norm(omega))
        project = self.orientation_reference == "project"
        if angle < 1e-12:
            return self._project_to_band(quat) if project else quat
        rot = np.empty(4)
        mujoco.mju_axisAngle2Quat(rot, omega / angle, angle)
        out = np.empty(4)
        mujoco.mju_mulQuat(out, rot, quat)
        if project:
            return self._project_to_band(out / np.linalg.norm(out))
        palm = self.arm.palm_quat
        # Keep the reference within 0.5 rad of the actual palm orientation.
        if quat_angle(out, palm) > ORI_LEAD_MAX:
            return quat
        return out / np.linalg.norm(out)

    def _project_to_band(self, quat: NDArray[np.float64]) -> NDArray[np.float64]:
        """``quat``, or the point ``ORI_LEAD_MAX`` from the palm on the geodesic toward it."""
        palm = self.arm.palm_quat
        if quat_angle(quat, palm) <= ORI_LEAD_MAX:
            return quat
        v = np.empty(3)
        mujoco.mju_subQuat(v, quat, palm)  # palm * exp(v) = quat (palm frame)
        out = palm.copy()
        mujoco.mju_quatIntegrate(out, v, ORI_LEAD_MAX / float(np.linalg.norm(v)))
        return out / np.linalg.norm(out)

    def _get_rew(self, action: NDArray[np.float64]) -> dict[str, float]:
        """Reward terms of a step in the autonomous phase (their sum is the reward)."""
        dist = float(np.linalg.norm(self.arm.palm_pos - self._goal))
        terms = {
            "reward_distance": -self.distance_weight * dist,
            "reward_orientation": 0.0,
            "reward_ctrl": -self.ctrl_cost_weight * float(action @ action),
        }
        if self._use_ori:
            terms["reward_orientation"] = -self.orientation_weight * quat_angle(
                self.arm.palm_quat, self._goal_quat
            )
        return terms

    def _get_obs(self) -> NDArray[np.float64]:
        arm = self.arm
        lin, _ = arm.palm_velocity()
        t = float(self.data.time)
        # Blocks in the order and with the lengths of OBS_BLOCKS (self.obs_slices).
        parts = [
            arm.qpos,
            arm.qvel,
            arm.palm_pos,
            lin,
            arm.wrench(),
            [1.0 if self.human.holding(t) else 0.0, t],
            arm.palm_pos - self._start_sphere,
        ]
        if self._use_ori:
            parts.append(arm.palm_quat)
        obs = np.concatenate(parts)
        return np.clip(obs, self._obs_low, self._obs_high)

    def _get_info(self, terms: dict[str, float], action_ignored: bool) -> dict[str, Any]:
        arm = self.arm
        plan = cast("HumanPlan", self.human.plan_)  # planned by reset
        t = float(self.data.time)
        holding = self.human.holding(t)
        dist = float(np.linalg.norm(arm.palm_pos - self._goal))
        ori = quat_angle(arm.palm_quat, self._goal_quat)
        success = dist <= self.success_radius
        if self._use_ori:
            success = success and ori <= np.deg2rad(self.success_angle_deg)
        spec = self.task_spec
        return {
            "target_index": self._target,
            "target_name": spec.target_names[self._target],
            "target_position": self._goal.copy(),
            "target_sphere": np.array(spec.spheres[self._target]),
            "target_quat": self._goal_quat.copy(),
            "stop_point": plan.stop.copy(),
            "release_time": plan.release_time,
            "release_fraction": plan.release_fraction,
            "movement_end_time": plan.end_time,
            "style": plan.style,
            "phase": "guided" if holding else "autonomous",
            "contact": holding,
            "human_wrench": self._human_wrench.copy(),
            "action_ignored": action_ignored,
            "goal_distance": dist,
            "orientation_error": ori,
            "is_success": bool(success),
            "time": t,
            **terms,
        }

    # ------------------------------------------------------------------------------------------
    def render(self) -> NDArray[np.uint8] | None:
        """Render the scene from ``camera_name``.

        Returns
        -------
        numpy.ndarray of uint8, shape (height, width, 3), or None
            The image for ``render_mode="rgb_array"``; ``None`` otherwise.
        """
        if self.render_mode == "rgb_array":
            if self._renderer is None:
                self._renderer = mujoco.Renderer(self.model, self.height, self.width)
            self._renderer.update_scene(self.data, camera=self.camera_name)
            return self._renderer.render()
        if self.render_mode == "human":
            if self._viewer is None:
                if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
                    raise RuntimeError(
                        "render_mode='human' needs a display (DISPLAY is unset); "
                        "use render_mode='rgb_array' for headless rendering"
                    )
                from mujoco import viewer as mj_viewer

                self._viewer = mj_viewer.launch_passive(self.model, self.data)
            self._viewer.sync()
        return None

    def close(self) -> None:
        """Release the renderer and the viewer."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_renderer"] = None
        state["_viewer"] = None
        return state
