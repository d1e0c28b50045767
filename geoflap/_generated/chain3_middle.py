"""Generated code: chain3, frame 'middle' (three-link perfect-fluid swimmer (Kanso et al. 2005), middle-link frame).

DO NOT EDIT. Regenerate with `geoflap derive`; `geoflap derive --check` fails when
this file is stale.

Source: derivations/*.py, sha256 bf72dce9434982696d6be926437244b54a1cc277f1de2660e2ead0aa1609796a
Group rows: x, y, beta; shape variables: alpha1, alpha2 (arguments theta1, theta2).
Inertia blocks are polynomials in c1, s1 = cos, sin(theta1) and c2, s2 = cos, sin(theta2).
"""

import numpy as np

MODEL = 'chain3'
FRAME = 'middle'
GROUP_ROWS = ('x', 'y', 'beta')
N_LINKS = 3
POINTS = ('middle_centre',)
SOURCE_SHA256 = 'bf72dce9434982696d6be926437244b54a1cc277f1de2660e2ead0aa1609796a'


def _as_arrays(*args):
    return tuple(np.asarray(a, dtype=float) for a in args)


def inertia_blocks(theta1, theta2, J, m1, m2, l):
    """Locked inertia (...,3,3), coupling (...,3,2), shape inertia (...,2,2). Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(theta1.shape, theta2.shape, J.shape, m1.shape, m2.shape, l.shape)
    c1, s1 = np.cos(theta1), np.sin(theta1)
    c2, s2 = np.cos(theta2), np.sin(theta2)
    x0 = 2*m2
    x1 = c1**2
    x2 = m1 - m2
    x3 = c2**2
    x4 = -x2
    x5 = c1*s1
    x6 = c2*s2
    x7 = x2*x6 + x4*x5
    x8 = l*m2
    x9 = s1*x8
    x10 = -s2*x8
    x11 = l*m1 - x8
    x12 = x10 + x11*x5 + x11*x6 - x9
    x13 = 2*m1
    x14 = c2*x8
    x15 = c1*x8
    x16 = x1*x11 - x11*x3 + x14 - x15
    x17 = l**2
    x18 = x0*x17
    x19 = m2*x17
    x20 = -m1*x17 + x19
    x21 = J + x19
    I_loc = np.empty(_shape + (3, 3))
    I_loc[..., 0, 0] = m1 + x0 + x1*x2 + x2*x3
    I_loc[..., 0, 1] = x7
    I_loc[..., 0, 2] = x12
    I_loc[..., 1, 0] = x7
    I_loc[..., 1, 1] = m2 + x1*x4 + x13 + x3*x4
    I_loc[..., 1, 2] = x16
    I_loc[..., 2, 0] = x12
    I_loc[..., 2, 1] = x16
    I_loc[..., 2, 2] = 3*J + c1*x18 + c2*x18 + x1*x20 + x13*x17 + x18 + x20*x3
    I_cpl = np.empty(_shape + (3, 2))
    I_cpl[..., 0, 0] = x9
    I_cpl[..., 0, 1] = x10
    I_cpl[..., 1, 0] = x15
    I_cpl[..., 1, 1] = x14
    I_cpl[..., 2, 0] = -c1*x19 - x21
    I_cpl[..., 2, 1] = c2*x19 + x21
    I_shp = np.empty(_shape + (2, 2))
    I_shp[..., 0, 0] = x21
    I_shp[..., 0, 1] = 0
    I_shp[..., 1, 0] = 0
    I_shp[..., 1, 1] = x21
    return I_loc, I_cpl, I_shp


def inertia_blocks_d1(theta1, theta2, J, m1, m2, l):
    """First derivatives; axis -3 (or -3 of each block) is d/dtheta_j. Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(theta1.shape, theta2.shape, J.shape, m1.shape, m2.shape, l.shape)
    c1, s1 = np.cos(theta1), np.sin(theta1)
    c2, s2 = np.cos(theta2), np.sin(theta2)
    x0 = 2*m1
    x1 = -2*m2 + x0
    x2 = -x1
    x3 = c1*s1
    x4 = c1**2
    x5 = m1 - m2 + x2*x4
    x6 = 2*m2
    x7 = l*x0 - l*x6
    x8 = l*m2
    x9 = c1*x8
    x10 = -l*m1 + x8
    x11 = x10 + x4*x7 - x9
    x12 = s1*x8
    x13 = x12 - x3*x7
    x14 = l**2
    x15 = x14*x6
    x16 = x0*x14 - x15
    x17 = c2*s2
    x18 = c2**2
    x19 = -m1 + m2 + x1*x18
    x20 = -c2*x8
    x21 = x10 + x18*x7 + x20
    x22 = -s2*x8
    x23 = x17*x7 + x22
    x24 = m2*x14
    dI_loc = np.empty(_shape + (2, 3, 3))
    dI_loc[..., 0, 0, 0] = x2*x3
    dI_loc[..., 0, 0, 1] = x5
    dI_loc[..., 0, 0, 2] = x11
    dI_loc[..., 0, 1, 0] = x5
    dI_loc[..., 0, 1, 1] = x1*x3
    dI_loc[..., 0, 1, 2] = x13
    dI_loc[..., 0, 2, 0] = x11
    dI_loc[..., 0, 2, 1] = x13
    dI_loc[..., 0, 2, 2] = -s1*x15 + x16*x3
    dI_loc[..., 1, 0, 0] = x17*x2
    dI_loc[..., 1, 0, 1] = x19
    dI_loc[..., 1, 0, 2] = x21
    dI_loc[..., 1, 1, 0] = x19
    dI_loc[..., 1, 1, 1] = x1*x17
    dI_loc[..., 1, 1, 2] = x23
    dI_loc[..., 1, 2, 0] = x21
    dI_loc[..., 1, 2, 1] = x23
    dI_loc[..., 1, 2, 2] = -s2*x15 + x16*x17
    dI_cpl = np.empty(_shape + (2, 3, 2))
    dI_cpl[..., 0, 0, 0] = x9
    dI_cpl[..., 0, 0, 1] = 0
    dI_cpl[..., 0, 1, 0] = -x12
    dI_cpl[..., 0, 1, 1] = 0
    dI_cpl[..., 0, 2, 0] = s1*x24
    dI_cpl[..., 0, 2, 1] = 0
    dI_cpl[..., 1, 0, 0] = 0
    dI_cpl[..., 1, 0, 1] = x20
    dI_cpl[..., 1, 1, 0] = 0
    dI_cpl[..., 1, 1, 1] = x22
    dI_cpl[..., 1, 2, 0] = 0
    dI_cpl[..., 1, 2, 1] = -s2*x24
    dI_shp = np.empty(_shape + (2, 2, 2))
    dI_shp[..., 0, 0, 0] = 0
    dI_shp[..., 0, 0, 1] = 0
    dI_shp[..., 0, 1, 0] = 0
    dI_shp[..., 0, 1, 1] = 0
    dI_shp[..., 1, 0, 0] = 0
    dI_shp[..., 1, 0, 1] = 0
    dI_shp[..., 1, 1, 0] = 0
    dI_shp[..., 1, 1, 1] = 0
    return dI_loc, dI_cpl, dI_shp


