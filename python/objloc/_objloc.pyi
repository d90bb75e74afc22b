"""Type stubs of objloc's native module (``objloc._objloc``)."""

from __future__ import annotations

import os
from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, "os.PathLike[str]"]
_F64 = npt.NDArray[np.float64]
_ArrayLike = npt.ArrayLike
_ClassArg = Union[None, str, Mapping[str, float]]

__version__: str

class ObjlocError(Exception): ...
class FormatError(ObjlocError): ...
class LocalizerError(ObjlocError): ...
class ConfigError(LocalizerError): ...
class PvhkError(ObjlocError): ...
class RecognitionError(ObjlocError): ...
class RecordingError(ObjlocError): ...
class SimulationError(ObjlocError): ...

class Pose:
    """A planar pose (metres, radians); unpacks as ``x, y, theta = pose``."""
    x: float
    y: float
    theta: float
    def __init__(self, x: float = 0.0, y: float = 0.0, theta: float = 0.0) -> None: ...
    def as_tuple(self) -> Tuple[float, float, float]: ...
    def compose(self, other: Pose) -> Pose: ...
    def inverse(self) -> Pose: ...
    def between(self, other: Pose) -> Pose: ...
    def distance(self, other: Pose) -> float: ...
    def heading_error(self, other: Pose) -> float: ...
    def __iter__(self) -> Iterator[float]: ...
    def __len__(self) -> int: ...
    def __getitem__(self, i: int) -> float: ...

class Hypothesis:
    """One place the robot may be: a cluster of particles."""
    weight: float
    pose: Pose
    covariance: _F64
    particles: int

class Health:
    """Whether the estimate can be trusted; ``bool(health)`` is ``not health.failure``."""
    failure: bool
    cause: Optional[str]
    likelihood_drop: float
    position_std: float
    heading_std_deg: float
    ess_share: float
    expected_in_view: int
    blind_steps: int
    def __bool__(self) -> bool: ...

class Estimate:
    """The localizer's answer to one sensor input."""
    stamp: float
    pose: Pose
    covariance: _F64
    hypotheses: List[Hypothesis]
    unclustered_weight: float
    health: Health
    step: int
    weight_near: float
    objects_used: int
    scan_used: bool
    effective_sample_size: float
    resampled: bool
    injected: int
    particles: Optional[_F64]

class ObjectMap:
    """An object map (``map.json``)."""
    @staticmethod
    def load(path: _Path) -> ObjectMap: ...
    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> ObjectMap: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def save(self, path: _Path) -> None: ...
    @property
    def objects(self) -> List[Dict[str, Any]]: ...
    @property
    def positions(self) -> _F64: ...
    @property
    def classes(self) -> List[str]: ...
    @property
    def bounds(self) -> Tuple[Tuple[float, float], Tuple[float, float]]: ...
    def __len__(self) -> int: ...

class OccupancyGrid:
    """A ROS map_server occupancy grid."""
    @staticmethod
    def load(path: _Path) -> OccupancyGrid: ...
    def to_array(self) -> npt.NDArray[np.int8]: ...
    @property
    def resolution(self) -> float: ...
    @property
    def origin(self) -> Tuple[float, float, float]: ...
    @property
    def shape(self) -> Tuple[int, int]: ...

class World:
    """A simulated world (TOML, or the embedded default world)."""
    @staticmethod
    def load(path: _Path) -> World: ...
    @staticmethod
    def default() -> World: ...
    @property
    def name(self) -> str: ...
    @property
    def map(self) -> Optional[ObjectMap]: ...
    def simulate(self, seed: int = 1) -> Dataset: ...

class Frame:
    """The objects one step saw."""
    @property
    def stamp(self) -> float: ...
    @property
    def positions(self) -> _F64: ...
    @property
    def classes(self) -> List[Optional[str]]: ...
    @property
    def descriptors(self) -> List[Optional[_F64]]: ...
    @property
    def object_ids(self) -> List[Optional[int]]: ...
    def __len__(self) -> int: ...

