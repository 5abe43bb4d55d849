"""Build the MuJoCo model of the iCub left arm from the installed ``icub-models`` package.

The model is generated at run time from the official URDF (CC-BY-SA 4.0, not copied into this
repository) and cached as a compiled MuJoCo binary in the user cache directory, keyed by a hash
of the URDF, of this module's build parameters and of the MuJoCo version.

What the builder does, in order:

1. Reads ``icub_models.get_model_file("iCubErzelli02")`` (a model with real inertias).
2. Drops every ``<collision>`` element (nothing needs to collide; the hulls of neighbouring links
   overlap) and every Gazebo extension, resolves ``package://`` mesh paths to absolute paths.
3. Turns every joint except the seven left-arm joints into a fixed joint (torso, head, legs and
   right arm locked, as in the 2017 study), and narrows the arm's joint limits to the
   intersection of the URDF limits and the limits of the 2017 recording model.
4. Imports the URDF with ``mujoco.MjSpec.from_string``, adds the palm site at the pose of
   ``l_hand_dh_frame`` (computed from the URDF, since the importer fuses massless frames away),
   a wrist force/torque sensor, torque-limited motors, armature, target spheres, a camera,
   lights and a floor, and compiles.
"""

from __future__ import annotations

import hashlib
import os
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import TypedDict

import mujoco
import numpy as np
from numpy.typing import NDArray

ROBOT_NAME = "iCubErzelli02"

#: The seven left-arm joints, proximal to distal.
ARM_JOINTS: tuple[str, ...] = (
    "l_shoulder_pitch",
    "l_shoulder_roll",
    "l_shoulder_yaw",
    "l_elbow",
    "l_wrist_prosup",
    "l_wrist_pitch",
    "l_wrist_yaw",
)

#: Joint limits (rad) of the 2017 recording model (seed-data README).
RECORDING_LIMITS: dict[str, tuple[float, float]] = {
    "l_shoulder_pitch": (-1.658, 0.087),
    "l_shoulder_roll": (0.0, 2.806),
    "l_shoulder_yaw": (-0.646, 1.745),
    "l_elbow": (0.096, 1.850),
    "l_wrist_prosup": (-0.873, 0.873),
    "l_wrist_pitch": (-1.134, 0.175),
    "l_wrist_yaw": (-0.436, 0.436),
}

#: Motor torque limits (N m). iCub arm motors deliver a few N m at the shoulder and elbow; the
#: tendon-driven wrist much less. Gravity is compensated separately (body ``gravcomp``).
TORQUE_LIMITS: tuple[float, ...] = (12.0, 12.0, 8.0, 8.0, 2.0, 2.0, 2.0)

#: Reflected rotor inertia (kg m^2) added to each joint. The wrist links weigh a few grams, so
#: without armature the wrist would need a tiny timestep.
ARMATURE: tuple[float, ...] = (0.01, 0.01, 0.008, 0.008, 0.002, 0.002, 0.002)

#: Coulomb friction (N m) of each arm joint; viscous damping comes from the URDF (0.06 N m s).
FRICTIONLOSS = 0.005

PALM_SITE = "l_hand_dh_frame"
WRIST_FT_SITE = "l_wrist_ft"

#: Radius (m) of the target spheres of the 2017 recording worlds.
SPHERE_RADIUS = 0.0209


@dataclass(frozen=True)
class Marker:
    """A visual-only sphere (target or start point) added to the world.

    Parameters
    ----------
    name : str
        Name of the site.
    pos : tuple of float, shape (3,)
        Position in the iCub root frame (m).
    rgba : tuple of float, shape (4,)
        Colour.
    radius : float
        Sphere radius (m).
    """

    name: str
    pos: tuple[float, float, float]
    rgba: tuple[float, float, float, float] = (0.9, 0.2, 0.2, 0.5)
    radius: float = SPHERE_RADIUS


@dataclass(frozen=True)
class BuildOptions:
    """Inputs of the model build; every field enters the cache key.

    Parameters
    ----------
    markers : tuple of Marker
        Visual spheres (targets, start point, bins).
    timestep : float
        Physics timestep (s).
    robot : str
        Name of the icub-models robot.
    """

    markers: tuple[Marker, ...] = field(default_factory=tuple)
    timestep: float = 0.002
    robot: str = ROBOT_NAME


