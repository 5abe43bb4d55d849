"""The model cache and the builder's contract (``icub_collab_env.model``), beyond the build itself.

From the docstrings and docs/env.md, "Robot model": ``use_cache=False`` neither reads nor writes
the cache; a failed cache write leaves no file behind and the model is still returned; a model
that breaks the env's invariants is refused before it is cached; the cache key covers what can
change the model (here: the icub-models version, whose meshes can change under an unchanged
URDF); the build options are immutable values; ``package://`` URIs resolve to the package folder
that holds the URDF; the builder refuses a URDF whose ``root_link`` is not at the world frame;
the URDF errors name the element; the sites, sensors and motors carry their documented names.
"""

import dataclasses
import importlib.metadata
import time
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

from icub_collab_env import model as M

#: Site, sensor and actuator names as docs/env.md, "Robot model", gives them.
DOC_PALM_SITE = "l_hand_dh_frame"
DOC_WRIST_SITE = "l_wrist_ft"


@pytest.fixture()
def cache(tmp_path, monkeypatch):
    """An empty cache directory, selected with ``ICUB_COLLAB_CACHE``."""
    monkeypatch.setenv("ICUB_COLLAB_CACHE", str(tmp_path))
    return tmp_path


def _key_path(cache, options=None):
    options = options or M.BuildOptions()
    return cache / f"{options.robot}_{M._cache_key(options)}.mjb"


def test_use_cache_false_neither_reads_nor_writes_the_cache(cache):
    """A cached load reads the file at the key path; use_cache=False neither reads nor writes it."""
    other = M.load_model(M.BuildOptions(timestep=0.004), use_cache=False)
    assert list(cache.iterdir()) == []
    mujoco.mj_saveModel(other, str(_key_path(cache)), None)
    assert M.load_model().opt.timestep == pytest.approx(0.004)  # read from the planted file
    assert M.load_model(use_cache=False).opt.timestep == pytest.approx(0.002)
    assert [p.name for p in cache.iterdir()] == [_key_path(cache).name]


@pytest.mark.parametrize("partial", [False, True], ids=["nothing-written", "partial-file"])
def test_a_failed_cache_write_leaves_no_file_and_returns_the_model(cache, monkeypatch, partial):
    """A cache write failing before or after creating its temporary file leaves no file behind."""

    def failing_save(model, path, buffer):
        if partial:
            with open(path, "wb") as f:
                f.write(b"partial")
        raise OSError("no space left on device")

    monkeypatch.setattr(mujoco, "mj_saveModel", failing_save)
    model = M.load_model()
    assert model.njnt == 7 and model.nu == 7
    assert list(cache.iterdir()) == []


def test_a_build_that_breaks_the_invariants_is_refused_and_not_cached(cache, monkeypatch):
    """load_model runs check_model: a build with an extra joint is refused and not cached."""
    build = M.build_spec

    def extra_joint(options):
        spec = build(options)
        hand = next(b for b in spec.bodies if b.name == "l_hand")
        joint = hand.add_joint()
        joint.name = "extra_hinge"
        return spec

    monkeypatch.setattr(M, "build_spec", extra_joint)
    with pytest.raises(ValueError, match="expected joints"):
        M.load_model()
    assert list(cache.iterdir()) == []


def test_cache_key_covers_the_icub_models_version(monkeypatch):
    """Another or no icub-models version is another key (meshes can change, the URDF not)."""
    base = M._cache_key(M.BuildOptions())
    real = importlib.metadata.version

    def version(name, release):
        return release if name == "icub-models" else real(name)

    monkeypatch.setattr(importlib.metadata, "version", lambda n: version(n, "99.0.0"))
    newer = M._cache_key(M.BuildOptions())

    def missing(name):
        raise importlib.metadata.PackageNotFoundError(name)

    monkeypatch.setattr(importlib.metadata, "version", missing)
    unversioned = M._cache_key(M.BuildOptions())
    assert len({base, newer, unversioned}) == 3


def test_cache_key_covers_the_urdf(tmp_path, monkeypatch):
    """An edited URDF (one mass) is another key, so a stale model is never loaded."""
    base = M._cache_key(M.BuildOptions())
    edited = tmp_path / "model.urdf"
    text = M.urdf_path().read_text()
    edited.write_text(text.replace('<mass value="', '<mass value="1', 1))
    assert edited.read_text() != text
    monkeypatch.setattr(M, "urdf_path", lambda robot=M.ROBOT_NAME: edited)
    assert M._cache_key(M.BuildOptions()) != base


def test_timed_load_returns_the_model_and_its_wall_time(cache):
    """timed_load returns the model and a wall time within the call's own duration."""
    t0 = time.perf_counter()
    model, seconds = M.timed_load(M.BuildOptions(timestep=0.004))
    elapsed = time.perf_counter() - t0
    assert isinstance(model, mujoco.MjModel) and model.opt.timestep == pytest.approx(0.004)
    assert 0.0 < seconds <= elapsed


def test_build_options_and_markers_are_immutable_values():
    """Options enter the key by value: equal ones hash equal, and no field can be changed."""
    marker = M.Marker("m", (0.1, 0.2, 0.3))
    a = M.BuildOptions(markers=(marker,), timestep=0.004)
    b = M.BuildOptions(markers=(M.Marker("m", (0.1, 0.2, 0.3)),), timestep=0.004)
    assert a == b and hash(a) == hash(b) and len({a, b}) == 1
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.timestep = 0.002
    with pytest.raises(dataclasses.FrozenInstanceError):
        marker.radius = 0.1


