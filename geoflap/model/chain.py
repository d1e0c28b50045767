"""Frames of chains derived on demand: a model file -> generated module (cached) -> frame.

:func:`build_model` turns a :class:`~geoflap.model.spec.ChainSpec` into a
:class:`~geoflap.model.registry.Model`. The derivation (:mod:`geoflap.model.derive.fourier`)
depends only on the number of links and the frame, so its module is cached per
``(N, frame, generator)`` in the user's cache folder (``$GEOFLAP_CACHE``, else
``$XDG_CACHE_HOME/geoflap``, else ``~/.cache/geoflap``): ``models/chain<N>_<frame>_<hash>.py``.
A second use (another file, other link parameters, another shape map) only imports it.

:class:`ChainFrame` evaluates the trigonometric polynomial in the shape variables ``s``
(``q = P s + q0``): with ``W = FREQUENCIES P`` (``K x n``) and phases ``o = FREQUENCIES q0``,

    I(s) = Re sum_k Z_k exp(i (W_k . s + o_k)),   Z = T^T (C - i S) T,   T = diag(I_3, P)

and a derivative ``d/ds_a`` multiplies term ``k`` by ``i W_ka`` (exact to any order); each
order is one real matrix product of ``[cos, sin]`` of the ``K`` angles with coefficients
computed once per set of link parameters.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from geoflap.io import atomic_write
from geoflap.model.group import SE2, Group
from geoflap.model.params import ChainParams, LinkParams
from geoflap.model.spec import ChainSpec, parse_frame


def cache_dir() -> Path:
    """The folder of derived modules (created on first write)."""
    root = os.environ.get("GEOFLAP_CACHE")
    if root:
        return Path(root)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "geoflap"


#: Seconds each derivation of this process took, by cache file name (for the docs' table).
DERIVATION_SECONDS: dict[str, float] = {}


def derived_module(n_links: int, frame: str) -> ModuleType:
    """The generated module of a chain of ``n_links`` in ``frame`` (derived once, cached)."""
    kind, index = parse_frame(frame, n_links)
    return _load(n_links, kind, index)


@functools.cache
def _load(n_links: int, kind: str, index: int) -> ModuleType:
    from geoflap.model.derive.fourier import generator_hash

    digest = hashlib.sha256(f"{n_links}|{kind}:{index}|{generator_hash()}".encode())
    stem = f"chain{n_links}_{kind}{index}_{digest.hexdigest()[:16]}"
    path = cache_dir() / "models" / f"{stem}.py"
    if not path.exists():
        from geoflap.model.derive.fourier import module_text

        t0 = time.perf_counter()
        text = module_text(n_links, kind, index)
        DERIVATION_SECONDS[stem] = time.perf_counter() - t0
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(path, text)
    name = f"geoflap_derived_{stem}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot import the derived model module {path}")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    sys.modules[name] = module
    return module


class ChainFrame:
    """A body frame of a derived chain (implements :class:`geoflap.model.contract.ModelFrame`).

    ``P`` ((N-1) x n) and ``q0`` (N-1) map the shape variables to the joint angles.
    """

    def __init__(self, name: str, module: ModuleType, P: np.ndarray, q0: np.ndarray,
                 shape_names: tuple[str, ...], group: Group = SE2) -> None:
        self.name = name
        self.module = module
        self.group = group
        self.shape_names = tuple(shape_names)
        self.n_links = int(module.N_LINKS)
        self.P = np.asarray(P, dtype=float)
        self.q0 = np.asarray(q0, dtype=float)
        n = self.P.shape[1]
        self.n = n
        freq = module.FREQUENCIES  # (K, N-1)
        self._W = freq @ self.P  # (K, n)
        self._o = freq @ self.q0
        self._pW = module.POSITION_FREQUENCIES @ self.P
        self._po = module.POSITION_FREQUENCIES @ self.q0
        self._phiW = module.LINK_ANGLES @ self.P
        self._phio = module.LINK_ANGLES @ self.q0
        T = np.zeros((3 + self.n_links - 1, 3 + n))
        T[:3, :3] = np.eye(3)
        T[3:, 3:] = self.P
        self._T = T
        self._coeff_cache: dict[tuple, np.ndarray] = {}
        self.points = tuple(f"joint{j}" for j in range(1, self.n_links))

    @property
    def rows(self) -> tuple[str, ...]:
        return self.group.rows

    def __repr__(self) -> str:
        return f"ChainFrame({self.name!r}, {self.n_links} links, {self.n} shape variables)"

    def _coefficients(self, params: ChainParams | LinkParams, order: int) -> np.ndarray:
        """Real ``(2K, n^order * d * d)``: ``[Re; -Im]`` of ``(i W)^order Z``, so that the
        order-``order`` derivative is ``[cos(angle), sin(angle)] @ this``."""
        key = (_per_link(params, self.n_links).symbols(), order)
        R = self._coeff_cache.get(key)
        if R is None:
            J, m1, m2, l = (np.array(v) for v in zip(*key[0], strict=True))
            C, S = self.module.coefficients(J, m1, m2, l)
            Z = np.einsum("ia,kij,jb->kab", self._T, C - 1j * S, self._T)  # (K, 3+n, 3+n)
            keep = [r for r in range(3) if ("x", "y", "beta")[r] in self.group.rows]
            idx = keep + list(range(3, 3 + self.n))
            Z = Z[:, idx][:, :, idx]
            iW = 1j * self._W
            for _ in range(order):  # a new derivative axis before the ones already there
                Z = iW.reshape(iW.shape + (1,) * (Z.ndim - 1)) * Z[:, None]
            flat = Z.reshape(Z.shape[0], -1)
            R = np.ascontiguousarray(np.concatenate([flat.real, -flat.imag], axis=0))
            if len(self._coeff_cache) > 64:
                self._coeff_cache.clear()
            self._coeff_cache[key] = R
        return R

    def _check(self, theta: np.ndarray) -> np.ndarray:
        th = np.asarray(theta, dtype=float)
        if th.ndim == 0 or th.shape[-1] != self.n:
            raise ValueError(f"shapes for frame {self.name!r} need a last axis of length "
                             f"{self.n} ({', '.join(self.shape_names)}), got shape {th.shape}")
        return th

    def _basis(self, th: np.ndarray) -> np.ndarray:
        angle = th @ self._W.T + self._o  # (..., K)
        return np.concatenate([np.cos(angle), np.sin(angle)], axis=-1)

    def full_inertia(self, theta: np.ndarray, params: ChainParams, order: int = 0,
                     basis: np.ndarray | None = None) -> np.ndarray:
        """``[[I_loc, I_cpl], [I_cpl^T, I_shp]]`` (..., n^order..., k+n, k+n)."""
        if order not in (0, 1, 2, 3):
            raise ValueError(f"derivative order must be 0..3, got {order!r}")
        th = self._check(theta)
        B = self._basis(th) if basis is None else basis
        d = self.group.k + self.n
        out = B @ self._coefficients(params, order)
        return out.reshape(th.shape[:-1] + (self.n,) * order + (d, d))

    def inertia_blocks(self, theta: np.ndarray, params: ChainParams,
                       orders: tuple[int, ...] = (0,)) -> tuple[tuple[np.ndarray, ...], ...]:
        k = self.group.k
        th = self._check(theta)
        B = self._basis(th)
        out = []
        for order in orders:
            F = self.full_inertia(th, params, order, basis=B)
            out.append((F[..., :k, :k], F[..., :k, k:], F[..., k:, k:]))
        return tuple(out)

    def joint_angles(self, theta: np.ndarray) -> np.ndarray:
        """``q = P s + q0`` (..., N-1)."""
        return self._check(theta) @ self.P.T + self.q0

    def link_poses(self, theta: np.ndarray, params: ChainParams) -> np.ndarray:
        th = self._check(theta)
        l = np.array([link.l for link in _per_link(params, self.n_links).links])
        re, im = self.module.position_coefficients(l)
        E = np.exp(1j * (th @ self._pW.T + self._po))  # (..., Kp)
        z = np.einsum("...k,ik->...i", E, re + 1j * im)
        phi = th @ self._phiW.T + self._phio
        return np.stack([phi, z.real, z.imag], axis=-1)

    def point(self, name: str, theta: np.ndarray, params: ChainParams) -> np.ndarray:
        if name not in self.points:
            raise ValueError(f"unknown point {name!r} of frame {self.name!r}; choose one of "
                             f"{self.points}")
        j = int(name[5:]) - 1
        poses = self.link_poses(theta, params)
        l = _per_link(params, self.n_links).links[j].l
        phi = poses[..., j, 0]
        return poses[..., j, 1:] + l * np.stack([np.cos(phi), np.sin(phi)], axis=-1)

    def closed_form(self, name: str) -> Callable[..., Any] | None:
        return None


def _per_link(params: ChainParams | LinkParams, n: int) -> ChainParams:
    """Per-link parameters; a :class:`LinkParams` stands for ``n`` identical links."""
    if isinstance(params, LinkParams):
        return ChainParams.identical(n, params)
    if not isinstance(params, ChainParams) or params.n_links != n:
        raise ValueError(f"a chain of {n} links needs ChainParams with {n} links or a "
                         f"LinkParams (identical links), got {params!r}")
    return params


def chain_frame(spec: ChainSpec, frame: str, rows: tuple[str, ...] = SE2.rows) -> ChainFrame:
    """The frame ``link:K`` / ``joint:K`` of the chain ``spec``, keeping the group ``rows``.

    A 1-D translation group (``rows = ("y",)``) is the exact reduction of a body that is
    symmetric about the frame's ``y`` axis at every shape (the flapper in its middle-joint
    frame): then the dropped rows of ``A`` and the locked inertia's coupling to them vanish
    identically. That is checked at random shapes; an asymmetric body is refused.
    """
    kind, index = parse_frame(frame, spec.n_links)
    name = f"{kind}:{index}"
    args = (name, _load(spec.n_links, kind, index), np.array(spec.joint_matrix()),
            np.array(spec.joint_offsets()), spec.variables)
    full = ChainFrame(*args)
    if tuple(rows) == SE2.rows:
        return full
    _check_symmetric(full, spec, tuple(rows))
    return ChainFrame(*args, group=Group(tuple(rows)))


def _check_symmetric(full: ChainFrame, spec: ChainSpec, rows: tuple[str, ...]) -> None:
    keep = [SE2.rows.index(r) for r in rows]
    drop = [i for i in range(3) if i not in keep]
    s = np.random.default_rng(0).uniform(-1.0, 1.0, (16, full.n))
    ((loc, cpl, _),) = full.inertia_blocks(s, spec.params())
    A = np.linalg.solve(loc, cpl)
    scale = max(float(np.abs(A).max()), 1e-300)
    coupling = float(np.abs(loc[:, keep][:, :, drop]).max()) / float(np.abs(loc).max())
    worst = float(np.abs(A[:, drop]).max())
    if worst > 1e-10 * scale or coupling > 1e-10:
        raise ValueError(f"frame.rows {list(rows)} keeps only a translation, which is exact only "
                         f"for a body symmetric about that axis at every shape; this chain in "
                         f"frame {full.name} is not (its connection has rows "
                         f"{[SE2.rows[i] for i in drop]} up to {worst:.3g}); use rows = "
                         f"['x', 'y', 'beta']")
