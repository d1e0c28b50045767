"""Generated code: flapper4, frame 'middle-se2' (symmetric four-link flapper of Ross (2006)).

DO NOT EDIT. Regenerate with `geoflap derive`; `geoflap derive --check` fails when
this file is stale.

Source: derivations/*.py, sha256 14ad4d2682af819316d10ed25be252831954772e9ff5ed0896f3d9ba7288573f
Group rows: x, y, beta; shape variables: theta1, theta2 (arguments theta1, theta2).
Inertia blocks are polynomials in c1, s1 = cos, sin(theta1) and c2, s2 = cos, sin(theta2/2).
"""

import numpy as np

MODEL = 'flapper4'
FRAME = 'middle-se2'
GROUP_ROWS = ('x', 'y', 'beta')
N_LINKS = 4
POINTS = ('middle_joint',)
SOURCE_SHA256 = '14ad4d2682af819316d10ed25be252831954772e9ff5ed0896f3d9ba7288573f'


def _as_arrays(*args):
    return tuple(np.asarray(a, dtype=float) for a in args)


def inertia_blocks(theta1, theta2, J, m1, m2, l):
    """Locked inertia (...,3,3), coupling (...,3,2), shape inertia (...,2,2). Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(theta1.shape, theta2.shape, J.shape, m1.shape, m2.shape, l.shape)
    c1, s1 = np.cos(theta1), np.sin(theta1)
    c2, s2 = np.cos(0.5 * theta2), np.sin(0.5 * theta2)
    x0 = c1**2
    x1 = 2*m1
    x2 = -2*m2 + x1
    x3 = 4*m1
    x4 = 4*m2
    x5 = x3 - x4
    x6 = c2**2*x0
    x7 = -x5
    x8 = c1*c2
    x9 = s1*x8
    x10 = s2*x9
    x11 = 2*m2
    x12 = x1 + x11
    x13 = l*x11
    x14 = l*x3
    x15 = -l*x4 + x14
    x16 = -c1*s2*x13 - c2*s1*x13 + s2*x0*x15 + s2*(-x13 - x14) + x15*x9
    x17 = l**2
    x18 = 8*m1*x17
    x19 = m2*x17
    x20 = s1*s2
    x21 = l*m2
    x22 = l*x1
    x23 = -x13 + x22
    x24 = x11*x17
    x25 = J + c1*x24 + x19
    x26 = x1*x17
    I_loc = np.empty(_shape + (3, 3))
    I_loc[..., 0, 0] = -x0*x2 + x10*x7 + x12 + x5*x6
    I_loc[..., 0, 1] = 0
    I_loc[..., 0, 2] = x16
    I_loc[..., 1, 0] = 0
    I_loc[..., 1, 1] = x0*x2 + x10*x5 + x12 + x6*x7
    I_loc[..., 1, 2] = 0
    I_loc[..., 2, 0] = x16
    I_loc[..., 2, 1] = 0
    I_loc[..., 2, 2] = 4*J + 8*c1*x19 + x0*(8*m2*x17 - x18) + x17*x4 + x18
    I_cpl = np.empty(_shape + (3, 2))
    I_cpl[..., 0, 0] = 0
    I_cpl[..., 0, 1] = 0
    I_cpl[..., 1, 0] = -x13*x20 + x13*x8
    I_cpl[..., 1, 1] = c1*x20*x23 - c2*x0*x23 + c2*(x21 + x22) - x20*x21 + x21*x8
    I_cpl[..., 2, 0] = 0
    I_cpl[..., 2, 1] = 0
    I_shp = np.empty(_shape + (2, 2))
    I_shp[..., 0, 0] = 2*J + x24
    I_shp[..., 0, 1] = x25
    I_shp[..., 1, 0] = x25
    I_shp[..., 1, 1] = x0*(2*m2*x17 - x26) + x25 + x26
    return I_loc, I_cpl, I_shp


def inertia_blocks_d1(theta1, theta2, J, m1, m2, l):
    """First derivatives; axis -3 (or -3 of each block) is d/dtheta_j. Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(theta1.shape, theta2.shape, J.shape, m1.shape, m2.shape, l.shape)
    c1, s1 = np.cos(theta1), np.sin(theta1)
    c2, s2 = np.cos(0.5 * theta2), np.sin(0.5 * theta2)
    x0 = 4*m1
    x1 = 4*m2
    x2 = x0 - x1
    x3 = c1*s1
    x4 = x2*x3
    x5 = c2*s2
    x6 = x2*x5
    x7 = 8*m1
    x8 = -8*m2 + x7
    x9 = -x8
    x10 = c2**2
    x11 = x10*x3
    x12 = c1**2
    x13 = x12*x5
    x14 = 2*m2
    x15 = l*x14
    x16 = c1*x15
    x17 = s1*x15
    x18 = -4*l*m2 + l*x0
    x19 = 8*m2
    x20 = -l*x19 + l*x7
    x21 = c2*x12
    x22 = -c2*x16 - c2*x18 + s2*x17 - s2*x20*x3 + x20*x21
    x23 = -x2
    x24 = x23*x3
    x25 = x23*x5
    x26 = l**2
    x27 = s1*x26
    x28 = 16*x26
    x29 = 2*m1
    x30 = -x14 + x29
    x31 = l*m2
    x32 = s2*x31
    x33 = c2*x31
    x34 = l*x29
    x35 = -x15 + x34
    x36 = -s2*x35
    x37 = -c1*x33 + c2*(-x31 - x34) + s1*x32 + x21*x35 + x3*x36
    x38 = c1*x32
    x39 = s1*x33
    x40 = c2*x3
    x41 = s2*x12
    x42 = (1/2)*x31
    x43 = l*m1
    x44 = -x31 + x43
    x45 = -x14*x27
    dI_loc = np.empty(_shape + (2, 3, 3))
    dI_loc[..., 0, 0, 0] = x11*x9 + x13*x9 + x4 + x6
    dI_loc[..., 0, 0, 1] = 0
    dI_loc[..., 0, 0, 2] = x22
    dI_loc[..., 0, 1, 0] = 0
    dI_loc[..., 0, 1, 1] = x11*x8 + x13*x8 + x24 + x25
    dI_loc[..., 0, 1, 2] = 0
    dI_loc[..., 0, 2, 0] = x22
    dI_loc[..., 0, 2, 1] = 0
    dI_loc[..., 0, 2, 2] = -x19*x27 + x3*(m1*x28 - m2*x28)
    dI_loc[..., 1, 0, 0] = x10*x24 + x12*x25 + x3*x30
    dI_loc[..., 1, 0, 1] = 0
    dI_loc[..., 1, 0, 2] = x37
    dI_loc[..., 1, 1, 0] = 0
    dI_loc[..., 1, 1, 1] = x10*x4 + x12*x6 - x3*x30
    dI_loc[..., 1, 1, 2] = 0
    dI_loc[..., 1, 2, 0] = x37
    dI_loc[..., 1, 2, 1] = 0
    dI_loc[..., 1, 2, 2] = 0
    dI_cpl = np.empty(_shape + (2, 3, 2))
    dI_cpl[..., 0, 0, 0] = 0
    dI_cpl[..., 0, 0, 1] = 0
    dI_cpl[..., 0, 1, 0] = -c2*x17 - s2*x16
    dI_cpl[..., 0, 1, 1] = x18*x40 + x18*x41 + x36 - x38 - x39
    dI_cpl[..., 0, 2, 0] = 0
    dI_cpl[..., 0, 2, 1] = 0
    dI_cpl[..., 1, 0, 0] = 0
    dI_cpl[..., 1, 0, 1] = 0
    dI_cpl[..., 1, 1, 0] = -x38 - x39
    dI_cpl[..., 1, 1, 1] = -c1*s2*x42 - c2*s1*x42 + s2*(-x42 - x43) + x40*x44 + x41*x44
    dI_cpl[..., 1, 2, 0] = 0
    dI_cpl[..., 1, 2, 1] = 0
    dI_shp = np.empty(_shape + (2, 2, 2))
    dI_shp[..., 0, 0, 0] = 0
    dI_shp[..., 0, 0, 1] = x45
    dI_shp[..., 0, 1, 0] = x45
    dI_shp[..., 0, 1, 1] = x3*(x0*x26 - x1*x26) + x45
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
    c2, s2 = np.cos(0.5 * theta2), np.sin(0.5 * theta2)
    x0 = 4*m1
    x1 = 4*m2
    x2 = c1**2
    x3 = 8*m1
    x4 = 8*m2
    x5 = x3 - x4
    x6 = x2*x5
    x7 = c2**2
    x8 = 16*m1
    x9 = -16*m2 + x8
    x10 = c1*s1
    x11 = c2*x10
    x12 = s2*x11
    x13 = -x9
    x14 = x2*x7
    x15 = 2*m2
    x16 = l*x15
    x17 = c1*s2
    x18 = c2*s1
    x19 = l*x3 - l*x4
    x20 = 16*l*m2 - l*x8
    x21 = s2*x2
    x22 = s2*x19 + x11*x20 + x16*x17 + x16*x18 + x20*x21
    x23 = -x5
    x24 = x2*x23
    x25 = x0 - x1
    x26 = l**2
    x27 = x26*x4
    x28 = 32*x26
    x29 = 2*m1
    x30 = x2*x25
    x31 = x12*x5 + x15 + x24*x7 + x25*x7 - x29 + x30
    x32 = l*m2
    x33 = s2*x32
    x34 = c2*x32
    x35 = l*x29 - x16
    x36 = 4*l*m2 - l*x0
    x37 = c2*x36
    x38 = c1*x33 + s1*x34 + s2*x35 + x10*x37 + x21*x36
    x39 = -x25
    x40 = x2*x39
    x41 = -x15 + x29
    x42 = x12*x23 + x39*x7 + x40 + x41 + x6*x7
    x43 = (1/2)*x32
    x44 = l*m1
    x45 = l*m2 - x44
    x46 = c2*x45
    x47 = s2*(x43 + x44) + x10*x46 + x17*x43 + x18*x43 + x21*x45
    x48 = c1*c2
    x49 = c1*x34
    x50 = s2*x10
    x51 = c2*x2
    x52 = l*m2*s1*s2 - x49
    x53 = x43*x48
    x54 = s1*s2
    x55 = -x35*x50 + x35*x51 + x43*x54 + x46 - x53
    x56 = (1/4)*x32
    x57 = (1/2)*x44
    x58 = -x43 + x57
    x59 = -c1*x15*x26
    ddI_loc = np.empty(_shape + (2, 2, 3, 3))
    ddI_loc[..., 0, 0, 0, 0] = -x0 + x1 + x12*x9 + x13*x14 + x5*x7 + x6
    ddI_loc[..., 0, 0, 0, 1] = 0
    ddI_loc[..., 0, 0, 0, 2] = x22
    ddI_loc[..., 0, 0, 1, 0] = 0
    ddI_loc[..., 0, 0, 1, 1] = x12*x13 + x14*x9 + x23*x7 + x24 + x25
    ddI_loc[..., 0, 0, 1, 2] = 0
    ddI_loc[..., 0, 0, 2, 0] = x22
    ddI_loc[..., 0, 0, 2, 1] = 0
    ddI_loc[..., 0, 0, 2, 2] = -c1*x27 + 16*m2*x26 + x2*(m1*x28 - m2*x28) - x26*x8
    ddI_loc[..., 0, 1, 0, 0] = x31
    ddI_loc[..., 0, 1, 0, 1] = 0
    ddI_loc[..., 0, 1, 0, 2] = x38
    ddI_loc[..., 0, 1, 1, 0] = 0
    ddI_loc[..., 0, 1, 1, 1] = x42
    ddI_loc[..., 0, 1, 1, 2] = 0
    ddI_loc[..., 0, 1, 2, 0] = x38
    ddI_loc[..., 0, 1, 2, 1] = 0
    ddI_loc[..., 0, 1, 2, 2] = 0
    ddI_loc[..., 1, 0, 0, 0] = x31
    ddI_loc[..., 1, 0, 0, 1] = 0
    ddI_loc[..., 1, 0, 0, 2] = x38
    ddI_loc[..., 1, 0, 1, 0] = 0
    ddI_loc[..., 1, 0, 1, 1] = x42
    ddI_loc[..., 1, 0, 1, 2] = 0
    ddI_loc[..., 1, 0, 2, 0] = x38
    ddI_loc[..., 1, 0, 2, 1] = 0
    ddI_loc[..., 1, 0, 2, 2] = 0
    ddI_loc[..., 1, 1, 0, 0] = x12*x25 + x2*x41 + x40*x7
    ddI_loc[..., 1, 1, 0, 1] = 0
    ddI_loc[..., 1, 1, 0, 2] = x47
    ddI_loc[..., 1, 1, 1, 0] = 0
    ddI_loc[..., 1, 1, 1, 1] = x12*x39 - x2*x41 + x30*x7
    ddI_loc[..., 1, 1, 1, 2] = 0
    ddI_loc[..., 1, 1, 2, 0] = x47
    ddI_loc[..., 1, 1, 2, 1] = 0
    ddI_loc[..., 1, 1, 2, 2] = 0
    ddI_cpl = np.empty(_shape + (2, 2, 3, 2))
    ddI_cpl[..., 0, 0, 0, 0] = 0
    ddI_cpl[..., 0, 0, 0, 1] = 0
    ddI_cpl[..., 0, 0, 1, 0] = 2*l*m2*s1*s2 - x16*x48
    ddI_cpl[..., 0, 0, 1, 1] = s1*x33 - x19*x50 + x19*x51 + x37 - x49
    ddI_cpl[..., 0, 0, 2, 0] = 0
    ddI_cpl[..., 0, 0, 2, 1] = 0
    ddI_cpl[..., 0, 1, 0, 0] = 0
    ddI_cpl[..., 0, 1, 0, 1] = 0
    ddI_cpl[..., 0, 1, 1, 0] = x52
    ddI_cpl[..., 0, 1, 1, 1] = x55
    ddI_cpl[..., 0, 1, 2, 0] = 0
    ddI_cpl[..., 0, 1, 2, 1] = 0
    ddI_cpl[..., 1, 0, 0, 0] = 0
    ddI_cpl[..., 1, 0, 0, 1] = 0
    ddI_cpl[..., 1, 0, 1, 0] = x52
    ddI_cpl[..., 1, 0, 1, 1] = x55
    ddI_cpl[..., 1, 0, 2, 0] = 0
    ddI_cpl[..., 1, 0, 2, 1] = 0
    ddI_cpl[..., 1, 1, 0, 0] = 0
    ddI_cpl[..., 1, 1, 0, 1] = 0
    ddI_cpl[..., 1, 1, 1, 0] = (1/2)*l*m2*s1*s2 - x53
    ddI_cpl[..., 1, 1, 1, 1] = c2*(-x56 - x57) - x48*x56 - x50*x58 + x51*x58 + x54*x56
    ddI_cpl[..., 1, 1, 2, 0] = 0
    ddI_cpl[..., 1, 1, 2, 1] = 0
    ddI_shp = np.empty(_shape + (2, 2, 2, 2))
    ddI_shp[..., 0, 0, 0, 0] = 0
    ddI_shp[..., 0, 0, 0, 1] = x59
    ddI_shp[..., 0, 0, 1, 0] = x59
    ddI_shp[..., 0, 0, 1, 1] = -x0*x26 + x1*x26 + x2*(x26*x3 - x27) + x59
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
    """(phi, x, y) of each of the 4 links in this frame, (...,4,3). Arguments: theta1, theta2, l."""
    theta1, theta2, l, = _as_arrays(theta1, theta2, l)
    _shape = np.broadcast_shapes(theta1.shape, theta2.shape, l.shape)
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
    _shape = np.broadcast_shapes(theta1.shape, theta2.shape, l.shape)
    p = np.empty(_shape + (2,))
    p[..., 0] = 0
    p[..., 1] = 0
    return p