class Dataset:
    """A dataset directory in memory."""
    @staticmethod
    def load(path: _Path) -> Dataset: ...
    def save(self, path: _Path) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def map(self) -> ObjectMap: ...
    @property
    def sensor(self) -> Dict[str, float]: ...
    @property
    def odometry(self) -> _F64: ...
    @property
    def ground_truth(self) -> Optional[_F64]: ...
    @property
    def stamps(self) -> _F64: ...
    @property
    def frames(self) -> List[Frame]: ...
    @property
    def camera(self) -> Optional[Camera]: ...
    @property
    def has_depth_frames(self) -> bool: ...
    def __len__(self) -> int: ...
    def __getitem__(self, t: int) -> Frame: ...

class ModelLibrary:
    """Object models (``objloc model build``)."""
    @staticmethod
    def load(path: _Path) -> ModelLibrary: ...
    @property
    def classes(self) -> List[str]: ...
    @property
    def pvhk_config(self) -> Optional[Dict[str, Any]]: ...
    @property
    def focal_px(self) -> Optional[float]: ...
    def __len__(self) -> int: ...

class CarmenScan:
    """One FLASER record of a CARMEN log."""
    @property
    def ranges(self) -> _F64: ...
    @property
    def angles(self) -> _F64: ...
    @property
    def laser_pose(self) -> Pose: ...
    @property
    def odometry(self) -> Pose: ...
    @property
    def timestamp(self) -> float: ...
    @property
    def line(self) -> int: ...
    def points(self, min_range: float = 0.05, max_range: Optional[float] = None) -> _F64: ...
    def __len__(self) -> int: ...

class CarmenLog:
    """A CARMEN laser log."""
    @staticmethod
    def load(path: _Path, max_range: Optional[float] = None) -> CarmenLog: ...
    @property
    def laser_poses(self) -> _F64: ...
    @property
    def timestamps(self) -> _F64: ...
    @property
    def max_range(self) -> float: ...
    def __len__(self) -> int: ...
    def __getitem__(self, i: int) -> CarmenScan: ...

class Bag:
    """A robot recording: a ROS 2 bag (MCAP) or a ROS 1 bag (v2.0)."""
    @staticmethod
    def load(path: _Path) -> Bag: ...
    @property
    def path(self) -> str: ...
    @property
    def format(self) -> str: ...
    @property
    def topics(self) -> List[Dict[str, Any]]: ...
    def __len__(self) -> int: ...

class Camera:
    """A depth camera: intrinsics and its mounting on the robot."""
    def __init__(
        self,
        width: int,
        height: int,
        fx: float,
        fy: float,
        cx: float,
        cy: float,
        *,
        mount_height: Optional[float] = None,
        tilt: Optional[float] = None,
        robot_from_camera: Optional[_ArrayLike] = None,
    ) -> None: ...
    @property
    def intrinsics(self) -> Tuple[int, int, float, float, float, float]: ...
    @property
    def robot_from_camera(self) -> _F64: ...

