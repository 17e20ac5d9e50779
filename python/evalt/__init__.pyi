"""Type stubs of evalt, the event camera altitude library (python/src/*.cpp)."""
import os
from typing import Any, Callable, Iterator, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str
pipeline_version: int
simulator_version: int

EVENT_DTYPE: np.dtype  # t int64 us, x, y uint16, p uint8 at offsets 0, 8, 10, 12; itemsize 16
IMU_DTYPE: np.dtype  # t, gx gy gz rad/s, ax ay az m/s^2
TELEMETRY_DTYPE: np.dtype  # t, airspeed, roll, pitch, yaw, groundspeed, vn, ve, vd (NaN: none)
TRUTH_DTYPE: np.dtype  # t, altitude, phase
TRACE_DTYPE: np.dtype  # the trace CSV's columns

Path = Union[str, os.PathLike]
Array = npt.NDArray[Any]
Config = Union[None, Path, dict]

class ConfigError(ValueError): ...

class InputError(OSError):
    source: str
    position: int
    column: int
    unit: Optional[str]
    message: str

def read_events(path: Path, *, resolution: Optional[tuple[int, int]] = None, salvage: bool = False,
                io_threads: int = 1) -> Array: ...
def open_events(path: Path, max_events: int = 65536, *, resolution: Optional[tuple[int, int]] = None,
                salvage: bool = False, io_threads: int = 1) -> EventReader: ...
def write_events(path: Path, events: Union[Array, Sequence[Array]], *, resolution: Optional[tuple[int, int]] = None,
                 compression: str = "lz4") -> None: ...

class EventReader(Iterator[Array]):
    def __iter__(self) -> EventReader: ...
    def __next__(self) -> Array: ...
    def __enter__(self) -> EventReader: ...
    def __exit__(self, *args: Any) -> None: ...
    def close(self) -> None: ...
    @property
    def resolution(self) -> tuple[int, int]: ...
    @property
    def format(self) -> str: ...
    def imu(self) -> Array: ...

class Camera:
    def __init__(self, width: int, height: int, fx: float, fy: float, cx: Optional[float] = None,
                 cy: Optional[float] = None, *, distortion: Sequence[float] = ..., distortion_model: str = "radtan",
                 tilt_deg: float = 45.0, R_cam_imu: Optional[Array] = None, imu_time_shift_us: int = 0) -> None: ...
    width: int
    height: int
    resolution: tuple[int, int]
    fx: float
    fy: float
    cx: float
    cy: float
    distortion: list[float]
    distortion_model: str
    tilt_deg: float
    R_cam_imu: Array
    imu_time_shift_us: int

def read_camera(path: Path, *, tilt_deg: Optional[float] = None) -> Camera: ...
def write_camera(path: Path, camera: Camera) -> None: ...

class Flight:
    def __init__(self, camera: Camera, events: Array, imu: Array, telemetry: Array,
                 truth: Optional[Array] = None) -> None: ...
    camera: Camera
    events: Array
    imu: Array
    telemetry: Array
    truth: Array
    files: Optional[dict[str, Optional[str]]]
    summary: Optional[dict[str, float]]
    def open_events(self, max_events: int = 65536) -> Iterator[Array]: ...

def read_flight(dir: Optional[Path] = None, *, events: Optional[Path] = None, imu: Optional[Path] = None,
                telemetry: Optional[Path] = None, rtk: Optional[Path] = None, camera: Optional[Path] = None,
                config: Optional[Path] = None, ulog: Optional[Path] = None, time_offset_us: int = 0,
                auto_time_offset: bool = False, tilt_deg: Optional[float] = None, salvage: bool = False) -> Flight: ...
def read_dataset(dir: Path, *, layout: Optional[str] = None, ground_z: float = 0.0,
                 ground_plane: Optional[tuple[float, float, float, float]] = None, pose_body: Optional[str] = None,
                 imu_order: Optional[str] = None, velocity_window_s: float = 0.1, camera: Optional[Path] = None,
                 resolution: Optional[tuple[int, int]] = None) -> Flight: ...
