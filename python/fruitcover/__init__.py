"""fruitcover: plan where a robot arm's cameras look so that every fruit gets seen.

The C++ core as a Python package: scenes (Gazebo worlds, YAML scenes, generated plants), the
RGB-D camera and 3×3 camera array renderer, the fruit detector, the ROI octree, the UR arm
(kinematics, motion planning), the planners by name, the metrics, whole trials (``run_trial``,
the same summary as ``fruitcover run``) and a step-by-step environment for learning planners
(``Environment``, shaped like a Gymnasium environment).

Conventions: poses are 4×4 float64 arrays (world from the camera body frame: x forward, z up),
lengths in metres, angles in radians, durations in seconds; colour images are H×W×3 uint8 RGB,
depth images H×W float32 in metres with NaN where there is no return. Bad input raises
``fruitcover.InputError`` (a ``ValueError``) with the command line's message.
"""

from ._core import (  # noqa: F401  (re-exported)
    CameraIntrinsics,
    Fruit,
    InputError,
    Renderer,
    Robot,
    RoiMap,
    Scene,
    default_config,
    detect_roi,
    evaluate,
    look_at,
    metrics_columns,
    planners,
    read_metrics,
    run_trial,
)
from .environment import Environment  # noqa: F401

__all__ = [
    "CameraIntrinsics", "Environment", "Fruit", "InputError", "Renderer", "Robot", "RoiMap", "Scene",
    "default_config", "detect_roi", "evaluate", "look_at", "metrics_columns", "planners", "read_metrics", "run_trial",
]
