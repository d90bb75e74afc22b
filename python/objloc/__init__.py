"""objloc: global localization of a mobile robot in a known map, with everyday objects as
landmarks (GLSOR-3D; hybrid maps), from Python. numpy in, numpy out.

The online localizer::

    import objloc
    ds = objloc.simulate(seed=1)                 # the embedded default world, simulated
    loc = objloc.Localizer.for_dataset(ds, seed=1)
    odo = ds.odometry                            # (N, 4): stamp, x, y, theta
    for t, frame in enumerate(ds.frames):
        loc.odometry(odo[t, 0], *odo[t, 1:])
        est = loc.observations(frame.stamp, frame)
    print(est.pose, est.covariance, est.health)

Inputs: ``Localizer.odometry``, ``.depth`` (uint16 mm or float32 m images with an
``objloc.Camera``), ``.scan`` (``sensor_msgs/LaserScan``-like), ``.detections`` (any
detector), ``.observations``; each returns an ``objloc.Estimate``.

Algorithms: ``objloc.pvhk.describe`` (the PVHK descriptor), ``objloc.recognize`` (soft
recognition against a model library), ``objloc.scanmatch.align`` (ICP, correlative, SSM),
``objloc.simulate``.

Loaders: ``objloc.load_map``, ``load_grid``, ``load_world``, ``load_dataset``,
``load_models``, ``load_carmen``, ``load_bag`` (ROS 2 MCAP and ROS 1 bags; each also a
``load`` static method of its class). Recordings: ``Localizer.replay_bag`` and
``Localizer.replay_carmen`` stream a bag or a CARMEN log through the localizer, as
``objloc localize --bag`` / ``--carmen`` do.

Errors: every error objloc raises is an ``objloc.ObjlocError``: ``FormatError`` (a file),
``LocalizerError`` (and its ``ConfigError``), ``PvhkError``, ``RecognitionError``,
``RecordingError`` (a topic or transform a recording lacks), ``SimulationError``; the
message is the CLI's one line.
"""

from __future__ import annotations

import os
from typing import Optional, Union

from . import _objloc
from ._objloc import (
    Bag,
    Camera,
    CarmenLog,
    CarmenScan,
    ConfigError,
    Dataset,
    Estimate,
    FormatError,
    Frame,
    Health,
    Hypothesis,
    Localizer,
    LocalizerError,
    Match,
    ModelLibrary,
    ObjectMap,
    ObjlocError,
    OccupancyGrid,
    Pose,
    PvhkError,
    Recognition,
    RecognitionError,
    RecordingError,
    SimulationError,
    World,
    config_toml,
    recognize,
    simulate,
)
from . import pvhk, scanmatch

__version__ = _objloc.__version__

PathLike = Union[str, "os.PathLike[str]"]


def load_map(path: PathLike) -> ObjectMap:
    """Reads and validates an object map (``map.json``); raises ``objloc.FormatError``."""
    return ObjectMap.load(path)


def load_grid(path: PathLike) -> OccupancyGrid:
    """Reads a ROS map_server occupancy grid (``map.yaml`` and its image)."""
    return OccupancyGrid.load(path)


def load_world(path: PathLike) -> World:
    """Reads a world file (TOML), e.g. one of ``crates/sim/worlds``."""
    return World.load(path)


def load_dataset(path: PathLike) -> Dataset:
    """Reads a dataset directory (``objloc simulate --out DIR`` writes one)."""
    return Dataset.load(path)


def load_models(path: PathLike) -> ModelLibrary:
    """Reads an object model library (``objloc model build --out DIR``)."""
    return ModelLibrary.load(path)


def load_carmen(path: PathLike, max_range: Optional[float] = None) -> CarmenLog:
    """Reads a CARMEN laser log (``.log`` or ``.log.gz``)."""
    return CarmenLog.load(path, max_range)


def load_bag(path: PathLike) -> Bag:
    """Reads the topics of a robot recording: a ROS 2 bag (MCAP) or a ROS 1 bag (v2.0);
    ``Localizer.replay_bag`` localizes from it."""
    return Bag.load(path)


__all__ = [
    "Bag",
    "Camera",
    "CarmenLog",
    "CarmenScan",
    "ConfigError",
    "Dataset",
    "Estimate",
    "FormatError",
    "Frame",
    "Health",
    "Hypothesis",
    "Localizer",
    "LocalizerError",
    "Match",
    "ModelLibrary",
    "ObjectMap",
    "ObjlocError",
    "OccupancyGrid",
    "Pose",
    "PvhkError",
    "Recognition",
    "RecognitionError",
    "RecordingError",
    "SimulationError",
    "World",
    "config_toml",
    "load_bag",
    "load_carmen",
    "load_dataset",
    "load_grid",
    "load_map",
    "load_models",
    "load_world",
    "pvhk",
    "recognize",
    "scanmatch",
    "simulate",
]
