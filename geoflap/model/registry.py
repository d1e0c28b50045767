"""Registry of models: swimmers by name, each a chain, a shape map and body frames.

A :class:`Model` is data; every algorithm (connection, displacement, torques, optimiser) is
shared and reads the model only through its frames (:class:`geoflap.model.contract.ModelFrame`).

* Shipped models come from :data:`geoflap.model._generated.CATALOGUE`, which ``geoflap
  derive`` emits from the specs in :mod:`geoflap.model.derive.specs` (descriptions, shape
  names and labels, frames, the forward row): ``flapper4`` (frames ``middle``: the exact
  1-D reduction at the middle joint; ``middle-se2``; ``link3``) and ``chain3`` (``middle``).
* Any chain described by a model file or a :class:`~geoflap.model.spec.ChainSpec`:
  :func:`get_model` accepts a file path, :func:`model_from_spec` a spec; its frames
  ``link:K`` / ``joint:K`` are derived on demand (:mod:`geoflap.model.chain`).
* :func:`register_model` makes a model known by name in this process; models pickle by
  name (shipped) or by spec (the rest), so worker processes and Dask workers rebuild them.
"""

from __future__ import annotations

import functools
import importlib
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from geoflap.model._generated import CATALOGUE
from geoflap.model.contract import ModelFrame
from geoflap.model.group import Group
from geoflap.model.params import PAPER, ChainParams, LinkParams
from geoflap.model.spec import ChainSpec, load_spec

#: Names of the fused generated passes for pairs of derivative orders.
_FUSED = {(0, 1): "inertia_blocks_with_d1", (2, 3): "inertia_blocks_d2_d3"}
_SINGLE = ("inertia_blocks", "inertia_blocks_d1", "inertia_blocks_d2", "inertia_blocks_d3")


class GeneratedFrame:
    """A frame of a shipped model, backed by its generated module (two shape variables,
    identical links, arguments ``theta1, theta2, J, m1, m2, l``).

    ``rows``: the group rows; ``module``: any object with the generated functions
    (``inertia_blocks``, ``inertia_blocks_d1`` .. ``_d3``; optionally the fused passes,
    ``link_poses``, ``point_<name>``, ``connection``) and ``POINTS``.
    """

    def __init__(self, name: str, rows: tuple[str, ...], module: ModuleType | Any,
                 shape_names: tuple[str, ...] = ("theta1", "theta2")) -> None:
        self.name = name
        self.module = module
        self.group = Group(tuple(rows))
        self.shape_names = tuple(shape_names)
        self.n_links = int(getattr(module, "N_LINKS", 0))
        self.points = tuple(getattr(module, "POINTS", ()))

    @property
    def rows(self) -> tuple[str, ...]:
        return self.group.rows

    @property
    def k(self) -> int:
        return self.group.k

    @property
    def abelian(self) -> bool:
        """Same as ``group.commutative`` (kept for old callers)."""
        return self.group.commutative

    def __repr__(self) -> str:
        return f"GeneratedFrame({self.name!r}, rows={self.rows})"

    @staticmethod
    def _args(theta: np.ndarray, params: LinkParams) -> tuple:
        th = np.asarray(theta, dtype=float)
        if th.ndim == 0 or th.shape[-1] != 2:
            raise ValueError(f"shapes must have a last axis of length 2, got shape {th.shape}")
        return (th[..., 0], th[..., 1], *params.symbols())

    def inertia_blocks(self, theta: np.ndarray, params: LinkParams,
                       orders: tuple[int, ...] = (0,)) -> tuple[tuple[np.ndarray, ...], ...]:
        args = self._args(theta, params)
        out: list[tuple[np.ndarray, ...]] = []
        i = 0
        orders = tuple(orders)
        while i < len(orders):
            pair = orders[i:i + 2]
            fused = getattr(self.module, _FUSED.get(pair, ""), None) if len(pair) == 2 else None
            if fused is not None:
                values = fused(*args)
                out += [tuple(values[:3]), tuple(values[3:])]
                i += 2
                continue
            if orders[i] not in (0, 1, 2, 3):
                raise ValueError(f"derivative order must be 0..3, got {orders[i]!r}")
            out.append(tuple(getattr(self.module, _SINGLE[orders[i]])(*args)))
            i += 1
        return tuple(out)

    def link_poses(self, theta: np.ndarray, params: LinkParams) -> np.ndarray:
        th = np.asarray(theta, dtype=float)
        return self.module.link_poses(th[..., 0], th[..., 1], params.l)

    def point(self, name: str, theta: np.ndarray, params: LinkParams) -> np.ndarray:
        if name not in self.points:
            raise ValueError(f"unknown point {name!r} of frame {self.name!r}; choose one of "
                             f"{self.points}")
        th = np.asarray(theta, dtype=float)
        return getattr(self.module, f"point_{name}")(th[..., 0], th[..., 1], params.l)

    def closed_form(self, name: str) -> Callable[..., Any] | None:
        fn = getattr(self.module, name, None)
        if fn is None:
            return None
        return lambda theta, params: fn(*self._args(theta, params))


