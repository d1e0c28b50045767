"""Morphology sweeps: which flapper is best? A design space of model parameters, the
objectives of each design (small-stroke infima, speed and distance optima, the certified
bound), executed in small resumable units on local processes or a Dask cluster, one tidy
results table and a report.

Every call into the rest of geoflap goes through :mod:`geoflap.sweep.evaluate_design`.
"""

from geoflap.sweep.execute import SweepRun, plan, run_sweep
from geoflap.sweep.space import GridAxis, SampledRange, designs
from geoflap.sweep.spec import SweepSpec, load_spec, parse_spec
from geoflap.sweep.table import COLUMNS, read_table, write_table

__all__ = [
    'COLUMNS', 'GridAxis', 'SampledRange', 'SweepRun', 'SweepSpec', 'designs', 'load_spec',
    'parse_spec', 'plan', 'read_table', 'run_sweep', 'write_table',
]