def cache_dir() -> Path:
    """Return the cache directory of built models (``$ICUB_COLLAB_CACHE`` or ``~/.cache``).

    Returns
    -------
    pathlib.Path
        The directory (created if needed).
    """
    root = os.environ.get("ICUB_COLLAB_CACHE")
    if root:
        path = Path(root)
    else:
        base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
        path = Path(base) / "icub_collab_env"
    path.mkdir(parents=True, exist_ok=True)
    return path


def urdf_path(robot: str = ROBOT_NAME) -> Path:
    """Return the path of the robot's URDF in the installed icub-models package.

    Parameters
    ----------
    robot : str
        Robot name, e.g. ``"iCubErzelli02"``.

    Returns
    -------
    pathlib.Path
        Absolute path of ``model.urdf``.
    """
    import icub_models

    return Path(icub_models.get_model_file(robot)).resolve()


def _resolve_package(uri: str, urdf: Path) -> str:
    """Resolve a ``package://<pkg>/<rel>`` URI against the folders above the URDF."""
    rest = uri[len("package://") :]
    pkg, _, rel = rest.partition("/")
    for parent in urdf.parents:
        if parent.name == pkg:
            return str(parent / rel)
        if (parent / pkg).is_dir():
            return str(parent / pkg / rel)
    raise FileNotFoundError(f"cannot resolve {uri!r} from {urdf}")


def _find(el: ET.Element, tag: str) -> ET.Element:
    """Return the ``tag`` child of a URDF element, or raise if the URDF lacks it."""
    child = el.find(tag)
    if child is None:
        raise ValueError(f"URDF element <{el.tag} name={el.get('name')!r}> lacks <{tag}>")
    return child


def _attr(el: ET.Element, key: str) -> str:
    """Return the ``key`` attribute of a URDF element, or raise if the URDF lacks it."""
    value = el.get(key)
    if value is None:
        raise ValueError(f"URDF element <{el.tag} name={el.get('name')!r}> lacks {key!r}")
    return value


def _rpy_to_quat(rpy: NDArray[np.float64]) -> NDArray[np.float64]:
    """URDF roll-pitch-yaw (fixed axes x, y, z) to a MuJoCo quaternion (w, x, y, z)."""
    r, p, y = rpy
    cr, sr = np.cos(r / 2), np.sin(r / 2)
    cp, sp = np.cos(p / 2), np.sin(p / 2)
    cy, sy = np.cos(y / 2), np.sin(y / 2)
    return np.array(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ]
    )


class UrdfMeta(TypedDict):
    """What :func:`prepare_urdf` reads from the URDF."""

    palm_pos: NDArray[np.float64]
    palm_quat: NDArray[np.float64]
    urdf_limits: dict[str, tuple[float, float]]
    limits: dict[str, tuple[float, float]]


def prepare_urdf(urdf: Path) -> tuple[str, UrdfMeta]:
    """Rewrite the icub-models URDF for import: arm joints only, visuals only, absolute meshes.

    Parameters
    ----------
    urdf : pathlib.Path
        The icub-models URDF.

    Returns
    -------
    text : str
        The rewritten URDF.
    meta : dict
        ``palm_pos``/``palm_quat`` (pose of ``l_hand_dh_frame`` in ``l_hand``), ``urdf_limits``
        and ``limits`` (the applied limits) per arm joint.
    """
    tree = ET.parse(urdf)
    robot = tree.getroot()
    for gz in robot.findall("gazebo"):
        robot.remove(gz)
    for link in robot.findall("link"):
        for col in link.findall("collision"):
            link.remove(col)
    for mesh in robot.iter("mesh"):
        fn = mesh.get("filename", "")
        if fn.startswith("package://"):
            mesh.set("filename", _resolve_package(fn, urdf))
    urdf_limits: dict[str, tuple[float, float]] = {}
    limits: dict[str, tuple[float, float]] = {}
    palm_pos = palm_quat = None
    for joint in robot.findall("joint"):
        name = joint.get("name")
        if name is not None and name in ARM_JOINTS:
            lim = _find(joint, "limit")
            lo, hi = float(_attr(lim, "lower")), float(_attr(lim, "upper"))
            urdf_limits[name] = (lo, hi)
            rlo, rhi = RECORDING_LIMITS[name]
            new = (max(lo, rlo), min(hi, rhi))
            limits[name] = new
            lim.set("lower", repr(new[0]))
            lim.set("upper", repr(new[1]))
        elif joint.get("type") != "fixed":
            joint.set("type", "fixed")
            for tag in ("limit", "axis"):
                el = joint.find(tag)
                if el is not None:
                    joint.remove(el)
        if _find(joint, "child").get("link") == PALM_SITE:
            origin = _find(joint, "origin")
            if _find(joint, "parent").get("link") != "l_hand":
                raise ValueError("expected l_hand_dh_frame to be attached to l_hand")
            palm_pos = np.array([float(v) for v in _attr(origin, "xyz").split()])
            palm_quat = _rpy_to_quat(np.array([float(v) for v in _attr(origin, "rpy").split()]))
    if set(limits) != set(ARM_JOINTS) or palm_pos is None or palm_quat is None:
        raise ValueError(f"URDF {urdf} lacks the iCub left arm joints or {PALM_SITE}")
    mj = ET.SubElement(robot, "mujoco")
    ET.SubElement(
        mj, "compiler", discardvisual="false", fusestatic="true", strippath="false", angle="radian"
    )
    text = ET.tostring(robot, encoding="unicode")
    meta: UrdfMeta = {
        "palm_pos": palm_pos,
        "palm_quat": palm_quat,
        "urdf_limits": urdf_limits,
        "limits": limits,
    }
    return text, meta


