"""The convex relaxation (CVXPY) of the best-region problem, its certified dual bound (interval
arithmetic) and the strokes it seeds the SCP with.
"""

from geoflap.relax.bound import Bound, certified_bound
from geoflap.relax.field import METRICS, Field, as_field, model_field
from geoflap.relax.mesh import Mesh, build_mesh, refine_mesh
from geoflap.relax.program import (
    DIRECTIONS,
    SOLVERS,
    Frontier,
    FrontierPoint,
    Region,
    Relaxation,
    Status,
    relax,
)
from geoflap.relax.seeding import Seed, extract_seed, seeds

__all__ = [
    'Bound', 'DIRECTIONS', 'Field', 'Frontier', 'FrontierPoint', 'METRICS', 'Mesh', 'Region',
    'Relaxation', 'SOLVERS', 'Seed', 'Status', 'as_field', 'build_mesh', 'certified_bound',
    'extract_seed', 'model_field', 'refine_mesh', 'relax', 'seeds',
]