def simulate(*, scenario: str = "mission", duration: Optional[float] = None, start: float = 0, seed: int = 1,
             width: int = 640, height: int = 480, efps: int = 1000, sensitivity: str = "medium", lux: float = 1000,
             texture: Optional[Path] = None, texture_scale: float = 0.05, buildings: int = 0, step_px: float = 0.5,
             keyframe_px: Optional[float] = None, interpolation: str = "hermite", band_stride: int = 1,
             distortion_k1: float = 0, wind_n: float = 0, wind_e: float = 0, gust: float = 0, aoa_deg: float = 3,
             sideslip_deg: float = 0, turn_coordination: float = 1, tilt_deg: float = 45, fov_deg: float = 71.6, imu_rate_hz: float = 800, telemetry_rate_hz: float = 50,
             truth_rate_hz: float = 10, out: Optional[Path] = None, format: str = "aedat4") -> Flight: ...
def run_flight(flight: Flight, config: Config = None, *, threads: int = 0, min_gt_m: float = 1.0,
               out: Optional[Path] = None, report: Optional[Path] = None, plot: Optional[Path] = None,
               video: Optional[Path] = None) -> tuple[Array, dict[str, Any]]: ...

class Pipeline:
    def __init__(self, camera: Camera, config: Config = None,
                 callback: Optional[Callable[[np.void], None]] = None) -> None: ...
    def push_events(self, events: Array) -> None: ...
    def push_imu(self, imu: Array) -> None: ...
    def push_telemetry(self, telemetry: Array) -> None: ...
    def finish(self) -> None: ...
    def results(self) -> Array: ...
    @property
    def config(self) -> dict[str, Any]: ...

def push_flight(pipeline: Pipeline, flight: Flight, batch_us: int = 10000) -> None: ...
def _push_in_cpp(camera: Camera, config: Config, events: Array, imu: Array, telemetry: Array,
                 batch_us: int) -> float: ...

class Slice:
    t_begin: int
    t_end: int
    index: int
    events: Array
    mid_time: int

class Slicer:
    def __init__(self, *, mode: str = "time_window", window_us: int = 20000, start_time_us: Optional[int] = None,
                 max_empty_slices: int = 1000, event_count: int = 100000, resolution: tuple[int, int] = (640, 480),
                 block: tuple[int, int] = (20, 20), block_trigger: int = 1000) -> None: ...
    def push(self, events: Array) -> list[Slice]: ...
    def flush(self) -> list[Slice]: ...
    window_us: int

class EdgeAccumulator:
    def __init__(self, resolution: tuple[int, int], *, contribution: int = 100, encoding: str = "count",
                 neutral: int = 128) -> None: ...
    def accumulate(self, events: Array) -> npt.NDArray[np.uint8]: ...

class GradientScoredFast:
    def __init__(self, *, threshold: int = 90, nonmax_suppression: bool = False, max_corners: int = 150,
                 min_distance_px: float = 0.0) -> None: ...
    def detect(self, image: npt.NDArray[np.uint8]) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]: ...

class Flow:
    t_from: int
    t_to: int
    vectors: dict[str, Array]
    def __len__(self) -> int: ...

class PyrLK:
    def __init__(self, *, window: tuple[int, int] = (50, 50), levels: int = 5, max_iterations: int = 40,
                 epsilon: float = 0.01, min_eigen_threshold: float = 1e-4, end_support_radius_px: int = 2) -> None: ...
    def process(self, image: npt.NDArray[np.uint8], t_mid: int, points: Array) -> Optional[Flow]: ...

class DerotatedFlow:
    t_from: int
    t_to: int
    mean_displacement_px: float
    index: npt.NDArray[np.uint32]
    direction: npt.NDArray[np.float64]
    flow: npt.NDArray[np.float64]
    def __len__(self) -> int: ...

class Derotator:
    def __init__(self, method: str, camera: Camera, *, gyro_bias: Sequence[float] = ...) -> None: ...
    def derotate(self, flow: Flow, imu: Array, kept: Optional[Sequence[int]] = None) -> Optional[DerotatedFlow]: ...
    method: str

class AltitudeEstimator:
    def __init__(self, *, aggregation: str = "median", tilt_deg: float = 45, min_depression_deg: float = 5,
                 min_angle_from_velocity_deg: float = 5, min_features: int = 3, max_altitude_m: float = 500,
                 angle_of_attack_deg: float = 0, speed_sigma_mps: float = 0.5,
                 min_relative_sigma: float = 0.015, known_direction_sigma_deg: float = 1.0,
                 project_flow: bool = False, max_flow_angle_deg: float = 15,
                 max_cross_flow_px: float = 0.5,
                 min_feature_flow_px: float = 1.5) -> None: ...
    def estimate(self, flow: DerotatedFlow, airspeed: float, roll: float, pitch: float,
                 velocity_body: Optional[Sequence[float]] = None) -> dict[str, Any]: ...