def inertia_blocks_d2(theta1, theta2, J, m1, m2, l):
    """Second derivatives d2/dtheta_i dtheta_j before the block axes. Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(theta1.shape, theta2.shape, J.shape, m1.shape, m2.shape, l.shape)
    c1, s1 = np.cos(theta1), np.sin(theta1)
    c2, s2 = np.cos(theta2), np.sin(theta2)
    x0 = c1**2
    x1 = 4*m1
    x2 = -4*m2 + x1
    x3 = -x2
    x4 = 2*m2
    x5 = 2*m1
    x6 = -x4 + x5
    x7 = c1*s1
    x8 = x2*x7
    x9 = l*m2
    x10 = s1*x9
    x11 = -4*l*m2 + l*x1
    x12 = -x11
    x13 = x10 + x12*x7
    x14 = x4 - x5
    x15 = l*x5
    x16 = l*x4
    x17 = c1*x9
    x18 = x0*x12 + x15 - x16 + x17
    x19 = l**2
    x20 = -4*m2*x19 + x1*x19
    x21 = x19*x4
    x22 = -x19*x5 + x21
    x23 = c2**2
    x24 = c2*s2
    x25 = x24*x3
    x26 = s2*x9
    x27 = x12*x24 + x26
    x28 = -c2*x9
    x29 = x11*x23 - x15 + x16 + x28
    x30 = m2*x19
    ddI_loc = np.empty(_shape + (2, 2, 3, 3))
    ddI_loc[..., 0, 0, 0, 0] = x0*x3 + x6
    ddI_loc[..., 0, 0, 0, 1] = x8
    ddI_loc[..., 0, 0, 0, 2] = x13
    ddI_loc[..., 0, 0, 1, 0] = x8
    ddI_loc[..., 0, 0, 1, 1] = x0*x2 + x14
    ddI_loc[..., 0, 0, 1, 2] = x18
    ddI_loc[..., 0, 0, 2, 0] = x13
    ddI_loc[..., 0, 0, 2, 1] = x18
    ddI_loc[..., 0, 0, 2, 2] = -c1*x21 + x0*x20 + x22
    ddI_loc[..., 0, 1, 0, 0] = 0
    ddI_loc[..., 0, 1, 0, 1] = 0
    ddI_loc[..., 0, 1, 0, 2] = 0
    ddI_loc[..., 0, 1, 1, 0] = 0
    ddI_loc[..., 0, 1, 1, 1] = 0
    ddI_loc[..., 0, 1, 1, 2] = 0
    ddI_loc[..., 0, 1, 2, 0] = 0
    ddI_loc[..., 0, 1, 2, 1] = 0
    ddI_loc[..., 0, 1, 2, 2] = 0
    ddI_loc[..., 1, 0, 0, 0] = 0
    ddI_loc[..., 1, 0, 0, 1] = 0
    ddI_loc[..., 1, 0, 0, 2] = 0
    ddI_loc[..., 1, 0, 1, 0] = 0
    ddI_loc[..., 1, 0, 1, 1] = 0
    ddI_loc[..., 1, 0, 1, 2] = 0
    ddI_loc[..., 1, 0, 2, 0] = 0
    ddI_loc[..., 1, 0, 2, 1] = 0
    ddI_loc[..., 1, 0, 2, 2] = 0
    ddI_loc[..., 1, 1, 0, 0] = x23*x3 + x6
    ddI_loc[..., 1, 1, 0, 1] = x25
    ddI_loc[..., 1, 1, 0, 2] = x27
    ddI_loc[..., 1, 1, 1, 0] = x25
    ddI_loc[..., 1, 1, 1, 1] = x14 + x2*x23
    ddI_loc[..., 1, 1, 1, 2] = x29
    ddI_loc[..., 1, 1, 2, 0] = x27
    ddI_loc[..., 1, 1, 2, 1] = x29
    ddI_loc[..., 1, 1, 2, 2] = -c2*x21 + x20*x23 + x22
    ddI_cpl = np.empty(_shape + (2, 2, 3, 2))
    ddI_cpl[..., 0, 0, 0, 0] = -x10
    ddI_cpl[..., 0, 0, 0, 1] = 0
    ddI_cpl[..., 0, 0, 1, 0] = -x17
    ddI_cpl[..., 0, 0, 1, 1] = 0
    ddI_cpl[..., 0, 0, 2, 0] = c1*x30
    ddI_cpl[..., 0, 0, 2, 1] = 0
    ddI_cpl[..., 0, 1, 0, 0] = 0
    ddI_cpl[..., 0, 1, 0, 1] = 0
    ddI_cpl[..., 0, 1, 1, 0] = 0
    ddI_cpl[..., 0, 1, 1, 1] = 0
    ddI_cpl[..., 0, 1, 2, 0] = 0
    ddI_cpl[..., 0, 1, 2, 1] = 0
    ddI_cpl[..., 1, 0, 0, 0] = 0
    ddI_cpl[..., 1, 0, 0, 1] = 0
    ddI_cpl[..., 1, 0, 1, 0] = 0
    ddI_cpl[..., 1, 0, 1, 1] = 0
    ddI_cpl[..., 1, 0, 2, 0] = 0
    ddI_cpl[..., 1, 0, 2, 1] = 0
    ddI_cpl[..., 1, 1, 0, 0] = 0
    ddI_cpl[..., 1, 1, 0, 1] = x26
    ddI_cpl[..., 1, 1, 1, 0] = 0
    ddI_cpl[..., 1, 1, 1, 1] = x28
    ddI_cpl[..., 1, 1, 2, 0] = 0
    ddI_cpl[..., 1, 1, 2, 1] = -c2*x30
    ddI_shp = np.empty(_shape + (2, 2, 2, 2))
    ddI_shp[..., 0, 0, 0, 0] = 0
    ddI_shp[..., 0, 0, 0, 1] = 0
    ddI_shp[..., 0, 0, 1, 0] = 0
    ddI_shp[..., 0, 0, 1, 1] = 0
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


def inertia_blocks_with_d1(theta1, theta2, J, m1, m2, l):
    """inertia_blocks and inertia_blocks_d1 in one pass (shared subexpressions). Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(theta1.shape, theta2.shape, J.shape, m1.shape, m2.shape, l.shape)
    c1, s1 = np.cos(theta1), np.sin(theta1)
    c2, s2 = np.cos(theta2), np.sin(theta2)
    x0 = 2*m2
    x1 = c1**2
    x2 = m1 - m2
    x3 = c2**2
    x4 = -x2
    x5 = c1*s1
    x6 = c2*s2
    x7 = x2*x6 + x4*x5
    x8 = l*m2
    x9 = s1*x8
    x10 = -x9
    x11 = -s2*x8
    x12 = l*m1
    x13 = x12 - x8
    x14 = x10 + x11 + x13*x5 + x13*x6
    x15 = 2*m1
    x16 = c2*x8
    x17 = c1*x8
    x18 = -x17
    x19 = x1*x13 - x13*x3 + x16 + x18
    x20 = l**2
    x21 = x15*x20
    x22 = x0*x20
    x23 = m2*x20
    x24 = -m1*x20 + x23
    x25 = J + x23
    x26 = -2*m2 + x15
    x27 = -x26
    x28 = x1*x27 + x2
    x29 = -l*x0 + 2*x12
    x30 = -x12 + x8
    x31 = x1*x29 + x18 + x30
    x32 = -x29*x5 + x9
    x33 = x21 - x22
    x34 = -m1 + m2 + x26*x3
    x35 = -x16
    x36 = x29*x3 + x30 + x35
    x37 = x11 + x29*x6
    I_loc = np.empty(_shape + (3, 3))
    I_loc[..., 0, 0] = m1 + x0 + x1*x2 + x2*x3
    I_loc[..., 0, 1] = x7
    I_loc[..., 0, 2] = x14
    I_loc[..., 1, 0] = x7
    I_loc[..., 1, 1] = m2 + x1*x4 + x15 + x3*x4
    I_loc[..., 1, 2] = x19
    I_loc[..., 2, 0] = x14
    I_loc[..., 2, 1] = x19
    I_loc[..., 2, 2] = 3*J + c1*x22 + c2*x22 + x1*x24 + x21 + x22 + x24*x3
    I_cpl = np.empty(_shape + (3, 2))
    I_cpl[..., 0, 0] = x9
    I_cpl[..., 0, 1] = x11
    I_cpl[..., 1, 0] = x17
    I_cpl[..., 1, 1] = x16
    I_cpl[..., 2, 0] = -c1*x23 - x25
    I_cpl[..., 2, 1] = c2*x23 + x25
    I_shp = np.empty(_shape + (2, 2))
    I_shp[..., 0, 0] = x25
    I_shp[..., 0, 1] = 0
    I_shp[..., 1, 0] = 0
    I_shp[..., 1, 1] = x25
    dI_loc = np.empty(_shape + (2, 3, 3))
    dI_loc[..., 0, 0, 0] = x27*x5
    dI_loc[..., 0, 0, 1] = x28
    dI_loc[..., 0, 0, 2] = x31
    dI_loc[..., 0, 1, 0] = x28
    dI_loc[..., 0, 1, 1] = x26*x5
    dI_loc[..., 0, 1, 2] = x32
    dI_loc[..., 0, 2, 0] = x31
    dI_loc[..., 0, 2, 1] = x32
    dI_loc[..., 0, 2, 2] = -s1*x22 + x33*x5
    dI_loc[..., 1, 0, 0] = x27*x6
    dI_loc[..., 1, 0, 1] = x34
    dI_loc[..., 1, 0, 2] = x36
    dI_loc[..., 1, 1, 0] = x34
    dI_loc[..., 1, 1, 1] = x26*x6
    dI_loc[..., 1, 1, 2] = x37
    dI_loc[..., 1, 2, 0] = x36
    dI_loc[..., 1, 2, 1] = x37
    dI_loc[..., 1, 2, 2] = -s2*x22 + x33*x6
    dI_cpl = np.empty(_shape + (2, 3, 2))
    dI_cpl[..., 0, 0, 0] = x17
    dI_cpl[..., 0, 0, 1] = 0
    dI_cpl[..., 0, 1, 0] = x10
    dI_cpl[..., 0, 1, 1] = 0
    dI_cpl[..., 0, 2, 0] = s1*x23
    dI_cpl[..., 0, 2, 1] = 0
    dI_cpl[..., 1, 0, 0] = 0
    dI_cpl[..., 1, 0, 1] = x35
    dI_cpl[..., 1, 1, 0] = 0
    dI_cpl[..., 1, 1, 1] = x11
    dI_cpl[..., 1, 2, 0] = 0
    dI_cpl[..., 1, 2, 1] = -s2*x23
    dI_shp = np.empty(_shape + (2, 2, 2))
    dI_shp[..., 0, 0, 0] = 0
    dI_shp[..., 0, 0, 1] = 0
    dI_shp[..., 0, 1, 0] = 0
    dI_shp[..., 0, 1, 1] = 0
    dI_shp[..., 1, 0, 0] = 0
    dI_shp[..., 1, 0, 1] = 0
    dI_shp[..., 1, 1, 0] = 0
    dI_shp[..., 1, 1, 1] = 0
    return I_loc, I_cpl, I_shp, dI_loc, dI_cpl, dI_shp


