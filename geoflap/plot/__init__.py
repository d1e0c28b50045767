"""Figures: shape-space maps (:mod:`.shape_space`) and body figures and movies (:mod:`.figures`).
"""

from geoflap.plot.figures import (
    animate,
    lab_motion,
    plot_displacement,
    plot_frontier,
    plot_small_stroke_map,
    plot_snapshots,
    plot_stroke,
    plot_tips,
    tip_paths,
)
from geoflap.plot.shape_space import curvature_map, save_figure, shape_labels

__all__ = [
    'animate', 'curvature_map', 'lab_motion', 'plot_displacement', 'plot_frontier',
    'plot_small_stroke_map', 'plot_snapshots', 'plot_stroke', 'plot_tips', 'save_figure',
    'shape_labels', 'tip_paths',
]
