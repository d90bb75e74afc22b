import numpy as np
import pytest

import objloc
from test_localizer import write_box_grid


@pytest.fixture(scope="module")
def fixtures(repo):
    return repo / "crates" / "bag" / "tests" / "data"


def test_load_bag_lists_topics(fixtures):
    mcap = objloc.load_bag(fixtures / "tiny.mcap")
    ros1 = objloc.load_bag(fixtures / "tiny.bag")
    assert mcap.format == "MCAP"
    assert ros1.format.startswith("ROS 1")
    for bag in (mcap, ros1):
        topics = {t["name"]: t for t in bag.topics}
        assert {"/odom", "/scan", "/tf_static"} <= set(topics)
        assert topics["/scan"]["count"] == topics["/odom"]["count"] > 2
        assert topics["/scan"]["use"] is not None
        assert topics["/scan"]["first"] <= topics["/scan"]["last"]
        assert len(bag) == sum(t["count"] for t in bag.topics)
        assert repr(bag).startswith("Bag(") and "\n" not in repr(bag)
    assert [t["count"] for t in mcap.topics if t["name"] == "/scan"] == [
        t["count"] for t in ros1.topics if t["name"] == "/scan"
    ]


def test_bags_localize_as_the_log_they_were_made_from(fixtures, tmp_path):
    """The fixtures are one CARMEN log and the ROS 2 and ROS 1 bags Python `rosbags` wrote of
    it: the three replays give the same poses, bit for bit, as the CLI's do."""
    grid = objloc.load_grid(write_box_grid(tmp_path))

    def localizer():
        return objloc.Localizer(None, config="scan", grid=grid, seed=4,
                                options={"filter": {"particles": 300}})

    log_est, log_summary = localizer().replay_carmen(fixtures / "tiny.log")
    assert log_summary["scans"] == len(log_est) > 2
    assert log_summary["stamps_adjusted"] == 1  # the log repeats one timestamp
    gt = log_summary["ground_truth"]
    assert gt.shape == (len(log_est), 4)
    assert np.array_equal(gt[:, 0], [e.stamp for e in log_est])
    for name in ("tiny.mcap", "tiny.bag"):
        est, summary = localizer().replay_bag(fixtures / name)
        assert summary["scans"] == len(est) == len(log_est), name
        assert summary["transforms"] >= 1 and summary["skipped"] == {}
        for a, b in zip(est, log_est):
            assert a.pose == b.pose, name
            assert np.array_equal(a.covariance, b.covariance), name
    est, _ = localizer().replay_bag(fixtures / "tiny.mcap", particles=True)
    assert est[-1].particles.shape == (300, 4)


def test_bag_errors_are_typed(fixtures, tmp_path):
    grid = objloc.load_grid(write_box_grid(tmp_path))
    loc = objloc.Localizer(None, config="scan", grid=grid, seed=1)
    with pytest.raises(objloc.RecordingError, match="/no_such_scan"):
        loc.replay_bag(fixtures / "tiny.mcap", scan_topic="/no_such_scan")
    # Depth frames are asked for by topic, with their camera info: a bag without either says so.
    with pytest.raises(objloc.RecordingError, match="/camera/depth/image_raw"):
        loc.replay_bag(fixtures / "tiny.mcap", depth_topic="/camera/depth/image_raw")
    bad = tmp_path / "not-a-bag.mcap"
    bad.write_bytes(b"hello, world")
    with pytest.raises(objloc.FormatError, match="not-a-bag.mcap"):
        objloc.load_bag(bad)
    cut = tmp_path / "cut.mcap"
    cut.write_bytes((fixtures / "tiny.mcap").read_bytes()[:3000])
    with pytest.raises(objloc.FormatError, match="cut.mcap"):
        loc.replay_bag(cut)
    assert issubclass(objloc.RecordingError, objloc.ObjlocError)
    with pytest.raises(TypeError, match="only with a grid"):
        objloc.Localizer(None)

