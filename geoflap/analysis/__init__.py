"""Analysis beyond single optima: the small-stroke limit, the effort-displacement frontier and
the fastest (torque- or power-limited) swimming.
"""

from geoflap.analysis.frontier import Frontier, trace_frontier
from geoflap.analysis.smallstroke import (
    SmallStrokeMap,
    infimum,
    optimal_small_stroke,
    small_stroke_limit,
)
from geoflap.analysis.time_optimal import (
    FastestTiming,
    LimitCheck,
    MaxSpeed,
    check_limits,
    fastest_timing,
    max_speed,
)

__all__ = [
    'FastestTiming', 'Frontier', 'LimitCheck', 'MaxSpeed', 'SmallStrokeMap', 'check_limits',
    'fastest_timing', 'infimum', 'max_speed', 'optimal_small_stroke', 'small_stroke_limit',
    'trace_frontier',
]
