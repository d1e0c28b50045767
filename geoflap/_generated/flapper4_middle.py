"""Generated code: flapper4, frame 'middle' (symmetric four-link flapper of Ross (2006)).

DO NOT EDIT. Regenerate with `geoflap derive`; `geoflap derive --check` fails when
this file is stale.

Source: derivations/*.py, sha256 861321bd2489ece11e61601db6a7db024af99dfd34c1028cc5a71ea30a665007
Group rows: y; shape variables: theta1, theta2 (arguments theta1, theta2).
Inertia blocks are polynomials in c1, s1 = cos, sin(theta1) and c2, s2 = cos, sin(theta2/2).
"""

import numpy as np

MODEL = 'flapper4'
FRAME = 'middle'
GROUP_ROWS = ('y',)
N_LINKS = 4
POINTS = ('middle_joint',)
SOURCE_SHA256 = '861321bd2489ece11e61601db6a7db024af99dfd34c1028cc5a71ea30a665007'


def _as_arrays(*args):
    """Arrays, except that scalars become Python floats: the many subexpressions in
    the parameters alone then cost a float operation each, not a NumPy call."""
    out = tuple(np.asarray(a, dtype=float) for a in args)
    return tuple(float(a) if a.ndim == 0 else a for a in out)


def inertia_blocks(theta1, theta2, J, m1, m2, l):
    """Locked inertia (...,1,1), coupling (...,1,2), shape inertia (...,2,2). Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(np.shape(theta1), np.shape(theta2), np.shape(J), np.shape(m1), np.shape(m2), np.shape(l))
    c1, s1 = np.cos(theta1), np.sin(theta1)
    c2, s2 = np.cos(0.5 * theta2), np.sin(0.5 * theta2)
    x0 = 2*m1
    x1 = 2*m2
    x2 = c1**2
    x3 = 4*m1 - 4*m2
    x4 = c1*c2
    x5 = s1*s2
    x6 = l*x1
    x7 = l*m2
    x8 = l*x0
    x9 = -2*l*m2 + x8
    x10 = l**2
    x11 = x1*x10
    x12 = J + c1*x11 + m2*x10
    x13 = x0*x10
    I_loc = np.empty(_shape + (1, 1))
    I_loc[..., 0, 0] = -c2**2*x2*x3 + x0 + x1 + x2*(x0 - x1) + x3*x4*x5
    I_cpl = np.empty(_shape + (1, 2))
    I_cpl[..., 0, 0] = x4*x6 - x5*x6
    I_cpl[..., 0, 1] = c1*x5*x9 - c2*x2*x9 + c2*(x7 + x8) + x4*x7 - x5*x7
    I_shp = np.empty(_shape + (2, 2))
    I_shp[..., 0, 0] = 2*J + x11
    I_shp[..., 0, 1] = x12
    I_shp[..., 1, 0] = x12
    I_shp[..., 1, 1] = x12 + x13 + x2*(2*m2*x10 - x13)
    return I_loc, I_cpl, I_shp


def inertia_blocks_d1(theta1, theta2, J, m1, m2, l):
    """First derivatives; axis -3 (or -3 of each block) is d/dtheta_j. Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(np.shape(theta1), np.shape(theta2), np.shape(J), np.shape(m1), np.shape(m2), np.shape(l))
    c1, s1 = np.cos(theta1), np.sin(theta1)
    c2, s2 = np.cos(0.5 * theta2), np.sin(0.5 * theta2)
    x0 = 4*m1
    x1 = -4*m2 + x0
    x2 = -x1
    x3 = c1*s1
    x4 = c2*s2
    x5 = 8*m1 - 8*m2
    x6 = c2**2*x3
    x7 = c1**2
    x8 = x4*x7
    x9 = 2*m1
    x10 = 2*m2
    x11 = l*x10
    x12 = c1*s2
    x13 = c2*s1
    x14 = l*m2
    x15 = x12*x14
    x16 = x13*x14
    x17 = 4*m2
    x18 = l*x0 - l*x17
    x19 = c2*x3
    x20 = s2*x7
    x21 = (1/2)*x14
    x22 = l*m1
    x23 = -x14 + x22
    x24 = l**2
    x25 = -s1*x10*x24
    dI_loc = np.empty(_shape + (2, 1, 1))
    dI_loc[..., 0, 0, 0] = x2*x3 + x2*x4 + x5*x6 + x5*x8
    dI_loc[..., 1, 0, 0] = x1*x6 + x1*x8 + x3*(2*m2 - x9)
    dI_cpl = np.empty(_shape + (2, 1, 2))
    dI_cpl[..., 0, 0, 0] = -x11*x12 - x11*x13
    dI_cpl[..., 0, 0, 1] = s2*(2*l*m2 - l*x9) - x15 - x16 + x18*x19 + x18*x20
    dI_cpl[..., 1, 0, 0] = -x15 - x16
    dI_cpl[..., 1, 0, 1] = s2*(-x21 - x22) - x12*x21 - x13*x21 + x19*x23 + x20*x23
    dI_shp = np.empty(_shape + (2, 2, 2))
    dI_shp[..., 0, 0, 0] = 0
    dI_shp[..., 0, 0, 1] = x25
    dI_shp[..., 0, 1, 0] = x25
    dI_shp[..., 0, 1, 1] = x25 + x3*(x0*x24 - x17*x24)
    dI_shp[..., 1, 0, 0] = 0
    dI_shp[..., 1, 0, 1] = 0
    dI_shp[..., 1, 1, 0] = 0
    dI_shp[..., 1, 1, 1] = 0
    return dI_loc, dI_cpl, dI_shp


