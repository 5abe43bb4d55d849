"""Identities of the unit-quaternion helpers, checked against scipy's Rotation.

Convention of ``predictor.quaternion``: (w, x, y, z), scalar first; scipy's ``as_quat`` is
(x, y, z, w). q and -q are the same rotation.
"""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from predictor.quaternion import (
    align_hemisphere,
    normalise_quaternions,
    quat_error_world,
    quat_multiply,
)


def _wxyz(rot: Rotation) -> np.ndarray:
    xyzw = rot.as_quat()
    return np.concatenate([xyzw[..., 3:], xyzw[..., :3]], axis=-1)


def _rotation(q) -> Rotation:
    q = np.asarray(q, dtype=float)
    return Rotation.from_quat(np.concatenate([q[..., 1:], q[..., :1]], axis=-1))


def _random_unit(rng, n):
    return _wxyz(Rotation.random(n, random_state=rng))


def test_alignment_keeps_each_rotation_and_removes_sign_flips():
    """Every output row is +-its input row (the same rotation) and consecutive rows lie in
    one hemisphere; the input is not modified."""
    rng = np.random.default_rng(0)
    base = _wxyz(Rotation.from_rotvec(np.outer(np.linspace(0, 3.0, 12), [0.0, 0.6, -0.8])))
    signs = rng.choice([-1.0, 1.0], size=12)
    q = base * signs[:, None]
    before = q.copy()
    out = align_hemisphere(q)
    np.testing.assert_array_equal(q, before)
    row_sign = np.sign(np.einsum("ij,ij->i", out, q))  # +1 or -1 per row
    np.testing.assert_array_equal(out, q * row_sign[:, None])
    assert not np.all(row_sign == 1.0)  # some rows were flipped
    assert np.all(np.einsum("ij,ij->i", out[1:], out[:-1]) > 0)
    np.testing.assert_array_equal(out[0], q[0])  # without a reference the first is kept
    assert np.all(_rotation(out).approx_equal(_rotation(q), atol=1e-12))


def test_alignment_to_a_reference():
    """With a reference the first row goes to its hemisphere, the rest follow."""
    ref = np.array([0.1443, -0.0387, 0.5950, -0.7897])
    q = np.array([-ref, ref, -ref])
    out = align_hemisphere(q, reference=ref)
    np.testing.assert_array_equal(out, np.array([ref, ref, ref]))
    out = align_hemisphere(np.array([ref, -ref]), reference=-ref)
    np.testing.assert_array_equal(out, np.array([-ref, -ref]))
    # a first row already on the reference's side is kept
    out = align_hemisphere(np.array([ref, -ref]), reference=ref)
    np.testing.assert_array_equal(out, np.array([ref, ref]))
    # the caller's array is not modified, even when its first row is flipped
    q = np.array([-ref, ref])
    align_hemisphere(q, reference=ref)
    np.testing.assert_array_equal(q, np.array([-ref, ref]))


def test_alignment_shapes():
    assert align_hemisphere(np.zeros((0, 4))).shape == (0, 4)
    assert align_hemisphere(np.zeros((0, 4)), reference=[1.0, 0, 0, 0]).shape == (0, 4)
    with pytest.raises(ValueError, match=r"shape \(n, 4\), got \(4,\)"):
        align_hemisphere(np.ones(4))
    with pytest.raises(ValueError, match=r"shape \(n, 4\), got \(2, 3\)"):
        align_hemisphere(np.ones((2, 3)))


def test_normalisation_gives_unit_quaternions_of_the_same_rotation():
    rng = np.random.default_rng(1)
    q = _random_unit(rng, 6) * rng.uniform(0.2, 5.0, size=(6, 1))
    q[2] = -q[2]
    unit = normalise_quaternions(q)
    np.testing.assert_allclose(np.linalg.norm(unit, axis=1), 1.0, atol=1e-15)
    np.testing.assert_allclose(unit * np.linalg.norm(q, axis=1, keepdims=True), q, rtol=1e-14)
    # q and -q: the same rotation matrix
    np.testing.assert_allclose(
        _rotation(unit).as_matrix(), _rotation(-unit).as_matrix(), atol=1e-14
    )
    with pytest.raises(ValueError, match="zero norm"):
        normalise_quaternions(np.array([[1.0, 0, 0, 0], [0.0, 0, 0, 0]]))


def test_product_is_scipys_composition():
    """``a b`` is the rotation b followed by a: scipy's ``Rotation(a) * Rotation(b)``."""
    rng = np.random.default_rng(2)
    a, b = _random_unit(rng, 2)
    ab = quat_multiply(a, b)
    assert _rotation(ab).approx_equal(_rotation(a) * _rotation(b), atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(ab), 1.0, atol=1e-14)
    # the norm is multiplicative for non-unit quaternions, and (1, 0, 0, 0) is the identity
    np.testing.assert_allclose(np.linalg.norm(quat_multiply(2 * a, 3 * b)), 6.0, rtol=1e-14)
    np.testing.assert_allclose(quat_multiply([1.0, 0, 0, 0], b), b, atol=1e-15)
    np.testing.assert_allclose(quat_multiply(a, [1.0, 0, 0, 0]), a, atol=1e-15)
    # i j = k (Hamilton)
    np.testing.assert_array_equal(quat_multiply([0, 1, 0, 0], [0, 0, 1, 0]), [0, 0, 0, 1])


@pytest.mark.parametrize("seed", range(4))
def test_world_error_is_scipys_rotation_vector_and_turns_q_into_q_des(seed):
    rng = np.random.default_rng(10 + seed)
    q_des, q = _random_unit(rng, 2)
    err = quat_error_world(q_des, q)
    expected = (_rotation(q_des) * _rotation(q).inv()).as_rotvec()  # angle in [0, pi]
    np.testing.assert_allclose(err, expected, atol=1e-12)
    assert np.linalg.norm(err) <= np.pi + 1e-12
    # exp(err) applied in the world frame turns q into q_des
    assert (Rotation.from_rotvec(err) * _rotation(q)).approx_equal(_rotation(q_des), atol=1e-12)
    # q and -q are the same orientation: the same error
    for a, b in ((-q_des, q), (q_des, -q), (-q_des, -q)):
        np.testing.assert_allclose(quat_error_world(a, b), err, atol=1e-12)


def test_world_error_small_cases():
    """A rotation about z by 0.3 rad gives (0, 0, 0.3); equal orientations give zeros."""
    q = _wxyz(Rotation.from_rotvec([0.2, -0.1, 0.4]))
    q_des = _wxyz(Rotation.from_rotvec([0, 0, 0.3]) * Rotation.from_rotvec([0.2, -0.1, 0.4]))
    np.testing.assert_allclose(quat_error_world(q_des, q), [0, 0, 0.3], atol=1e-12)
    np.testing.assert_array_equal(quat_error_world(q, q), np.zeros(3))
    np.testing.assert_array_equal(quat_error_world(q, -q), np.zeros(3))
    # the shortest way round: a 1.9 pi turn about x is a -0.1 pi turn
    half = 0.95 * np.pi
    turned = np.array([np.cos(half), np.sin(half), 0.0, 0.0])
    np.testing.assert_allclose(
        quat_error_world(turned, [1.0, 0, 0, 0]), [-0.1 * np.pi, 0, 0], atol=1e-12
    )
