"""Task layer: targets, start points, stopping points and goal orientations of each task.

Positions are in the iCub root frame (m) and come from the 2017 recording worlds and recorded
mean points (seed-data README). A target's *goal* is its nominal stopping point, the recorded
mean end point of its class (2.7-5.9 cm from the sphere centre, in front of it and 1-5 cm above
it), since that is where people put the hand when they meant that target.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import mujoco
import numpy as np
from numpy.typing import NDArray

from icub_collab_env.human import TargetHuman
from icub_collab_env.robot import FIXED_QUAT


def _rotated(
    quat: NDArray[np.float64], axis: tuple[float, float, float], deg: float
) -> NDArray[np.float64]:
    """``quat`` turned by ``deg`` degrees about a palm-frame (local) axis."""
    rot = np.empty(4)
    mujoco.mju_axisAngle2Quat(rot, np.asarray(axis, dtype=float), np.deg2rad(deg))
    out = np.empty(4)
    mujoco.mju_mulQuat(out, quat, rot)
    return out if out[0] >= 0 else -out


@dataclass(frozen=True)
class TaskSpec:
    """Geometry and people of one task.

    Parameters
    ----------
    name : str
        Task name.
    target_names : tuple of str
        Names of the targets, in index order.
    spheres : tuple of tuple of float
        Target sphere centres (m).
    goals : tuple of tuple of float
        Nominal stopping points (recorded mean end points, m).
    start_sphere : tuple of float
        Start sphere centre (m).
    start_point : tuple of float
        Mean recorded start point of the hand (m).
    goal_quats : tuple of tuple of float
        Goal hand orientation (w, x, y, z) per target.
    styles : tuple of str
        Person styles drawn by the human.
    start_std : tuple of float
        Per-axis std (m) of the recorded start points.
    use_orientation : bool
        Whether orientation is observed, commanded and needed for success.
    human_v1 : tuple of TargetHuman, optional
        Per target, the person's end-point scatter, path bump and duration factor of human
        calibrations v1 and v2 (v2 also its path shape), fitted to the recorded class
        (``sorting`` reuses FLT front and left).
    """

    name: str
    target_names: tuple[str, ...]
    spheres: tuple[tuple[float, float, float], ...]
    goals: tuple[tuple[float, float, float], ...]
    start_sphere: tuple[float, float, float]
    start_point: tuple[float, float, float]
    goal_quats: tuple[tuple[float, ...], ...]
    styles: tuple[str, ...]
    start_std: tuple[float, float, float] = (0.010, 0.006, 0.006)
    use_orientation: bool = False
    human_v1: tuple[TargetHuman, ...] | None = None

    def target_index(self, target: int | str) -> int:
        """Index of a target given by index or name.

        Parameters
        ----------
        target : int or str
            Index in ``range(len(target_names))`` or one of ``target_names``.

        Returns
        -------
        int

        Raises
        ------
        ValueError
            If the target is unknown.
        """
        if isinstance(target, str):
            if target not in self.target_names:
                raise ValueError(
                    f"unknown target {target!r} for task {self.name!r}; "
                    f"expected one of {self.target_names}"
                )
            return self.target_names.index(target)
        if isinstance(target, (int, np.integer)) and not isinstance(target, bool):
            if 0 <= int(target) < len(self.target_names):
                return int(target)
        raise ValueError(
            f"unknown target {target!r} for task {self.name!r}; expected a name in "
            f"{self.target_names} or an index in [0, {len(self.target_names) - 1}]"
        )


_FIXED = tuple(float(v) for v in FIXED_QUAT)

#: Human calibration v1 of the FLT targets (front, left, top): recorded per-axis end-point std,
#: bump range and duration factor.
#: The path shapes (``path_mean``, ``path_std``) are used by calibrations v2 and v3, the
#: recorded path-length, dwell and duration ranges of the class (``path_range_m``,
#: ``dwell_range_s``, ``duration_range_s``,
#: ``records.summarise`` of ``../shared/seed-data``) by v3 only.
_FLT_V1 = (
    TargetHuman(
        (0.0091, 0.0118, 0.0067), (0.003, 0.015), 1.0, 0.04, (0.30, 0.25, 0.18),
        path_mean=((-0.0014, 0.0023, 0.0037), (0.0003, -0.0004, -0.0004)),
        path_std=((0.0065, 0.0057, 0.0049), (0.0013, 0.0016, 0.0022)),
        path_range_m=(0.0859, 0.1650), dwell_range_s=(0.13, 0.27),
        duration_range_s=(0.56, 0.95),
    ),
    TargetHuman(
        (0.0163, 0.0099, 0.0100), (0.012, 0.025), 1.03, 0.0, (0.49, 0.0, 0.02),
        path_mean=((0.0048, -0.0032, -0.0186), (-0.0044, 0.0010, 0.0043)),
        path_std=((0.0068, 0.0015, 0.0064), (0.0016, 0.0006, 0.0019)),
        path_range_m=(0.1852, 0.2223), dwell_range_s=(0.08, 0.23),
        duration_range_s=(0.83, 1.15),
    ),
    TargetHuman(
        (0.0117, 0.0056, 0.0079), (0.000, 0.008), 0.92, 0.0, (0.83, 0.38, 0.31),
        path_mean=((-0.0074, -0.0048, -0.0011), (-0.0013, -0.0013, -0.0002)),
        path_std=((0.0028, 0.0049, 0.0005), (0.0010, 0.0015, 0.0002)),
        path_range_m=(0.1722, 0.2033), dwell_range_s=(0.08, 0.21),
        duration_range_s=(0.77, 1.01),
    ),
)  # fmt: skip

TASKS: dict[str, TaskSpec] = {
    "heights": TaskSpec(
        name="heights",
        target_names=("bottom", "middle", "top"),
        spheres=((-0.297, -0.104, 0.052), (-0.295, -0.112, 0.174), (-0.294, -0.106, 0.245)),
        goals=((-0.327, -0.092, 0.063), (-0.318, -0.096, 0.197), (-0.309, -0.092, 0.269)),
        start_sphere=(-0.234, -0.112, 0.034),
        start_point=(-0.264, -0.096, 0.051),
        goal_quats=(_FIXED, _FIXED, _FIXED),
        styles=("fast", "steady", "careful", "slow"),
        start_std=(0.0099, 0.0055, 0.0055),
        human_v1=(
            TargetHuman(
                (0.0078, 0.0065, 0.0143),
                (0.016, 0.034),
                1.0,
                0.06,
                (0.66, 0.42, 0.43),
                path_mean=((0.0031, 0.0114, 0.0158), (-0.0004, -0.0037, -0.0025)),
                path_std=((0.0035, 0.0073, 0.0082), (0.0023, 0.0032, 0.0045)),
                path_range_m=(0.0686, 0.1772),
                dwell_range_s=(0.05, 0.76),
                duration_range_s=(0.63, 3.89),
            ),
            TargetHuman(
                (0.0097, 0.0077, 0.0075),
                (0.012, 0.035),
                start_corr=(0.08, 0.0, 0.53),
                path_mean=((0.0015, 0.0064, 0.0007), (-0.0033, -0.0060, -0.0013)),
                path_std=((0.0069, 0.0139, 0.0029), (0.0035, 0.0057, 0.0014)),
                path_range_m=(0.1449, 0.2365),
                dwell_range_s=(0.10, 0.42),
                duration_range_s=(0.76, 3.48),
            ),
            TargetHuman(
                (0.0125, 0.0079, 0.0062),
                (0.025, 0.055),
                1.05,
                start_corr=(0.59, 0.17, 0.16),
                path_mean=((-0.0033, 0.0003, -0.0007), (-0.0053, -0.0045, -0.0010)),
                path_std=((0.0076, 0.0080, 0.0017), (0.0043, 0.0058, 0.0009)),
                path_range_m=(0.2079, 0.3898),
                dwell_range_s=(0.14, 0.55),
                duration_range_s=(0.78, 4.05),
            ),
        ),  # fmt: skip
    ),
    "FLT": TaskSpec(
        name="FLT",
        target_names=("front", "left", "top"),
        spheres=((-0.299, -0.108, 0.061), (-0.270, -0.238, 0.036), (-0.256, -0.058, 0.187)),
        goals=((-0.324, -0.107, 0.071), (-0.283, -0.229, 0.059), (-0.298, -0.046, 0.226)),
        start_sphere=(-0.237, -0.055, 0.032),
        start_point=(-0.266, -0.037, 0.041),
        goal_quats=(_FIXED, _FIXED, _FIXED),
        styles=("brisk",),
        start_std=(0.0109, 0.0063, 0.0067),
        human_v1=_FLT_V1,
    ),
    # The 2017 real-robot sorting: two bins, front and left, each with its own drop gesture.
    # The bins sit below the FLT front and left targets; the drop gestures tip the palm by 40
    # degrees about its own x axis (front bin) or y axis (left bin). Both gestures are reachable
    # exactly at the goal points (bounded IK: position and orientation errors below 1e-4); the
    # two goal orientations are 56 degrees apart.
    "sorting": TaskSpec(
        name="sorting",
        target_names=("front", "left"),
        spheres=((-0.300, -0.108, 0.030), (-0.270, -0.238, 0.010)),
        goals=((-0.324, -0.107, 0.071), (-0.283, -0.229, 0.059)),
        start_sphere=(-0.237, -0.055, 0.032),
        start_point=(-0.266, -0.037, 0.041),
        goal_quats=(
            tuple(_rotated(FIXED_QUAT, (1.0, 0.0, 0.0), -40.0)),
            tuple(_rotated(FIXED_QUAT, (0.0, 1.0, 0.0), -40.0)),
        ),
        styles=("brisk", "steady", "careful"),
        start_std=(0.0109, 0.0063, 0.0067),
        use_orientation=True,
        # No sorting person was recorded: no recorded ranges (calibration v3 is v2 here).
        human_v1=tuple(
            replace(t, path_range_m=None, dwell_range_s=None, duration_range_s=None)
            for t in _FLT_V1[:2]
        ),
    ),
}