#: The old name of :class:`GeneratedFrame` (``Frame(name, rows, module)``).
Frame = GeneratedFrame


@dataclass(frozen=True, eq=False)
class Model:
    """A swimmer: its frames, shape variables, the forward direction and default parameters.

    ``forward = (frame, row)``: the frame and row whose net motion is the distance ``D``;
    ``params``: the parameters the algorithms use when given the library default
    (:data:`~geoflap.model.params.PAPER`); ``spec``: the chain it was built from (``None``
    for shipped models).
    """

    name: str
    description: str
    shape_names: tuple[str, ...]
    frames: dict[str, ModelFrame]
    default_frame: str
    forward: tuple[str, str]
    n_links: int
    symmetric: bool
    labels: tuple[str, ...] = ()
    params: LinkParams | ChainParams = PAPER
    spec: ChainSpec | None = None
    make_frame: Callable[[str], ModelFrame] | None = field(default=None, repr=False)
    #: frames derived on demand by ``make_frame`` (kept apart: ``frames`` are the named ones)
    derived: dict[str, ModelFrame] = field(default_factory=dict, repr=False)

    @property
    def n_shape(self) -> int:
        """Number of shape variables ``n``."""
        return len(self.shape_names)

    def frame(self, name: str | None = None) -> ModelFrame:
        """The named frame (default frame when ``None``), with a clear error otherwise.

        Derived chains accept any ``link:K`` / ``joint:K`` and derive it on first use.
        """
        key = self.default_frame if name is None else name
        if key not in self.frames and self.make_frame is not None:
            if key not in self.derived:
                try:
                    fr = self.make_frame(key)
                except ValueError as exc:
                    raise ValueError(
                        f"unknown frame {key!r} for model {self.name!r}; choose one of "
                        f"{', '.join(repr(f) for f in self.frames)} or {exc}") from None
                if fr.name in self.frames:  # e.g. "link:03" names the file's own frame
                    return self.frames[fr.name]
                self.derived[key] = fr
            return self.derived[key]
        if key not in self.frames:
            raise ValueError(
                f"unknown frame {key!r} for model {self.name!r}; choose one of "
                f"{', '.join(repr(f) for f in self.frames)}"
            )
        return self.frames[key]

    def forward_frame(self) -> tuple[ModelFrame, int]:
        """The frame and row whose net motion is "distance travelled" ``D``."""
        frame = self.frame(self.forward[0])
        return frame, frame.group.row(self.forward[1])

    def resolve_params(self, params: Any = None) -> Any:
        """The parameters the frames receive: ``None`` or :data:`PAPER` (the library default)
        mean the model's own; a model with its own links accepts a :class:`ChainParams` with
        as many links."""
        if params is None:
            return self.params
        if isinstance(self.params, ChainParams):
            if isinstance(params, LinkParams) and params == PAPER:
                return self.params
            if isinstance(params, ChainParams) and params.n_links == self.n_links:
                return params
            raise ValueError(
                f"model {self.name!r} sets its {self.n_links} links in its spec; pass "
                f"params=ChainParams(...) with {self.n_links} links (or model.params), or edit "
                f"the model file, got {params!r}")
        if not isinstance(params, LinkParams):
            raise ValueError(f"model {self.name!r} has identical links: params must be a "
                             f"LinkParams, got {params!r}")
        return params

    def portable(self) -> str | Model:
        """What to send to another process: the name of a shipped model, else the model
        (which pickles by spec)."""
        return self.name if self.spec is None else self

    def __reduce__(self):
        if self.spec is None:
            return (get_model, (self.name,))
        return (model_from_spec, (self.spec,))


