"""Generated code: chain3, frame 'middle' (three-link perfect-fluid swimmer (Kanso et al. 2005), middle-link frame).

DO NOT EDIT. Regenerate with `geoflap derive`; `geoflap derive --check` fails when
this file is stale.

Source: derivations/*.py, sha256 6c9f2ce62cb4aae70f3700b229c7e1a392a0a7e70e9df98b7035885a96f82ba8
Group rows: x, y, beta; shape variables: alpha1, alpha2 (arguments theta1, theta2).
"""

import numpy as np

MODEL = 'chain3'
FRAME = 'middle'
GROUP_ROWS = ('x', 'y', 'beta')
N_LINKS = 3
POINTS = ('middle_centre',)
SOURCE_SHA256 = '6c9f2ce62cb4aae70f3700b229c7e1a392a0a7e70e9df98b7035885a96f82ba8'


def _as_arrays(*args):
    return tuple(np.asarray(a, dtype=float) for a in args)


def inertia_blocks(theta1, theta2, J, m1, m2, l):
    """Locked inertia (...,3,3), coupling (...,3,2), shape inertia (...,2,2). Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(theta1.shape, theta2.shape, J.shape, m1.shape, m2.shape, l.shape)
    x0 = np.cos(theta1)
    x1 = x0**2
    x2 = np.cos(theta2)
    x3 = x2**2
    x4 = np.sin(theta1)
    x5 = x4**2
    x6 = m2*x5
    x7 = np.sin(theta2)
    x8 = x7**2
    x9 = m2*x8
    x10 = np.sin(2*theta1)
    x11 = (1/2)*m1*x10
    x12 = (1/2)*m2
    x13 = x10*x12
    x14 = np.sin(2*theta2)
    x15 = -1/2*m1*x14 + x12*x14
    x16 = -x11 + x13 - x15
    x17 = m2*x4
    x18 = m2*x7
    x19 = l*(x11 - x13 - x15 - x17 - x18)
    x20 = m1*x5
    x21 = m1*x8
    x22 = m2*x0
    x23 = l*(m1*x8 + m2*x2 + m2*x5 - x20 - x22 - x9)
    x24 = l**2
    x25 = m2*x24
    x26 = x22*x24
    x27 = m2*x2
    x28 = x24*x27
    x29 = J + x25
    I_loc = np.empty(_shape + (3, 3))
    I_loc[..., 0, 0] = m1*x1 + m1*x3 + m1 + x6 + x9
    I_loc[..., 0, 1] = x16
    I_loc[..., 0, 2] = x19
    I_loc[..., 1, 0] = x16
    I_loc[..., 1, 1] = m2*x1 + m2*x3 + m2 + x20 + x21
    I_loc[..., 1, 2] = x23
    I_loc[..., 2, 0] = x19
    I_loc[..., 2, 1] = x23
    I_loc[..., 2, 2] = 3*J + x20*x24 + x21*x24 - x24*x6 - x24*x9 + 4*x25 + 2*x26 + 2*x28
    I_cpl = np.empty(_shape + (3, 2))
    I_cpl[..., 0, 0] = l*x17
    I_cpl[..., 0, 1] = -l*x18
    I_cpl[..., 1, 0] = l*x22
    I_cpl[..., 1, 1] = l*x27
    I_cpl[..., 2, 0] = -x26 - x29
    I_cpl[..., 2, 1] = x28 + x29
    I_shp = np.empty(_shape + (2, 2))
    I_shp[..., 0, 0] = x29
    I_shp[..., 0, 1] = 0
    I_shp[..., 1, 0] = 0
    I_shp[..., 1, 1] = x29
    return I_loc, I_cpl, I_shp


def inertia_blocks_d1(theta1, theta2, J, m1, m2, l):
    """First derivatives; axis -3 (or -3 of each block) is d/dtheta_j. Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(theta1.shape, theta2.shape, J.shape, m1.shape, m2.shape, l.shape)
    x0 = np.cos(theta1)
    x1 = np.sin(theta1)
    x2 = 2*x1
    x3 = m1*x0*x2
    x4 = -2*m2*x0*x1 + x3
    x5 = np.cos(2*theta1)
    x6 = m1*x5
    x7 = m2*x5
    x8 = -x6 + x7
    x9 = m2*x0
    x10 = l*(x6 - x7 - x9)
    x11 = m2*x1
    x12 = x2*x9
    x13 = l*(x11 + x12 - x3)
    x14 = l**2
    x15 = x11*x14
    x16 = np.cos(theta2)
    x17 = np.sin(theta2)
    x18 = 2*x17
    x19 = m1*x16*x18
    x20 = m2*x16
    x21 = x18*x20
    x22 = x19 - x21
    x23 = np.cos(2*theta2)
    x24 = m2*x23
    x25 = m1*x23 - x24
    x26 = l*(m1*x23 - x20 - x24)
    x27 = m2*x17
    x28 = l*(x19 - x21 - x27)
    x29 = x14*x27
    dI_loc = np.empty(_shape + (2, 3, 3))
    dI_loc[..., 0, 0, 0] = -x4
    dI_loc[..., 0, 0, 1] = x8
    dI_loc[..., 0, 0, 2] = x10
    dI_loc[..., 0, 1, 0] = x8
    dI_loc[..., 0, 1, 1] = x4
    dI_loc[..., 0, 1, 2] = x13
    dI_loc[..., 0, 2, 0] = x10
    dI_loc[..., 0, 2, 1] = x13
    dI_loc[..., 0, 2, 2] = 2*m1*x0*x1*x14 - x12*x14 - 2*x15
    dI_loc[..., 1, 0, 0] = -x22
    dI_loc[..., 1, 0, 1] = x25
    dI_loc[..., 1, 0, 2] = x26
    dI_loc[..., 1, 1, 0] = x25
    dI_loc[..., 1, 1, 1] = x22
    dI_loc[..., 1, 1, 2] = x28
    dI_loc[..., 1, 2, 0] = x26
    dI_loc[..., 1, 2, 1] = x28
    dI_loc[..., 1, 2, 2] = 2*m1*x14*x16*x17 - x14*x21 - 2*x29
    dI_cpl = np.empty(_shape + (2, 3, 2))
    dI_cpl[..., 0, 0, 0] = l*x9
    dI_cpl[..., 0, 0, 1] = 0
    dI_cpl[..., 0, 1, 0] = -l*x11
    dI_cpl[..., 0, 1, 1] = 0
    dI_cpl[..., 0, 2, 0] = x15
    dI_cpl[..., 0, 2, 1] = 0
    dI_cpl[..., 1, 0, 0] = 0
    dI_cpl[..., 1, 0, 1] = -l*x20
    dI_cpl[..., 1, 1, 0] = 0
    dI_cpl[..., 1, 1, 1] = -l*x27
    dI_cpl[..., 1, 2, 0] = 0
    dI_cpl[..., 1, 2, 1] = -x29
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
    x0 = np.sin(theta1)
    x1 = x0**2
    x2 = 2*m1
    x3 = x1*x2
    x4 = np.cos(theta1)
    x5 = x4**2
    x6 = 2*m2
    x7 = x5*x6
    x8 = -x1*x6 - x2*x5 + x3 + x7
    x9 = np.sin(2*theta1)
    x10 = x2*x9
    x11 = x6*x9
    x12 = x10 - x11
    x13 = m2*x0
    x14 = l*(-x10 + x11 + x13)
    x15 = m2*x4
    x16 = l*(x15 + x8)
    x17 = l**2
    x18 = x15*x17
    x19 = np.sin(theta2)
    x20 = x19**2
    x21 = x2*x20
    x22 = np.cos(theta2)
    x23 = x22**2
    x24 = x23*x6
    x25 = -x2*x23 - x20*x6 + x21 + x24
    x26 = np.sin(2*theta2)
    x27 = x2*x26
    x28 = 2*m2*x26 - x27
    x29 = m2*x19
    x30 = l*(x26*x6 - x27 + x29)
    x31 = m2*x22
    x32 = l*(-x25 - x31)
    x33 = x17*x31
    ddI_loc = np.empty(_shape + (2, 2, 3, 3))
    ddI_loc[..., 0, 0, 0, 0] = x8
    ddI_loc[..., 0, 0, 0, 1] = x12
    ddI_loc[..., 0, 0, 0, 2] = x14
    ddI_loc[..., 0, 0, 1, 0] = x12
    ddI_loc[..., 0, 0, 1, 1] = -x8
    ddI_loc[..., 0, 0, 1, 2] = x16
    ddI_loc[..., 0, 0, 2, 0] = x14
    ddI_loc[..., 0, 0, 2, 1] = x16
    ddI_loc[..., 0, 0, 2, 2] = 2*m1*x17*x5 + 2*m2*x1*x17 - x17*x3 - x17*x7 - 2*x18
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
    ddI_loc[..., 1, 1, 0, 0] = x25
    ddI_loc[..., 1, 1, 0, 1] = x28
    ddI_loc[..., 1, 1, 0, 2] = x30
    ddI_loc[..., 1, 1, 1, 0] = x28
    ddI_loc[..., 1, 1, 1, 1] = -x25
    ddI_loc[..., 1, 1, 1, 2] = x32
    ddI_loc[..., 1, 1, 2, 0] = x30
    ddI_loc[..., 1, 1, 2, 1] = x32
    ddI_loc[..., 1, 1, 2, 2] = 2*m1*x17*x23 + 2*m2*x17*x20 - x17*x21 - x17*x24 - 2*x33
    ddI_cpl = np.empty(_shape + (2, 2, 3, 2))
    ddI_cpl[..., 0, 0, 0, 0] = -l*x13
    ddI_cpl[..., 0, 0, 0, 1] = 0
    ddI_cpl[..., 0, 0, 1, 0] = -l*x15
    ddI_cpl[..., 0, 0, 1, 1] = 0
    ddI_cpl[..., 0, 0, 2, 0] = x18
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
    ddI_cpl[..., 1, 1, 0, 1] = l*x29
    ddI_cpl[..., 1, 1, 1, 0] = 0
    ddI_cpl[..., 1, 1, 1, 1] = -l*x31
    ddI_cpl[..., 1, 1, 2, 0] = 0
    ddI_cpl[..., 1, 1, 2, 1] = -x33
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
