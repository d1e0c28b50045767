"""Regions of shape space for optimal coordinates (boxes, convex polygons) and their quadrature.

* :class:`Box`: ``lo_k <= q_k <= hi_k`` in ``n >= 1`` dimensions; tensor Gauss-Legendre.
* :class:`ConvexPolygon`: a convex polygon in the plane (vertices counter-clockwise or
  clockwise); a fan of triangles from the first vertex, each with a collapsed (Duffy)
  Gauss-Legendre rule.

:meth:`quadrature` returns points ``(P, n)`` and weights ``(P,)`` integrating polynomials of
degree ``<= 2 m - 1`` per variable (box) or total degree ``<= 2 m - 2`` (polygon) exactly,
``m`` the points per axis. Regions are frozen and hashable (so results can be cached per
region).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def _gauss01(m: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(m)
    return 0.5 * (x + 1.0), 0.5 * w


@dataclass(frozen=True)
class Box:
    """The box ``lo[k] <= q_k <= hi[k]`` (radians)."""

    lo: tuple[float, ...]
    hi: tuple[float, ...]

    def __post_init__(self) -> None:
        lo = tuple(float(v) for v in self.lo)
        hi = tuple(float(v) for v in self.hi)
        if len(lo) != len(hi) or len(lo) < 1:
            raise ValueError(f"lo and hi must have the same length >= 1, got {lo} and {hi}")
        if not all(np.isfinite(lo + hi)) or not all(a < b for a, b in zip(lo, hi, strict=True)):
            raise ValueError(f"a box needs finite lo < hi in every variable, got lo={lo}, "
                             f"hi={hi}")
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)

    @classmethod
    def square(cls, half_width: float, n: int = 2) -> Box:
        """``[-w, w]^n``."""
        return cls((-half_width,) * n, (half_width,) * n)

    @property
    def dim(self) -> int:
        return len(self.lo)

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The bounding box ``(lo, hi)``."""
        return np.array(self.lo), np.array(self.hi)

    @property
    def centroid(self) -> np.ndarray:
        return 0.5 * (np.array(self.lo) + np.array(self.hi))

    def contains(self, q: np.ndarray, tol: float = 1e-12) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        lo, hi = self.bounds
        pad = tol * np.maximum(1.0, hi - lo)
        return np.all((q >= lo - pad) & (q <= hi + pad), axis=-1)

    def quadrature(self, m: int) -> tuple[np.ndarray, np.ndarray]:
        u, w = _gauss01(m)
        lo, hi = self.bounds
        axes = [lo[k] + (hi[k] - lo[k]) * u for k in range(self.dim)]
        pts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, self.dim)
        wts = np.ones(1)
        for k in range(self.dim):
            wts = np.multiply.outer(wts, w * (hi[k] - lo[k]))
        return pts, wts.reshape(-1)

    def describe(self) -> str:
        return "box " + " x ".join(f"[{a:g}, {b:g}]" for a, b in zip(self.lo, self.hi,
                                                                      strict=True))


@dataclass(frozen=True)
class ConvexPolygon:
    """A convex polygon of the plane given by its vertices ``((q1, q2), ...)``."""

    vertices: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        v = np.asarray(self.vertices, dtype=float)
        if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 3 or not np.all(np.isfinite(v)):
            raise ValueError(f"a polygon needs >= 3 finite vertices (q1, q2), got "
                             f"{self.vertices!r}")
        e = np.roll(v, -1, axis=0) - v
        cross = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
        scale = float(np.max(np.abs(v))) ** 2 + 1e-300
        if not (np.all(cross > 1e-12 * scale) or np.all(cross < -1e-12 * scale)):
            raise ValueError("the polygon must be convex with no repeated or collinear "
                             f"vertices, got {v.tolist()}")
        if cross[0] < 0:
            v = v[::-1]
        object.__setattr__(self, "vertices", tuple((float(a), float(b)) for a, b in v))

    @property
    def dim(self) -> int:
        return 2

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        v = np.asarray(self.vertices)
        return v.min(axis=0), v.max(axis=0)

    @property
    def centroid(self) -> np.ndarray:
        pts, w = self.quadrature(2)
        return (pts * w[:, None]).sum(axis=0) / w.sum()

    def contains(self, q: np.ndarray, tol: float = 1e-12) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        v = np.asarray(self.vertices)
        e = np.roll(v, -1, axis=0) - v
        rel = q[..., None, :] - v
        side = e[:, 0] * rel[..., 1] - e[:, 1] * rel[..., 0]
        scale = np.linalg.norm(e, axis=1) * max(1.0, float(np.max(np.abs(v))))
        return np.all(side >= -tol * scale, axis=-1)

    def quadrature(self, m: int) -> tuple[np.ndarray, np.ndarray]:
        v = np.asarray(self.vertices)
        u, w = _gauss01(m)
        uu, ww = np.meshgrid(u, u, indexing="ij")
        wu = np.outer(w, w) * uu  # Duffy Jacobian u
        pts, wts = [], []
        for k in range(1, len(v) - 1):
            a, b, c = v[0], v[k], v[k + 1]
            area2 = abs((b - a)[0] * (c - a)[1] - (b - a)[1] * (c - a)[0])
            p = a + uu[..., None] * (b - a) + (uu * ww)[..., None] * (c - b)
            pts.append(p.reshape(-1, 2))
            wts.append((wu * area2).reshape(-1))
        return np.concatenate(pts), np.concatenate(wts)

    def describe(self) -> str:
        return "polygon " + ", ".join(f"({a:g}, {b:g})" for a, b in self.vertices)


Region = Box | ConvexPolygon
