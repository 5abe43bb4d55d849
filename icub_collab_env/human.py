"""The scripted human partner: grasps the hand, guides it toward a target and lets go.

The person pulls the palm with a saturated spring-damper toward a desired point that moves along
a minimum-jerk profile on a curved path (a lateral bump), after an initial dwell, and turns the
hand toward a goal orientation the same way. Person styles differ in speed (up to about 4x),
each episode draws a person-specific stopping point near the target, end-point scatter and a
small tremor. All randomness comes from the generator passed to :meth:`ScriptedHuman.plan`.

Four calibrations exist (``ScriptedHuman(calibration=...)``, the env's ``human_calibration``):
``"v0"``, the first release, used by the ``-v0`` ids and kept bit for bit; ``"v1"``, refitted
so that the durations, path lengths, initial dwell and end-point scatter of simulated full
demonstrations lie within the recorded ranges (``docs/env.md``). v1 adds an earlier velocity
peak for the slower people (:func:`skewed_phase`), truncated log-normal durations, per-target
duration factors, end-point scatter and path-bump amplitudes (:class:`TargetHuman`) and a weaker
tremor; and ``"v2"``, v1 with the recorded speed profiles per person (:func:`beta_phase`,
:data:`STYLES_V2`) and the recorded mean path shape per target (``TargetHuman.path_mean``), so
that the first 20-40 % of a movement looks like the recorded ones; ``"v3"``, v2 whose person
stays within the recorded support: a plan whose path length, initial dwell or recording length
would fall outside the recorded range of its class (``TargetHuman.path_range_m``,
``dwell_range_s``, ``duration_range_s``) is redrawn (:meth:`ScriptedHuman.plan`), so that a v3
episode whose first draw lies inside is the v2 episode of the same seed.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import cast

import mujoco
import numpy as np
from numpy.typing import NDArray
from scipy.special import betainc as _betainc
from scipy.special import betaincinv as _betaincinv
from scipy.special import betaln as _betaln

from icub_collab_env.records import DWELL_THRESHOLD, RECORD_TAIL_S
from icub_collab_env.robot import quat_error


def check_number(name: str, value: object, *, positive: bool = False) -> float:
    """``value`` as a float, refusing non-numbers, NaN, inf and the wrong sign by name.

    ``positive`` asks for > 0, otherwise >= 0. Used for the env's and the person's arguments.
    """
    expected = "a finite number " + ("> 0" if positive else ">= 0")
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be {expected}, got {type(value).__name__} {value!r}")
    v = float(value)
    if not np.isfinite(v) or v < 0.0 or (positive and v == 0.0):
        raise ValueError(f"{name} must be {expected}, got {v}")
    return v


@dataclass(frozen=True)
class PersonStyle:
    """Timing of one kind of person, calibrated on the recorded demonstrations.

    Parameters
    ----------
    name : str
        Style name.
    movement_s : float
        Median duration (s) of the movement itself (after the dwell).
    dwell_s : tuple of float
        Range (s) of the initial dwell, drawn uniformly.
    distance_exponent : float
        The movement duration scales as ``(distance / reference_m) ** distance_exponent``.
    reference_m : float
        Distance (m) at which the median duration is ``movement_s``.
    log_std : float, optional
        Std of the log duration; ``ScriptedHuman.duration_log_std`` when None.
    skew : float, optional
        Calibration v1 only: exponent ``k`` of the phase warp of :func:`skewed_phase` (1 is the
        plain minimum-jerk profile; larger values move the velocity peak earlier and lengthen
        the final approach).
    profile : tuple of float, optional
        Calibration v2 only: shape parameters ``(a, b)`` of the speed profile of
        :func:`beta_phase` (``(3, 3)`` is minimum jerk; ``a < b`` peaks early).
    """

    name: str
    movement_s: float
    dwell_s: tuple[float, float]
    distance_exponent: float = 0.0
    reference_m: float = 0.15
    log_std: float | None = None
    skew: float = 1.0
    profile: tuple[float, float] | None = None


#: Styles fitted to the four people of the ``heights`` recordings (total durations about 0.8,
#: 1.3-1.9, 1.3-1.7 and 2.4-2.8 s, dwell medians 0.17-0.46 s, about the same for the three
#: heights) and to the FLT session (0.56-1.15 s, longer for the farther targets).
STYLES: dict[str, PersonStyle] = {
    "fast": PersonStyle("fast", 0.55, (0.02, 0.12)),
    "steady": PersonStyle("steady", 1.0, (0.05, 0.2)),
    "careful": PersonStyle("careful", 1.35, (0.03, 0.15)),
    "slow": PersonStyle("slow", 2.2, (0.05, 0.25), log_std=0.22),
    "brisk": PersonStyle("brisk", 0.7, (0.0, 0.08), distance_exponent=0.5),
}


#: Styles of calibration v1 (same names as :data:`STYLES`), refitted on the recordings: the
#: slower people reach their peak speed early and approach the target slowly (recorded peak at
#: 20-30 % of the movement for the slowest person), so the initial dwell stays below 0.45 s at
#: the middle and top heights even for 3.5 s demonstrations; spreads from the per-person ranges.
STYLES_V1: dict[str, PersonStyle] = {
    "fast": PersonStyle("fast", 0.64, (0.04, 0.12), distance_exponent=0.2, log_std=0.06),
    "steady": PersonStyle("steady", 1.0, (0.05, 0.2), log_std=0.12, skew=1.4),
    "careful": PersonStyle("careful", 1.35, (0.03, 0.15), log_std=0.15, skew=1.8),
    "slow": PersonStyle("slow", 2.2, (0.08, 0.18), log_std=0.18, skew=2.5),
    "brisk": PersonStyle("brisk", 0.7, (0.0, 0.08), distance_exponent=0.5, log_std=0.08),
}


@dataclass(frozen=True)
class TargetHuman:
    """Calibration v1 of the person's movement to one target, fitted to its recorded class.

    Parameters
    ----------
    end_std : tuple of float
        Per-axis std (m) of the stopping point around the nominal one (the recorded per-axis
        end-point std of the class, times :attr:`ScriptedHuman.scatter_scale`).
    bump_m : tuple of float
        Range (m) of the peak lateral deviation of the path, drawn uniformly; absolute, so that
        short reaches wander as much as the recorded ones.
    duration_scale : float
        Factor on the style's median movement duration.
    dwell_offset_s : float
        Added to the style's planned initial dwell (s).
    start_corr : tuple of float
        Per-axis correlation of the stopping point with the start point (the recorded start and
        end points of a person move together, 0-0.8 per axis, which keeps the path lengths as
        narrow as recorded); the stopping point keeps its std ``end_std``.
    path_mean : tuple of tuple of float, optional
        Calibrations v2 and v3: the class's mean path shape, the root-frame deviations (m) from
        the straight start-stop line carried by ``sin(pi s)`` and ``sin(2 pi s)`` along the
        phase s (least-squares fit of every recorded demonstration of the class, averaged);
        replaces v1's randomly oriented bump of ``bump_m``.
    path_std : tuple of tuple of float, optional
        Calibrations v2 and v3: the per-axis std (m) of the same two coefficients over the
        recorded demonstrations of the class; each episode draws its own around the mean.
    path_range_m : tuple of float, optional
        Calibration v3 only: the recorded range (m) of the class's path lengths, within which
        the planned path is kept.
    dwell_range_s : tuple of float, optional
        Calibration v3 only: the recorded range (s) of the class's initial dwell (time to the
        5 mm onset), within which the planned onset is kept.
    duration_range_s : tuple of float, optional
        Calibration v3 only: the recorded range (s) of the class's recording durations, within
        which the planned recording (movement end plus ``records.RECORD_TAIL_S``) is kept.
    """

    end_std: tuple[float, float, float]
    bump_m: tuple[float, float]
    duration_scale: float = 1.0
    dwell_offset_s: float = 0.0
    start_corr: tuple[float, float, float] = (0.0, 0.0, 0.0)
    path_mean: tuple[tuple[float, float, float], tuple[float, float, float]] | None = None
    path_std: tuple[tuple[float, float, float], tuple[float, float, float]] | None = None
    path_range_m: tuple[float, float] | None = None
    dwell_range_s: tuple[float, float] | None = None
    duration_range_s: tuple[float, float] | None = None


#: Styles of calibration v2: the durations and dwell of v1, with speed profiles
#: (:func:`beta_phase`) fitted to the recorded progress along the path of the person each style
#: stands for (``fast``: oriane, ``steady``: vassilis, ``careful``: thomas, ``slow``: rituraj,
#: ``brisk``: the FLT sessions), matching the times at which 10, 50 and 90 % of the way are
#: covered, and the median movement durations rescaled to the recorded movement times
#: (``scripts/fit_human_v2.py``, ``docs/results/env/human_v2_fit.json``; ``a, b >= 2`` so that
#: the acceleration stays finite at both ends). ``slow`` has a log std of 0.17 (v1: 0.18) and a
#: planned dwell of 0.05-0.15 s (v1: 0.08-0.18): its longer, gentler v2 start delays the 5 mm
#: onset (fitted dwell 0.39 s against 0.35 recorded), and the longest middle-height
#: demonstration and dwell would otherwise exceed the recorded ones (3.48 s, 0.42 s).
STYLES_V2: dict[str, PersonStyle] = {
    "fast": PersonStyle("fast", 0.612, (0.04, 0.12), 0.2, log_std=0.06, profile=(2.5, 2.0)),
    "steady": PersonStyle("steady", 1.179, (0.05, 0.2), log_std=0.12, profile=(2.5, 2.5)),
    "careful": PersonStyle("careful", 1.214, (0.03, 0.15), log_std=0.15, profile=(2.0, 3.0)),
    "slow": PersonStyle("slow", 2.249, (0.05, 0.15), log_std=0.17, profile=(2.5, 4.0)),
    "brisk": PersonStyle("brisk", 0.724, (0.0, 0.08), 0.5, log_std=0.08, profile=(2.5, 2.0)),
}

#: Calibrations: the styles each one draws from and its ``ScriptedHuman`` defaults.
CALIBRATIONS: dict[str, tuple[dict[str, PersonStyle], dict[str, float]]] = {
    "v0": (STYLES, {}),
    "v1": (STYLES_V1, {"damping": 40.0, "tremor_amplitude": 0.0001}),
    "v2": (STYLES_V2, {"damping": 40.0, "tremor_amplitude": 0.0001}),
    "v3": (STYLES_V2, {"damping": 40.0, "tremor_amplitude": 0.0001}),
}

#: Calibration v3: a plan is accepted when its path length lies these distances (m) inside the
#: lower and upper ends of the class's recorded range, and its planned 5 mm onset these times (s)
#: inside the recorded dwell range. The margins cover what the physical follower adds to the
#: plan, measured on 120 v2 demonstrations: the path is 0-3 mm longer than planned on average
#: (-4 to +7 mm), the onset 10-40 ms later than planned (``docs/results/env/v3_checks.py``).
V3_PATH_MARGIN_M = (0.003, 0.006)
V3_DWELL_MARGIN_S = (0.0, 0.02)

#: Calibration v3: margins (s) on the recorded range of the recording durations, which the
#: planned movement end plus ``records.RECORD_TAIL_S`` and one sample must lie inside.
V3_DURATION_MARGIN_S = (0.0, 0.01)

#: Calibration v3: draws tried before the last one is kept. At least 74 % of the first path draws
#: and 86 % of the first timing draws are accepted on every recorded class (600 plans per task,
#: ``docs/results/env/v3_checks.py acceptance``), so the cap is not reached in practice.
V3_MAX_DRAWS = 64

#: Points on the phase grid on which calibration v3 measures a planned path.
_PLAN_GRID = np.linspace(0.0, 1.0, 201)


def beta_phase(tau: float, a: float, b: float) -> tuple[float, float]:
    """Phase of a Beta(a, b) speed profile (its regularised incomplete beta function).

    The minimum-jerk phase ``10 tau^3 - 15 tau^4 + 6 tau^5`` is the Beta(3, 3) case; ``a < b``
    moves the speed peak (the mode ``(a - 1) / (a + b - 2)``) earlier and lengthens the final
    approach, ``a`` sets how abruptly the hand starts.

    Parameters
    ----------
    tau : float
        Normalised time in [0, 1] (clipped).
    a, b : float
        Shape parameters (> 1, so that the speed starts and ends at zero).

    Returns
    -------
    s : float
        Phase in [0, 1].
    ds : float
        ``ds/dtau``, the Beta(a, b) density at ``tau``.
    """
    tau = min(max(tau, 0.0), 1.0)
    s = float(_betainc(a, b, tau))
    if tau <= 0.0 or tau >= 1.0:
        return s, 0.0
    return s, float(np.exp((a - 1.0) * np.log(tau) + (b - 1.0) * np.log1p(-tau) - _log_beta(a, b)))


@lru_cache(maxsize=64)
def _log_beta(a: float, b: float) -> float:
    """``log B(a, b)``, constant over an episode (:func:`beta_phase` runs every physics step)."""
    return float(_betaln(a, b))


def skewed_phase(tau: float, k: float) -> tuple[float, float]:
    """Minimum-jerk phase on the warped time ``1 - (1 - tau)^k`` and its derivative.

    Parameters
    ----------
    tau : float
        Normalised time in [0, 1] (clipped).
    k : float
        Warp exponent (>= 1); 1 gives :func:`min_jerk`. Half of the way is covered at
        ``tau = 1 - 0.5^(1/k)`` (0.5 for minimum jerk, 0.24 for ``k = 2.5``), and the velocity
        peaks before that.

    Returns
    -------
    s : float
        Phase in [0, 1].
    ds : float
        ``ds/dtau``.
    """
    if k == 1.0:
        return min_jerk(tau)
    tau = min(max(tau, 0.0), 1.0)
    w = 1.0 - (1.0 - tau) ** k
    s, ds = min_jerk(w)
    return s, ds * k * (1.0 - tau) ** (k - 1.0)


def min_jerk(tau: float) -> tuple[float, float]:
    """Minimum-jerk phase and its derivative.

    Parameters
    ----------
    tau : float
        Normalised time in [0, 1] (clipped).

    Returns
    -------
    s : float
        ``10 tau^3 - 15 tau^4 + 6 tau^5``.
    ds : float
        ``ds/dtau``.
    """
    tau = min(max(tau, 0.0), 1.0)
    s = tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)
    ds = 30.0 * tau**2 * (1.0 - tau) ** 2
    return s, ds


def path_points(
    start: NDArray[np.float64],
    stop: NDArray[np.float64],
    bump: NDArray[np.float64],
    bump2: NDArray[np.float64] | None,
    s: float | NDArray[np.float64],
) -> NDArray[np.float64]:
    """Points of the person's planned path at phase ``s``.

    The straight start-stop line plus ``sin(pi s) bump`` and, when given (v2, v3),
    ``sin(2 pi s) bump2``.

    Parameters
    ----------
    start, stop : numpy.ndarray, shape (3,)
        Start and stopping points (m).
    bump : numpy.ndarray, shape (3,)
        Deviation (m) carried by ``sin(pi s)``.
    bump2 : numpy.ndarray, shape (3,), optional
        Deviation (m) carried by ``sin(2 pi s)``.
    s : float or numpy.ndarray, shape (n,)
        Phase(s) in [0, 1].

    Returns
    -------
    numpy.ndarray, shape (3,) or (n, 3)
    """
    if np.ndim(s) == 0:
        pos = start + s * (stop - start) + np.sin(np.pi * s) * bump
        return pos if bump2 is None else pos + np.sin(2 * np.pi * s) * bump2
    s = np.asarray(s, dtype=float)[:, None]
    pos = start + s * (stop - start) + np.sin(np.pi * s) * bump
    return pos if bump2 is None else pos + np.sin(2 * np.pi * s) * bump2


def planned_path_length(
    start: NDArray[np.float64],
    stop: NDArray[np.float64],
    bump: NDArray[np.float64],
    bump2: NDArray[np.float64] | None,
) -> float:
    """Length (m) of the planned path (:func:`path_points` on a 201-point phase grid)."""
    points = path_points(start, stop, bump, bump2, _PLAN_GRID)
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


def _inside(value: float, bounds: tuple[float, float], margins: tuple[float, float]) -> bool:
    """Whether ``value`` lies ``margins`` inside the lower and upper ``bounds`` (calibration v3)."""
    return bounds[0] + margins[0] <= value <= bounds[1] - margins[1]


@dataclass
class HumanPlan:
    """One episode's plan of the person (all quantities in the root frame, SI units).

    Parameters
    ----------
    style : str
        Person style name.
    start : numpy.ndarray, shape (3,)
        Hand position at the grasp.
    stop : numpy.ndarray, shape (3,)
        The person's intended stopping point.
    quat_start, quat_goal : numpy.ndarray, shape (4,)
        Hand orientation at the start and the one the person turns it to.
    dwell : float
        Initial dwell (s).
    duration : float
        Movement duration after the dwell (s).
    bump : numpy.ndarray, shape (3,)
        Peak lateral deviation of the path from the straight line (m).
    release_time : float
        Time (s) at which the person lets go (``inf`` for full demonstrations).
    tremor_amp, tremor_freq, tremor_phase : numpy.ndarray, shape (3,)
        Per-axis tremor amplitude (m), frequency (Hz) and phase (rad).
    skew : float
        Phase warp exponent of :func:`skewed_phase` (1: minimum jerk, as in calibration v0).
    profile : tuple of float, optional
        Calibration v2: ``(a, b)`` of :func:`beta_phase`, which then replaces ``skew``.
    bump2 : numpy.ndarray, shape (3,), optional
        Calibration v2: deviation (m) carried by ``sin(2 pi s)``, added to the ``sin(pi s)`` of
        ``bump``.
    """

    style: str
    start: NDArray[np.float64]
    stop: NDArray[np.float64]
    quat_start: NDArray[np.float64]
    quat_goal: NDArray[np.float64]
    dwell: float
    duration: float
    bump: NDArray[np.float64]
    release_time: float
    tremor_amp: NDArray[np.float64]
    tremor_freq: NDArray[np.float64]
    tremor_phase: NDArray[np.float64]
    skew: float = 1.0
    profile: tuple[float, float] | None = None
    bump2: NDArray[np.float64] | None = None

    @property
    def end_time(self) -> float:
        """Time (s) at which the planned movement ends."""
        return self.dwell + self.duration

    @property
    def release_fraction(self) -> float:
        """Fraction of the movement completed at the release (may exceed 1)."""
        return (self.release_time - self.dwell) / self.duration


class ScriptedHuman:
    """A person who guides the iCub's hand with a saturated spring-damper.

    Parameters
    ----------
    stiffness : float
        Translational stiffness of the grasp (N/m).
    damping : float, optional
        Translational damping (N s/m); 25 in calibration v0, 40 in v1 (less overshoot: the
        recorded hand was driven by a Cartesian controller and stopped without wobbling).
    max_force : float
        Saturation of the force norm (N).
    rot_stiffness : float
        Rotational stiffness (N m/rad).
    rot_damping : float
        Rotational damping (N m s/rad).
    max_torque : float
        Saturation of the torque norm (N m).
    stop_offset_std : float
        Per-axis std (m) of the person-specific stopping point around the nominal one.
    scatter_std : float
        Per-axis std (m) of the episode's end-point scatter around the person's point.
    duration_log_std : float
        Std of the log movement duration around the style median.
    bump_fraction : tuple of float
        Range of the path bump, as a fraction of the start-stop distance.
    tremor_amplitude : float, optional
        Upper bound of the per-axis tremor amplitude (m), 8-12 Hz; 0.5 mm in calibration v0,
        0.1 mm from v1 on (the recorded paths are smooth: path / chord down to 1.01).
    calibration : str
        ``"v0"`` (first release), ``"v1"``, ``"v2"`` or ``"v3"`` (see the module docstring):
        the style table (:data:`STYLES`, :data:`STYLES_V1` or :data:`STYLES_V2`) and the way
        :meth:`plan` draws the movement.
    scatter_scale : float
        Calibration v1: factor on the per-target stopping-point std of :class:`TargetHuman`.
    max_log_z : float
        Calibration v1: the log-normal duration factor is truncated at this many stds.

    Raises
    ------
    ValueError
        If a number is NaN, infinite or negative, or ``bump_fraction`` is not ordered (the
        message names the argument, what was expected and what came); also for an unknown
        calibration.
    TypeError
        If a number is not a number (a string, a bool, None where no default applies).
    """

    def __init__(
        self,
        stiffness: float = 400.0,
        damping: float | None = None,
        max_force: float = 30.0,
        rot_stiffness: float = 1.0,
        rot_damping: float = 0.02,
        max_torque: float = 1.0,
        stop_offset_std: float = 0.006,
        scatter_std: float = 0.005,
        duration_log_std: float = 0.15,
        bump_fraction: tuple[float, float] = (0.02, 0.15),
        tremor_amplitude: float | None = None,
        calibration: str = "v0",
        scatter_scale: float = 1.0,
        max_log_z: float = 2.0,
    ):
        if calibration not in CALIBRATIONS:
            raise ValueError(
                f"unknown human calibration {calibration!r}; expected one of {tuple(CALIBRATIONS)}"
            )
        self.calibration = calibration
        self.styles, defaults = CALIBRATIONS[calibration]
        if damping is None:
            damping = float(defaults.get("damping", 25.0))
        if tremor_amplitude is None:
            tremor_amplitude = float(defaults.get("tremor_amplitude", 0.0005))
        for name, value in (
            ("stiffness", stiffness),
            ("damping", damping),
            ("max_force", max_force),
            ("rot_stiffness", rot_stiffness),
            ("rot_damping", rot_damping),
            ("max_torque", max_torque),
            ("stop_offset_std", stop_offset_std),
            ("scatter_std", scatter_std),
            ("duration_log_std", duration_log_std),
            ("tremor_amplitude", tremor_amplitude),
            ("scatter_scale", scatter_scale),
            ("max_log_z", max_log_z),
        ):
            check_number(name, value)
        lo, hi = (check_number("bump_fraction", v) for v in bump_fraction)
        if lo > hi:
            raise ValueError(
                f"bump_fraction must be (low, high) with low <= high, got {bump_fraction}"
            )
        self.scatter_scale = float(scatter_scale)
        self.max_log_z = float(max_log_z)
        self.stiffness = stiffness
        self.damping = damping
        self.max_force = max_force
        self.rot_stiffness = rot_stiffness
        self.rot_damping = rot_damping
        self.max_torque = max_torque
        self.stop_offset_std = stop_offset_std
        self.scatter_std = scatter_std
        self.duration_log_std = duration_log_std
        self.bump_fraction = bump_fraction
        self.tremor_amplitude = tremor_amplitude
        self.plan_: HumanPlan | None = None

    def plan(
        self,
        rng: np.random.Generator,
        start: NDArray[np.float64],
        nominal_stop: NDArray[np.float64],
        quat_start: NDArray[np.float64],
        quat_goal: NDArray[np.float64],
        styles: tuple[str, ...],
        release_fraction: float | None = None,
        release_time: float | None = None,
        full_demo: bool = False,
        release_range: tuple[float, float] = (0.2, 0.6),
        target: TargetHuman | None = None,
        start_z: NDArray[np.float64] | None = None,
    ) -> HumanPlan:
        """Draw the person and the episode's movement.

        Parameters
        ----------
        rng : numpy.random.Generator
            The env's generator.
        start : numpy.ndarray, shape (3,)
            Hand position at the grasp (m).
        nominal_stop : numpy.ndarray, shape (3,)
            Nominal stopping point of the target (mean recorded end point, m).
        quat_start, quat_goal : numpy.ndarray, shape (4,)
            Start and goal hand orientations (w, x, y, z).
        styles : tuple of str
            Styles to draw from (keys of :data:`STYLES`).
        release_fraction : float, optional
            Release after this fraction of the movement, in [0, 1].
        release_time : float, optional
            Release at this time (s) since the start.
        full_demo : bool
            Never let go.
        release_range : tuple of float
            Range of the default release fraction, drawn uniformly.
        target : TargetHuman, optional
            Calibration v1: the target's scatter, bump and duration factor (without it, v1 uses
            the scalar ``stop_offset_std``, ``scatter_std`` and ``bump_fraction``).
        start_z : numpy.ndarray, shape (3,), optional
            Calibration v1: the start point's standardised offset from the task's mean start
            point, to which the stopping point is correlated by ``target.start_corr``.

        Returns
        -------
        HumanPlan
            The plan, also kept in ``plan_``.
        """
        if self.calibration != "v0":
            return self._plan_v1(
                rng,
                start,
                nominal_stop,
                quat_start,
                quat_goal,
                styles,
                release_fraction,
                release_time,
                full_demo,
                release_range,
                target,
                start_z,
            )
        style = STYLES[styles[int(rng.integers(len(styles)))]]
        dwell = float(rng.uniform(*style.dwell_s))
        nominal = float(np.linalg.norm(np.asarray(nominal_stop) - np.asarray(start)))
        log_std = self.duration_log_std if style.log_std is None else style.log_std
        median = style.movement_s * (nominal / style.reference_m) ** style.distance_exponent
        duration = float(np.clip(median * np.exp(rng.normal(0.0, log_std)), 0.35, 3.6))
        stop = (
            np.asarray(nominal_stop, dtype=float)
            + rng.normal(0.0, self.stop_offset_std, 3)
            + rng.normal(0.0, self.scatter_std, 3)
        )
        return self._finish_plan(
            rng, style.name, start, stop, quat_start, quat_goal, dwell, duration, None,
            release_fraction, release_time, full_demo, release_range, 1.0,
        )  # fmt: skip

    def _plan_v1(
        self,
        rng: np.random.Generator,
        start: NDArray[np.float64],
        nominal_stop: NDArray[np.float64],
        quat_start: NDArray[np.float64],
        quat_goal: NDArray[np.float64],
        styles: tuple[str, ...],
        release_fraction: float | None,
        release_time: float | None,
        full_demo: bool,
        release_range: tuple[float, float],
        target: TargetHuman | None,
        start_z: NDArray[np.float64] | None,
    ) -> HumanPlan:
        """Calibrations v1, v2 and v3 of :meth:`plan` (same arguments).

        v2 draws the same quantities in the same order, except that the path shape comes from
        ``target.path_mean`` / ``path_std`` and the speed profile from the style's ``profile``.
        v3 makes the v2 draws, then redraws the stopping point and path shape while the planned
        path length lies outside ``target.path_range_m`` (less ``V3_PATH_MARGIN_M``), and then
        the dwell and duration while the planned 5 mm onset lies outside
        ``target.dwell_range_s`` (less ``V3_DWELL_MARGIN_S``) or the planned recording outside
        ``target.duration_range_s`` (less ``V3_DURATION_MARGIN_S``), up to ``V3_MAX_DRAWS``
        draws each (the last one is kept).
        """
        style = self.styles[styles[int(rng.integers(len(styles)))]]
        nominal = float(np.linalg.norm(np.asarray(nominal_stop) - np.asarray(start)))
        log_std = self.duration_log_std if style.log_std is None else style.log_std
        median = style.movement_s * (nominal / style.reference_m) ** style.distance_exponent
        offset = 0.0
        sigma = np.full(3, np.hypot(self.stop_offset_std, self.scatter_std))
        if target is not None:
            median *= target.duration_scale
            offset = target.dwell_offset_s
            sigma = np.asarray(target.end_std, dtype=float) * self.scatter_scale
        with_shape = (
            self.calibration in ("v2", "v3") and target is not None and target.path_mean is not None
        )

        def draw_timing() -> tuple[float, float]:
            dwell = float(rng.uniform(*style.dwell_s)) + offset
            z = float(np.clip(rng.normal(), -self.max_log_z, self.max_log_z))
            return dwell, float(np.clip(median * np.exp(log_std * z), 0.35, 3.6))

        def draw_path() -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
            noise = rng.normal(0.0, 1.0, 3)
            if target is not None and start_z is not None:
                rho = np.asarray(target.start_corr, dtype=float)
                noise = rho * np.asarray(start_z, dtype=float) + np.sqrt(1.0 - rho**2) * noise
            stop = np.asarray(nominal_stop, dtype=float) + noise * sigma
            if not with_shape:
                return stop, None
            assert target is not None  # with_shape
            mean, std = np.asarray(target.path_mean), np.asarray(target.path_std)
            return stop, mean + std * rng.normal(0.0, 1.0, mean.shape)  # (2, 3)

        dwell, duration = draw_timing()
        stop, shape = draw_path()
        if self.calibration == "v3" and with_shape:
            # Redraw, after the v2 draws, until the plan lies within the recorded support.
            assert target is not None  # with_shape
            start_arr = np.asarray(start, dtype=float)
            if target.path_range_m is not None:
                for _ in range(V3_MAX_DRAWS - 1):
                    assert shape is not None  # draw_path draws a shape when with_shape
                    length = planned_path_length(start_arr, stop, shape[0], shape[1])
                    if _inside(length, target.path_range_m, V3_PATH_MARGIN_M):
                        break
                    stop, shape = draw_path()
            if target.dwell_range_s is not None and style.profile is not None:
                assert shape is not None  # draw_path draws a shape when with_shape
                points = path_points(start_arr, stop, shape[0], shape[1], _PLAN_GRID)
                moved = np.linalg.norm(points - start_arr, axis=1) > DWELL_THRESHOLD
                s_onset = float(_PLAN_GRID[int(np.argmax(moved))]) if moved.any() else 1.0
                tau_onset = float(_betaincinv(*style.profile, s_onset))
                for _ in range(V3_MAX_DRAWS - 1):
                    onset = dwell + duration * tau_onset
                    recorded = dwell + duration + RECORD_TAIL_S + 0.01
                    if _inside(onset, target.dwell_range_s, V3_DWELL_MARGIN_S) and (
                        target.duration_range_s is None
                        or _inside(recorded, target.duration_range_s, V3_DURATION_MARGIN_S)
                    ):
                        break
                    dwell, duration = draw_timing()
        bump_m = None if target is None else target.bump_m
        return self._finish_plan(
            rng, style.name, start, stop, quat_start, quat_goal, dwell, duration, bump_m,
            release_fraction, release_time, full_demo, release_range, style.skew,
            shape, style.profile,
        )  # fmt: skip

    def _finish_plan(
        self,
        rng: np.random.Generator,
        style: str,
        start: NDArray[np.float64],
        stop: NDArray[np.float64],
        quat_start: NDArray[np.float64],
        quat_goal: NDArray[np.float64],
        dwell: float,
        duration: float,
        bump_m: tuple[float, float] | None,
        release_fraction: float | None,
        release_time: float | None,
        full_demo: bool,
        release_range: tuple[float, float],
        skew: float,
        shape: NDArray[np.float64] | None = None,
        profile: tuple[float, float] | None = None,
    ) -> HumanPlan:
        """Path bump, release time and tremor shared by the calibrations; sets ``plan_``.

        ``bump_m`` is the bump amplitude range in metres, or None for ``bump_fraction`` of the
        start-to-stop distance. ``shape`` (2, 3), when given (v2), is the drawn path shape
        (``sin(pi s)`` and ``sin(2 pi s)`` deviations) and replaces the random bump. The random
        draws keep the order of calibration v0.
        """
        start = np.asarray(start, dtype=float).copy()
        bump2 = None
        if shape is not None:
            bump, bump2 = np.array(shape[0], dtype=float), np.array(shape[1], dtype=float)
        else:
            chord = stop - start
            length = float(np.linalg.norm(chord))
            axis = chord / max(length, 1e-9)
            side = rng.normal(size=3)
            side -= axis * float(side @ axis)
            side /= max(float(np.linalg.norm(side)), 1e-9)
            if bump_m is not None:
                bump = side * float(rng.uniform(*bump_m))
            else:
                bump = side * length * float(rng.uniform(*self.bump_fraction))
        if full_demo:
            t_rel = float("inf")
        elif release_time is not None:
            t_rel = float(release_time)
        else:
            frac = (
                float(rng.uniform(*release_range)) if release_fraction is None else release_fraction
            )
            t_rel = dwell + float(frac) * duration
        self.plan_ = HumanPlan(
            style=style,
            start=start,
            stop=stop,
            quat_start=np.asarray(quat_start, dtype=float).copy(),
            quat_goal=np.asarray(quat_goal, dtype=float).copy(),
            dwell=dwell,
            duration=duration,
            bump=bump,
            release_time=t_rel,
            tremor_amp=rng.uniform(0.0, self.tremor_amplitude, 3),
            tremor_freq=rng.uniform(8.0, 12.0, 3),
            tremor_phase=rng.uniform(0.0, 2 * np.pi, 3),
            skew=skew,
            profile=profile,
            bump2=bump2,
        )
        return self.plan_

    def holding(self, t: float) -> bool:
        """Whether the person holds the hand at time ``t`` (s).

        Parameters
        ----------
        t : float
            Time since the start (s).

        Returns
        -------
        bool
        """
        return self.plan_ is not None and t < self.plan_.release_time

    def desired(
        self, t: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Return the person's desired hand position, velocity and orientation at time ``t``.

        Parameters
        ----------
        t : float
            Time since the start (s).

        Returns
        -------
        pos : numpy.ndarray, shape (3,)
        vel : numpy.ndarray, shape (3,)
        quat : numpy.ndarray, shape (4,)
        """
        p = cast("HumanPlan", self.plan_)  # set by plan() (None before it: fails on p.dwell)
        tau = (t - p.dwell) / p.duration
        if p.profile is not None:
            s, ds = beta_phase(tau, *p.profile)
        else:
            s, ds = min_jerk(tau) if p.skew == 1.0 else skewed_phase(tau, p.skew)
        ds = ds / p.duration if 0.0 < tau < 1.0 else 0.0
        # Curved path: straight line plus a half-sine bump along the phase (v2: and a full sine).
        pos = path_points(p.start, p.stop, p.bump, p.bump2, s)
        vel = ds * ((p.stop - p.start) + np.pi * np.cos(np.pi * s) * p.bump)
        if p.bump2 is not None:
            vel = vel + ds * 2 * np.pi * np.cos(2 * np.pi * s) * p.bump2
        w = 2 * np.pi * p.tremor_freq
        pos = pos + p.tremor_amp * np.sin(w * t + p.tremor_phase)
        vel = vel + p.tremor_amp * w * np.cos(w * t + p.tremor_phase)
        quat = np.empty(4)
        # Spherical interpolation along the same phase.
        rel = np.empty(3)
        mujoco.mju_subQuat(rel, p.quat_goal, p.quat_start)
        mujoco.mju_copy(quat, p.quat_start)
        mujoco.mju_quatIntegrate(quat, rel, s)
        return pos, vel, quat

    def wrench(
        self,
        t: float,
        palm_pos: NDArray[np.float64],
        palm_vel: NDArray[np.float64],
        palm_quat: NDArray[np.float64],
        palm_angvel: NDArray[np.float64],
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Force and torque the person applies at the palm (zero once released).

        Parameters
        ----------
        t : float
            Time since the start (s).
        palm_pos, palm_vel : numpy.ndarray, shape (3,)
            Palm position (m) and linear velocity (m/s).
        palm_quat : numpy.ndarray, shape (4,)
            Palm orientation (w, x, y, z).
        palm_angvel : numpy.ndarray, shape (3,)
            Palm angular velocity (rad/s, world frame).

        Returns
        -------
        force : numpy.ndarray, shape (3,)
            Force (N), norm at most ``max_force``.
        torque : numpy.ndarray, shape (3,)
            Torque (N m), norm at most ``max_torque``.
        """
        if not self.holding(t):
            return np.zeros(3), np.zeros(3)
        pos, vel, quat = self.desired(t)
        force = self.stiffness * (pos - palm_pos) + self.damping * (vel - palm_vel)
        fn = float(np.linalg.norm(force))
        if fn > self.max_force:
            force *= self.max_force / fn
        torque = self.rot_stiffness * quat_error(quat, palm_quat) - self.rot_damping * palm_angvel
        tn = float(np.linalg.norm(torque))
        if tn > self.max_torque:
            torque *= self.max_torque / tn
        return force, torque
