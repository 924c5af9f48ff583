"""topochannel: spatial constraints for motion planning in dynamic environments.

Triangulate the scene's nodes, predict when the triangulation's connectivity changes as they move, and return a
sequence of connected channels, each valid for its own time window, with a funnel path through them.
"""

import os as _os
import sys as _sys

if "numpy" not in _sys.modules:
    # The planners' numpy work is on small arrays; OpenBLAS's spinning threads then cost far more than they give,
    # 10-30 times on a loaded machine. Where topochannel is imported first (its CLI, the benchmark workers) one
    # thread is the default; a value the user set wins.
    _os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from .boundary import add_boundaries, boundary_nodes, boundary_spacing
from .channel import PlanStatus, Segment
from .config import PlannerConfig
from .corridor import Corridor
from .errors import (
    InvalidConfigError,
    InvalidSceneError,
    NoPathError,
    PlanningError,
    QueryError,
    SearchLimitError,
    SearchStopped,
    TopochannelError,
)
from .mesh import Mesh, MeshError
from .partial import PartialMesh
from .planner import Plan, plan
from .scene import Ego, LinearMotion, MotionModel, Scene

__version__ = "0.1.0"

__all__ = [
    "Scene",
    "Ego",
    "MotionModel",
    "LinearMotion",
    "PlannerConfig",
    "plan",
    "Plan",
    "PlanStatus",
    "Segment",
    "Corridor",
    "Mesh",
    "PartialMesh",
    "boundary_nodes",
    "boundary_spacing",
    "add_boundaries",
    "TopochannelError",
    "InvalidSceneError",
    "InvalidConfigError",
    "QueryError",
    "PlanningError",
    "NoPathError",
    "SearchLimitError",
    "SearchStopped",
    "MeshError",
]
