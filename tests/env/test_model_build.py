"""What the model builder adds to the URDF and what it checks (``icub_collab_env.model``).

docs/env.md, "Robot model": the palm site at the URDF pose of ``l_hand_dh_frame``, the wrist
sensor site, torque-limited motors on the seven arm joints, armature and friction, gravity
compensation, contacts off, the markers as visual sites, a camera looking at the workspace;
the build options enter the cache key; a URDF or model that breaks the env's assumptions is
refused with a ``ValueError`` that names what is missing.
"""

import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

from icub_collab_env import model as M
from icub_collab_env.robot import START_QPOS


@pytest.fixture(scope="module")
def model():
    return M.load_model()


def _urdf_joint(name):
    root = ET.parse(M.urdf_path()).getroot()
    return next(j for j in root.findall("joint") if j.get("name") == name)


def _mat(quat):
    mat = np.empty(9)
    mujoco.mju_quat2Mat(mat, np.asarray(quat, dtype=float))
    return mat.reshape(3, 3)


def _rpy_matrix(r, p, y):
    """URDF convention: fixed axes x, y, z, i.e. R = Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def test_rpy_to_quat_follows_the_urdf_convention():
    rng = np.random.default_rng(0)
    for rpy in [np.zeros(3), np.array([np.pi / 2, 0, 0]), *rng.uniform(-np.pi, np.pi, (20, 3))]:
        quat = M._rpy_to_quat(rpy)
        assert np.linalg.norm(quat) == pytest.approx(1.0)
        np.testing.assert_allclose(_mat(quat), _rpy_matrix(*rpy), atol=1e-12)


def test_palm_site_is_at_the_urdf_pose_of_l_hand_dh_frame(model):
    origin = _urdf_joint("l_hand_dh_frame_fixed_joint").find("origin")
    xyz = np.array([float(v) for v in origin.get("xyz").split()])
    rpy = np.array([float(v) for v in origin.get("rpy").split()])
    site = model.site(M.PALM_SITE)
    assert model.site_bodyid[site.id] == model.body("l_hand").id
    np.testing.assert_allclose(site.pos, xyz, atol=1e-12)
    np.testing.assert_allclose(_mat(site.quat), _rpy_matrix(*rpy), atol=1e-9)
    ft = model.site(M.WRIST_FT_SITE)
    assert model.site_bodyid[ft.id] == model.body("l_hand").id
    np.testing.assert_allclose(ft.pos, 0.0)
    for sensor in ("wrist_force", "wrist_torque"):
        assert model.sensor(sensor).objid[0] == ft.id


def test_motors_armature_friction_and_gravity_compensation(model):
    for i, name in enumerate(M.ARM_JOINTS):
        jid = model.joint(name).id
        act = model.actuator(f"{name}_motor")
        assert act.trnid[0] == jid and int(act.trntype[0]) == int(mujoco.mjtTrn.mjTRN_JOINT)
        assert act.gear[0] == 1.0 and act.gainprm[0] == 1.0 and act.ctrllimited[0]
        np.testing.assert_array_equal(act.ctrlrange, [-M.TORQUE_LIMITS[i], M.TORQUE_LIMITS[i]])
        dof = model.jnt_dofadr[jid]
        assert model.dof_armature[dof] == pytest.approx(M.ARMATURE[i])
        assert model.dof_frictionloss[dof] == pytest.approx(M.FRICTIONLOSS)
        assert model.jnt_limited[jid]
    # every body but the world is gravity-compensated: at rest with no torque nothing moves
    np.testing.assert_array_equal(model.body_gravcomp[1:], 1.0)
    data = mujoco.MjData(model)
    data.qpos[:] = np.clip(START_QPOS, model.jnt_range[:, 0], model.jnt_range[:, 1])
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(data.qacc, 0.0, atol=1e-9)


def test_contacts_off_timestep_camera_and_floor(model):
    assert model.opt.disableflags & int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    assert model.opt.timestep == pytest.approx(0.002)
    cam = model.camera("side")
    np.testing.assert_allclose(cam.pos, M.CAMERA_POS)
    # the camera looks along its -z axis at the workspace, with its x axis horizontal
    mat = _mat(cam.quat)
    view = np.subtract(M.CAMERA_TARGET, M.CAMERA_POS)
    np.testing.assert_allclose(-mat[:, 2], view / np.linalg.norm(view), atol=1e-9)
    assert abs(mat[2, 0]) < 1e-9 and mat[2, 1] > 0.0  # x horizontal, y (image up) upward
    assert model.geom("floor").pos[2] < -0.5 and model.nlight == 2


def test_markers_and_timestep_are_build_options_with_their_own_cache_entry(tmp_path, monkeypatch):
    monkeypatch.setenv("ICUB_COLLAB_CACHE", str(tmp_path))
    marker = M.Marker("target_x", (-0.3, -0.1, 0.2), (0.1, 0.2, 0.3, 0.4), radius=0.03)
    options = M.BuildOptions(markers=(marker,), timestep=0.004)
    built = M.load_model(options)
    plain = M.load_model()
    assert len(list(tmp_path.glob("iCubErzelli02_*.mjb"))) == 2  # one file per options
    assert built.opt.timestep == pytest.approx(0.004) and plain.opt.timestep == 0.002
    site = built.site("target_x")
    assert site.bodyid[0] == 0  # a world site: visual only
    np.testing.assert_allclose(site.pos, marker.pos)
    np.testing.assert_allclose(site.rgba, marker.rgba, rtol=1e-6)
    assert site.size[0] == pytest.approx(0.03)
    assert built.nsite == plain.nsite + 1
    assert M.Marker("s", (0.0, 0.0, 0.0)).radius == M.SPHERE_RADIUS
    # the same options again come from the cache, a timestep change is a new model
    assert M.load_model(options).opt.timestep == pytest.approx(0.004)
    assert M.load_model(M.BuildOptions(markers=(marker,))).opt.timestep == pytest.approx(0.002)


def test_works_without_a_writable_cache(monkeypatch):
    def no_cache():
        raise OSError("read-only")

    monkeypatch.setattr(M, "cache_dir", no_cache)
    assert M.load_model().njnt == 7


def test_cache_dir_defaults_under_xdg_cache_home_then_home(tmp_path, monkeypatch):
    monkeypatch.delenv("ICUB_COLLAB_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert M.cache_dir() == tmp_path / "xdg" / "icub_collab_env" and M.cache_dir().is_dir()
    # neither variable set: ~/.cache/icub_collab_env
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert M.cache_dir() == tmp_path / "home" / ".cache" / "icub_collab_env"
    assert M.cache_dir().is_dir()


def test_resolve_package_uris(tmp_path):
    urdf = tmp_path / "share" / "iCub" / "robots" / "x" / "model.urdf"
    urdf.parent.mkdir(parents=True)
    # the package is a folder above the URDF ...
    assert M._resolve_package("package://iCub/meshes/a.stl", urdf) == str(
        tmp_path / "share" / "iCub" / "meshes" / "a.stl"
    )
    # ... or a sibling of one
    (tmp_path / "share" / "other").mkdir()
    assert M._resolve_package("package://other/m/b.stl", urdf) == str(
        tmp_path / "share" / "other" / "m" / "b.stl"
    )
    with pytest.raises(FileNotFoundError, match="cannot resolve 'package://nowhere/c.stl'"):
        M._resolve_package("package://nowhere/c.stl", urdf)


def test_prepared_urdf_locks_every_other_joint_and_resolves_meshes():
    text, meta = M.prepare_urdf(M.urdf_path())
    root = ET.fromstring(text)
    for joint in root.findall("joint"):
        if joint.get("name") in M.ARM_JOINTS:
            lim = joint.find("limit")
            lo, hi = meta["limits"][joint.get("name")]
            assert float(lim.get("lower")) == lo and float(lim.get("upper")) == hi
        else:
            assert joint.get("type") == "fixed"
    assert root.findall("gazebo") == [] and list(root.iter("collision")) == []
    meshes = [m.get("filename") for m in root.iter("mesh")]
    assert meshes and not any(m.startswith("package://") for m in meshes)
    compiler = root.find("mujoco/compiler")
    assert compiler.get("fusestatic") == "true" and compiler.get("angle") == "radian"


def _joint(root, name):
    return next(j for j in root.findall("joint") if j.get("name") == name)


def test_prepared_urdf_prepares_again_unchanged(edited_urdf):
    _, meta = M.prepare_urdf(M.urdf_path())
    _, again = M.prepare_urdf(edited_urdf(lambda root: None))
    assert again["limits"] == meta["limits"]
    np.testing.assert_array_equal(again["palm_pos"], meta["palm_pos"])


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            lambda r: _joint(r, "l_elbow").remove(_joint(r, "l_elbow").find("limit")),
            "lacks <limit>",
        ),
        (lambda r: _joint(r, "l_elbow").find("limit").attrib.pop("lower"), "lacks 'lower'"),
        (lambda r: r.remove(_joint(r, "l_wrist_yaw")), "lacks the iCub left arm joints"),
        (
            lambda r: r.remove(_joint(r, "l_hand_dh_frame_fixed_joint")),
            "lacks the iCub left arm joints or l_hand_dh_frame",
        ),
        (
            lambda r: _joint(r, "l_hand_dh_frame_fixed_joint").find("parent").set("link", "x"),
            "attached to l_hand",
        ),
        (
            lambda r: _joint(r, "l_hand_dh_frame_fixed_joint").find("origin").attrib.pop("rpy"),
            "lacks 'rpy'",
        ),
    ],
    ids=["no-limit", "no-lower", "no-arm-joint", "no-palm-frame", "palm-parent", "no-rpy"],
)
def test_a_urdf_without_what_the_env_needs_is_refused(edited_urdf, edit, message):
    with pytest.raises(ValueError, match=message):
        M.prepare_urdf(edited_urdf(edit))


def test_check_model_refuses_other_joints_and_non_hinges():
    M.check_model(M.build_spec(M.BuildOptions()).compile())
    extra = M.build_spec(M.BuildOptions())
    hand = next(b for b in extra.bodies if b.name == "l_hand")
    slide = hand.add_joint()
    slide.name = "extra_slide"
    slide.type = mujoco.mjtJoint.mjJNT_SLIDE
    with pytest.raises(ValueError, match="expected joints"):
        M.check_model(extra.compile())
    swapped = M.build_spec(M.BuildOptions())
    elbow = next(j for j in swapped.joints if j.name == "l_elbow")
    elbow.type = mujoco.mjtJoint.mjJNT_SLIDE
    with pytest.raises(ValueError, match="l_elbow is not a hinge"):
        M.check_model(swapped.compile())


def test_cache_key_covers_options_builder_source_and_mujoco_version(tmp_path, monkeypatch):
    """docs/env.md: the hash covers the URDF, the build options, ``model.py`` itself and the
    MuJoCo version, so an edit of any of them never loads a stale model."""
    base = M._cache_key(M.BuildOptions())
    assert M._cache_key(M.BuildOptions()) == base
    assert M._cache_key(M.BuildOptions(timestep=0.004)) != base
    marker = M.Marker("m", (0.0, 0.0, 0.0))
    assert M._cache_key(M.BuildOptions(markers=(marker,))) != base
    edited = tmp_path / "model.py"
    edited.write_bytes(open(M.__file__, "rb").read() + b"\n# edited\n")
    monkeypatch.setattr(M, "__file__", str(edited))
    assert M._cache_key(M.BuildOptions()) != base
    monkeypatch.undo()
    monkeypatch.setattr(mujoco, "__version__", mujoco.__version__ + ".post1")
    assert M._cache_key(M.BuildOptions()) != base


def _scene_points(arm):
    """The arm (palm and link origins at the start posture) and every task's spheres and goals."""
    from icub_collab_env.tasks import TASKS

    arm.set_joint_state(np.clip(START_QPOS, arm.lower, arm.upper))
    points = [arm.palm_pos]
    for body in ("l_shoulder_1", "l_elbow_1", "l_forearm", "l_hand"):
        points.append(arm.data.xpos[arm.model.body(body).id].copy())
    for spec in TASKS.values():
        points += [*map(np.array, spec.spheres), *map(np.array, spec.goals)]
        points.append(np.array(spec.start_sphere))
    return np.array(points)


