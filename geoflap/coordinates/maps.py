"""Publication figures of the coordinate tools: curvature and connection maps in any frame,
the frame change, the metric stretch with strokes, and estimate errors against stroke size.

Units (the paper's: lengths in ``a``, angles in rad): the connection's rows ``x, y`` are
lengths per rad, ``beta`` is rad per rad; the curvatures ``-dA`` and ``-DA`` are per rad^2
(``x, y`` in ``a``/rad^2, ``beta`` in 1/rad). Every function draws on a new figure and
returns it; matplotlib is imported inside (the CLI stays fast).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from geoflap.coordinates.domain import Box, ConvexPolygon, Region
from geoflap.coordinates.frame_change import BodyFrame, ChangedFrame, curvature
from geoflap.coordinates.stretch import Stretch
from geoflap.io import atomic_write

ROW_LABELS = {"x": r"$x$", "y": r"$y$", "beta": r"$\beta$"}
_CURV_UNITS = {"x": r"$a$/rad$^2$", "y": r"$a$/rad$^2$", "beta": r"rad$^{-1}$"}
_CONN_UNITS = {"x": r"$a$/rad", "y": r"$a$/rad", "beta": "rad/rad"}
ROWS = ("x", "y", "beta")


def _grid(region: Region, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    lo, hi = region.bounds
    t1, t2 = np.linspace(lo[0], hi[0], n), np.linspace(lo[1], hi[1], n)
    q = np.stack(np.meshgrid(t1, t2, indexing="xy"), axis=-1)
    return t1, t2, q, region.contains(q)


def _outline(ax, region: Region, admissible: ConvexPolygon | None = None) -> None:
    if isinstance(region, Box):
        lo, hi = region.bounds
        v = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
    else:
        v = np.asarray(region.vertices)
    v = np.vstack([v, v[:1]])
    ax.plot(v[:, 0], v[:, 1], "k-", lw=0.8)
    if admissible is not None:
        w = np.vstack([np.asarray(admissible.vertices), np.asarray(admissible.vertices[:1])])
        ax.plot(w[:, 0], w[:, 1], "k--", lw=0.9, label="admissible")


def _labels(ax, shape_names: Sequence[str]) -> None:
    tex = {"alpha1": r"$\alpha_1$", "alpha2": r"$\alpha_2$", "theta1": r"$\theta_1$",
           "theta2": r"$\theta_2$"}
    ax.set_xlabel(tex.get(shape_names[0], shape_names[0]) + " (rad)")
    ax.set_ylabel(tex.get(shape_names[1], shape_names[1]) + " (rad)")
    ax.set_aspect("equal")


def _diverging(ax, t1, t2, Z, inside, label):
    vmax = float(np.nanmax(np.abs(np.where(inside, Z, np.nan)))) or 1.0
    mesh = ax.pcolormesh(t1, t2, np.where(inside, Z, np.nan), cmap="RdBu_r", vmin=-vmax,
                         vmax=vmax, shading="auto", rasterized=True)
    ax.contour(t1, t2, np.where(inside, Z, np.nan), levels=[0.0], colors="k",
               linewidths=0.5)
    ax.figure.colorbar(mesh, ax=ax, shrink=0.85, label=label)


def curvature_rows(
    frames: Sequence[BodyFrame],
    region: Region,
    kind: str = "total",
    n: int = 121,
    shape_names: Sequence[str] = ("alpha1", "alpha2"),
    strokes: Sequence[np.ndarray] = (),
    admissible: ConvexPolygon | None = None,
):
    """One row of panels per frame, one panel per group row ``x, y, beta``.

    ``kind="total"``: the constraint curvature ``-DA = -dA + [A_1, A_2]`` (the corrected BVI's
    density); ``kind="exterior"``: ``-dA`` alone (the BVI's density by Stokes).
    """
    import matplotlib.pyplot as plt

    from geoflap.coordinates.frame_change import exterior_derivative

    if kind not in ("total", "exterior"):
        raise ValueError(f"kind must be 'total' or 'exterior', got {kind!r}")
    t1, t2, q, inside = _grid(region, n)
    fig, axes = plt.subplots(len(frames), 3, figsize=(13, 3.9 * len(frames)),
                             constrained_layout=True, squeeze=False)
    sym = r"-DA" if kind == "total" else r"-dA"
    for fr, row_axes in zip(frames, axes, strict=True):
        Z = curvature(fr, q) if kind == "total" else -exterior_derivative(fr, q)
        for k, (ax, row) in enumerate(zip(row_axes, ROWS, strict=True)):
            _diverging(ax, t1, t2, Z[..., k], inside,
                       f"${sym}$ {ROW_LABELS[row]} ({_CURV_UNITS[row]})")
            _outline(ax, region, admissible)
            for s in strokes:
                c = np.vstack([s, s[:1]])
                ax.plot(c[:, 0], c[:, 1], "-", color="0.15", lw=1.2)
            _labels(ax, shape_names)
            ax.set_title(f"{fr.name} frame: {ROW_LABELS[row]} row", fontsize=10)
    return fig


def connection_fields(
    frames: Sequence[BodyFrame],
    region: Region,
    n: int = 17,
    shape_names: Sequence[str] = ("alpha1", "alpha2"),
):
    """The connection's rows as vector fields ``(A_r1, A_r2)`` over shape space, one row of
    panels per frame; arrow colour is the field's magnitude."""
    import matplotlib.pyplot as plt

    t1, t2, q, inside = _grid(region, n)
    fig, axes = plt.subplots(len(frames), 3, figsize=(13, 3.9 * len(frames)),
                             constrained_layout=True, squeeze=False)
    for fr, row_axes in zip(frames, axes, strict=True):
        A = fr.connection(q)
        for k, (ax, row) in enumerate(zip(row_axes, ROWS, strict=True)):
            U, V = np.where(inside, A[..., k, 0], np.nan), np.where(inside, A[..., k, 1], np.nan)
            mag = np.hypot(U, V)
            quiv = ax.quiver(q[..., 0], q[..., 1], U, V, mag, cmap="viridis", pivot="mid",
                             angles="xy")
            fig.colorbar(quiv, ax=ax, shrink=0.85,
                         label=f"$|A|$ {ROW_LABELS[row]} ({_CONN_UNITS[row]})")
            _outline(ax, region)
            _labels(ax, shape_names)
            ax.set_title(f"{fr.name} frame: {ROW_LABELS[row]} row", fontsize=10)
    return fig


def frame_change_map(frame: ChangedFrame, n: int = 121,
                     shape_names: Sequence[str] = ("alpha1", "alpha2")):
    """The frame change ``h(q) = (x_h, y_h, beta_h)``: the optimal frame in the original."""
    import matplotlib.pyplot as plt

    region = frame.change.region
    t1, t2, q, inside = _grid(region, n)
    h = frame.change.group(q)
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.9), constrained_layout=True)
    units = {"x": r"$a$", "y": r"$a$", "beta": "rad"}
    for k, (ax, row) in enumerate(zip(axes, ROWS, strict=True)):
        _diverging(ax, t1, t2, h[..., k], inside, f"{ROW_LABELS[row]}$_h$ ({units[row]})")
        _outline(ax, region)
        _labels(ax, shape_names)
        ax.set_title(f"frame change {ROW_LABELS[row]}$_h$", fontsize=10)
    return fig


