"""geoflap: geometric mechanics of swimming in a perfect fluid.

Conventions (PHYSICS.md): body velocity ``xi = g^-1 dg/dt = -A(theta) thetadot`` with rows
``(x, y, beta)`` (SE(2) frames) or ``y`` (the flapper's abelian middle-joint frame);
``dA = dA_.2/dtheta1 - dA_.1/dtheta2``, ``DA = dA - [A1, A2]``, ``F = -DA``; reduced metric
``M``; strokes are periodic samples ``theta(kT/N)`` of shape ``(..., N, 2)``.
"""

from geoflap.admissible import Polygon, collision_free, diamond, thin_link_set
from geoflap.connection import (
    connection,
    curvature,
    exterior_derivative,
    forward_curvature,
    total_curvature,
)
from geoflap.displacement import (
    Holonomy,
    displacement_area,
    displacement_line,
    displacement_polygon,
    holonomy,
    net_displacement,
)
from geoflap.efficiency import Efficiency, evaluate
from geoflap.frontier import Frontier, trace_frontier
from geoflap.models import MODELS, Frame, Model, get_model
from geoflap.multistart import ScanResult, scan
from geoflap.optimize import OptimizeResult, Problem, Status, optimize_stroke
from geoflap.params import PAPER, LinkParams
from geoflap.reduction import Reduced, reduce
from geoflap.simulate import Trajectory, simulate
from geoflap.smallstroke import infimum, optimal_small_stroke, small_stroke_limit
from geoflap.stroke import Stroke
from geoflap.torque import (
    christoffel,
    discrete_torques,
    energy_cost,
    torque_effort,
    torques,
)

__all__ = [
    "MODELS", "PAPER", "Efficiency", "Frame", "Frontier", "Holonomy", "LinkParams", "Model",
    "OptimizeResult", "Polygon", "Problem", "Reduced", "ScanResult", "Status", "Stroke",
    "Trajectory", "christoffel", "collision_free", "connection", "curvature", "diamond",
    "discrete_torques", "displacement_area", "displacement_line", "displacement_polygon",
    "energy_cost", "evaluate", "exterior_derivative", "forward_curvature", "get_model",
    "holonomy", "infimum", "net_displacement", "optimal_small_stroke", "optimize_stroke",
    "reduce", "scan", "simulate", "small_stroke_limit", "thin_link_set", "torque_effort",
    "torques", "total_curvature", "trace_frontier",
]
