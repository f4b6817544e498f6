"""The stereo rig from Python: calibration files, projection and
triangulation round trips."""

import math

import numpy as np
import pytest

import strand


def rig():
    K1 = np.array([[800.0, 0, 320], [0, 805.0, 240], [0, 0, 1]])
    K2 = np.array([[790.0, 0, 330], [0, 795.0, 235], [0, 0, 1]])
    a = math.radians(-4)  # toed in about y
    R = np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])
    T = np.array([-60.0, 0.5, 1.0])
    left = strand.Camera(K1, [-0.1, 0.02, 0.001, -0.0005, 0.0], width=640, height=480)
    right = strand.Camera(K2, [-0.08, 0.01, 0.0, 0.0, 0.0], width=640, height=480)
    return strand.StereoRig(left, right, R, T)


def points():
    rng = np.random.default_rng(1)
    return np.column_stack([rng.uniform(-40, 40, 20), rng.uniform(-30, 30, 20), rng.uniform(250, 450, 20)])


def test_file_round_trip(tmp_path):
    r = rig()
    path = str(tmp_path / "rig.yml")
    strand.write_rig(path, r)
    back = strand.read_rig(path)
    np.testing.assert_allclose(back.left.K, r.left.K)
    np.testing.assert_allclose(back.right.distortion, r.right.distortion)
    np.testing.assert_allclose(back.R, r.R, atol=1e-12)
    np.testing.assert_allclose(back.T, r.T)
    assert (back.left.width, back.left.height) == (640, 480)
    cam = strand.read_camera(path)  # a rig file is a camera file (K1, D1)
    np.testing.assert_allclose(cam.K, r.left.K)
    # E and F come from R, T and the intrinsics.
    assert np.linalg.matrix_rank(back.E, tol=1e-9) == 2


def test_project_then_triangulate_returns_the_points():
    r = rig()
    X = points()
    uv_left, uv_right = r.project(X)
    assert uv_left.shape == (20, 2) and uv_right.shape == (20, 2)
    # The rig's two views differ (baseline 60): the pixels are not the same.
    assert np.abs(uv_left - uv_right).max() > 10
    # Projection by hand for the left camera without distortion is close
    # (distortion moves pixels by a few px at most here).
    ideal = (r.left.K @ X.T).T
    assert np.abs(ideal[:, :2] / ideal[:, 2:] - uv_left).max() < 15
    back = r.triangulate(uv_left, uv_right)
    np.testing.assert_allclose(back, X, rtol=0, atol=1e-6)
    # A pixel moved by 1 px moves the point.
    moved = r.triangulate(uv_left + [1.0, 0.0], uv_right)
    assert np.abs(moved - X).max() > 0.05


def test_bad_geometry_inputs_name_the_problem():
    r = rig()
    behind = points()
    behind[3, 2] = -100
    with pytest.raises(strand.InvalidArgument, match="point 3"):
        r.project(behind)
    with pytest.raises(strand.InvalidArgument, match="N x 3"):
        r.project(np.zeros((4, 2)))
    with pytest.raises(strand.InvalidArgument, match="uv_left has 2 pixels, uv_right 3"):
        r.triangulate(np.zeros((2, 2)), np.zeros((3, 2)))
    with pytest.raises(strand.InvalidArgument):
        strand.Camera(np.eye(3) * -1, width=640, height=480)
    with pytest.raises(strand.InvalidArgument):
        strand.StereoRig(r.left, r.right, np.eye(3) * 2, np.array([-60.0, 0, 0]))


def frames():
    X = points()
    rng = np.random.default_rng(2)
    t = rng.normal(size=X.shape)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    n = np.cross(t, [0.0, 0.0, 1.0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    b = np.cross(t, n)
    return X, t, n, b


def test_curve_frames_project_with_their_jacobian():
    r = rig()
    X, t, n, b = frames()
    p = r.project_frames(X, t, n, b)
    uv_left, uv_right = r.project(X)
    np.testing.assert_allclose(p["left"]["pixel"], uv_left, atol=1e-9)
    np.testing.assert_allclose(p["right"]["pixel"], uv_right, atol=1e-9)
    J = p["left"]["jacobian"]
    assert J.shape == (20, 2, 3)
    # The Jacobian is the derivative of the projection (central differences).
    h = 1e-4
    for c in range(3):
        e = np.zeros(3)
        e[c] = h
        fd = (r.project(X + e)[0] - r.project(X - e)[0]) / (2 * h)
        np.testing.assert_allclose(J[:, :, c], fd, rtol=1e-5, atol=1e-6)
    # The projected basis is J t, J n, J b.
    np.testing.assert_allclose(p["right"]["tangent"], np.einsum("nij,nj->ni", p["right"]["jacobian"], t), atol=1e-9)
    np.testing.assert_allclose(p["left"]["binormal"], np.einsum("nij,nj->ni", J, b), atol=1e-9)
    assert np.all(p["left"]["depth"] > 200)


def test_deproject_inverts_the_projected_displacement():
    r = rig()
    X, t, n, b = frames()
    p = r.project_frames(X, t, n, b)
    dp = np.random.default_rng(5).normal(size=X.shape)
    d_left = np.einsum("nij,nj->ni", p["left"]["jacobian"], dp)
    d_right = np.einsum("nij,nj->ni", p["right"]["jacobian"], dp)
    np.testing.assert_allclose(r.deproject(X, t, n, b, d_left, d_right), dp, atol=1e-8)
    with pytest.raises(strand.InvalidArgument, match="same number of rows"):
        r.project_frames(X, t[:5], n, b)