def test_side_camera_sees_the_arm_and_every_target_from_in_front_and_to_the_left(arm):
    """docs/env.md: the side camera sees the arm and every target, from in front and the left."""
    points = _scene_points(arm)
    model, data = arm.model, arm.data
    cam = model.camera("side").id
    pos, rot = data.cam_xpos[cam], data.cam_xmat[cam].reshape(3, 3)
    assert np.all(pos[:2] < points[:, :2].min(axis=0))  # in front of and left of everything
    local = (points - pos) @ rot  # camera frame: x right, y up, looking along -z
    depth = -local[:, 2]
    assert np.all(depth > 0.1)
    half_h = np.tan(np.deg2rad(model.cam_fovy[cam]) / 2)
    half_w = half_h * 640 / 480
    assert np.all(np.abs(local[:, 0] / depth) < half_w)
    assert np.all(np.abs(local[:, 1] / depth) < half_h)


def test_both_lights_shine_on_the_arm_and_every_target(arm):
    """Both spotlights sit above the scene, emit light and hold every target in their cone."""
    points = _scene_points(arm)
    model, data = arm.model, arm.data
    assert model.nlight == 2
    for i in range(model.nlight):
        pos, direction = data.light_xpos[i], data.light_xdir[i]
        assert pos[2] > points[:, 2].max() and np.max(model.light_diffuse[i]) > 0.0
        rays = points - pos
        cos = rays @ direction / np.linalg.norm(rays, axis=1)
        assert np.all(cos > np.cos(np.deg2rad(model.light_cutoff[i]))), (i, cos)


