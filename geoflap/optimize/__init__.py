"""Optimal strokes: the problem and its objectives, the sequential convex programming (SCP)
loop (:mod:`.scp`), its QP subproblems (:mod:`.qp`), the discrete variational transcription
(:mod:`.transcription`) and the multistart scan (:mod:`.multistart`).
"""

from geoflap.optimize.multistart import Minimum, ScanResult, StartResult, initial_strokes, scan
from geoflap.optimize.options import Options
from geoflap.optimize.scp import COSTS, OBJECTIVES, OptimizeResult, Problem, Status, optimize_stroke

__all__ = [
    'COSTS', 'Minimum', 'OBJECTIVES', 'OptimizeResult', 'Options', 'Problem', 'ScanResult',
    'StartResult', 'Status', 'initial_strokes', 'optimize_stroke', 'scan',
]
