"""The models geoflap ships generated code for (chain + shape map + body frames).

``flapper4``: Ross's symmetric four-link flapper. Chain 1-2-3-4 with every link axis pointing
along the chain; the physics conventions' angles give joint angles
``(q12, q23, q34) = (theta1, theta2, theta1)``: link 3 has orientation ``alpha = theta2/2``
in the middle-joint frame and the chain
direction of link 2 is ``-alpha`` (its mirror image ``pi - alpha`` flipped by ``pi``, which
leaves ``diag(J, m1, m2)`` unchanged).
Frames: ``middle`` (middle joint, symmetry axis +y, exact 1-D reduction: only the ``y`` row),
``middle-se2`` (the same frame, full SE(2): the ``x`` and ``beta`` rows vanish by symmetry),
``link3`` (the paper's frame: centre and axis of inner link B3, full SE(2)).

``chain3``: the three-link swimmer, shape ``(alpha1, alpha2) = (phi2 - phi1, phi3 - phi2)``,
body frame on the middle link (GeometricSystemPlotter's convention), full SE(2).
"""

from __future__ import annotations

import sympy as sp

from geoflap.model.derive.chain import THETA, JointFrame, LinkFrame, ModelSpec, identical_links

t1, t2 = THETA
SE2 = ("x", "y", "beta")

FLAPPER4 = ModelSpec(
    name="flapper4",
    description="symmetric four-link flapper of Ross (2006)",
    links=identical_links(4),
    joint_angles=(t1, t2, t1),
    base=2,
    frames={
        "middle": (JointFrame(1), ("y",)),
        "middle-se2": (JointFrame(1), SE2),
        "link3": (LinkFrame(2), SE2),
    },
    points={"middle_joint": (JointFrame(1), sp.Matrix([0, 0]))},
    forward=("middle", "y"),
    symmetric=True,
)

CHAIN3 = ModelSpec(
    name="chain3",
    description="three-link perfect-fluid swimmer (Kanso et al. 2005), middle-link frame",
    links=identical_links(3),
    joint_angles=(t1, t2),
    base=1,
    frames={"middle": (LinkFrame(1), SE2)},
    shape_names=("alpha1", "alpha2"),
    points={"middle_centre": (LinkFrame(1), sp.Matrix([0, 0]))},
    forward=("middle", "x"),
    labels=(r"$\alpha_1$", r"$\alpha_2$"),
)

MODELS = (FLAPPER4, CHAIN3)