def inertia_blocks_d2(theta1, theta2, J, m1, m2, l):
    """Second derivatives d2/dtheta_i dtheta_j before the block axes. Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(np.shape(theta1), np.shape(theta2), np.shape(J), np.shape(m1), np.shape(m2), np.shape(l))
    c1, s1 = np.cos(theta1), np.sin(theta1)
    c2, s2 = np.cos(0.5 * theta2), np.sin(0.5 * theta2)
    x0 = c1**2
    x1 = 8*m1
    x2 = -8*m2 + x1
    x3 = -x2
    x4 = c2**2
    x5 = 16*m1 - 16*m2
    x6 = x0*x4
    x7 = s1*s2
    x8 = c1*x7
    x9 = c2*x8
    x10 = 4*m1
    x11 = 4*m2
    x12 = x10 - x11
    x13 = -x12
    x14 = 2*m1
    x15 = 2*m2
    x16 = x14 - x15
    x17 = x0*x13 + x13*x4 + x16 + x2*x6 + x3*x9
    x18 = l*x15
    x19 = c1*c2
    x20 = l*m2
    x21 = x19*x20
    x22 = 8*m2
    x23 = l*x1 - l*x22
    x24 = c2*x0
    x25 = l*m2*s1*s2 - x21
    x26 = (1/2)*x20
    x27 = x19*x26
    x28 = l*m1
    x29 = l*x14 - x18
    x30 = c2*(l*m2 - x28) + x24*x29 + x26*x7 - x27 - x29*x8
    x31 = (1/4)*x20
    x32 = (1/2)*x28
    x33 = -x26 + x32
    x34 = l**2
    x35 = -c1*x15*x34
    ddI_loc = np.empty(_shape + (2, 2, 1, 1))
    ddI_loc[..., 0, 0, 0, 0] = x0*x3 + x12 + x3*x4 + x5*x6 - x5*x9
    ddI_loc[..., 0, 1, 0, 0] = x17
    ddI_loc[..., 1, 0, 0, 0] = x17
    ddI_loc[..., 1, 1, 0, 0] = -x0*x16 + x12*x6 + x13*x9
    ddI_cpl = np.empty(_shape + (2, 2, 1, 2))
    ddI_cpl[..., 0, 0, 0, 0] = 2*l*m2*s1*s2 - x18*x19
    ddI_cpl[..., 0, 0, 0, 1] = c2*(4*l*m2 - l*x10) + x20*x7 - x21 + x23*x24 - x23*x8
    ddI_cpl[..., 0, 1, 0, 0] = x25
    ddI_cpl[..., 0, 1, 0, 1] = x30
    ddI_cpl[..., 1, 0, 0, 0] = x25
    ddI_cpl[..., 1, 0, 0, 1] = x30
    ddI_cpl[..., 1, 1, 0, 0] = (1/2)*l*m2*s1*s2 - x27
    ddI_cpl[..., 1, 1, 0, 1] = c2*(-x31 - x32) - x19*x31 + x24*x33 + x31*x7 - x33*x8
    ddI_shp = np.empty(_shape + (2, 2, 2, 2))
    ddI_shp[..., 0, 0, 0, 0] = 0
    ddI_shp[..., 0, 0, 0, 1] = x35
    ddI_shp[..., 0, 0, 1, 0] = x35
    ddI_shp[..., 0, 0, 1, 1] = x0*(x1*x34 - x22*x34) - x10*x34 + x11*x34 + x35
    ddI_shp[..., 0, 1, 0, 0] = 0
    ddI_shp[..., 0, 1, 0, 1] = 0
    ddI_shp[..., 0, 1, 1, 0] = 0
    ddI_shp[..., 0, 1, 1, 1] = 0
    ddI_shp[..., 1, 0, 0, 0] = 0
    ddI_shp[..., 1, 0, 0, 1] = 0
    ddI_shp[..., 1, 0, 1, 0] = 0
    ddI_shp[..., 1, 0, 1, 1] = 0
    ddI_shp[..., 1, 1, 0, 0] = 0
    ddI_shp[..., 1, 1, 0, 1] = 0
    ddI_shp[..., 1, 1, 1, 0] = 0
    ddI_shp[..., 1, 1, 1, 1] = 0
    return ddI_loc, ddI_cpl, ddI_shp


def inertia_blocks_d3(theta1, theta2, J, m1, m2, l):
    """Third derivatives d3/dtheta_i dtheta_j dtheta_k before the block axes. Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(np.shape(theta1), np.shape(theta2), np.shape(J), np.shape(m1), np.shape(m2), np.shape(l))
    c1, s1 = np.cos(theta1), np.sin(theta1)
    c2, s2 = np.cos(0.5 * theta2), np.sin(0.5 * theta2)
    x0 = 16*m1
    x1 = -16*m2 + x0
    x2 = c1*s1
    x3 = c2*s2
    x4 = -32*m1 + 32*m2
    x5 = c2**2*x2
    x6 = c1**2
    x7 = x3*x6
    x8 = 8*m1
    x9 = 8*m2
    x10 = x8 - x9
    x11 = -x1
    x12 = x10*x2 + x10*x3 + x11*x5 + x11*x7
    x13 = 4*m1
    x14 = -4*m2 + x13
    x15 = -x10
    x16 = x14*x2 + x14*x3 + x15*x5 + x15*x7
    x17 = 2*m1
    x18 = 2*m2
    x19 = -x14
    x20 = l*x18
    x21 = c1*s2
    x22 = c2*s1
    x23 = 16*l*m2 - l*x0
    x24 = s2*x6
    x25 = c2*x2
    x26 = l*m2
    x27 = x21*x26 + x22*x26
    x28 = 4*l*m2 - l*x13
    x29 = (1/2)*x26
    x30 = x21*x29 + x22*x29
    x31 = s2*(l*x17 - x20) + x24*x28 + x25*x28 + x30
    x32 = l*m1
    x33 = l*m2 - x32
    x34 = (1/4)*x26
    x35 = x21*x34 + x22*x34
    x36 = s2*(-x29 + (1/2)*x32) + x24*x33 + x25*x33 + x35
    x37 = (1/8)*x26
    x38 = (1/4)*x32
    x39 = (1/4)*l*m2 - x38
    x40 = l**2
    x41 = s1*x18*x40
    dddI_loc = np.empty(_shape + (2, 2, 2, 1, 1))
    dddI_loc[..., 0, 0, 0, 0, 0] = x1*x2 + x1*x3 + x4*x5 + x4*x7
    dddI_loc[..., 0, 0, 1, 0, 0] = x12
    dddI_loc[..., 0, 1, 0, 0, 0] = x12
    dddI_loc[..., 0, 1, 1, 0, 0] = x16
    dddI_loc[..., 1, 0, 0, 0, 0] = x12
    dddI_loc[..., 1, 0, 1, 0, 0] = x16
    dddI_loc[..., 1, 1, 0, 0, 0] = x16
    dddI_loc[..., 1, 1, 1, 0, 0] = x19*x5 + x19*x7 + x2*(x17 - x18)
    dddI_cpl = np.empty(_shape + (2, 2, 2, 1, 2))
    dddI_cpl[..., 0, 0, 0, 0, 0] = x20*x21 + x20*x22
    dddI_cpl[..., 0, 0, 0, 0, 1] = s2*(l*x8 - l*x9) + x23*x24 + x23*x25 + x27
    dddI_cpl[..., 0, 0, 1, 0, 0] = x27
    dddI_cpl[..., 0, 0, 1, 0, 1] = x31
    dddI_cpl[..., 0, 1, 0, 0, 0] = x27
    dddI_cpl[..., 0, 1, 0, 0, 1] = x31
    dddI_cpl[..., 0, 1, 1, 0, 0] = x30
    dddI_cpl[..., 0, 1, 1, 0, 1] = x36
    dddI_cpl[..., 1, 0, 0, 0, 0] = x27
    dddI_cpl[..., 1, 0, 0, 0, 1] = x31
    dddI_cpl[..., 1, 0, 1, 0, 0] = x30
    dddI_cpl[..., 1, 0, 1, 0, 1] = x36
    dddI_cpl[..., 1, 1, 0, 0, 0] = x30
    dddI_cpl[..., 1, 1, 0, 0, 1] = x36
    dddI_cpl[..., 1, 1, 1, 0, 0] = x35
    dddI_cpl[..., 1, 1, 1, 0, 1] = s2*(x37 + x38) + x21*x37 + x22*x37 + x24*x39 + x25*x39
    dddI_shp = np.empty(_shape + (2, 2, 2, 2, 2))
    dddI_shp[..., 0, 0, 0, 0, 0] = 0
    dddI_shp[..., 0, 0, 0, 0, 1] = x41
    dddI_shp[..., 0, 0, 0, 1, 0] = x41
    dddI_shp[..., 0, 0, 0, 1, 1] = x2*(16*m2*x40 - x0*x40) + x41
    dddI_shp[..., 0, 0, 1, 0, 0] = 0
    dddI_shp[..., 0, 0, 1, 0, 1] = 0
    dddI_shp[..., 0, 0, 1, 1, 0] = 0
    dddI_shp[..., 0, 0, 1, 1, 1] = 0
    dddI_shp[..., 0, 1, 0, 0, 0] = 0
    dddI_shp[..., 0, 1, 0, 0, 1] = 0
    dddI_shp[..., 0, 1, 0, 1, 0] = 0
    dddI_shp[..., 0, 1, 0, 1, 1] = 0
    dddI_shp[..., 0, 1, 1, 0, 0] = 0
    dddI_shp[..., 0, 1, 1, 0, 1] = 0
    dddI_shp[..., 0, 1, 1, 1, 0] = 0
    dddI_shp[..., 0, 1, 1, 1, 1] = 0
    dddI_shp[..., 1, 0, 0, 0, 0] = 0
    dddI_shp[..., 1, 0, 0, 0, 1] = 0
    dddI_shp[..., 1, 0, 0, 1, 0] = 0
    dddI_shp[..., 1, 0, 0, 1, 1] = 0
    dddI_shp[..., 1, 0, 1, 0, 0] = 0
    dddI_shp[..., 1, 0, 1, 0, 1] = 0
    dddI_shp[..., 1, 0, 1, 1, 0] = 0
    dddI_shp[..., 1, 0, 1, 1, 1] = 0
    dddI_shp[..., 1, 1, 0, 0, 0] = 0
    dddI_shp[..., 1, 1, 0, 0, 1] = 0
    dddI_shp[..., 1, 1, 0, 1, 0] = 0
    dddI_shp[..., 1, 1, 0, 1, 1] = 0
    dddI_shp[..., 1, 1, 1, 0, 0] = 0
    dddI_shp[..., 1, 1, 1, 0, 1] = 0
    dddI_shp[..., 1, 1, 1, 1, 0] = 0
    dddI_shp[..., 1, 1, 1, 1, 1] = 0
    return dddI_loc, dddI_cpl, dddI_shp