def test_floor_is_a_plane_under_the_whole_scene(arm):
    """docs/env.md's floor: a horizontal plane below the arm and the targets, reaching under all."""
    points = _scene_points(arm)
    model = arm.model
    floor = model.geom("floor")
    assert int(floor.type[0]) == int(mujoco.mjtGeom.mjGEOM_PLANE)
    np.testing.assert_allclose(_mat(floor.quat), np.eye(3), atol=1e-12)
    assert floor.pos[2] < points[:, 2].min()
    for axis in (0, 1):
        half = floor.size[axis]
        assert half == 0.0 or np.all(np.abs(points[:, axis] - floor.pos[axis]) < half)


def test_markers_are_drawn_by_the_env_renderer(tmp_path, monkeypatch):
    """The marker sites and the arm's geoms are in groups the env's default renderer shows."""
    monkeypatch.setenv("ICUB_COLLAB_CACHE", str(tmp_path))
    built = M.load_model(M.BuildOptions(markers=(M.Marker("target_x", (-0.3, -0.1, 0.2)),)))
    shown = mujoco.MjvOption()
    site = built.site("target_x")
    assert shown.sitegroup[site.group[0]]
    arm_geoms = built.geom_bodyid == built.body("l_hand").id
    assert arm_geoms.any() and all(shown.geomgroup[g] for g in built.geom_group[arm_geoms])
