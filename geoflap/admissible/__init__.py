"""Admissible shapes: convex polygons of shape space (the paper's diamond, the thin-link
hexagon, boxes) and the exact collision test between the links.
"""

from geoflap.admissible.region import (
    Polygon,
    box,
    collision_free,
    collision_free_grid,
    diamond,
    ellipse_separation,
    ellipses_overlap,
    link_pairs,
    link_separations,
    parse_polygon,
    thin_link_set,
)

__all__ = [
    'Polygon', 'box', 'collision_free', 'collision_free_grid', 'diamond', 'ellipse_separation',
    'ellipses_overlap', 'link_pairs', 'link_separations', 'parse_polygon', 'thin_link_set',
]