def test_package_uri_resolves_to_the_package_folder_that_holds_the_urdf(tmp_path):
    """The nearest folder above the URDF named like the package is it, even holding a namesake."""
    urdf = tmp_path / "share" / "iCub" / "robots" / "model.urdf"
    (tmp_path / "share" / "iCub" / "iCub").mkdir(parents=True)
    urdf.parent.mkdir(parents=True)
    assert M._resolve_package("package://iCub/meshes/a.stl", urdf) == str(
        tmp_path / "share" / "iCub" / "meshes" / "a.stl"
    )


def _with_root_pose(xyz, rpy):
    """``prepare_urdf`` whose URDF places ``root_link`` at a pose in the world link."""
    prepare = M.prepare_urdf

    def prepared(urdf):
        text, meta = prepare(urdf)
        root = ET.fromstring(text)
        ET.SubElement(root, "link", name="world")
        joint = ET.SubElement(root, "joint", name="world_to_root", type="fixed")
        ET.SubElement(joint, "parent", link="world")
        ET.SubElement(joint, "child", link="root_link")
        ET.SubElement(joint, "origin", xyz=xyz, rpy=rpy)
        return ET.tostring(root, encoding="unicode"), meta

    return prepared


@pytest.mark.parametrize(
    ("xyz", "rpy"), [("0 0 0.1", "0 0 0"), ("0 0 0", "0 0 0.3")], ids=["offset", "turned"]
)
def test_build_refuses_a_root_link_away_from_the_world_frame(monkeypatch, xyz, rpy):
    """docs/env.md: a root_link offset or turned from the world frame is refused."""
    monkeypatch.setattr(M, "prepare_urdf", _with_root_pose(xyz, rpy))
    with pytest.raises(ValueError, match="expected root_link at the world frame"):
        M.build_spec(M.BuildOptions())


def test_build_refuses_a_urdf_whose_root_is_not_root_link(monkeypatch):
    """A URDF whose root link is not root_link is refused, naming the root it found."""
    prepare = M.prepare_urdf

    def renamed(urdf):
        text, meta = prepare(urdf)
        return text.replace('"root_link"', '"icub_root"'), meta

    monkeypatch.setattr(M, "prepare_urdf", renamed)
    with pytest.raises(ValueError, match="expected root_link at the world frame, got icub_root"):
        M.build_spec(M.BuildOptions())


def test_build_accepts_a_root_link_placed_at_the_world_frame(monkeypatch):
    """A root_link attached to a world link at the identity pose is accepted."""
    monkeypatch.setattr(M, "prepare_urdf", _with_root_pose("0 0 0", "0 0 0"))
    assert M.build_spec(M.BuildOptions()).worldbody.first_body().name == "root_link"


def test_prepared_urdf_is_text_with_the_palm_pose_as_numbers():
    """prepare_urdf returns str text and the palm pose as float arrays equal to the URDF's."""
    text, meta = M.prepare_urdf(M.urdf_path())
    assert isinstance(text, str) and text.startswith("<robot")
    origin = _joint(ET.fromstring(text), "l_hand_dh_frame_fixed_joint").find("origin")
    assert meta["palm_pos"].dtype == np.float64 and meta["palm_quat"].dtype == np.float64
    np.testing.assert_array_equal(meta["palm_pos"], [float(v) for v in origin.get("xyz").split()])


def test_only_package_uris_are_rewritten(tmp_path, edited_urdf):
    """Only package:// mesh paths are rewritten; a plain file path is kept as it is."""
    plain = str(tmp_path / "meshes" / "hand.stl")

    def edit(root):
        next(root.iter("mesh")).set("filename", plain)

    text, _ = M.prepare_urdf(edited_urdf(edit))
    meshes = [m.get("filename") for m in ET.fromstring(text).iter("mesh")]
    assert meshes[0] == plain
    assert not any(m.startswith("package://") for m in meshes)


def _joint(root, name):
    return next(j for j in root.findall("joint") if j.get("name") == name)


def test_urdf_errors_name_the_element_and_what_it_lacks(edited_urdf):
    """The errors name the element (with its name) and the missing child or the wrong link."""
    no_limit = edited_urdf(
        lambda r: _joint(r, "l_elbow").remove(_joint(r, "l_elbow").find("limit"))
    )
    with pytest.raises(ValueError, match="^URDF element <joint name='l_elbow'> lacks <limit>$"):
        M.prepare_urdf(no_limit)
    palm = edited_urdf(
        lambda r: _joint(r, "l_hand_dh_frame_fixed_joint").find("parent").set("link", "x"),
    )
    with pytest.raises(ValueError, match="^expected l_hand_dh_frame to be attached to l_hand$"):
        M.prepare_urdf(palm)


def test_sites_sensors_and_motors_carry_their_documented_names(arm):
    """docs/env.md's names: palm and wrist sites on l_hand, both wrist sensors, <joint>_motor."""
    model = arm.model
    hand = model.body("l_hand").id
    for site in (DOC_PALM_SITE, DOC_WRIST_SITE):
        assert model.site_bodyid[model.site(site).id] == hand
    assert arm.joint_names == M.ARM_JOINTS
    assert arm.palm_id == model.site(DOC_PALM_SITE).id
    assert arm.ft_site == model.site(DOC_WRIST_SITE).id
    for sensor, kind in (("wrist_force", "mjSENS_FORCE"), ("wrist_torque", "mjSENS_TORQUE")):
        s = model.sensor(sensor)
        assert int(s.type[0]) == int(getattr(mujoco.mjtSensor, kind))
        assert int(s.objtype[0]) == int(mujoco.mjtObj.mjOBJ_SITE)
        assert s.objid[0] == arm.ft_site
    for name in M.ARM_JOINTS:
        assert model.actuator(f"{name}_motor").trnid[0] == model.joint(name).id
    assert np.all(model.actuator_trntype == int(mujoco.mjtTrn.mjTRN_JOINT))
