"""Analysis beyond single optima: the small-stroke limit and the effort-displacement frontier.
"""

from geoflap.analysis.frontier import Frontier, trace_frontier
from geoflap.analysis.smallstroke import (
    SmallStrokeMap,
    infimum,
    optimal_small_stroke,
    small_stroke_limit,
)

__all__ = [
    'Frontier', 'SmallStrokeMap', 'infimum', 'optimal_small_stroke', 'small_stroke_limit',
    'trace_frontier',
]