def inertia_blocks_with_d1(theta1, theta2, J, m1, m2, l):
    """inertia_blocks and inertia_blocks_d1 in one pass (shared subexpressions). Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(np.shape(theta1), np.shape(theta2), np.shape(J), np.shape(m1), np.shape(m2), np.shape(l))
    c1, s1 = np.cos(theta1), np.sin(theta1)
    c2, s2 = np.cos(0.5 * theta2), np.sin(0.5 * theta2)
    x0 = 2*m1
    x1 = 2*m2
    x2 = c1**2
    x3 = x0 - x1
    x4 = 4*m1
    x5 = -4*m2 + x4
    x6 = c1*s1
    x7 = c2*s2
    x8 = c2**2
    x9 = -x5
    x10 = l*x1
    x11 = c2*x10
    x12 = s2*x10
    x13 = l*m2
    x14 = c1*x13
    x15 = s1*x13
    x16 = l*x0
    x17 = -2*l*m2 + x16
    x18 = -x17
    x19 = c2*x2
    x20 = l**2
    x21 = x1*x20
    x22 = J + c1*x21 + m2*x20
    x23 = x0*x20
    x24 = 8*m1 - 8*m2
    x25 = x6*x8
    x26 = s2*x19
    x27 = s2*x14
    x28 = c2*x15
    x29 = 4*m2
    x30 = -l*x29 + l*x4
    x31 = c2*x6
    x32 = s2*x2
    x33 = (1/2)*x13
    x34 = l*m1
    x35 = -x13 + x34
    x36 = -s1*x21
    I_loc = np.empty(_shape + (1, 1))
    I_loc[..., 0, 0] = x0 + x1 + x2*x3 + x2*x8*x9 + x5*x6*x7
    I_cpl = np.empty(_shape + (1, 2))
    I_cpl[..., 0, 0] = c1*x11 - s1*x12
    I_cpl[..., 0, 1] = c2*x14 + c2*(x13 + x16) - s2*x15 + s2*x17*x6 + x18*x19
    I_shp = np.empty(_shape + (2, 2))
    I_shp[..., 0, 0] = 2*J + x21
    I_shp[..., 0, 1] = x22
    I_shp[..., 1, 0] = x22
    I_shp[..., 1, 1] = x2*(2*m2*x20 - x23) + x22 + x23
    dI_loc = np.empty(_shape + (2, 1, 1))
    dI_loc[..., 0, 0, 0] = x24*x25 + x24*x26 + x6*x9 + x7*x9
    dI_loc[..., 1, 0, 0] = x25*x5 + x26*x5 - x3*x6
    dI_cpl = np.empty(_shape + (2, 1, 2))
    dI_cpl[..., 0, 0, 0] = -c1*x12 - s1*x11
    dI_cpl[..., 0, 0, 1] = s2*x18 - x27 - x28 + x30*x31 + x30*x32
    dI_cpl[..., 1, 0, 0] = -x27 - x28
    dI_cpl[..., 1, 0, 1] = -c1*s2*x33 - c2*s1*x33 + s2*(-x33 - x34) + x31*x35 + x32*x35
    dI_shp = np.empty(_shape + (2, 2, 2))
    dI_shp[..., 0, 0, 0] = 0
    dI_shp[..., 0, 0, 1] = x36
    dI_shp[..., 0, 1, 0] = x36
    dI_shp[..., 0, 1, 1] = x36 + x6*(-x20*x29 + x20*x4)
    dI_shp[..., 1, 0, 0] = 0
    dI_shp[..., 1, 0, 1] = 0
    dI_shp[..., 1, 1, 0] = 0
    dI_shp[..., 1, 1, 1] = 0
    return I_loc, I_cpl, I_shp, dI_loc, dI_cpl, dI_shp


def link_poses(theta1, theta2, l):
    """(phi, x, y) of each of the 4 links in this frame, (...,4,3). Arguments: theta1, theta2, l."""
    theta1, theta2, l, = _as_arrays(theta1, theta2, l)
    _shape = np.broadcast_shapes(np.shape(theta1), np.shape(theta2), np.shape(l))
    x0 = (1/2)*theta2
    x1 = theta1 + x0
    x2 = np.cos(x0)
    x3 = l*(2*x2 + np.cos(x1))
    x4 = np.sin(x0)
    x5 = l*(2*x4 + np.sin(x1))
    x6 = l*x2
    x7 = l*x4
    poses = np.empty(_shape + (4, 3))
    poses[..., 0, 0] = -x1
    poses[..., 0, 1] = -x3
    poses[..., 0, 2] = x5
    poses[..., 1, 0] = -x0
    poses[..., 1, 1] = -x6
    poses[..., 1, 2] = x7
    poses[..., 2, 0] = x0
    poses[..., 2, 1] = x6
    poses[..., 2, 2] = x7
    poses[..., 3, 0] = x1
    poses[..., 3, 1] = x3
    poses[..., 3, 2] = x5
    return poses


def point_middle_joint(theta1, theta2, l):
    """Position of the middle joint in this frame, (...,2). Arguments: theta1, theta2, l."""
    theta1, theta2, l, = _as_arrays(theta1, theta2, l)
    _shape = np.broadcast_shapes(np.shape(theta1), np.shape(theta2), np.shape(l))
    p = np.empty(_shape + (2,))
    p[..., 0] = 0
    p[..., 1] = 0
    return p


def connection(theta1, theta2, J, m1, m2, l):
    """Closed-form connection A = I_cpl / I_loc, (...,1,2). Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(np.shape(theta1), np.shape(theta2), np.shape(J), np.shape(m1), np.shape(m2), np.shape(l))
    c1, s1 = np.cos(theta1), np.sin(theta1)
    c2, s2 = np.cos(0.5 * theta2), np.sin(0.5 * theta2)
    x0 = 2*m2
    x1 = l*x0
    x2 = c1*c2
    x3 = s1*s2
    x4 = 2*m1
    x5 = c1**2
    x6 = 4*m1 - 4*m2
    x7 = (-c2**2*x5*x6 + x0 + x2*x3*x6 + x4 + x5*(-x0 + x4))**(-1.0)
    x8 = l*m2
    x9 = l*x4
    x10 = -2*l*m2 + x9
    A = np.empty(_shape + (1, 2))
    A[..., 0, 0] = x7*(x1*x2 - x1*x3)
    A[..., 0, 1] = x7*(c1*x10*x3 - c2*x10*x5 + c2*(x8 + x9) + x2*x8 - x3*x8)
    return A


