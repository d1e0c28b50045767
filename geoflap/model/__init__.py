"""The swimmer: link parameters, the registry of models and body frames, and the generated
code behind them (``_generated/``, emitted by :mod:`geoflap.model.derive`).
"""

from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import MODELS, Frame, Model, get_model, resolve_frame

__all__ = ['Frame', 'LinkParams', 'MODELS', 'Model', 'PAPER', 'get_model', 'resolve_frame']
