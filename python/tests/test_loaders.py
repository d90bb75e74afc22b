import json

import numpy as np
import pytest

import objloc


def test_tiny_dataset(tiny_dataset):
    ds = objloc.load_dataset(tiny_dataset)
    assert len(ds) == len(ds.frames) == ds.odometry.shape[0]
    assert ds.sensor["fov_deg"] > 0
    f = ds[0]
    assert f.positions.shape == (len(f), 2)
    assert ds[-1].stamp == ds.frames[-1].stamp
    with pytest.raises(IndexError):
        ds[len(ds)]


def test_map_roundtrip(tiny_dataset, tmp_path):
    m = objloc.load_map(tiny_dataset / "map.json")
    d = m.to_dict()
    assert objloc.ObjectMap.from_dict(d).to_dict() == d
    assert m.positions.shape == (len(m), 2)
    m.save(tmp_path / "m.json")
    assert objloc.load_map(tmp_path / "m.json").to_dict() == d


def test_format_errors_name_the_field(tiny_dataset, tmp_path):
    d = json.loads((tiny_dataset / "map.json").read_text())
    d["objects"][0]["x"] = "left"
    p = tmp_path / "map.json"
    p.write_text(json.dumps(d))
    with pytest.raises(objloc.FormatError) as e:
        objloc.load_map(p)
    msg = str(e.value)
    assert "map.json" in msg and "objects[0].x" in msg and "\n" not in msg
    with pytest.raises(objloc.FormatError, match="cannot read"):
        objloc.load_map(tmp_path / "missing.json")
    assert issubclass(objloc.FormatError, objloc.ObjlocError)


def test_world(repo):
    w = objloc.load_world(repo / "crates" / "sim" / "worlds" / "default.toml")
    assert len(w.map) == len(objloc.World.default().map)
    a, b = w.simulate(seed=4), objloc.simulate(w, seed=4)
    assert np.array_equal(a.odometry, b.odometry)
    assert np.array_equal(objloc.simulate(seed=4).odometry, a.odometry)


def test_dataset_save_load(tmp_path):
    ds = objloc.simulate(seed=2)
    ds.save(tmp_path / "ds")
    back = objloc.load_dataset(tmp_path / "ds")
    assert len(back) == len(ds)
    assert back.odometry.shape == ds.odometry.shape
    # TUM text holds stamps and positions to the micrometre, the yaw's quaternion to 1e-9
    assert np.allclose(back.odometry[:, :3], ds.odometry[:, :3], rtol=0, atol=5.1e-7)
    dtheta = np.angle(np.exp(1j * (back.odometry[:, 3] - ds.odometry[:, 3])))
    assert np.max(np.abs(dtheta)) < 1e-8
    assert [f.classes for f in back.frames] == [f.classes for f in ds.frames]


def test_models_missing_is_a_format_error(tmp_path):
    with pytest.raises(objloc.FormatError):
        objloc.load_models(tmp_path / "nothing")


def test_pose():
    p = objloc.Pose(1.0, 2.0, 0.5)
    q = p.compose(p.inverse())
    assert abs(q.x) < 1e-12 and abs(q.y) < 1e-12 and abs(q.theta) < 1e-12
    assert p.between(p) == objloc.Pose()
    assert list(p) == [1.0, 2.0, 0.5]
    assert p[2] == 0.5
