"""Geometry of the shape space: the reduction of the inertia to the connection ``A`` and the
reduced metric ``M`` (:mod:`.reduction`), the curvature (:mod:`.connection`), the group SE(2)
(:mod:`.se2`) and periodic (Fourier) calculus (:mod:`.fourier`).
"""

from geoflap.geometry.local_connection import (
    connection,
    curvature,
    exterior_derivative,
    forward_curvature,
    total_curvature,
)
from geoflap.geometry.reduction import Reduced, as_shapes, reduce

__all__ = [
    'Reduced', 'as_shapes', 'connection', 'curvature', 'exterior_derivative',
    'forward_curvature', 'reduce', 'total_curvature',
]
