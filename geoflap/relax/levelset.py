"""Superlevel sets ``{u > level}`` of a P1 function ``u`` on a :class:`~geoflap.relax.mesh.Mesh`.

``u`` is linear on each triangle and taken as 0 outside ``P``, so ``{u > level}`` is a polygon
whose boundary crosses each edge at the linear interpolation point: :func:`superlevel_triangles`
gives it exactly as a signed sum of triangles (for area integrals), :func:`level_loops` as
closed polylines with the set on their left (marching triangles): outer boundaries
counter-clockwise, holes clockwise, boundary pieces along ``dP`` where ``u > level`` there.
"""

from __future__ import annotations

import numpy as np

from geoflap.relax.mesh import Mesh

__all__ = ["level_loops", "superlevel_triangles"]


def superlevel_triangles(mesh: Mesh, u: np.ndarray,
                         level: float) -> tuple[np.ndarray, np.ndarray]:
    """Triangles ``(k, 3, 2)`` with signs ``(k,)`` whose signed sum is ``{u > level}``: the
    triangles with two or three vertices above, minus the corner cut off below in those with
    two, plus the corner above in those with one."""
    above = u[mesh.triangles] > level
    count = above.sum(axis=1)
    whole = mesh.corners[(count == 3) | (count == 2)]
    parts = [whole]
    signs = [np.ones(whole.shape[0])]
    for k, sign in ((1, 1.0), (2, -1.0)):
        sel = np.nonzero(count == k)[0]
        if sel.size == 0:
            continue
        odd = above[sel] if k == 1 else ~above[sel]
        first = np.argmax(odd, axis=1)  # the vertex alone on its side
        idx = (first[:, None] + np.arange(3)) % 3
        tri = np.take_along_axis(mesh.triangles[sel], idx, axis=1)
        p = mesh.nodes[tri]
        uu = u[tri]
        t1 = (uu[:, 0] - level) / (uu[:, 0] - uu[:, 1])
        t2 = (uu[:, 0] - level) / (uu[:, 0] - uu[:, 2])
        x1 = p[:, 0] + t1[:, None] * (p[:, 1] - p[:, 0])
        x2 = p[:, 0] + t2[:, None] * (p[:, 2] - p[:, 0])
        parts.append(np.stack([p[:, 0], x1, x2], axis=1))
        signs.append(np.full(sel.size, sign))
    return np.concatenate(parts), np.concatenate(signs)


def _crossing(mesh: Mesh, u: np.ndarray, e: np.ndarray, level: float) -> np.ndarray:
    """Points ``(k, 2)`` where ``u = level`` on edges ``e`` (from the sorted pair: the same
    floats whichever triangle asks)."""
    a, b = mesh.edges[e, 0], mesh.edges[e, 1]
    t = (u[a] - level) / (u[a] - u[b])
    return mesh.nodes[a] + t[:, None] * (mesh.nodes[b] - mesh.nodes[a])


def level_loops(mesh: Mesh, u: np.ndarray, level: float) -> list[np.ndarray]:
    """Closed polylines ``(k, 2)`` bounding ``{u > level}`` (u = 0 outside ``P``), with the set
    on their left: outer boundaries counter-clockwise, holes clockwise (marching triangles)."""
    n = mesh.nodes.shape[0]
    above = u > level
    ab = above[mesh.triangles]
    mixed = np.nonzero(ab.any(axis=1) & ~ab.all(axis=1))[0]
    succ: dict[int, tuple[int, np.ndarray]] = {}
    if mixed.size:
        te = mesh.tri_edges[mixed]  # (k, 3) edge opposite vertex i
        ea = mesh.edges[te]  # (k, 3, 2)
        crossed = above[ea[..., 0]] != above[ea[..., 1]]
        e_cross = te[crossed].reshape(-1, 2)  # exactly two per mixed triangle
        p0 = _crossing(mesh, u, e_cross[:, 0], level)
        p1 = _crossing(mesh, u, e_cross[:, 1], level)
        grad = np.einsum("ki,kid->kd", u[mesh.triangles[mixed]], mesh.gradients[mixed])
        d = p1 - p0
        swap = (-d[:, 1] * grad[:, 0] + d[:, 0] * grad[:, 1]) < 0
        k0 = np.where(swap, e_cross[:, 1], e_cross[:, 0]) + n
        k1 = np.where(swap, e_cross[:, 0], e_cross[:, 1]) + n
        q0 = np.where(swap[:, None], p1, p0)
        for a, b, q in zip(k0.tolist(), k1.tolist(), q0, strict=True):
            succ[a] = (b, q)
    edge_index = {(int(a), int(b)): k for k, (a, b) in enumerate(mesh.edges)}
    for a, b in mesh.boundary.tolist():
        if not (above[a] or above[b]):
            continue
        key = n + edge_index[(min(a, b), max(a, b))]
        if above[a] and above[b]:
            succ[a] = (b, mesh.nodes[a])
        elif above[a]:
            succ[a] = (key, mesh.nodes[a])
        else:
            point = _crossing(mesh, u, np.array([key - n]), level)[0]
            succ[key] = (b, point)
    loops = []
    while succ:
        start, (nxt, q) = succ.popitem()
        pts = [q]
        while nxt != start:
            nxt, q = succ.pop(nxt)
            pts.append(q)
        loop = np.array(pts)
        step = np.linalg.norm(loop - np.roll(loop, 1, axis=0), axis=1)
        loop = loop[step > 1e-14 * mesh.h]
        if loop.shape[0] >= 3:
            loops.append(loop)
    return loops
