"""The model contract: what a body frame of a swimmer provides to the algorithms.

Every algorithm (connection, curvature, displacement, torques, the optimiser) reads a model
only through this interface, as scipy's integrators read a method only through ``OdeSolver``.
Two implementations exist: frames of the shipped models, backed by code generated ahead of
time (:class:`geoflap.model.registry.GeneratedFrame`), and frames of chains derived on demand
from a model file (:class:`geoflap.model.chain.ChainFrame`).

Notation: ``theta`` are shapes, arrays ``(..., n)`` (``n`` shape variables); the frame's group
has ``k`` rows (:class:`geoflap.model.group.Group`); the chain has ``N`` links. The kinetic
energy at ``g = e`` is ``1/2 [xi; sdot]^T [[I_loc, I_cpl], [I_cpl^T, I_shp]] [xi; sdot]``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

import numpy as np

from geoflap.model.group import Group


@runtime_checkable
class ModelFrame(Protocol):
    """A body frame of a swimmer.

    Attributes
    ----------
    name : str
        The frame's name within its model (``"middle"``, ``"link:3"``, ...).
    group : Group
        The symmetry group kept in this frame; ``group.rows`` are the connection rows.
    rows : tuple of str
        ``group.rows``.
    shape_names : tuple of str
        The ``n`` shape variables, in the order of the last axis of ``theta``.
    n_links : int
        Number of links ``N``.
    points : tuple of str
        Named body points whose position :meth:`point` gives (e.g. ``"middle_joint"``).

    Methods
    -------
    inertia_blocks(theta, params, orders=(0,))
        For each requested derivative order ``m`` (0 to 3) the triple ``(I_loc, I_cpl,
        I_shp)`` with ``m`` derivative axes (each of length ``n``, ``d/dtheta_i`` in axis
        order) before the block axes: order 0 ``(..., k, k)``, ``(..., k, n)``,
        ``(..., n, n)``; order 1 ``(..., n, k, k)``, ...; order 3 ``(..., n, n, n, n, n)``
        for ``I_shp``. Returns a tuple of triples in the order of ``orders``.
    link_poses(theta, params)
        ``(phi, x, y)`` of every link in this frame, ``(..., N, 3)``.
    point(name, theta, params)
        Position ``(..., 2)`` of the named point in this frame.
    closed_form(name)
        An optional faster closed form (``"connection"``, ``"curvature_metric_terms"``) as
        a function of ``(theta, params)``, or ``None``.

    ``params`` is the model's parameter object (:class:`geoflap.model.params.LinkParams` or
    :class:`geoflap.model.params.ChainParams`); the model resolves defaults
    (:meth:`geoflap.model.registry.Model.resolve_params`) before a frame sees them.
    """

    name: str
    group: Group
    shape_names: tuple[str, ...]
    n_links: int
    points: tuple[str, ...]

    @property
    def rows(self) -> tuple[str, ...]: ...

    def inertia_blocks(self, theta: np.ndarray, params: Any,
                       orders: tuple[int, ...] = (0,)) -> tuple[tuple[np.ndarray, ...], ...]:
        ...

    def link_poses(self, theta: np.ndarray, params: Any) -> np.ndarray: ...

    def point(self, name: str, theta: np.ndarray, params: Any) -> np.ndarray: ...

    def closed_form(self, name: str) -> Callable[..., Any] | None: ...
