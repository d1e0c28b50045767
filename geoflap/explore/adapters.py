"""The explorer's only door into geoflap: small functions over the public API.

Every number, map and motion the explorer shows comes through this module, so a changed
signature elsewhere in geoflap is one fix here. Nothing in it knows about Panel or Bokeh.

Notation: a *stroke* is ``N`` periodic samples ``theta(k T/N)`` (N, 2) and means their
trigonometric interpolant; the explorer's editable stroke is ``K`` *control points* at the
times ``k T/K``, whose interpolant is evaluated at :data:`LIVE_SAMPLES` samples (exactly the
same loop: resampling a trigonometric interpolant upwards does not change it).
"""

from __future__ import annotations

import io
import math
import os
import tempfile
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from geoflap.admissible.region import Polygon, collision_free, diamond, parse_polygon
from geoflap.analysis.smallstroke import small_stroke_limit
from geoflap.dynamics import energy_cost, holonomy, torque_effort
from geoflap.dynamics.efficiency import DEGENERATE_RTOL, evaluate
from geoflap.geometry import se2
from geoflap.geometry.local_connection import curvature
from geoflap.model.params import PAPER, LinkParams
from geoflap.model.registry import Frame, Model, get_model
from geoflap.optimize import Options, Problem, optimize_stroke
from geoflap.plot.figures import displacement_curve, lab_motion, tip_paths
from geoflap.stroke import Stroke

#: Samples of the live stroke (the interpolant of the control points), as in the issue.
LIVE_SAMPLES = 256
#: Stroke file types the explorer reads and writes.
STROKE_SUFFIXES = (".csv", ".json")
#: Largest upload accepted (bytes): a 256-sample CSV is about 15 kB.
MAX_UPLOAD_BYTES = 5_000_000


@dataclass(frozen=True)
class Setting:
    """What the explorer looks at: a model, a frame of it, the link parameters, a polygon."""

    model: Model
    frame: Frame
    params: LinkParams
    polygon: Polygon
    polygon_text: str

    @property
    def forward_axis(self) -> int:
        """Lab axis (0 = x, 1 = y) of the model's forward direction."""
        fr, row = self.model.forward_frame()
        return ("x", "y").index(fr.rows[row])


def setting(model: str | Model = "flapper4", frame: str | None = None,
            params: LinkParams = PAPER, polygon: str = "diamond") -> Setting:
    """Resolve names into a :class:`Setting`; ``ValueError`` names a bad model, frame or
    polygon (``polygon``: ``diamond``, ``thin``, ``box:...``, ``vertices:...``)."""
    m = get_model(model)
    fr = m.frame(frame if frame is not None else m.forward[0])
    return Setting(m, fr, params, parse_polygon(polygon), polygon)


def shape_names(s: Setting) -> tuple[str, str]:
    return s.model.shape_names


def map_box(s: Setting) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corners of the shape-space map: the polygon's box, at least
    ``[-pi, pi]^2``."""
    lo = np.minimum(s.polygon.vertices.min(axis=0), -math.pi)
    hi = np.maximum(s.polygon.vertices.max(axis=0), math.pi)
    return lo, hi


def grid(s: Setting, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``t1`` (n,), ``t2`` (n,) and the shapes (n, n, 2) indexed ``[i2, i1]``."""
    lo, hi = map_box(s)
    t1, t2 = np.linspace(lo[0], hi[0], n), np.linspace(lo[1], hi[1], n)
    return t1, t2, np.stack(np.meshgrid(t1, t2, indexing="xy"), axis=-1)


def curvature_layer(s: Setting, row: str, n: int = 161) -> np.ndarray:
    """``F = -DA`` of ``row`` of the setting's frame on the map grid (n, n) ``[i2, i1]``."""
    if row not in s.frame.rows:
        raise ValueError(f"row {row!r} is not a row of frame {s.frame.name!r}; choose one of "
                         f"{', '.join(s.frame.rows)}")
    _, _, th = grid(s, n)
    return curvature(s.model, th, s.params, s.frame)[..., s.frame.rows.index(row)]


def small_stroke_layer(s: Setting, n: int = 161, period: float = 1.0) -> np.ndarray:
    """``log10 delta_0`` (the least ``W/|D|`` of vanishing strokes) on the map grid; NaN
    where the curvature vanishes."""
    _, _, th = grid(s, n)
    with np.errstate(divide="ignore", invalid="ignore"):
        v = np.log10(small_stroke_limit(s.model, th, s.params, period))
    return np.where(np.isfinite(v), v, np.nan)