def stretch_map(
    stretch: Stretch,
    frame: BodyFrame | None = None,
    row: int = 0,
    strokes: Sequence[np.ndarray] = (),
    every: int = 4,
):
    """Shape space in stretched coordinates: the mesh (every ``every``-th line), coloured by
    the constraint curvature ``-DA`` of ``row`` of ``frame`` (if given), with strokes.

    Distances in the plot approximate the reduced metric's (units ``sqrt(rho_f a^4)``); the
    title states the embedding's distortion.
    """
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.2, 5.2), constrained_layout=True)
    X, Y = stretch.x[..., 0], stretch.x[..., 1]
    if frame is not None:
        q = np.stack(np.meshgrid(*stretch.axes, indexing="ij"), axis=-1)
        Z = curvature(frame, q)[..., row]
        vmax = float(np.abs(Z).max()) or 1.0
        mesh = ax.pcolormesh(X, Y, Z, cmap="RdBu_r", vmin=-vmax, vmax=vmax, shading="gouraud",
                             rasterized=True)
        name = ROWS[row]
        fig.colorbar(mesh, ax=ax, shrink=0.85,
                     label=f"$-DA$ {ROW_LABELS[name]} ({_CURV_UNITS[name]}), {frame.name} frame")
    for i in range(0, X.shape[0], every):
        ax.plot(X[i], Y[i], "-", color="0.4", lw=0.4)
    for j in range(0, X.shape[1], every):
        ax.plot(X[:, j], Y[:, j], "-", color="0.4", lw=0.4)
    for s in strokes:
        z = stretch.map(np.vstack([s, s[:1]]))
        ax.plot(z[:, 0], z[:, 1], "k-", lw=1.5)
    d = stretch.distortion()
    ax.set_aspect("equal")
    ax.set_xlabel(r"stretched coordinate 1 ($\sqrt{\rho_f a^4}$)")
    ax.set_ylabel(r"stretched coordinate 2 ($\sqrt{\rho_f a^4}$)")
    ax.set_title(f"metric stretch: edge-length error RMS {100 * d['rms']:.2g}%, "
                 f"max {100 * d['max']:.2g}%", fontsize=10)
    return fig


def estimate_errors(sizes: np.ndarray, errors: dict[str, dict[str, np.ndarray]],
                    orders: dict[str, dict[str, float]], title: str = ""):
    """Error of each estimate against the exact net motion against the stroke's size, per
    frame (``errors[frame][estimate]`` arrays over ``sizes``), with fitted orders in the
    legend."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.6), constrained_layout=True)
    styles = {"bvi": "o", "cbvi": "s", "second_order": "^"}
    colours = ["C0", "C3", "C2", "C1"]
    for c, (frame, errs) in zip(colours, errors.items(), strict=False):
        for name, err in errs.items():
            ax.loglog(sizes, err, styles.get(name, "x") + ("-" if frame != "optimal" else "--"),
                      color=c, ms=4, lw=1,
                      label=f"{name}, {frame} (order {orders[frame][name]:.2f})")
    ax.set_xlabel("stroke radius (rad)")
    ax.set_ylabel(r"error $|\Delta (x, y)|$ ($a$)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7.5, ncol=1)
    if title:
        ax.set_title(title, fontsize=10)
    return fig


def save(fig, path: str | Path) -> list[Path]:
    """Write the figure as PNG (200 dpi) and PDF beside it (a ``.png``/``.pdf`` suffix of
    ``path`` is replaced, anything else kept),
    each through :func:`geoflap.io.atomic_write`; closes the figure."""
    import io

    import matplotlib.pyplot as plt

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    out = []
    for suffix in (".png", ".pdf"):
        buf = io.BytesIO()
        fig.savefig(buf, format=suffix[1:], dpi=200)
        stem = path.with_suffix("") if path.suffix in (".png", ".pdf") else path
        target = stem.with_name(stem.name + suffix)
        atomic_write(target, buf.getvalue())
        out.append(target)
    plt.close(fig)
    return out
