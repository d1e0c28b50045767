"""Admissible shapes: convex polygons of shape space (the paper's diamond, the thin-link
hexagon, boxes), the exact collision test between the links and their smooth signed
clearance; every region judges a stroke by its whole interpolant (``curve_violation``).
"""

from geoflap.admissible.collision import (
    CollisionFree,
    LinearisedClearance,
    clearance_rows,
    collision_free,
    collision_free_grid,
    ellipse_clearance,
    ellipse_separation,
    ellipses_overlap,
    ellipses_overlap_sampled,
    link_clearances,
    link_pairs,
    link_separations,
    parse_region,
)
from geoflap.admissible.polygon import Polygon, Region, box, diamond, parse_polygon, thin_link_set

__all__ = [
    'CollisionFree', 'LinearisedClearance', 'Polygon', 'Region', 'box', 'clearance_rows',
    'collision_free', 'collision_free_grid', 'diamond', 'ellipse_clearance',
    'ellipse_separation', 'ellipses_overlap', 'ellipses_overlap_sampled', 'link_clearances',
    'link_pairs', 'link_separations', 'parse_polygon', 'parse_region', 'thin_link_set',
]