def inside_layer(s: Setting, n: int = 161) -> np.ndarray:
    """Bool (n, n): inside the admissible polygon."""
    _, _, th = grid(s, n)
    return s.polygon.contains(th, tol=1e-12)


def collision_layer(s: Setting, n: int = 161) -> np.ndarray:
    """Bool (n, n): no two links overlap (the exact collision-free set)."""
    _, _, th = grid(s, n)
    return collision_free(s.model, s.params, th)


def polygon_outline(s: Setting) -> np.ndarray:
    """The polygon's vertices, closed (V+1, 2)."""
    v = np.asarray(s.polygon.vertices, dtype=float)
    return np.vstack([v, v[:1]])


# ---------------------------------------------------------------------------- strokes
def stroke_from_controls(controls: np.ndarray, period: float = 1.0,
                         n: int = LIVE_SAMPLES) -> Stroke:
    """The trigonometric interpolant of ``K`` control points at ``k T/K``, as ``n`` samples.

    ``ValueError`` when a point is not finite or there are too few of them.
    """
    pts = np.asarray(controls, dtype=float)
    base = Stroke(pts, period)
    return base if base.n == n else base.resampled(max(n, base.n))


def controls_from_stroke(stroke: Stroke, k: int) -> np.ndarray:
    """``k`` control points on the stroke's interpolant at the times ``j T/k`` (k, 2)."""
    return np.asarray(stroke.evaluate(np.arange(k) * (stroke.period / k)), dtype=float)


def ellipse_controls(centre: Sequence[float], radii: Sequence[float], tilt: float, k: int,
                     period: float = 1.0) -> np.ndarray:
    """Control points of ``centre + R(tilt) (r1 cos, r2 sin)`` (its samples at ``j T/k``)."""
    return np.array(Stroke.ellipse(np.asarray(centre, float), np.asarray(radii, float),
                                   float(tilt), n=k, period=period).samples)


def signed_area(stroke: Stroke) -> float:
    """Signed area of the loop (> 0 counter-clockwise in the shape plane)."""
    return float(stroke.area())


def load_stroke_bytes(filename: str, data: bytes) -> Stroke:
    """A stroke from an uploaded file's name and bytes; ``ValueError`` with a message for
    the page (bad type, size, encoding or content) and never anything else."""
    name = os.path.basename(str(filename or ""))
    suffix = Path(name).suffix.lower()
    if suffix not in STROKE_SUFFIXES:
        raise ValueError(f"{name or 'the file'}: unknown stroke file type {suffix or '(none)'!r};"
                         f" upload a {' or '.join(STROKE_SUFFIXES)} file with columns theta1, "
                         f"theta2 (and optionally t)")
    if len(data) > MAX_UPLOAD_BYTES:
        raise ValueError(f"{name}: {len(data)} bytes is larger than the {MAX_UPLOAD_BYTES} "
                         f"bytes a stroke file may have")
    try:
        data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise ValueError(f"{name}: not a UTF-8 text file ({err.reason} at byte "
                         f"{err.start})") from None
    with tempfile.TemporaryDirectory(prefix="geoflap-upload-") as tmp:
        path = Path(tmp) / f"upload{suffix}"
        path.write_bytes(data)
        try:
            stroke = Stroke.load(path)
        except (ValueError, TypeError, OverflowError, IndexError, KeyError) as err:
            raise ValueError(str(err).replace(str(path), name)) from None
    return stroke


def stroke_file_bytes(stroke: Stroke, suffix: str = ".csv") -> bytes:
    """The stroke as the bytes of a ``.csv`` or ``.json`` stroke file (:meth:`Stroke.save`)."""
    with tempfile.TemporaryDirectory(prefix="geoflap-export-") as tmp:
        path = Path(tmp) / f"stroke{suffix}"
        stroke.save(path)
        return path.read_bytes()


