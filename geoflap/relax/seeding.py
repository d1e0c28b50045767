"""Seeds for the stroke optimiser: the boundaries of the relaxation's optimal regions
(:mod:`geoflap.relax.program`) as smooth, admissible, constant-speed strokes.

A region ``{u > level}`` of an optimal P1 function ``u`` is bounded by closed polylines
(:func:`geoflap.relax.levelset.level_loops`, counter-clockwise, so ``D = integral_E F`` has the sign
of the region's direction; ``stroke.reversed()`` of a ``-1`` seed swims forwards). The
component with the largest ``direction * D`` is resampled at constant Euclidean speed and
low-passed to ``K`` Fourier modes with Lanczos factors ``sinc(m / (K + 1))`` (by default the
fewest ``K`` keeping ``D`` within ``rtol`` of the polyline's and ``L <= (1 + rtol)`` times its
length), shrunk by a homothety towards its centroid until every sample lies in ``P``, and
re-timed at constant speed: metric speed when the field has a model and its metric, so ``E =
L^2 / T``, the case of equality in the bound of :mod:`geoflap.relax.bound`.
"""

from __future__ import annotations

import math
import numbers
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from geoflap.admissible.region import Polygon
from geoflap.geometry import continuous
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Model
from geoflap.relax.field import (
    METRICS,
    Field,
    polyline_displacement,
    polyline_length,
    stroke_displacement,
    stroke_length,
)
from geoflap.relax.mesh import polygon_area, polygon_centroid
from geoflap.relax.program import DIRECTIONS, Frontier, Region, relax
from geoflap.stroke.stroke import Stroke
from geoflap.validate import check_int

__all__ = ["Seed", "extract_seed", "seeds"]

_HARMONICS = (4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 192, 256)


@dataclass(frozen=True)
class Seed:
    """A region's boundary as a smooth, admissible, constant-speed stroke.

    ``D_region``: ``integral F`` over the region's chosen component; ``D`` and ``length``: the
    stroke's own (``length`` in the field's metric); ``shrink``: the homothety factor towards
    the region's centroid that made it admissible (1 = none); ``harmonics``: Fourier modes kept;
    ``timing``: ``'metric'`` or ``'euclidean'`` constant speed, held to the relative
    ``speed_spread`` (max - min over mean) at the samples.
    """

    stroke: Stroke
    mu: float
    direction: int
    D_region: float
    D: float
    length: float
    shrink: float
    harmonics: int
    timing: str
    speed_spread: float


