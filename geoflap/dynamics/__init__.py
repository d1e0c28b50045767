"""What a stroke does: net motion (line integral, Stokes area integral, SE(2) holonomy),
joint torques and costs, the batched evaluator and forward simulation.
"""

from geoflap.dynamics.displacement import (
    BodyPath,
    Holonomy,
    body_path,
    body_velocity,
    displacement_area,
    displacement_line,
    displacement_polygon,
    holonomy,
    net_displacement,
    net_motion,
)
from geoflap.dynamics.efficiency import Efficiency, evaluate, net_rotation
from geoflap.dynamics.simulation import Trajectory, simulate
from geoflap.dynamics.torque import (
    christoffel,
    discrete_torques,
    energy_cost,
    torque_effort,
    torques,
)

__all__ = [
    'BodyPath', 'Efficiency', 'Holonomy', 'Trajectory', 'body_path', 'body_velocity',
    'christoffel', 'discrete_torques', 'displacement_area', 'displacement_line',
    'displacement_polygon', 'energy_cost', 'evaluate', 'holonomy', 'net_displacement',
    'net_motion', 'net_rotation', 'simulate', 'torque_effort', 'torques',
]