def build_spec(options: BuildOptions) -> mujoco.MjSpec:
    """Build (without compiling) the MuJoCo spec of the arm scene.

    Parameters
    ----------
    options : BuildOptions
        Build inputs.

    Returns
    -------
    mujoco.MjSpec
        The scene spec, ready to compile.
    """
    text, meta = prepare_urdf(urdf_path(options.robot))
    spec = mujoco.MjSpec.from_string(text)
    root = spec.worldbody.first_body()
    if root.name != "root_link" or not (
        np.allclose(root.pos, 0) and np.allclose(root.quat, [1, 0, 0, 0])
    ):
        raise ValueError(f"expected root_link at the world frame, got {root.name} at {root.pos}")
    spec.modelname = "icub_left_arm"
    spec.option.timestep = options.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    spec.visual.global_.offwidth = 640
    spec.visual.global_.offheight = 480
    for geom in spec.geoms:
        geom.contype = 0
        geom.conaffinity = 0
        geom.group = 1
    joints = {j.name: j for j in spec.joints}
    for i, name in enumerate(ARM_JOINTS):
        j = joints[name]
        j.armature = ARMATURE[i]
        j.frictionloss = FRICTIONLOSS
        j.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        j.range = list(meta["limits"][name])
        act = spec.add_actuator()
        act.name = f"{name}_motor"
        act.target = name
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.gainprm[0] = 1.0
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.ctrlrange = [-TORQUE_LIMITS[i], TORQUE_LIMITS[i]]
    bodies = {b.name: b for b in spec.bodies}
    for b in spec.bodies:
        if b.name and b.name != "world":
            b.gravcomp = 1.0
    hand = bodies["l_hand"]
    palm = hand.add_site()
    palm.name = PALM_SITE
    palm.pos = list(meta["palm_pos"])
    palm.quat = list(meta["palm_quat"])
    palm.size = [0.006, 0, 0]
    palm.rgba = [0.1, 0.8, 0.1, 1.0]
    palm.group = 3
    ft = hand.add_site()
    ft.name = WRIST_FT_SITE
    ft.size = [0.004, 0, 0]
    ft.group = 4
    for kind, suffix in ((mujoco.mjtSensor.mjSENS_FORCE, "force"),):
        s = spec.add_sensor()
        s.name = f"wrist_{suffix}"
        s.type = kind
        s.objtype = mujoco.mjtObj.mjOBJ_SITE
        s.objname = WRIST_FT_SITE
    s = spec.add_sensor()
    s.name = "wrist_torque"
    s.type = mujoco.mjtSensor.mjSENS_TORQUE
    s.objtype = mujoco.mjtObj.mjOBJ_SITE
    s.objname = WRIST_FT_SITE
    world = spec.worldbody
    for m in options.markers:
        site = world.add_site()
        site.name = m.name
        site.pos = list(m.pos)
        site.size = [m.radius, 0, 0]
        site.rgba = list(m.rgba)
        site.group = 2
    floor = world.add_geom()
    floor.name = "floor"
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    floor.size = [2, 2, 0.05]
    floor.pos = [0, 0, -0.62]
    floor.rgba = [0.35, 0.4, 0.45, 1]
    floor.contype = 0
    floor.conaffinity = 0
    for pos, diffuse in (([-1.0, 0.5, 1.5], 0.7), ([-0.5, -1.0, 1.0], 0.4)):
        light = world.add_light()
        light.pos = pos
        light.dir = list(-np.asarray(pos) / np.linalg.norm(pos))
        light.diffuse = [diffuse] * 3
    cam = world.add_camera()
    cam.name = "side"
    cam.pos = list(CAMERA_POS)
    cam.quat = list(_look_at(np.array(CAMERA_POS), np.array(CAMERA_TARGET)))
    cam.fovy = 50.0
    return spec