class Localizer:
    """The online localizer (a particle filter over an object map, grid and models)."""
    def __init__(
        self,
        map: Union[None, ObjectMap, Dataset, Mapping[str, Any], _Path],
        config: Optional[_Path] = None,
        models: Optional[Union[ModelLibrary, _Path]] = None,
        grid: Optional[Union[OccupancyGrid, _Path]] = None,
        seed: int = 0,
        *,
        options: Optional[Mapping[str, Any]] = None,
        hybrid: Optional[_Path] = None,
    ) -> None: ...
    @staticmethod
    def for_dataset(
        dataset: Dataset,
        config: Optional[_Path] = None,
        models: Optional[Union[ModelLibrary, _Path]] = None,
        grid: Optional[Union[OccupancyGrid, _Path]] = None,
        seed: int = 0,
        *,
        options: Optional[Mapping[str, Any]] = None,
    ) -> Localizer: ...
    def odometry(self, stamp: float, x: float, y: float, theta: float) -> None: ...
    def depth(
        self, stamp: float, image: npt.NDArray[Any], camera: Camera, *, particles: bool = False
    ) -> Estimate: ...
    def scan(
        self,
        stamp: float,
        ranges: _ArrayLike,
        angle_min: float,
        angle_increment: float,
        range_min: float = 0.0,
        range_max: Optional[float] = None,
        laser_pose: Tuple[float, float, float] = (0.0, 0.0, 0.0),
        *,
        particles: bool = False,
    ) -> Estimate: ...
    def detections(
        self,
        stamp: float,
        positions: _ArrayLike,
        classes: Optional[Sequence[_ClassArg]] = None,
        descriptors: Optional[Sequence[Optional[_ArrayLike]]] = None,
        *,
        particles: bool = False,
    ) -> Estimate: ...
    def observations(
        self,
        stamp: float,
        objects: Union[Frame, _ArrayLike],
        descriptors: Optional[Sequence[Optional[_ArrayLike]]] = None,
        classes: Optional[Sequence[Optional[str]]] = None,
        *,
        particles: bool = False,
    ) -> Estimate: ...
    def place(
        self,
        stamp: float,
        observation: Union[_Path, Mapping[str, _ArrayLike]],
        *,
        particles: bool = False,
    ) -> Tuple[Estimate, Optional[Dict[str, Any]]]: ...
    def replay(self, dataset: Dataset, *, particles: bool = False) -> List[Estimate]: ...
    def replay_bag(
        self,
        path: _Path,
        *,
        odom_topic: str = "/odom",
        scan_topic: Optional[str] = "/scan",
        detections_topic: Optional[str] = None,
        depth_topic: Optional[str] = None,
        camera_info_topic: str = "/camera/depth/camera_info",
        tf_topic: str = "/tf",
        tf_static_topic: str = "/tf_static",
        base_frame: Optional[str] = None,
        laser_at_base: bool = False,
        max_gap: float = 5.0,
        particles: bool = False,
    ) -> Tuple[List[Estimate], Dict[str, Any]]: ...
    def replay_carmen(
        self, log: Union[CarmenLog, _Path], *, max_gap: float = 5.0, particles: bool = False
    ) -> Tuple[List[Estimate], Dict[str, Any]]: ...
    def particles(self) -> _F64: ...
    @property
    def config(self) -> str: ...
    @property
    def evidence(self) -> str: ...
    @property
    def object_update(self) -> str: ...
    @property
    def num_particles(self) -> int: ...

class Recognition:
    """What a partial view is and from where it was seen."""
    best_class: str
    class_posterior: Dict[str, float]
    @property
    def most_likely_views(self) -> List[Dict[str, Any]]: ...
    @property
    def view_angle_deg(self) -> Optional[float]: ...
    def to_dict(self) -> Dict[str, Any]: ...

class Match:
    """The result of a scan alignment."""
    pose: Pose
    score: float
    confidence: float
    iterations: int
    converged: bool
    method: str

def config_toml(config: Optional[_Path] = None, *, options: Optional[Mapping[str, Any]] = None) -> str: ...
def recognize(
    library: Union[ModelLibrary, _Path],
    view: Union[_Path, _ArrayLike],
    *,
    intrinsics: Optional[Tuple[float, float, float, float]] = None,
    view_depth: Optional[float] = None,
) -> Recognition: ...
def simulate(world: Optional[Union[World, _Path]] = None, seed: int = 1) -> Dataset: ...
def describe(
    view: _ArrayLike,
    intrinsics: Optional[Tuple[float, float, float, float]] = None,
    *,
    config: Optional[Mapping[str, Any]] = None,
    pixel_angle: Optional[float] = None,
) -> _F64: ...
def distance(a: _ArrayLike, b: _ArrayLike) -> float: ...
def default_config() -> Dict[str, Any]: ...
def align(
    reference: Union[_ArrayLike, CarmenScan],
    current: Union[_ArrayLike, CarmenScan],
    method: str = "icp-p2l",
    initial: Optional[Union[Pose, Tuple[float, float, float]]] = None,
    seed: int = 0,
) -> Match: ...
def methods() -> List[str]: ...
def scan_to_points(
    ranges: _ArrayLike,
    angle_min: float,
    angle_increment: float,
    range_min: float = 0.0,
    range_max: float = ...,
) -> _F64: ...
