import json
import math
import os
import pathlib
import subprocess
import threading

import numpy as np
import pytest

import objloc


@pytest.fixture(scope="module")
def dataset():
    return objloc.simulate(seed=1)


def run_python_loop(ds, seed=1, particles=False):
    loc = objloc.Localizer.for_dataset(ds, seed=seed)
    odo = ds.odometry
    out = []
    for t, frame in enumerate(ds.frames):
        loc.odometry(min(odo[t, 0], frame.stamp), odo[t, 1], odo[t, 2], odo[t, 3])
        out.append(loc.observations(frame.stamp, frame, particles=particles))
    return loc, out


def test_simulate_default_world(dataset):
    assert len(dataset) > 10
    assert dataset.odometry.shape == (len(dataset), 4)
    assert dataset.ground_truth.shape == (len(dataset), 4)
    assert len(dataset.map) == 9
    assert "Dataset(" in repr(dataset)


def test_localizes_the_default_world(dataset):
    loc, estimates = run_python_loop(dataset)
    last = estimates[-1]
    truth = dataset.ground_truth[-1]
    err = math.hypot(last.pose.x - truth[1], last.pose.y - truth[2])
    assert err < 0.5, last
    assert last.covariance.shape == (3, 3)
    assert np.allclose(last.covariance, last.covariance.T)
    assert last.hypotheses and isinstance(last.hypotheses[0], objloc.Hypothesis)
    assert isinstance(last.health, objloc.Health)
    assert last.particles is None
    assert loc.particles().shape == (2000, 4)
    assert abs(loc.particles()[:, 3].sum() - 1.0) < 1e-6


def test_python_loop_equals_replay(dataset):
    _, a = run_python_loop(dataset, seed=3)
    b = objloc.Localizer.for_dataset(dataset, seed=3).replay(dataset)
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert x.pose == y.pose
        assert np.array_equal(x.covariance, y.covariance)


def test_particles_on_request(dataset):
    loc = objloc.Localizer(dataset.map, seed=2, options={"filter": {"particles": 500}})
    loc.odometry(0.0, 0.0, 0.0, 0.0)
    e = loc.observations(0.0, dataset[0], particles=True)
    assert e.particles.shape == (500, 4)
    assert e.particles.dtype == np.float64


def test_detections_and_reprs(dataset):
    loc = objloc.Localizer(dataset.map, seed=1)
    loc.odometry(0.0, 0.0, 0.0, 0.0)
    e = loc.detections(0.0, [[1.2, 0.3, 0.4]], classes=["chair"])
    assert e.stamp == 0.0 and e.step == 0
    for text in (repr(e), repr(e.pose), repr(e.health), repr(loc)):
        assert "\n" not in text and len(text) < 200
    assert repr(loc).startswith("Localizer(2000 particles")
    x, y, theta = e.pose
    assert (x, y, theta) == e.pose.as_tuple()


def test_detection_covariances(dataset):
    loc = objloc.Localizer(dataset.map, seed=1)
    loc.odometry(0.0, 0.0, 0.0, 0.0)
    pos = [[1.2, 0.3, 0.4], [2.0, -1.0, 0.4]]
    e = loc.detections(0.0, pos, covariances=[np.diag([0.25, 0.01]), None])
    assert e.step == 0
    with pytest.raises(objloc.LocalizerError, match=r"\[0\]\.covariance"):
        loc.detections(1.0, pos, covariances=[[[0.01, 0.1], [0.1, 0.01]], None])
    with pytest.raises(ValueError, match="2×2"):
        loc.detections(1.0, pos, covariances=[np.zeros((3, 2)), None])
    with pytest.raises(ValueError, match="1 given for 2"):
        loc.detections(1.0, pos, covariances=[None])


def test_refused_inputs_are_typed_errors(dataset):
    loc = objloc.Localizer(dataset.map, seed=1)
    with pytest.raises(objloc.LocalizerError, match="no odometry yet"):
        loc.detections(0.0, [[1.0, 0.0]])
    loc.odometry(1.0, 0.0, 0.0, 0.0)
    with pytest.raises(objloc.LocalizerError, match="older than the last odometry"):
        loc.odometry(0.5, 0.0, 0.0, 0.0)
    with pytest.raises(objloc.LocalizerError, match="`x` is not a finite number"):
        loc.odometry(2.0, float("nan"), 0.0, 0.0)
    # the state is as it was: the next valid input carries on
    assert loc.detections(1.0, [[1.0, 0.0]]).step == 0
    assert issubclass(objloc.LocalizerError, objloc.ObjlocError)


def test_configuration(dataset):
    assert "version = 1" in objloc.config_toml("glsor3d-paper")
    with pytest.raises(objloc.ConfigError, match="unknown preset"):
        objloc.Localizer(dataset.map, config="no-such-preset")
    with pytest.raises(objloc.ConfigError, match=r"`filter\.particles`: invalid value: integer `-3`"):
        objloc.Localizer(dataset.map, options={"filter": {"particles": -3}})
    with pytest.raises(objloc.LocalizerError, match="evidence `scan` needs an occupancy grid"):
        objloc.Localizer(dataset.map, config="scan")
    with pytest.raises(objloc.ConfigError):
        objloc.Localizer(dataset.map, options={"filter": {"no_such_key": 1}})
    loc = objloc.Localizer(dataset.map, options={"filter": {"particles": 300}})
    assert loc.num_particles == 300
    assert "particles = 300" in loc.config


