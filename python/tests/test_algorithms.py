import math

import numpy as np
import pytest

import objloc


def bump_depth(w=160, h=120, f=130.0, r_px=30):
    """A sphere cap 1.5 m ahead, seen by a (w×h) pinhole camera: a partial view."""
    cx, cy = (w - 1) / 2, (h - 1) / 2
    v, u = np.mgrid[0:h, 0:w]
    d2 = ((u - cx) ** 2 + (v - cy) ** 2) / r_px**2
    depth = np.where(d2 < 1.0, 1.5 - 0.2 * np.sqrt(np.clip(1 - d2, 0, 1)), 0.0)
    return depth.astype(np.float32), (f, f, cx, cy)


def test_pvhk_describe_depth_and_points():
    depth, k = bump_depth()
    d = objloc.pvhk.describe(depth, k)
    assert d.shape == (80,) and d.dtype == np.float64
    assert 0.0 <= d.min() and d.max() <= 1.0 + 1e-12
    mm = (depth * 1000).astype(np.uint16)
    d_mm = objloc.pvhk.describe(mm, k)
    assert objloc.pvhk.distance(d, d_mm) < 0.05
    # the same view as an organized cloud
    fx, fy, cx, cy = k
    v, u = np.mgrid[0 : depth.shape[0], 0 : depth.shape[1]]
    z = np.where(depth > 0, depth, np.nan)
    cloud = np.dstack([(u - cx) * z / fx, (v - cy) * z / fy, z])
    d_cloud = objloc.pvhk.describe(cloud)
    assert objloc.pvhk.distance(d, d_cloud) < 1e-6
    assert objloc.pvhk.default_config()["boundary_points"] == 80


def test_pvhk_errors():
    with pytest.raises(objloc.PvhkError, match="empty view|vertices"):
        objloc.pvhk.describe(np.zeros((50, 50), np.float32), (50.0, 50.0, 25.0, 25.0))
    with pytest.raises(ValueError, match="intrinsics"):
        objloc.pvhk.describe(np.zeros((50, 50), np.float32))


def room(phase):
    corners = [(-3, -2), (4, -2), (4, 1), (2.5, 2.5), (-3, 2.5), (-3, 0.5)]
    pts = []
    for k in range(len(corners)):
        (ax, ay), (bx, by) = corners[k], corners[(k + 1) % len(corners)]
        n = int(math.hypot(bx - ax, by - ay) / 0.05)
        for i in range(n):
            s = (i + phase) / n
            pts.append((ax + s * (bx - ax), ay + s * (by - ay)))
    return np.array(pts)


def test_scanmatch_align():
    truth = objloc.Pose(0.3, -0.2, 0.15)
    ref = room(0.0)
    seen = room(0.5)
    inv = truth.inverse()
    c, s = math.cos(inv.theta), math.sin(inv.theta)
    cur = seen @ np.array([[c, s], [-s, c]]) + [inv.x, inv.y]
    start = truth.compose(objloc.Pose(0.2, -0.15, math.radians(8)))
    m = objloc.scanmatch.align(ref, cur, method="icp-p2l", initial=start)
    assert m.pose.distance(truth) < 0.02 and m.pose.heading_error(truth) < math.radians(0.5)
    assert "icp-p2l" in objloc.scanmatch.methods()
    assert "Match(icp-p2l" in repr(m)
    with pytest.raises(ValueError, match="unknown method"):
        objloc.scanmatch.align(ref, cur, method="magic")
    pts = objloc.scanmatch.scan_to_points([1.0, np.inf, 2.0], 0.0, math.pi / 2)
    assert np.allclose(pts, [[1.0, 0.0], [-2.0, 0.0]], atol=1e-12)


def test_carmen(shared_data):
    log_path = shared_data / "laser" / "intel-corrected.log.gz"
    if not log_path.exists():
        pytest.skip(f"{log_path} is absent (real data lives in ../shared/data)")
    log = objloc.load_carmen(log_path)
    assert len(log) > 500
    assert log.laser_poses.shape == (len(log), 3)
    a, b = log[100], log[101]
    truth = a.laser_pose.between(b.laser_pose)
    # the corrected poses are a SLAM solution, not ground truth: centimetres and a degree
    start = truth.compose(objloc.Pose(0.05, 0.0, 0.02))
    for method, metres, degrees in (("icp-p2p", 0.05, 2.0), ("icp-p2l", 0.05, 1.0)):
        m = objloc.scanmatch.align(a, b, method=method, initial=start)
        assert m.converged and 0.0 <= m.confidence <= 1.0, m
        assert m.pose.distance(truth) < metres, (method, m, truth)
        assert math.degrees(m.pose.heading_error(truth)) < degrees, (method, m, truth)


def test_carmen_format_error(tmp_path):
    p = tmp_path / "bad.log"
    p.write_text("FLASER 3 1.0 2.0\n")
    with pytest.raises(objloc.FormatError, match="bad.log:1"):
        objloc.load_carmen(p)


def test_recognize_needs_a_library(tmp_path):
    with pytest.raises(objloc.FormatError):
        objloc.recognize(tmp_path / "no-library", np.zeros(80))


def test_docstrings():
    for obj in (objloc.Localizer, objloc.Estimate, objloc.pvhk.describe, objloc.recognize,
                objloc.scanmatch.align, objloc.simulate, objloc.Camera, objloc.Dataset):
        assert obj.__doc__ and len(obj.__doc__) > 20, obj
    assert "odometry" in objloc.Localizer.__doc__
