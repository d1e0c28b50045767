"""Admissible shapes (compatibility module): the polygons of :mod:`geoflap.admissible.polygon`
and the link collisions of :mod:`geoflap.admissible.collision`, under their old names."""

from geoflap.admissible.collision import (
    collision_free,
    collision_free_grid,
    ellipse_separation,
    ellipses_overlap,
    link_pairs,
    link_separations,
)
from geoflap.admissible.polygon import Polygon, box, diamond, parse_polygon, thin_link_set

__all__ = [
    "Polygon",
    "box",
    "collision_free",
    "collision_free_grid",
    "diamond",
    "ellipse_separation",
    "ellipses_overlap",
    "link_pairs",
    "link_separations",
    "parse_polygon",
    "thin_link_set",
]
