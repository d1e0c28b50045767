"""Optimal (minimum-perturbation) coordinates, net-motion estimates and metric stretch.

* :mod:`.domain`: boxes and convex polygons of shape space with their Gauss rules;
* :mod:`.basis`: total-degree Legendre polynomials with exact derivatives;
* :mod:`.hodge`: the Hodge-Helmholtz (Poisson, natural boundary condition) projections;
* :mod:`.frame_change`: body frames, the frame change ``h(q)`` and optimal coordinates;
* :mod:`.estimates`: exact net motion, BVI, corrected BVI and the second-order estimate;
* :mod:`.stretch`: the metric-stretch embedding of shape space;
* :mod:`.adapter`: the one module that calls the rest of geoflap.
"""

from geoflap.coordinates.domain import Box, ConvexPolygon
from geoflap.coordinates.estimates import ESTIMATES, NetMotionEstimates, estimates
from geoflap.coordinates.frame_change import (
    BodyFrame,
    ChangedFrame,
    FrameChange,
    ModelFrame,
    curvature,
    exterior_derivative,
    optimal_coordinates,
    optimal_frame,
)

__all__ = [
    "ESTIMATES", "BodyFrame", "Box", "ChangedFrame", "ConvexPolygon", "FrameChange",
    "ModelFrame", "NetMotionEstimates", "curvature", "estimates", "exterior_derivative",
    "optimal_coordinates", "optimal_frame",
]