def exterior_derivative(theta1, theta2, J, m1, m2, l):
    """Closed-form dA = dA_2/dtheta1 - dA_1/dtheta2, (...,1). Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(np.shape(theta1), np.shape(theta2), np.shape(J), np.shape(m1), np.shape(m2), np.shape(l))
    c1, s1 = np.cos(theta1), np.sin(theta1)
    c2, s2 = np.cos(0.5 * theta2), np.sin(0.5 * theta2)
    x0 = 2*m1
    x1 = 2*m2
    x2 = c1**2
    x3 = x0 - x1
    x4 = 4*m1
    x5 = -4*m2 + x4
    x6 = c1*s1
    x7 = c2*s2
    x8 = c2**2
    x9 = -x5
    x10 = x0 + x1 + x2*x3 + x2*x8*x9 + x5*x6*x7
    x11 = l*x1
    x12 = x6*x8
    x13 = s2*x2
    x14 = c2*x13
    x15 = l*m2
    x16 = c1*x15
    x17 = s2*x16
    x18 = s1*x15
    x19 = c2*x18
    x20 = l*x0
    x21 = -2*l*m2 + x20
    x22 = -x21
    x23 = -4*l*m2 + l*x4
    x24 = 8*m1 - 8*m2
    dA = np.empty(_shape + (1,))
    dA[..., 0] = (-x10*(-x17 - x19) + x10*(c2*x23*x6 + s2*x22 + x13*x23 - x17 - x19) + (c1*c2*x11 - s1*s2*x11)*(x12*x5 + x14*x5 - x3*x6) - (x12*x24 + x14*x24 + x6*x9 + x7*x9)*(c2*x16 + c2*x2*x22 + c2*(x15 + x20) - s2*x18 + s2*x21*x6))/x10**2
    return dA


def reduced_metric(theta1, theta2, J, m1, m2, l):
    """Closed-form reduced metric M = I_shp - I_cpl^T I_cpl / I_loc. Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(np.shape(theta1), np.shape(theta2), np.shape(J), np.shape(m1), np.shape(m2), np.shape(l))
    c1, s1 = np.cos(theta1), np.sin(theta1)
    c2, s2 = np.cos(0.5 * theta2), np.sin(0.5 * theta2)
    x0 = l**2
    x1 = 2*m2
    x2 = x0*x1
    x3 = l*x1
    x4 = c1*c2
    x5 = s1*s2
    x6 = x3*x4 - x3*x5
    x7 = 2*m1
    x8 = c1**2
    x9 = 4*m1 - 4*m2
    x10 = (-c2**2*x8*x9 + x1 + x4*x5*x9 + x7 + x8*(-x1 + x7))**(-1.0)
    x11 = l*m2
    x12 = l*x7
    x13 = -2*l*m2 + x12
    x14 = c1*x13*x5 - c2*x13*x8 + c2*(x11 + x12) + x11*x4 - x11*x5
    x15 = J + c1*x2 + m2*x0
    x16 = -x10*x14*x6 + x15
    x17 = x0*x7
    M = np.empty(_shape + (2, 2))
    M[..., 0, 0] = 2*J - x10*x6**2 + x2
    M[..., 0, 1] = x16
    M[..., 1, 0] = x16
    M[..., 1, 1] = -x10*x14**2 + x15 + x17 + x8*(2*m2*x0 - x17)
    return M


