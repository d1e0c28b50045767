"""Geometry of the shape space: the reduction of the inertia to the connection ``A`` and the
reduced metric ``M`` (:mod:`.reduction`), the curvature (:mod:`.connection`), the group SE(2)
(:mod:`.se2`), periodic (Fourier) calculus (:mod:`.fourier`) and the best infinitesimal stroke
in any dimension (:mod:`.small_loops`).
"""

from geoflap.geometry.local_connection import (
    connection,
    curvature,
    curvature_components,
    exterior_derivative,
    forward_curvature,
    total_curvature,
)
from geoflap.geometry.reduction import Reduced, as_shapes, reduce
from geoflap.geometry.small_loops import SmallLoop, best_small_loop

__all__ = [
    'Reduced', 'SmallLoop', 'as_shapes', 'best_small_loop', 'connection', 'curvature',
    'curvature_components', 'exterior_derivative', 'forward_curvature', 'reduce',
    'total_curvature',
]
