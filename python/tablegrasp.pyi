# Type stubs of the tablegrasp module (python/src/*.cpp). Arrays are numpy arrays. Defaults the
# core owns are written `...` here (help() on the module shows their values).
from typing import Any, Optional, Union
import numpy as np
import numpy.typing as npt

__version__: str

class Error(RuntimeError): ...
class InvalidArgument(ValueError): ...
class IoError(OSError): ...

class Camera:
    def __init__(self, width: int, height: int, fx: float, fy: float, cx: float, cy: float,
                 depth_scale_m: float = ..., T_base_camera: Optional[npt.ArrayLike] = None) -> None: ...
    @staticmethod
    def from_file(path: str) -> Camera: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def fx(self) -> float: ...
    @property
    def fy(self) -> float: ...
    @property
    def cx(self) -> float: ...
    @property
    def cy(self) -> float: ...
    @property
    def depth_scale_m(self) -> float: ...
    @property
    def T_base_camera(self) -> Optional[np.ndarray]: ...

def read_depth_png(path: str) -> np.ndarray: ...
def default_params() -> dict[str, Any]: ...

class SupportPlane:
    found: bool
    reason: str
    normal: np.ndarray
    offset: float
    height_m: float
    hull: np.ndarray
    hull_edge_open: list[bool]
    num_inliers: int

class ObjectSegment:
    id: int
    surface: int  # the support surface it stands on: an index into SegmentationResult.planes
    centroid: np.ndarray
    box_pose: np.ndarray
    extent_m: np.ndarray
    height_m: float
    base_m: float  # 0, or the top of the object it stands on: the box spans base_m to height_m
    major_axis: np.ndarray
    minor_axis: np.ndarray
    num_points: int
    pixel_indices: list[int]
    pixels: np.ndarray  # (N, 2) row, column; set on the objects of a SegmentationResult

class SegmentationResult:
    plane: SupportPlane  # the primary support surface
    planes: list[SupportPlane]  # every one found, the primary first (support_plane.max_surfaces > 1 for more)
    objects: list[ObjectSegment]
    rejected: list[dict]  # structures that are no objects: reason, num_points, centroid
    labels: np.ndarray
    plane_mask: np.ndarray
    T_base_camera: np.ndarray
    pose_estimated: bool
    pose_reason: str
    width: int
    height: int
    num_valid: int
    timing_ms: dict[str, float]
    depth_address: int
    def pixels(self, object_id: int) -> np.ndarray: ...

class Pipeline:
    def __init__(self, params: Optional[dict[str, Any]] = None) -> None: ...
    def segment(self, depth: np.ndarray, camera: Camera) -> SegmentationResult: ...
    def cloud(self) -> np.ndarray: ...
    def params(self) -> dict[str, Any]: ...

class Grasp:
    position: np.ndarray
    orientation_wxyz: np.ndarray
    pose: np.ndarray
    pre_grasp_position: np.ndarray
    pre_grasp_orientation_wxyz: np.ndarray
    width_m: float
    score: float
    type: str
    arm: str
    waypoints: list[tuple[str, np.ndarray]]
    waypoint_openings_m: list[float]

class ObjectGrasps:
    object_id: int
    chosen: Optional[Grasp]
    ranked: list[Grasp]
    reason: str
    rejected: dict[str, int]

class Frame:
    def __init__(self, points: np.ndarray, labels: np.ndarray, plane_normal: npt.ArrayLike, plane_offset: float,
                 plane_height_m: Optional[float] = None) -> None: ...
    objects: list[ObjectSegment]
    plane: SupportPlane

class GraspPlanner:
    def __init__(self, robot: Union[str, dict[str, Any]] = "cosero", params: Optional[dict[str, Any]] = None) -> None: ...
    def plan(self, result: Union[SegmentationResult, Frame], object_id: Optional[int] = None) -> list[ObjectGrasps]: ...
    @property
    def robot(self) -> str: ...
    def params(self) -> dict[str, Any]: ...

class Track:
    id: int
    status: str
    position: np.ndarray
    velocity: np.ndarray
    extent_m: np.ndarray
    yaw_rad: float
    covariance: np.ndarray
    object: int

class Tracker:
    def __init__(self, params: Optional[dict[str, Any]] = None) -> None: ...
    def update(self, result: SegmentationResult, T_prev_curr: Optional[npt.ArrayLike] = None,
               dt_s: Optional[float] = None, camera: Optional[Camera] = None) -> list[Track]: ...
    def reset(self) -> None: ...
