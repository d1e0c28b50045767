"""The swimmer: link parameters, the model contract and group, the registry of models and body
frames, model files (:mod:`.spec`) derived on demand (:mod:`.chain`), and the generated code of
the shipped models (``_generated/``, emitted by :mod:`geoflap.model.derive`).
"""

from geoflap.model.contract import ModelFrame
from geoflap.model.group import SE2, Group
from geoflap.model.params import PAPER, ChainParams, LinkParams
from geoflap.model.registry import (
    MODELS,
    Frame,
    GeneratedFrame,
    Model,
    get_model,
    model_from_spec,
    register_model,
    resolve_frame,
)
from geoflap.model.spec import ChainSpec, Link, load_spec, parse_spec

__all__ = [
    'ChainParams', 'ChainSpec', 'Frame', 'GeneratedFrame', 'Group', 'LinkParams', 'Link',
    'MODELS', 'Model', 'ModelFrame', 'PAPER', 'SE2', 'get_model', 'load_spec',
    'model_from_spec', 'parse_spec', 'register_model', 'resolve_frame',
]