#: Default camera: in front of the robot and to its left, looking at the workspace.
CAMERA_POS = (-0.6, -0.8, 0.42)
CAMERA_TARGET = (-0.25, -0.1, 0.12)


def _look_at(pos: NDArray[np.float64], target: NDArray[np.float64]) -> NDArray[np.float64]:
    """Quaternion of a camera at ``pos`` looking at ``target`` with z up."""
    fwd = (target - pos) / np.linalg.norm(target - pos)
    x = np.cross(fwd, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(x, fwd)
    mat = np.column_stack([x, y, -fwd])
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, mat.ravel())
    return quat


def _cache_key(options: BuildOptions) -> str:
    h = hashlib.sha256()
    h.update(urdf_path(options.robot).read_bytes())
    h.update(repr(options).encode())
    h.update(Path(__file__).read_bytes())
    h.update(mujoco.__version__.encode())
    try:
        from importlib.metadata import version

        h.update(version("icub-models").encode())
    except Exception:  # not installed as a distribution: the URDF bytes still enter the key
        pass
    return h.hexdigest()[:20]


def load_model(options: BuildOptions | None = None, use_cache: bool = True) -> mujoco.MjModel:
    """Return the compiled model, from the cache when possible.

    Parameters
    ----------
    options : BuildOptions, optional
        Build inputs; the default has no markers.
    use_cache : bool
        Read and write the compiled model in :func:`cache_dir`.

    Returns
    -------
    mujoco.MjModel
        The compiled model.
    """
    options = options or BuildOptions()
    path = None
    if use_cache:
        try:
            path = cache_dir() / f"{options.robot}_{_cache_key(options)}.mjb"
        except OSError:  # no writable cache directory
            path = None
    if path is not None and path.is_file():
        try:
            return mujoco.MjModel.from_binary_path(str(path))
        except Exception:  # corrupt or partial cache file: rebuild it
            path.unlink(missing_ok=True)
    model = build_spec(options).compile()
    check_model(model)
    if path is not None:
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        try:
            mujoco.mj_saveModel(model, str(tmp), None)
            os.replace(tmp, path)  # atomic: concurrent builders never see a partial file
        except OSError:  # read-only cache: keep working without it
            tmp.unlink(missing_ok=True)
    return model


def check_model(model: mujoco.MjModel) -> None:
    """Check the invariants the env relies on; raise ``ValueError`` when one fails.

    Parameters
    ----------
    model : mujoco.MjModel
        A model built by :func:`build_spec`.

    Raises
    ------
    ValueError
        If the arm does not have exactly the seven hinge joints.

    Notes
    -----
    That the root link is at the world frame is checked by :func:`build_spec`, before
    compiling: the compiler fuses the static ``root_link`` into the world body, so it no longer
    exists in the compiled model.
    """
    names = [model.joint(i).name for i in range(model.njnt)]
    if tuple(names) != ARM_JOINTS:
        raise ValueError(f"expected joints {ARM_JOINTS}, got {tuple(names)}")
    for i in range(model.njnt):
        if int(model.jnt_type[i]) != int(mujoco.mjtJoint.mjJNT_HINGE):
            raise ValueError(f"joint {names[i]} is not a hinge")


def timed_load(options: BuildOptions | None = None) -> tuple[mujoco.MjModel, float]:
    """Load the model and return it with the wall time it took (s).

    Parameters
    ----------
    options : BuildOptions, optional
        Build inputs.

    Returns
    -------
    model : mujoco.MjModel
        The compiled model.
    seconds : float
        Wall time of the load.
    """
    t0 = time.perf_counter()
    model = load_model(options)
    return model, time.perf_counter() - t0