def test_config_file(tmp_path, dataset):
    path = tmp_path / "c.toml"
    path.write_text(objloc.config_toml(options={"filter": {"particles": 123}}))
    assert objloc.Localizer(dataset.map, config=str(path)).num_particles == 123
    assert objloc.Localizer(dataset.map, config=path).num_particles == 123
    path.write_text("version = 1\nbogus = 2\n")
    with pytest.raises(objloc.FormatError, match="c.toml"):
        objloc.Localizer(dataset.map, config=path)


def test_threads_run_localizers_in_parallel(dataset):
    results = {}

    def work(seed):
        results[seed] = objloc.Localizer.for_dataset(dataset, seed=seed).replay(dataset)[-1].pose

    threads = [threading.Thread(target=work, args=(s,)) for s in (1, 2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert set(results) == {1, 2}
    # same seed, same answer, in any thread
    assert results[1] == objloc.Localizer.for_dataset(dataset, seed=1).replay(dataset)[-1].pose


def write_box_grid(tmp_path, w=8.0, h=6.0, res=0.05):
    nx, ny = int(w / res), int(h / res)
    img = np.full((ny, nx), 254, dtype=np.uint8)
    img[:2, :] = img[-2:, :] = 0
    img[:, :2] = img[:, -2:] = 0
    img[10:30, 40:60] = 0  # a pillar near one corner breaks the symmetry
    pgm = tmp_path / "map.pgm"
    with open(pgm, "wb") as f:
        f.write(b"P5\n%d %d\n255\n" % (nx, ny))
        f.write(img.tobytes())
    yaml = tmp_path / "map.yaml"
    yaml.write_text(
        "image: map.pgm\nresolution: %g\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n" % res
    )
    return yaml


def test_scan_against_a_grid(tmp_path):
    yaml = write_box_grid(tmp_path)
    grid = objloc.load_grid(yaml)
    assert grid.shape == (120, 160)
    assert grid.to_array().dtype == np.int8
    m = objloc.ObjectMap.from_dict(
        {"version": 1, "bounds": {"min": [0, 0], "max": [8, 6]}, "objects": []}
    )
    loc = objloc.Localizer(m, config="scan", grid=grid, seed=1, options={"filter": {"particles": 500}})
    loc.odometry(0.0, 0.0, 0.0, 0.0)
    ranges = np.full(180, 3.0)
    e = loc.scan(0.0, ranges, -math.pi / 2, math.pi / 180, range_max=10.0)
    assert e.scan_used
    assert e.covariance.shape == (3, 3)


def objloc_binary(repo):
    """The objloc CLI `cargo test` built ($OBJLOC in CI, relative paths from the repository)."""
    path = pathlib.Path(os.environ.get("OBJLOC", "target/debug/objloc"))
    path = path if path.is_absolute() else repo / path
    if not path.exists():
        pytest.skip(f"no objloc binary at {path}: run `cargo build` or set OBJLOC")
    return path


@pytest.fixture(scope="module")
def hybrid_run(repo, tmp_path_factory):
    out = tmp_path_factory.mktemp("hybrid")
    subprocess.run(
        [objloc_binary(repo), "experiment", "hybrid", "--env", "home", "--quick",
         "--out", out],
        check=True, capture_output=True,
    )
    home = out / "home-static"
    runs = json.loads((home / "runs.json").read_text())["runs"]
    return home, runs


def test_a_place_observation_gives_the_hybrid_experiments_fix(hybrid_run):
    home, runs = hybrid_run
    run = runs[3]
    seed = int(run["command"].split("--seed ")[1].split()[0])
    loc = objloc.Localizer(None, seed=seed, hybrid=home / "map.json")
    loc.odometry(0.0, 0.0, 0.0, 0.0)
    est, fix = loc.place(0.0, home / run["observation"], particles=True)
    # The same pose as the experiment's, bit for bit: both are Localizer.place with this seed.
    assert fix["pose_in_world"] == run["estimate"]
    assert fix["node"] == run["node"]
    assert (est.pose.x, est.pose.y, est.pose.theta) == (
        run["estimate"]["x"], run["estimate"]["y"], run["estimate"]["theta"])
    truth = run["truth"]
    assert math.hypot(est.pose.x - truth["x"], est.pose.y - truth["y"]) < 0.1
    # The belief is reset around the fix: 5 cm by default.
    assert abs(np.std(est.particles[:, 0]) - 0.05) < 0.01
    # The same observation as arrays gives the same fix from a fresh localizer.
    obs = json.loads((home / run["observation"]).read_text())
    arrays = {
        "descriptors": np.array([f["descriptor"] for f in obs["features"]], dtype=np.float32),
        "points": np.array([f["point"] for f in obs["features"]]),
        "ranges": np.array([f["range_m"] for f in obs["features"]]),
        "depth_map": np.array([np.nan if r is None else r for r in obs["depth_map"]]),
    }
    again = objloc.Localizer(None, seed=seed, hybrid=home / "map.json")
    again.odometry(0.0, 0.0, 0.0, 0.0)
    _, fix2 = again.place(0.0, arrays)
    assert fix2["pose_in_world"] == fix["pose_in_world"]


def test_place_observations_are_checked(hybrid_run, dataset):
    home, runs = hybrid_run
    obs = home / runs[0]["observation"]
    loc = objloc.Localizer(None, hybrid=home / "map.json")
    with pytest.raises(objloc.LocalizerError, match="no odometry"):
        loc.place(0.0, obs)
    loc.odometry(0.0, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="360"):
        loc.place(0.0, {"descriptors": np.zeros((1, 36)), "points": np.zeros((1, 3)),
                        "depth_map": np.ones(10)})
    plain = objloc.Localizer(dataset.map)
    plain.odometry(0.0, 0.0, 0.0, 0.0)
    with pytest.raises(objloc.LocalizerError, match="no hybrid map"):
        plain.place(0.0, obs)