def link_poses(theta1, theta2, l):
    """(phi, x, y) of each of the 3 links in this frame, (...,3,3). Arguments: theta1, theta2, l."""
    theta1, theta2, l, = _as_arrays(theta1, theta2, l)
    _shape = np.broadcast_shapes(theta1.shape, theta2.shape, l.shape)
    poses = np.empty(_shape + (3, 3))
    poses[..., 0, 0] = -theta1
    poses[..., 0, 1] = -l*(np.cos(theta1) + 1)
    poses[..., 0, 2] = l*np.sin(theta1)
    poses[..., 1, 0] = 0
    poses[..., 1, 1] = 0
    poses[..., 1, 2] = 0
    poses[..., 2, 0] = theta2
    poses[..., 2, 1] = l*(np.cos(theta2) + 1)
    poses[..., 2, 2] = l*np.sin(theta2)
    return poses


def point_middle_centre(theta1, theta2, l):
    """Position of the middle centre in this frame, (...,2). Arguments: theta1, theta2, l."""
    theta1, theta2, l, = _as_arrays(theta1, theta2, l)
    _shape = np.broadcast_shapes(theta1.shape, theta2.shape, l.shape)
    p = np.empty(_shape + (2,))
    p[..., 0] = 0
    p[..., 1] = 0
    return p
