"""Publication figures. Every function draws on a Matplotlib axes and returns it.

Shape-space axes are labelled with the model's symbols (``theta_1, theta_2`` for the flapper,
``alpha_1, alpha_2`` for ``chain3``), in radians.
"""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from geoflap.admissible.region import Polygon, diamond
from geoflap.geometry.local_connection import curvature
from geoflap.io import atomic_write
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Model, get_model

_TEX = {"theta1": r"$\theta_1$", "theta2": r"$\theta_2$", "alpha1": r"$\alpha_1$",
        "alpha2": r"$\alpha_2$"}
#: Resolution of the written raster figures (dots per inch).
FIGURE_DPI = 200


def shape_labels(model: Model) -> tuple[str, str]:
    return tuple(_TEX.get(n, n) + " (rad)" for n in model.shape_names)  # type: ignore[return-value]


def curvature_map(
    model: str | Model,
    params: LinkParams = PAPER,
    frame: str | None = None,
    row: str | None = None,
    polygon: Polygon | None = None,
    n: int = 301,
    ax: plt.Axes | None = None,
) -> plt.Axes:
    """Colour map of the displacement density ``F = -DA`` (row ``row`` of the frame).

    The map spans the polygon's bounding box (at least ``[-pi, pi]^2``); shapes outside the
    admissible polygon are shaded grey.
    """
    m = get_model(model)
    fr = m.frame(frame if frame is not None else m.forward[0])
    row = row if row is not None else (m.forward[1] if fr.name == m.forward[0] else fr.rows[0])
    if row not in fr.rows:
        raise ValueError(f"row {row!r} is not a row of frame {fr.name!r}; choose from {fr.rows}")
    poly = polygon if polygon is not None else diamond()
    if n < 11:
        raise ValueError(f"n (grid points per axis) must be >= 11, got {n}")
    lo = np.minimum(poly.vertices.min(axis=0), -np.pi)
    hi = np.maximum(poly.vertices.max(axis=0), np.pi)
    t1 = np.linspace(lo[0], hi[0], n)
    t2 = np.linspace(lo[1], hi[1], n)
    grid = np.stack(np.meshgrid(t1, t2, indexing="xy"), axis=-1)
    F = curvature(m, grid, params, fr)[..., fr.rows.index(row)]
    inside = poly.contains(grid, tol=1e-12)
    if ax is None:
        _, ax = plt.subplots(figsize=(5.6, 4.8), constrained_layout=True)
    vmax = float(np.abs(F[inside]).max())
    mesh = ax.pcolormesh(t1, t2, F, cmap="RdBu_r", vmin=-vmax, vmax=vmax, shading="auto",
                         rasterized=True)
    ax.contour(t1, t2, F, levels=[0.0], colors="k", linewidths=0.6)
    shade = np.where(inside, np.nan, 1.0)
    ax.pcolormesh(t1, t2, shade, cmap="Greys", vmin=0, vmax=1.6, alpha=0.75, shading="auto",
                  rasterized=True)
    verts = np.vstack([poly.vertices, poly.vertices[:1]])
    ax.plot(verts[:, 0], verts[:, 1], "k-", lw=1.0)
    cb = ax.figure.colorbar(mesh, ax=ax)
    label = "F" if fr.group.commutative else f"F_{{{row}}}"
    cb.set_label(rf"${label} = -D\!A$ (per rad$^2$)" if not fr.group.commutative
                 else r"$F = -dA$")
    xl, yl = shape_labels(m)
    ax.set_xlabel(xl)
    ax.set_ylabel(yl)
    ax.set_aspect("equal")
    ax.set_title(f"{m.name}, frame {fr.name}: curvature ({row})", fontsize=11)
    return ax


def save_figure(fig: plt.Figure, path: str | Path, pdf: bool = False) -> list[Path]:
    """Write ``fig`` (at :data:`FIGURE_DPI`) through :func:`geoflap.io.atomic_write`; also a
    PDF beside it when ``pdf``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    targets = [path] + ([path.with_suffix(".pdf")] if pdf and path.suffix != ".pdf" else [])
    for target in targets:
        buf = io.BytesIO()
        fig.savefig(buf, format=target.suffix.lstrip("."), dpi=FIGURE_DPI)
        atomic_write(target, buf.getvalue())
    return targets
