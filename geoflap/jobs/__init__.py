"""Jobs that chain the stages: ``reproduce`` (the paper's figures and the report).
"""

from geoflap.jobs.reproduce import Settings, markdown, run

__all__ = ['Settings', 'markdown', 'run']
