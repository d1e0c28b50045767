"""Kinematics and kinetic energy of a planar open chain of rigid ellipses (SymPy).

Notation (docs/physics.md):

* Links ``i = 1..N`` are identical-shape rigid ellipses with body-frame inertia
  ``diag(J_i, m1_i, m2_i)`` acting on the link's body velocity ``(Omega_i, v_long, v_trans)``,
  joints on the link axes at distance ``l_i`` from each centre.
* Chain convention: every link axis points from link ``i`` towards link ``i+1``; the joint
  between ``i`` and ``i+1`` sits at ``p_i + l_i e_i = p_{i+1} - l_{i+1} e_{i+1}``; the joint
  angle is ``q_i = phi_{i+1} - phi_i`` (counter-clockwise positive).
* A *model* = chain + shape map (joint angles as functions of the shape ``theta``) + body
  frame (a pose, as a function of ``theta``, whose SE(2) motion is the group variable ``g``).
* Group velocity in the body frame ``xi = g^-1 dg/dt`` has components ordered ``(x, y, beta)``.
  At ``g = e`` a link placed at ``(phi_i(theta), p_i(theta))`` in the body frame moves with
  ``Omega_i = xi_beta + dphi_i/dtheta . thetadot`` and
  ``pdot_i = (xi_x, xi_y) + xi_beta * Jrot p_i + dp_i/dtheta . thetadot``,
  ``Jrot = [[0, -1], [1, 0]]``, so the kinetic energy is the quadratic form
  ``1/2 [xi; thetadot]^T  I_full(theta)  [xi; thetadot]`` with the 5x5 (for two shape
  variables) matrix ``I_full = sum_i B_i^T diag(J_i, m1_i, m2_i) B_i``.
* Blocks: locked inertia ``I_loc = I_full[:3, :3]``, coupling ``I_cpl = I_full[:3, 3:]``,
  shape inertia ``I_shp = I_full[3:, 3:]``. An abelian sub-frame keeps only some group rows.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import sympy as sp

THETA = sp.symbols("theta1 theta2", real=True)
GROUP_ROWS = ("x", "y", "beta")


@dataclass(frozen=True)
class LinkSymbols:
    """Inertia and joint-offset symbols of one link: ``diag(J, m1, m2)`` and ``l = a + c``."""

    J: sp.Symbol
    m1: sp.Symbol
    m2: sp.Symbol
    l: sp.Symbol


def identical_links(n: int) -> tuple[LinkSymbols, ...]:
    """``n`` links sharing the symbols ``J, m1, m2, l`` (identical ellipses)."""
    J, m1, m2, l = sp.symbols("J m1 m2 l", positive=True)
    return tuple(LinkSymbols(J, m1, m2, l) for _ in range(n))


def rot(angle: sp.Expr) -> sp.Matrix:
    return sp.Matrix([[sp.cos(angle), -sp.sin(angle)], [sp.sin(angle), sp.cos(angle)]])


def unit(angle: sp.Expr) -> sp.Matrix:
    return sp.Matrix([sp.cos(angle), sp.sin(angle)])


@dataclass(frozen=True)
class Placement:
    """Orientation ``phi`` and centre ``p`` of a link in some planar frame."""

    phi: sp.Expr
    p: sp.Matrix


def chain_placements(
    links: Sequence[LinkSymbols], joint_angles: Sequence[sp.Expr], base: int
) -> list[Placement]:
    """Place every link relative to link ``base`` (0-based), which sits at the origin, angle 0.

    ``joint_angles[i]`` is ``q_{i+1} = phi_{i+2} - phi_{i+1}`` in 1-based link numbering.
    """
    n = len(links)
    if len(joint_angles) != n - 1:
        raise ValueError(f"a chain of {n} links needs {n - 1} joint angles")
    out: list[Placement | None] = [None] * n
    out[base] = Placement(sp.Integer(0), sp.Matrix([0, 0]))
    for i in range(base + 1, n):
        prev = out[i - 1]
        phi = prev.phi + joint_angles[i - 1]
        joint = prev.p + links[i - 1].l * unit(prev.phi)
        out[i] = Placement(phi, joint + links[i].l * unit(phi))
    for i in range(base - 1, -1, -1):
        nxt = out[i + 1]
        phi = nxt.phi - joint_angles[i]
        joint = nxt.p - links[i + 1].l * unit(nxt.phi)
        out[i] = Placement(phi, joint - links[i].l * unit(phi))
    return out  # type: ignore[return-value]


@dataclass(frozen=True)
class LinkFrame:
    """Body frame = centre and orientation of link ``index`` (0-based)."""

    index: int


@dataclass(frozen=True)
class JointFrame:
    """Body frame at joint ``index`` (between links ``index`` and ``index+1``, 0-based).

    Its x-axis bisects the two adjacent link axes, so for a mirror-symmetric chain the
    symmetry axis is the frame's +y axis.
    """

    index: int


def frame_pose(
    frame: LinkFrame | JointFrame, placed: list[Placement], links: Sequence[LinkSymbols]
) -> Placement:
    if isinstance(frame, LinkFrame):
        return placed[frame.index]
    i = frame.index
    joint = placed[i].p + links[i].l * unit(placed[i].phi)
    return Placement((placed[i].phi + placed[i + 1].phi) / 2, joint)


def relative_to(frame: Placement, placed: list[Placement]) -> list[Placement]:
    """Express placements in ``frame`` coordinates."""
    r = rot(-frame.phi)
    return [
        Placement(sp.expand(pl.phi - frame.phi), (r * (pl.p - frame.p)).applyfunc(sp.simplify))
        for pl in placed
    ]


@dataclass(frozen=True)
class ModelSpec:
    """A chain, a shape map and a body frame: everything the code generator needs.

    ``frames`` maps a frame name to ``(frame, rows)`` where ``rows`` are the group rows kept
    (``("x", "y", "beta")`` for the full SE(2) connection, ``("y",)`` for the abelian
    reduction of a symmetric body). ``points`` are named points of the body (given in
    base-link coordinates) whose position in each frame is emitted, e.g. the middle joint.
    """

    name: str
    description: str
    links: tuple[LinkSymbols, ...]
    joint_angles: tuple[sp.Expr, ...]
    base: int
    frames: dict[str, tuple[LinkFrame | JointFrame, tuple[str, ...]]]
    shape_names: tuple[str, str] = ("theta1", "theta2")
    points: dict[str, tuple[LinkFrame | JointFrame, sp.Matrix]] = field(default_factory=dict)
    #: (frame, row) whose net motion is the distance D a stroke travels
    forward: tuple[str, str] = ("middle", "y")
    #: mirror-symmetric body (symmetric strokes move it along a fixed axis)
    symmetric: bool = False
    #: TeX labels of the shape variables, for plots
    labels: tuple[str, str] = (r"$\theta_1$", r"$\theta_2$")


def link_placements(spec: ModelSpec, frame_name: str) -> list[Placement]:
    """Placements of every link in the named body frame, as functions of ``theta``."""
    placed = chain_placements(spec.links, spec.joint_angles, spec.base)
    frame, _ = spec.frames[frame_name]
    return relative_to(frame_pose(frame, placed, spec.links), placed)


def point_in_frame(spec: ModelSpec, frame_name: str, point: str) -> sp.Matrix:
    """Position of a named point (a joint or a link centre) in the named frame."""
    placed = chain_placements(spec.links, spec.joint_angles, spec.base)
    frame, _ = spec.frames[frame_name]
    pose = frame_pose(frame, placed, spec.links)
    where, offset = spec.points[point]
    anchor = frame_pose(where, placed, spec.links)
    world = anchor.p + rot(anchor.phi) * offset
    return (rot(-pose.phi) * (world - pose.p)).applyfunc(sp.simplify)


def velocity_map(pl: Placement) -> sp.Matrix:
    """``B_i``: link body velocity ``(Omega, v_long, v_trans)`` from ``[xi_x, xi_y, xi_beta,
    thetadot1, thetadot2]`` at ``g = e``."""
    dphi = [sp.diff(pl.phi, th) for th in THETA]
    dp = pl.p.jacobian(sp.Matrix(THETA))
    jp = sp.Matrix([-pl.p[1], pl.p[0]])
    # lab-frame (= body-frame at g = e) velocity of the centre, columns per generalized velocity
    pdot = sp.Matrix.hstack(sp.Matrix([1, 0]), sp.Matrix([0, 1]), jp, dp)
    omega = sp.Matrix([[0, 0, 1, dphi[0], dphi[1]]])
    v_body = rot(-pl.phi) * pdot
    return sp.Matrix.vstack(omega, v_body)


def full_inertia(spec: ModelSpec, frame_name: str) -> sp.Matrix:
    """``I_full(theta)`` (5x5) with ``L = 1/2 [xi; thetadot]^T I_full [xi; thetadot]``."""
    placed = link_placements(spec, frame_name)
    total = sp.zeros(5, 5)
    for link, pl in zip(spec.links, placed, strict=True):
        b = velocity_map(pl)
        total += b.T * sp.diag(link.J, link.m1, link.m2) * b
    return total.applyfunc(sp.expand)


def lagrangian(spec: ModelSpec, frame_name: str) -> sp.Expr:
    """``L = 1/2 sum_i xi_i^T diag(J, m1, m2) xi_i`` in terms of ``xi`` and ``thetadot``."""
    xi = sp.symbols("xi_x xi_y xi_beta", real=True)
    thd = sp.symbols("thetadot1 thetadot2", real=True)
    v = sp.Matrix([*xi, *thd])
    return sp.Rational(1, 2) * (v.T * full_inertia(spec, frame_name) * v)[0, 0]


def inertia_blocks(spec: ModelSpec, frame_name: str) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
    """``(I_loc, I_cpl, I_shp)`` restricted to the frame's group rows."""
    full = full_inertia(spec, frame_name)
    _, rows = spec.frames[frame_name]
    idx = [GROUP_ROWS.index(r) for r in rows]
    loc = full.extract(idx, idx)
    cpl = full.extract(idx, [3, 4])
    shp = full.extract([3, 4], [3, 4])
    return loc, cpl, shp