def curvature_metric_terms(theta1, theta2, J, m1, m2, l, cos=np.cos, sin=np.sin):
    """Polynomial pieces with their theta-derivatives (X, X_d1, X_d2 for each), as a tuple: N, q with dA = N / q^2 (q = I_loc); P11, P12, P22, R with M / det M = P / R (P = q M, R = det of the full inertia = q det M). Plain arithmetic with the given cos and sin, so interval objects may be passed for theta1, theta2. Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    c1, s1 = cos(theta1), sin(theta1)
    c2, s2 = cos(0.5 * theta2), sin(0.5 * theta2)
    x0 = m1**2
    x1 = 4*l
    x2 = m2**2
    x3 = x1*x2
    x4 = -x3
    x5 = 4*m1
    x6 = l*m2
    x7 = x5*x6
    x8 = x4 + x7
    x9 = -x8
    x10 = c2*x9
    x11 = c2**3
    x12 = x11*x8
    x13 = c2**2
    x14 = s2*x13
    x15 = l*x0
    x16 = -16*x15
    x17 = l*x2
    x18 = 12*x17
    x19 = x16 + x18 + x7
    x20 = c1*s1
    x21 = 8*m2
    x22 = m1*x21
    x23 = l*x22
    x24 = -12*l*x0
    x25 = c1**2
    x26 = s2*x25
    x27 = -8*x15
    x28 = 8*x17
    x29 = x16 + x23 + x28
    x30 = c1*x11
    x31 = c1*x10
    x32 = s1*x14
    x33 = m1*x6
    x34 = 16*x33
    x35 = -24*x15
    x36 = s1*s2
    x37 = c1*x36
    x38 = -32*x15
    x39 = c2*x25
    x40 = 16*x17 + x34 + x38
    x41 = x11*x25
    x42 = x14*x20
    x43 = 2*m1
    x44 = x43*x6
    x45 = 6*x33
    x46 = 6*x17
    x47 = x45 - x46
    x48 = 12*x33
    x49 = x18 + x35 + x48
    x50 = 2*m2
    x51 = x43 - x50
    x52 = -4*m2 + x5
    x53 = c2*x37
    x54 = -x52
    x55 = x13*x25
    x56 = c2*s2
    x57 = 8*m1
    x58 = -x21 + x57
    x59 = x13*x20
    x60 = c2*x26
    x61 = J*x5
    x62 = 4*m2
    x63 = J*x62
    x64 = l**2
    x65 = m2*x64
    x66 = x5*x65
    x67 = x2*x64
    x68 = 4*x67
    x69 = x61 - x63
    x70 = x66 + x69
    x71 = x25*x70
    x72 = x22*x64
    x73 = J*x21
    x74 = J*x57
    x75 = -x73 + x74
    x76 = x72 + x75
    x77 = -x76
    x78 = 16*J
    x79 = m2*x78
    x80 = m1*x65
    x81 = m1*x78 - x79 + 16*x80
    x82 = -x70
    x83 = x20*x82 + x59*x76 + x60*x76
    x84 = x43*x65
    x85 = J*x50
    x86 = J*x43
    x87 = -x85 + x86
    x88 = x84 + x87
    x89 = 2*x67
    x90 = x72 - x89
    x91 = x66 + x89
    x92 = -c1*x13*x90 + c1*x72 + c2*x36*x91 + x86
    x93 = s1*x13
    x94 = c1*x56
    x95 = -s1*x72 + x90*x93 + x91*x94
    x96 = s1*(-x67 - x84) + x90*x94 + x91*x93
    x97 = x0*x64
    x98 = 4*x97
    x99 = x67 + x85 + x98
    x100 = x66 + x98
    x101 = -x61 + x63 + x89
    x102 = x101 - x72 + x98
    x103 = x69 + x89
    x104 = 8*x97
    x105 = 12*x80
    x106 = J**2
    x107 = x106*x43
    x108 = J*x89
    x109 = l**4
    x110 = -2*m1*x109*x2 + x108
    x111 = x106*x50
    x112 = x0*x109
    x113 = J*x104 + x112*x21
    x114 = x111 + x113
    x115 = m1*x64
    x116 = x113 + x115*x73
    x117 = x106*x5
    x118 = x106*x62
    x119 = x109*x2
    x120 = J*x68 - x119*x5
    x121 = -x117 + x118 + x120
    x122 = x113 - x115*x79 + x121
    x123 = x117 - x118 + x120
    x124 = x106*x21
    x125 = 8*J*x67 - x119*x57
    x126 = 16*m2*x112 + x78*x97
    N = c1*x14*x8 - c2*x19*x20 + s1*x10 + s1*x12 + s1*x29*x30 + s2*(-x0*x1 - x4) + x13*x26*x29 + x14*(-x27 - x3 - x7) + x26*(-x23 - x24 - x3)
    N_d1 = c1*x12 + c2*x19 - x11*x29 + x31 + x32*x9 + x37*(x28 + x34 + x35) + x39*(-24*x17 - x23 - x38) + x40*x41 - x40*x42
    N_d2 = c2*(-10*x15 + x46 + x7) + x11*(-x24 - x45 - x46) + x30*x47 + x31 - x32*x47 + x36*(-2*x17 + x44) + x37*(x27 + x44 + x46) + x39*(22*l*x0 - 10*x17 - x48) + x41*x49 - x42*x49
    q = x25*x51 + x43 + x50 + x52*x53 + x54*x55
    q_d1 = x20*x54 + x54*x56 + x58*x59 + x58*x60
    q_d2 = -x20*x51 + x52*x59 + x52*x60
    P11 = x13*x68 + x53*x76 + x55*x77 + x61 + x63 + x66 + x71
    P11_d1 = x20*x77 + x56*x77 + x59*x81 + x60*x81
    P11_d2 = -x56*x68 + x83
    P12 = x13*x89 + x25*x88 + x53*x70 + x55*x82 + x84 + x85 + x92
    P12_d1 = x56*x82 + x83 + x95
    P12_d2 = -x20*x88 + x56*x71 - x56*x89 + x59*x70 + x96
    P22 = -x100*x13 + x102*x55 + x103*x53 + x25*(6*m1*m2*x64 + x86 - x99) + 6*x80 + x92 + x99
    P22_d1 = -x103*x56 + x20*(x101 + x104 - x105) + x59*(16*m1*m2*x64 - x104 - x68 - x73 + x74) + x60*(x68 + x75) + x95
    P22_d2 = x100*x56 - x102*x60 + x103*x59 + x20*(-x67 - x87) + x96
    R = J*x105 + x107 + x108 + x114 - x116*x13 + x119*x43 + x122*x55 + x123*x53 + x25*(12*J*m1*m2*x64 + x107 - x110 - x114)
    R_d1 = -x123*x56 + x20*(-24*J*x80 + x121 + x126) + x59*(32*J*m1*m2*x64 + 8*m1*x106 - x124 - x125 - x126) + x60*(x106*x57 - x124 + x125)
    R_d2 = x116*x56 - x122*x60 + x123*x59 + x20*(-x107 - x110 + x111)
    return N, N_d1, N_d2, q, q_d1, q_d2, P11, P11_d1, P11_d2, P12, P12_d1, P12_d2, P22, P22_d1, P22_d2, R, R_d1, R_d2