def _build_shipped(name: str) -> Model:
    entry = CATALOGUE[name]
    frames: dict[str, ModelFrame] = {}
    for frame, module_name in entry["frames"].items():
        module = importlib.import_module(f"geoflap.model._generated.{module_name}")
        frames[frame] = GeneratedFrame(frame, tuple(module.GROUP_ROWS), module,
                                       tuple(entry["shape_names"]))
    return Model(name, entry["description"], tuple(entry["shape_names"]), frames,
                 entry["default_frame"], tuple(entry["forward"]), entry["n_links"],
                 entry["symmetric"], tuple(entry["labels"]),
                 make_frame=functools.partial(_shipped_chain_frame, name))


def _shipped_chain_frame(name: str, frame: str) -> ModelFrame:
    """Any ``link:K`` / ``joint:K`` frame of a shipped model, derived on demand (its links are
    identical, so the frame takes the model's :class:`LinkParams`)."""
    from geoflap.model.chain import chain_frame
    from geoflap.model.spec import Link

    entry = CATALOGUE[name]
    spec = ChainSpec(name=name, links=(Link(1.0, 0.1),) * entry["n_links"],
                     variables=tuple(entry["shape_names"]), joints=entry["joints"])
    return chain_frame(spec, frame)


MODELS: dict[str, Model] = {name: _build_shipped(name) for name in CATALOGUE}
SHIPPED = tuple(CATALOGUE)


def register_model(model: Model, replace: bool = False) -> Model:
    """Make ``model`` known by name in this process (``get_model(name)``, CLI ``--model``).

    A different model of the same name is refused unless ``replace``; shipped models are never
    replaced.
    """
    if not isinstance(model, Model):
        raise TypeError(f"register_model takes a Model, got {type(model).__name__}")
    old = MODELS.get(model.name)
    if old is not None and old is not model:
        same = old.spec is not None and old.spec == model.spec
        if model.name in SHIPPED or not (same or replace):
            raise ValueError(f"a different model named {model.name!r} is already registered; "
                             f"rename it or pass replace=True")
        if same:
            return old
    MODELS[model.name] = model
    return model


def model_from_spec(spec: ChainSpec, register: bool = True) -> Model:
    """The :class:`Model` of a chain spec (derived on demand, cached on disk).

    The registered model of the same name is returned when its spec is equal, so unpickling
    in a worker rebuilds each model once.
    """
    from geoflap.model.chain import chain_frame

    if not isinstance(spec, ChainSpec):
        raise TypeError(f"model_from_spec takes a ChainSpec, got {type(spec).__name__}")
    old = MODELS.get(spec.name)
    if old is not None and old.spec == spec:
        return old
    frame = chain_frame(spec, spec.frame, spec.rows)
    model = Model(
        name=spec.name,
        description=spec.description or f"chain of {spec.n_links} links (model file)",
        shape_names=spec.variables, frames={frame.name: frame}, default_frame=frame.name,
        forward=(frame.name, spec.forward), n_links=spec.n_links, symmetric=False,
        labels=spec.labels, params=spec.params(), spec=spec,
        make_frame=lambda name, s=spec: chain_frame(s, name))
    if register and (old is None or old.spec is not None) and spec.name not in SHIPPED:
        MODELS[spec.name] = model
    return model


def resolve_frame(model: str | Model, frame: str | ModelFrame | None = None
                  ) -> tuple[Model, ModelFrame]:
    """The model and its frame (by name, default when ``None``; a frame object passes)."""
    m = get_model(model)
    return m, m.frame(frame) if frame is None or isinstance(frame, str) else frame


def get_model(model: str | os.PathLike[str] | Model) -> Model:
    """A model by name, by model-file path (``*.toml``), or a :class:`Model` (passes)."""
    if isinstance(model, Model):
        return model
    if isinstance(model, ChainSpec):
        return model_from_spec(model)
    text = os.fspath(model) if isinstance(model, str | os.PathLike) else None
    if text is not None and text in MODELS:
        return MODELS[text]
    if text is not None and (text.endswith(".toml") or os.sep in text or Path(text).is_file()):
        if not Path(text).is_file():
            raise ValueError(f"model file {text!r} does not exist")
        return model_from_spec(load_spec(text))
    raise ValueError(
        f"unknown model {model!r}; choose one of {', '.join(repr(m) for m in MODELS)} or give "
        f"a model file (.toml)"
    )