def _smooth(loop: np.ndarray, harmonics: int, n: int) -> np.ndarray:
    """The loop resampled at constant Euclidean speed, low-passed to ``harmonics`` Fourier
    modes (Lanczos sigma factors against ringing), at ``n`` points."""
    closed = np.vstack([loop, loop[:1]])
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(closed, axis=0), axis=1))])
    p = max(2048, 8 * loop.shape[0])
    targets = np.arange(p) * (s[-1] / p)
    fine = np.stack([np.interp(targets, s, closed[:, k]) for k in range(2)], axis=-1)
    spec = np.fft.rfft(fine, axis=0)
    m = np.arange(spec.shape[0])
    sigma = np.where(m <= harmonics, np.sinc(m / (harmonics + 1)), 0.0)
    spec = spec * sigma[:, None]
    out = np.zeros((n // 2 + 1, 2), dtype=complex)
    keep = min(out.shape[0], spec.shape[0])
    out[:keep] = spec[:keep]
    return np.fft.irfft(out, n=n, axis=0) * (n / p)


def _shrink_into(samples: np.ndarray, polygon: Polygon, centre: np.ndarray,
                 margin: float) -> tuple[np.ndarray, float]:
    """The largest homothety ``centre + s (samples - centre)``, ``s <= 1``, keeping the whole
    interpolant at least ``margin`` inside ``polygon`` (its 8x samples and the proven gap
    between them, :meth:`Polygon.curve_margin`)."""
    G, h = polygon.G, polygon.h
    fine = continuous.upsample(samples, 8 * samples.shape[0])  # homothety commutes with it
    slack = h - margin - float(Polygon.curve_margin(samples, fine.shape[0])) - G @ centre
    if np.any(slack <= 0):
        raise ValueError("the region's centroid is not inside the polygon; cannot shrink the "
                         "seed into it")
    proj = (fine - centre) @ G.T  # (8N, m)
    with np.errstate(divide="ignore"):
        limits = np.where(proj > 0, slack / np.where(proj > 0, proj, 1.0), np.inf)
    s = min(1.0, float(np.min(limits)))
    if s >= 1.0:
        return samples, 1.0
    return centre + s * (samples - centre), s


def _timing(field: Field, timing: str | None) -> str:
    if timing is None:
        return "metric" if (field.model is not None and field.metric is not None) \
            else "euclidean"
    if timing not in METRICS:
        raise ValueError(f"timing must be 'metric' or 'euclidean', got {timing!r}")
    if timing == "metric" and field.model is None:
        raise ValueError("timing='metric' needs a field built from a model (model_field); "
                         "use timing='euclidean' for a custom field")
    return timing


def extract_seed(region: Region, level: float = 0.5, n: int = 256, timing: str | None = None,
                 period: float = 1.0, harmonics: int | None = None,
                 rtol: float = 0.01) -> Seed | None:
    """The boundary of ``{u > level}`` as a closed admissible stroke (``None`` if empty).

    The component with the largest ``direction * D`` is taken (counter-clockwise, so ``D``
    has the sign of the direction), resampled at constant Euclidean speed and low-passed
    (Lanczos-smoothed Fourier truncation) to ``harmonics`` modes. By default it is smoothed
    only as much as needed: the fewest modes (4, 6, 8, 12, ...) whose loop keeps ``D`` within
    ``rtol`` of the polyline's and its length below ``1 + rtol`` times the polyline's. If a
    sample leaves the polygon the loop is shrunk towards the region's centroid (just enough),
    then re-timed at constant speed: ``timing='metric'`` (default when the field has a model
    and its metric) via :meth:`Stroke.retimed`, else constant Euclidean speed.
    """
    field, mesh = region.field, region.mesh
    n = check_int(n, "n", 16)
    timing = _timing(field, timing)
    if not (isinstance(rtol, numbers.Real) and rtol > 0):
        raise ValueError(f"rtol must be a number > 0, got {rtol!r}")
    loops = [lp for lp in region.loops(level) if polygon_area(lp) > 0]
    if not loops:
        return None
    disp = [polyline_displacement(field, lp) for lp in loops]
    best = int(np.argmax([region.direction * d for d in disp]))
    loop, d_region = loops[best], disp[best]
    l_region = polyline_length(field, loop)
    centre = polygon_centroid(loop)
    if not mesh.polygon.contains(centre):
        centre = mesh.polygon.vertices.mean(axis=0)
    margin = 1e-9 * mesh.h

    def candidate(k: int) -> tuple[np.ndarray, float]:
        m = n
        while m < 4 * k:
            m *= 2
        return _shrink_into(_smooth(loop, k, m), mesh.polygon, centre, margin)

    if harmonics is None:
        for k in _HARMONICS:
            samples, shrink = candidate(k)
            trial = Stroke(samples, period)
            ok_d = abs(stroke_displacement(field, trial.samples) - d_region) <= rtol * abs(
                d_region)
            if ok_d and stroke_length(field, trial) <= (1 + rtol) * l_region:
                break
        harmonics = k
    else:
        samples, shrink = candidate(check_int(harmonics, "harmonics", 1))
    stroke = Stroke(samples, period)
    # D is a property of the path (reparametrisation invariant), so the loop before retiming
    # has the D of the retimed one (to the retiming's interpolation error); it has 16-32x
    # fewer samples, which matters for SE(2) models, whose D is a holonomy integral
    d_loop = stroke_displacement(field, stroke.samples)
    count = 1 << min(13, max(10, math.ceil(math.log2(64 * harmonics))))  # 64 per mode
    with warnings.catch_warnings():
        # the retimed loop has more harmonics than K; 64 samples per mode resolve its speed to
        # ~1e-4 or better (reported as Seed.speed_spread) without retimed()'s long search
        warnings.simplefilter("ignore", RuntimeWarning)
        if timing == "metric":
            stroke = stroke.retimed("metric", field.model, field.params, n=count)
        else:
            stroke = stroke.retimed("euclidean", n=count)
    moved, s2 = _shrink_into(stroke.samples, mesh.polygon, centre, margin)
    if s2 < 1.0:
        stroke, shrink = Stroke(moved, period), shrink * s2
        d_loop = stroke_displacement(field, stroke.samples)  # another loop: its own D
    if timing == "metric":
        speed = stroke.speed("metric", field.model, field.params)
    else:
        speed = stroke.speed("euclidean")
    spread = float((speed.max() - speed.min()) / speed.mean())
    return Seed(stroke, region.mu, region.direction, d_region, d_loop,
                stroke_length(field, stroke),
                shrink, harmonics, timing, spread)


def seeds(source: str | Model | Field | Frontier = "flapper4", polygon: Polygon | None = None,
          grid: int = 49, metric: str | None = None, mus: int | Sequence[float] = 8,
          params: LinkParams = PAPER, directions: Sequence[int] = DIRECTIONS,
          n: int = 256, timing: str | None = None, period: float = 1.0,
          refine: int = 4) -> list[Stroke]:
    """Global seeds for the stroke optimiser: the boundaries of the frontier's optimal regions
    (all directions, every ``mu``, the best-``D/L`` region included) as admissible
    constant-speed strokes; a ``-1`` seed has ``D < 0`` (reverse it to swim forwards). Pass a
    :class:`~geoflap.relax.program.Frontier` to reuse one already computed."""
    front = source if isinstance(source, Frontier) else relax(
        source, polygon, grid, metric, mus, params, directions, refine=refine)
    out = []
    for region in front.regions:
        seed = extract_seed(region, n=n, timing=timing, period=period)
        if seed is not None:
            out.append(seed.stroke)
    return out