def strokes_zip(strokes: Sequence[tuple[str, Stroke]], suffix: str = ".json") -> bytes:
    """A zip archive of named strokes (one stroke file each)."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, stroke in strokes:
            zf.writestr(f"{name}{suffix}", stroke_file_bytes(stroke, suffix))
    return buf.getvalue()


# ---------------------------------------------------------------------------- numbers
@dataclass(frozen=True)
class Numbers:
    """The live numbers of one stroke.

    ``D`` net displacement (model's forward direction), ``net`` the net motion ``(x, y,
    beta)`` of the setting's frame (SE(2) frames; ``None`` in an abelian frame, where it is
    ``D`` along the axis), ``W`` torque effort and ``E`` energy at the period ``T``,
    ``delta = W/|D|`` (``inf`` when degenerate), ``speed`` the speed objective ``U^3 W_1 /
    D^4`` at ``U = 1`` (``W_1`` at period 1), ``violation`` the largest distance outside
    the polygon (rad, 0 inside), ``margin`` the least distance inside (rad, < 0 outside),
    ``collision_free`` no two links overlap along the stroke.
    """

    D: float
    net: tuple[float, float, float] | None
    W: float
    E: float
    delta: float
    speed: float
    rotation: float
    admissible: bool
    violation: float
    margin: float
    collision_free: bool
    degenerate: bool
    area: float
    period: float
    samples: int

    def as_row(self) -> dict[str, float | bool | int]:
        """Plain numbers for a history row."""
        row: dict[str, float | bool | int] = {
            "D": self.D, "W": self.W, "E": self.E, "delta": self.delta, "speed": self.speed}
        if self.net is not None:
            row.update(x=self.net[0], y=self.net[1], beta=self.net[2])
        row.update(admissible=self.admissible, violation=self.violation,
                   collision_free=self.collision_free, period=self.period)
        return row


#: Magnus steps of the live SE(2) holonomy (on the control points: the same interpolant).
#: Its error against :func:`holonomy`'s default ``max(4 N, 512)`` steps on 256 samples was
#: ``6.5e-10`` on a ``chain3`` ellipse of radii ``(1.2, 0.7)``, at a quarter of the time.
LIVE_HOLONOMY_STEPS = 256


def _net_motion(s: Setting, frame: Frame, coarse: Stroke) -> tuple[float, float, float]:
    g = holonomy(s.model, coarse.samples, s.params, frame, steps=LIVE_HOLONOMY_STEPS).g
    return float(g[0]), float(g[1]), float(g[2])


def live_numbers(s: Setting, stroke: Stroke) -> Numbers:
    """Every live number of ``stroke`` (its interpolant), fast enough for every edit.

    Costs ``W``, ``E`` on :data:`LIVE_SAMPLES` samples of the interpolant. Models with an
    abelian forward frame (the flapper) take ``D`` from :func:`evaluate` (its exact abelian
    fast path); the others from the forward frame's SE(2) holonomy with
    :data:`LIVE_HOLONOMY_STEPS` steps on the stroke's own samples (``evaluate`` integrates
    the same interpolant with more steps: its ``D`` agrees to about ``1e-9``).
    """
    fine = stroke if stroke.n >= LIVE_SAMPLES else stroke.resampled(LIVE_SAMPLES)
    fr_fwd, row = s.model.forward_frame()
    if fr_fwd.abelian:
        e = evaluate(s.model, fine.samples, fine.period, s.params, s.polygon, rotation=False)
        D, W, E = float(e.D), float(e.W), float(e.E)
        violation, admissible = float(e.max_violation), bool(e.admissible)
        fwd_net = None
    else:
        fwd_net = _net_motion(s, fr_fwd, stroke)
        D = fwd_net[("x", "y", "beta").index(fr_fwd.rows[row])]
        W = float(torque_effort(s.model, fine.samples, fine.period, s.params))
        E = float(energy_cost(s.model, fine.samples, fine.period, s.params))
        violation = float(np.max(s.polygon.violation(fine.samples)))
        admissible = violation <= 1e-12
    net = None
    if not s.frame.abelian:
        net = fwd_net if s.frame.name == fr_fwd.name and fwd_net is not None else \
            _net_motion(s, s.frame, stroke)
    extent = float(np.ptp(fine.samples, axis=0).max())
    degenerate = abs(D) <= DEGENERATE_RTOL * max(extent, 1e-300) ** 2
    problem = Problem(model=s.model, params=s.params, objective="speed", polygon=s.polygon)
    speed = math.inf if degenerate else problem.value(W * fine.period**3, D)
    free = bool(np.all(collision_free(s.model, s.params, fine.samples)))
    margin = float(np.min(s.polygon.margin(fine.samples)))
    rotation = net[2] if net is not None else 0.0
    return Numbers(D=D, net=net, W=W, E=E, delta=math.inf if degenerate else W / abs(D),
                   speed=float(speed), rotation=rotation, admissible=admissible,
                   violation=violation, margin=margin, collision_free=free,
                   degenerate=degenerate, area=signed_area(stroke), period=stroke.period,
                   samples=fine.n)


# ---------------------------------------------------------------------------- the swimmer
@dataclass(frozen=True)
class Swim:
    """The body over ``strokes`` strokes in the lab frame, ``steps`` frames per stroke.

    ``times`` (F,) with ``F = strokes*steps + 1``; ``shapes`` (F, 2); ``links`` (F, n, 3)
    lab poses ``(x, y, beta)``; ``point`` (F, 2) the tracked point (flapper: middle joint);
    ``trace`` (M, 2) the tracked point finely; ``forward`` (M,) its forward displacement
    at ``trace_times`` (M,); ``tip_times`` (P,), ``tips`` (P, 2, 2) the outer tips in the
    body frame over one stroke (Fig. 6a).
    """

    times: np.ndarray
    shapes: np.ndarray
    links: np.ndarray
    point: np.ndarray
    trace: np.ndarray
    trace_times: np.ndarray
    forward: np.ndarray
    tip_times: np.ndarray
    tips: np.ndarray
    a: float
    b: float


def _power(g: np.ndarray, j: int) -> np.ndarray:
    out = np.zeros(3)
    for _ in range(j):
        out = se2.compose(out, g)
    return out


def swim(s: Setting, stroke: Stroke, strokes: int = 2, steps: int = 48) -> Swim:
    """Lab-frame motion over ``strokes`` periods (:func:`lab_motion` of one stroke, then
    carried on by the net motion per stroke ``g(T)``: ``g(t + jT) = g(T)^j g(t)``), the
    forward displacement of the tracked point (Fig. 6b) and the tip paths (Fig. 6a)."""
    motion = lab_motion(s.model, stroke, s.params, steps)
    g_end = motion.g[-1]
    per = motion.trace.shape[0] - 1
    links, points, traces = [motion.links], [motion.point], [motion.trace]
    for j in range(1, strokes):
        gj = _power(g_end, j)
        links.append(se2.compose(gj, motion.links[1:]))
        points.append(se2.act(gj, motion.point[1:]))
        traces.append(se2.act(gj, motion.trace[1:]))
    times = np.arange(strokes * steps + 1) * (stroke.period / steps)
    trace = np.concatenate(traces)
    ax = s.forward_axis
    tip_t, tips = tip_paths(s.model, stroke, s.params)
    return Swim(times=times, shapes=stroke.evaluate(np.mod(times, stroke.period)),
                links=np.concatenate(links), point=np.concatenate(points), trace=trace,
                trace_times=np.arange(trace.shape[0]) * (stroke.period / per),
                forward=trace[:, ax] - trace[0, ax], tip_times=tip_t, tips=tips,
                a=s.params.a, b=s.params.b)


def displacement_one_stroke(s: Setting, stroke: Stroke) -> tuple[np.ndarray, np.ndarray]:
    """``t/T`` and the forward displacement over one stroke (:func:`displacement_curve`)."""
    return displacement_curve(s.model, stroke, s.params)


# ---------------------------------------------------------------------------- optimiser
OBJECTIVES = ("speed", "paper")
COSTS = ("torque", "energy")


def optimise_chunk(model: str, params: LinkParams, polygon_text: str, objective: str,
                   cost: str, samples: np.ndarray, max_iter: int) -> dict:
    """Run the optimiser for at most ``max_iter`` SCP iterations from ``samples`` (N, 2).

    Returns plain data: ``samples``, ``status`` (name), ``message``, ``value``,
    ``iterations``, ``D``.
    """
    problem = Problem(model=model, params=params, objective=objective, cost=cost,
                      polygon=parse_polygon(polygon_text) if polygon_text else diamond())
    r = optimize_stroke(problem, Stroke(np.asarray(samples, dtype=float)),
                        options=Options(max_iter=max_iter))
    return {"samples": np.array(r.stroke.samples), "status": r.status.name,
            "message": r.status.value, "value": float(r.value), "iterations": int(r.iterations),
            "D": float(r.D)}
