"""Registry of models: a chain of links, a shape map and body frames, with generated code.

A :class:`Model` is data; every algorithm (connection, displacement, torques, optimiser) is
shared and takes the model as an argument. Frames:

* ``flapper4``: ``middle`` (default; middle joint, symmetry axis ``+y``, the exact abelian
  reduction with one group row ``y``), ``middle-se2`` (same frame, full SE(2)), ``link3``
  (the paper's frame on inner link B3, full SE(2)).
* ``chain3``: ``middle`` (middle link, full SE(2), rows ``x, y, beta``).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType

from geoflap.model._generated import MODULES


@dataclass(frozen=True)
class Frame:
    """A body frame of a model and its generated module.

    ``rows`` are the group components of ``xi = g^-1 dg/dt``: ``("x", "y", "beta")`` for
    SE(2) frames, ``("y",)`` for the flapper's abelian middle-joint reduction.
    """

    name: str
    rows: tuple[str, ...]
    module: ModuleType

    @property
    def abelian(self) -> bool:
        """True when the group is the 1-D translation along the symmetry axis."""
        return len(self.rows) == 1

    @property
    def k(self) -> int:
        """Number of group rows."""
        return len(self.rows)


@dataclass(frozen=True)
class Model:
    """A swimmer with a two-dimensional shape space."""

    name: str
    description: str
    shape_names: tuple[str, str]
    frames: dict[str, Frame]
    default_frame: str
    forward: tuple[str, str]
    n_links: int
    symmetric: bool

    def frame(self, name: str | None = None) -> Frame:
        """The named frame (default frame when ``None``), with a clear error otherwise."""
        key = self.default_frame if name is None else name
        if key not in self.frames:
            raise ValueError(
                f"unknown frame {key!r} for model {self.name!r}; choose one of "
                f"{', '.join(repr(f) for f in self.frames)}"
            )
        return self.frames[key]

    def forward_frame(self) -> tuple[Frame, int]:
        """The frame and row whose net motion is "distance travelled" ``D``."""
        frame = self.frame(self.forward[0])
        return frame, frame.rows.index(self.forward[1])


_DESCRIPTIONS = {
    "flapper4": ("symmetric four-link flapper (Ross 2006)", ("theta1", "theta2"), "middle",
                 ("middle", "y"), True),
    "chain3": ("three-link perfect-fluid swimmer (Kanso et al. 2005)", ("alpha1", "alpha2"),
               "middle", ("middle", "x"), False),
}


def _build(name: str) -> Model:
    desc, shape_names, default, forward, symmetric = _DESCRIPTIONS[name]
    frames = {}
    n_links = 0
    for (model, frame), module_name in MODULES.items():
        if model != name:
            continue
        module = importlib.import_module(f"geoflap.model._generated.{module_name}")
        frames[frame] = Frame(frame, tuple(module.GROUP_ROWS), module)
        n_links = module.N_LINKS
    return Model(name, desc, shape_names, frames, default, forward, n_links, symmetric)


MODELS: dict[str, Model] = {name: _build(name) for name in _DESCRIPTIONS}


def resolve_frame(model: str | Model, frame: str | Frame | None = None) -> tuple[Model, Frame]:
    """The model and its frame (by name, default when ``None``; a :class:`Frame` passes)."""
    m = get_model(model)
    return m, frame if isinstance(frame, Frame) else m.frame(frame)


def get_model(model: str | Model) -> Model:
    """Look a model up by name (a :class:`Model` passes through)."""
    if isinstance(model, Model):
        return model
    if model not in MODELS:
        raise ValueError(
            f"unknown model {model!r}; choose one of {', '.join(repr(m) for m in MODELS)}"
        )
    return MODELS[model]
