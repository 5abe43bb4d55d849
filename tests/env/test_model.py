"""The MuJoCo model built from icub-models: structure, frames, limits, cache (issue 3)."""

import time
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

from icub_collab_env import model as M
from icub_collab_env.robot import FIXED_QUAT, START_QPOS, quat_angle


def test_seven_arm_hinges_only(arm):
    m = arm.model
    assert m.njnt == 7 and m.nv == 7 and m.nu == 7
    assert tuple(m.joint(i).name for i in range(m.njnt)) == M.ARM_JOINTS
    assert all(int(t) == int(mujoco.mjtJoint.mjJNT_HINGE) for t in m.jnt_type)
    assert int(m.opt.integrator) == int(mujoco.mjtIntegrator.mjINT_IMPLICITFAST)


def test_no_collisions(arm):
    m = arm.model
    assert np.all(m.geom_contype == 0) and np.all(m.geom_conaffinity == 0)


def _urdf_links():
    root = ET.parse(M.urdf_path()).getroot()
    return {link.get("name"): link for link in root.findall("link")}


def test_masses_and_inertias_from_urdf(arm):
    links = _urdf_links()
    m = arm.model
    for body in ("l_shoulder_1", "l_shoulder_2", "l_elbow_1", "l_forearm", "l_wrist_1", "l_hand"):
        mass = float(links[body].find("inertial/mass").get("value"))
        assert m.body(body).mass[0] == pytest.approx(mass, rel=1e-9)
        inertia = links[body].find("inertial/inertia")
        trace = sum(float(inertia.get(k)) for k in ("ixx", "iyy", "izz"))
        assert float(m.body(body).inertia.sum()) == pytest.approx(trace, rel=1e-6)
    # l_upper_arm is fused into l_shoulder_3 (fixed joint): the masses add up.
    fused = sum(
        float(links[b].find("inertial/mass").get("value")) for b in ("l_shoulder_3", "l_upper_arm")
    )
    assert m.body("l_shoulder_3").mass[0] == pytest.approx(fused, rel=1e-9)


def test_joint_limits_are_urdf_within_recording_limits(arm):
    _, meta = M.prepare_urdf(M.urdf_path())
    for i, name in enumerate(M.ARM_JOINTS):
        ulo, uhi = meta["urdf_limits"][name]
        rlo, rhi = M.RECORDING_LIMITS[name]
        assert arm.lower[i] == pytest.approx(max(ulo, rlo))
        assert arm.upper[i] == pytest.approx(min(uhi, rhi))


def test_palm_at_recorded_start_with_fixed_orientation(arm):
    # Seed-data README: these angles put the palm at the mean start point, fixed orientation.
    arm.set_joint_state(START_QPOS)
    assert np.linalg.norm(arm.palm_pos - np.array([-0.264, -0.096, 0.051])) < 1.5e-3
    # The figures of docs/env.md ("Robot model", "Joint limits"): 0.04 degrees from the fixed
    # orientation at the README angles, 1.35 degrees once they are clipped to the applied
    # limits (wrist pitch -66.3 to -65 degrees; wrist yaw 25.0 to 24.98).
    assert np.rad2deg(quat_angle(arm.palm_quat, FIXED_QUAT)) == pytest.approx(0.04, abs=0.005)
    clipped = np.clip(START_QPOS, arm.lower, arm.upper)
    assert list(np.flatnonzero(clipped != START_QPOS)) == [5, 6]
    arm.set_joint_state(clipped)
    assert np.rad2deg(quat_angle(arm.palm_quat, FIXED_QUAT)) == pytest.approx(1.35, abs=0.005)


def test_sensors_and_sites(arm):
    m = arm.model
    assert m.sensor("wrist_force").dim[0] == 3 and m.sensor("wrist_torque").dim[0] == 3
    assert m.site_bodyid[m.site(M.PALM_SITE).id] == m.body("l_hand").id


def test_cached_build_is_fast(tmp_path, monkeypatch):
    monkeypatch.setenv("ICUB_COLLAB_CACHE", str(tmp_path))
    M.load_model()
    assert len(list(tmp_path.glob("*.mjb"))) == 1

    # an uncached build takes about 0.5 s, well under any timing bound: the second load must
    # come from the cache file, never from a rebuild
    def no_build(options):
        raise AssertionError("the cached model was rebuilt")

    monkeypatch.setattr(M, "build_spec", no_build)
    t0 = time.perf_counter()
    model = M.load_model()
    assert time.perf_counter() - t0 < 2.0
    assert model.njnt == 7


def test_build_without_cache_matches(arm):
    fresh = M.load_model(use_cache=False)
    assert fresh.nbody == arm.model.nbody
    np.testing.assert_allclose(fresh.body_mass, arm.model.body_mass)


def test_cache_dir_env_override(tmp_path, monkeypatch):
    monkeypatch.setenv("ICUB_COLLAB_CACHE", str(tmp_path))
    model = M.load_model()
    files = list(tmp_path.glob("iCubErzelli02_*.mjb"))
    assert len(files) == 1 and model.njnt == 7
    # A corrupt cache file is rebuilt, not fatal (MuJoCo logs its warning to MUJOCO_LOG.TXT in
    # the working directory: keep it out of the checkout).
    monkeypatch.chdir(tmp_path)
    files[0].write_bytes(b"garbage")
    assert M.load_model().njnt == 7
    assert files[0].read_bytes() != b"garbage"  # the cache file itself was rebuilt
    assert mujoco.MjModel.from_binary_path(str(files[0])).njnt == 7
