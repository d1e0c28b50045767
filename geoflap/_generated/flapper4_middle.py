"""Generated code: flapper4, frame 'middle' (symmetric four-link flapper of Ross (2006)).

DO NOT EDIT. Regenerate with `geoflap derive`; `geoflap derive --check` fails when
this file is stale.

Source: derivations/*.py, sha256 6c9f2ce62cb4aae70f3700b229c7e1a392a0a7e70e9df98b7035885a96f82ba8
Group rows: y; shape variables: theta1, theta2 (arguments theta1, theta2).
"""

import numpy as np

MODEL = 'flapper4'
FRAME = 'middle'
GROUP_ROWS = ('y',)
N_LINKS = 4
POINTS = ('middle_joint',)
SOURCE_SHA256 = '6c9f2ce62cb4aae70f3700b229c7e1a392a0a7e70e9df98b7035885a96f82ba8'


def _as_arrays(*args):
    return tuple(np.asarray(a, dtype=float) for a in args)


def inertia_blocks(theta1, theta2, J, m1, m2, l):
    """Locked inertia (...,1,1), coupling (...,1,2), shape inertia (...,2,2). Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(theta1.shape, theta2.shape, J.shape, m1.shape, m2.shape, l.shape)
    x0 = (1/2)*theta2
    x1 = np.sin(x0)
    x2 = x1**2
    x3 = 2*m1
    x4 = x2*x3
    x5 = np.cos(x0)
    x6 = x5**2
    x7 = 2*m2
    x8 = theta1 + x0
    x9 = np.sin(x8)
    x10 = x9**2
    x11 = x10*x3
    x12 = np.cos(x8)
    x13 = x12**2
    x14 = x13*x7
    x15 = l*m2
    x16 = x12**3
    x17 = l*x5
    x18 = x10*x12
    x19 = 2*theta1
    x20 = -1/2*np.cos((3/2)*theta2 + x19) + (1/2)*np.cos(x0 + x19)
    x21 = l**2
    x22 = m2*x21
    x23 = 2*x22
    x24 = J + x22 + x23*np.cos(theta1)
    x25 = (1/2)*x22
    x26 = x23*x5
    x27 = np.cos(x19) - np.cos(2*(theta1 + theta2))
    x28 = x13*x23
    I_loc = np.empty(_shape + (1, 1))
    I_loc[..., 0, 0] = x11 + x14 + x4 + x6*x7
    I_cpl = np.empty(_shape + (1, 2))
    I_cpl[..., 0, 0] = l*x12*x7
    I_cpl[..., 0, 1] = -l*m1*x20 + x11*x17 + x14*x17 + x15*x16 + x15*x18 + x15*x2*x5 + x15*x20 + x15*x5**3
    I_shp = np.empty(_shape + (2, 2))
    I_shp[..., 0, 0] = 2*J + x23
    I_shp[..., 0, 1] = x24
    I_shp[..., 1, 0] = x24
    I_shp[..., 1, 1] = J - 1/2*m1*x21*x27 + x1**4*x25 + x1*x23*x9**3 + x1*x28*x9 + x10*x13*x22 + x10*x2*x23 + x11*x21*x6 + x12**4*x25 + x13*x21*x4 + x16*x26 + x18*x26 + (1/8)*x22*(1 - np.cos(2*theta2)) + x25*x27 + x25*x5**4 + x25*x9**4 + x28*x6
    return I_loc, I_cpl, I_shp


def inertia_blocks_d1(theta1, theta2, J, m1, m2, l):
    """First derivatives; axis -3 (or -3 of each block) is d/dtheta_j. Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(theta1.shape, theta2.shape, J.shape, m1.shape, m2.shape, l.shape)
    x0 = (1/2)*theta2
    x1 = theta1 + x0
    x2 = np.sin(x1)
    x3 = np.cos(x1)
    x4 = x2*x3
    x5 = 4*x4
    x6 = m1*x5
    x7 = m2*x5
    x8 = np.cos(x0)
    x9 = np.sin(x0)
    x10 = x8*x9
    x11 = 2*m1
    x12 = x10*x11
    x13 = 2*m2
    x14 = x10*x13
    x15 = x11*x4
    x16 = x13*x4
    x17 = l*m2
    x18 = x17*x2
    x19 = 2*x18
    x20 = x2**3
    x21 = x17*x20
    x22 = x3**2
    x23 = x18*x22
    x24 = x3*x8
    x25 = 2*theta1
    x26 = np.sin(x0 + x25)
    x27 = np.sin((3/2)*theta2 + x25)
    x28 = -2*x26 + 2*x27
    x29 = l*m1
    x30 = x9**3
    x31 = (1/2)*x17
    x32 = x8**2
    x33 = x2**2
    x34 = -1/2*x26 + (3/2)*x27
    x35 = l**2
    x36 = x13*x35
    x37 = -x36*np.sin(theta1)
    x38 = x36*x8
    x39 = np.sin(2*(theta1 + theta2))
    x40 = 2*x39 - 2*np.sin(x25)
    x41 = x9**2
    x42 = m2*x35
    x43 = x35*x39
    x44 = x12*x35
    x45 = x14*x35
    x46 = x15*x35
    x47 = x16*x35
    dI_loc = np.empty(_shape + (2, 1, 1))
    dI_loc[..., 0, 0, 0] = x6 - x7
    dI_loc[..., 1, 0, 0] = x12 - x14 + x15 - x16
    dI_cpl = np.empty(_shape + (2, 1, 2))
    dI_cpl[..., 0, 0, 0] = -x19
    dI_cpl[..., 0, 0, 1] = 4*l*m1*x2*x3*x8 + (1/2)*l*m2*x28 - 4*x18*x24 - x21 - x23 - 1/2*x28*x29
    dI_cpl[..., 1, 0, 0] = -x18
    dI_cpl[..., 1, 0, 1] = 2*l*m1*x2*x3*x8 + (1/2)*l*m2*x34 - x17*x22*x9 - x19*x24 - 1/2*x21 - 1/2*x23 - x29*x33*x9 - 1/2*x29*x34 - x30*x31 - x31*x32*x9
    dI_shp = np.empty(_shape + (2, 2, 2))
    dI_shp[..., 0, 0, 0] = 0
    dI_shp[..., 0, 0, 1] = x37
    dI_shp[..., 0, 1, 0] = x37
    dI_shp[..., 0, 1, 1] = 4*m1*x2*x3*x32*x35 - 1/2*m1*x35*x40 + 4*m2*x2*x3*x35*x41 + 2*m2*x3**3*x35*x9 + 2*m2*x3*x33*x35*x9 + (1/2)*m2*x35*x40 - x2*x22*x38 - x20*x38 - x32*x35*x7 - x35*x41*x6
    dI_shp[..., 1, 0, 0] = 0
    dI_shp[..., 1, 0, 1] = 0
    dI_shp[..., 1, 1, 0] = 0
    dI_shp[..., 1, 1, 1] = -m1*x43 + m2*x43 + x22*x44 - x22*x45 + x30*x42*x8 + x32*x46 - x32*x47 - x33*x44 + x33*x45 - x41*x46 + x41*x47 - x42*x8**3*x9 + (1/4)*x42*np.sin(2*theta2)
    return dI_loc, dI_cpl, dI_shp


def inertia_blocks_d2(theta1, theta2, J, m1, m2, l):
    """Second derivatives d2/dtheta_i dtheta_j before the block axes. Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(theta1.shape, theta2.shape, J.shape, m1.shape, m2.shape, l.shape)
    x0 = (1/2)*theta2
    x1 = theta1 + x0
    x2 = np.sin(x1)
    x3 = x2**2
    x4 = m1*x3
    x5 = 4*x4
    x6 = np.cos(x1)
    x7 = x6**2
    x8 = m2*x7
    x9 = 4*x8
    x10 = 2*x4
    x11 = 2*x8
    x12 = 2*m1*x7 + 2*m2*x3 - x10 - x11
    x13 = np.sin(x0)
    x14 = x13**2
    x15 = m1*x14
    x16 = np.cos(x0)
    x17 = x16**2
    x18 = m2*x17
    x19 = l*m2
    x20 = x19*x6
    x21 = x6**3
    x22 = x19*x21
    x23 = l*x16
    x24 = m2*x3
    x25 = l*x24*x6
    x26 = 2*theta1
    x27 = np.cos(x0 + x26)
    x28 = np.cos((3/2)*theta2 + x26)
    x29 = -4*x27 + 4*x28
    x30 = l*m1
    x31 = -x20
    x32 = -x27 + 3*x28
    x33 = x13*x2
    x34 = x33*x6
    x35 = -2*l*m2*x13*x2*x6 + 2*x30*x34
    x36 = 2*l*m1*x16*x7 + 2*l*m2*x16*x3 + (1/2)*l*m2*x32 - x10*x23 - x11*x23 - 1/2*x22 - 1/2*x25 - 1/2*x30*x32 - x35
    x37 = -1/4*x27 + (9/4)*x28
    x38 = m2*x14
    x39 = (3/2)*x23
    x40 = l**2
    x41 = m2*x40
    x42 = 2*x41
    x43 = -x42*np.cos(theta1)
    x44 = m1*x7
    x45 = x14*x40
    x46 = m1*x17
    x47 = 4*x40
    x48 = x3*x47
    x49 = np.cos(2*(theta1 + theta2))
    x50 = 4*x49 - 4*np.cos(x26)
    x51 = m1*x40
    x52 = 2*x24
    x53 = 2*x40
    x54 = x3*x53
    x55 = x53*x7
    x56 = x17*x40
    x57 = 8*x16*x34
    x58 = x15*x54 - x18*x55 - x38*x54 + x38*x55 + x41*x57 + x42*x49 - 2*x44*x45 - x46*x54 + x46*x55 - 2*x49*x51 - x51*x57 + x52*x56
    x59 = (1/2)*x41
    ddI_loc = np.empty(_shape + (2, 2, 1, 1))
    ddI_loc[..., 0, 0, 0, 0] = 4*m1*x7 + 4*m2*x3 - x5 - x9
    ddI_loc[..., 0, 1, 0, 0] = x12
    ddI_loc[..., 1, 0, 0, 0] = x12
    ddI_loc[..., 1, 1, 0, 0] = m1*x17 + m1*x7 + m2*x14 + m2*x3 - x15 - x18 - x4 - x8
    ddI_cpl = np.empty(_shape + (2, 2, 1, 2))
    ddI_cpl[..., 0, 0, 0, 0] = -2*x20
    ddI_cpl[..., 0, 0, 0, 1] = 4*l*m1*x16*x7 + 4*l*m2*x16*x3 + (1/2)*l*m2*x29 - x22 - x23*x5 - x23*x9 - x25 - 1/2*x29*x30
    ddI_cpl[..., 0, 1, 0, 0] = x31
    ddI_cpl[..., 0, 1, 0, 1] = x36
    ddI_cpl[..., 1, 0, 0, 0] = x31
    ddI_cpl[..., 1, 0, 0, 1] = x36
    ddI_cpl[..., 1, 1, 0, 0] = -1/2*x20
    ddI_cpl[..., 1, 1, 0, 1] = l*m1*x16*x7 + l*m2*x16*x3 + (1/2)*l*m2*x37 - 1/4*x16**3*x19 - 1/4*x22 - 1/4*x23*x38 - 1/4*x25 - 1/2*x30*x37 - x35 - x39*x4 - x39*x8
    ddI_shp = np.empty(_shape + (2, 2, 2, 2))
    ddI_shp[..., 0, 0, 0, 0] = 0
    ddI_shp[..., 0, 0, 0, 1] = x43
    ddI_shp[..., 0, 0, 1, 0] = x43
    ddI_shp[..., 0, 0, 1, 1] = 4*m1*x14*x3*x40 + 4*m1*x17*x40*x7 + 4*m2*x14*x40*x7 + 4*m2*x17*x3*x40 + (1/2)*m2*x40*x50 - x11*x33*x40 - x13*x2**3*x42 - x16*x21*x42 - x16*x40*x52*x6 - x18*x47*x7 - x38*x48 - 4*x44*x45 - x46*x48 - 1/2*x50*x51
    ddI_shp[..., 0, 1, 0, 0] = 0
    ddI_shp[..., 0, 1, 0, 1] = 0
    ddI_shp[..., 0, 1, 1, 0] = 0
    ddI_shp[..., 0, 1, 1, 1] = x58
    ddI_shp[..., 1, 0, 0, 0] = 0
    ddI_shp[..., 1, 0, 0, 1] = 0
    ddI_shp[..., 1, 0, 1, 0] = 0
    ddI_shp[..., 1, 0, 1, 1] = x58
    ddI_shp[..., 1, 1, 0, 0] = 0
    ddI_shp[..., 1, 1, 0, 1] = 0
    ddI_shp[..., 1, 1, 1, 0] = 0
    ddI_shp[..., 1, 1, 1, 1] = -x13**4*x59 - x16**4*x59 + 3*x38*x56 + x58 + x59*np.cos(2*theta2)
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


def connection(theta1, theta2, J, m1, m2, l):
    """Closed-form connection A = I_cpl / I_loc, (...,1,2). Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(theta1.shape, theta2.shape, J.shape, m1.shape, m2.shape, l.shape)
    x0 = (1/2)*theta2
    x1 = theta1 + x0
    x2 = np.cos(x1)
    x3 = np.sin(x0)**2
    x4 = np.cos(x0)
    x5 = np.sin(x1)**2
    x6 = m1*x5
    x7 = m2*x2**2
    x8 = l/(m1*x3 + m2*x4**2 + x6 + x7)
    x9 = 2*m2
    x10 = 4*x4
    x11 = 2*theta1
    x12 = -np.cos((3/2)*theta2 + x11) + np.cos(x0 + x11)
    A = np.empty(_shape + (1, 2))
    A[..., 0, 0] = m2*x2*x8
    A[..., 0, 1] = (1/4)*x8*(-m1*x12 + m2*x12 + x10*x6 + x10*x7 + x2**3*x9 + x2*x5*x9 + x3*x4*x9 + x4**3*x9)
    return A


def exterior_derivative(theta1, theta2, J, m1, m2, l):
    """Closed-form dA = dA_2/dtheta1 - dA_1/dtheta2, (...,1). Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(theta1.shape, theta2.shape, J.shape, m1.shape, m2.shape, l.shape)
    x0 = (1/2)*theta2
    x1 = theta1 + x0
    x2 = np.sin(x1)
    x3 = np.sin(x0)
    x4 = x3**2
    x5 = np.cos(x0)
    x6 = x2**2
    x7 = m1*x6
    x8 = np.cos(x1)
    x9 = m2*x8**2
    x10 = m1*x4 + m2*x5**2 + x7 + x9
    x11 = l/x10
    x12 = x2*x8
    x13 = m1*x12
    x14 = l/x10**2
    x15 = 2*m2
    x16 = 2*theta1
    x17 = x0 + x16
    x18 = (3/2)*theta2 + x16
    x19 = -2*np.sin(x17) + 2*np.sin(x18)
    x20 = 4*x5
    x21 = np.cos(x17) - np.cos(x18)
    dA = np.empty(_shape + (1,))
    dA[..., 0] = (1/2)*m2*x11*x2 - m2*x14*x8*(-m1*x3*x5 + m2*x2*x8 + m2*x3*x5 - x13) + (1/4)*x11*(-m1*x19 + 8*m1*x2*x5*x8 - 8*m2*x12*x5 + m2*x19 - x15*x2**3 - 2*x2*x9) + (1/4)*x14*(2*m2*x2*x8 - 2*x13)*(-m1*x21 + m2*x21 + x15*x4*x5 + x15*x5**3 + x15*x6*x8 + x15*x8**3 + x20*x7 + x20*x9)
    return dA


def reduced_metric(theta1, theta2, J, m1, m2, l):
    """Closed-form reduced metric M = I_shp - I_cpl^T I_cpl / I_loc. Arguments: theta1, theta2 (rad, arrays broadcast together), J, m1, m2, l."""
    theta1, theta2, J, m1, m2, l, = _as_arrays(theta1, theta2, J, m1, m2, l)
    _shape = np.broadcast_shapes(theta1.shape, theta2.shape, J.shape, m1.shape, m2.shape, l.shape)
    x0 = l**2
    x1 = m2*x0
    x2 = 2*x1
    x3 = (1/2)*theta2
    x4 = np.sin(x3)
    x5 = x4**2
    x6 = 2*m1
    x7 = x5*x6
    x8 = np.cos(x3)
    x9 = x8**2
    x10 = 2*m2
    x11 = theta1 + x3
    x12 = np.sin(x11)
    x13 = x12**2
    x14 = x13*x6
    x15 = np.cos(x11)
    x16 = x15**2
    x17 = x10*x16
    x18 = (x10*x9 + x14 + x17 + x7)**(-1.0)
    x19 = x0*x16
    x20 = l*m2
    x21 = x15**3
    x22 = l*x8
    x23 = x13*x15
    x24 = 2*theta1
    x25 = -1/2*np.cos((3/2)*theta2 + x24) + (1/2)*np.cos(x24 + x3)
    x26 = -l*m1*x25 + x14*x22 + x17*x22 + x20*x21 + x20*x23 + x20*x25 + x20*x5*x8 + x20*x8**3
    x27 = J - l*x10*x15*x18*x26 + x1 + x2*np.cos(theta1)
    x28 = (1/2)*x1
    x29 = x2*x8
    x30 = np.cos(x24) - np.cos(2*(theta1 + theta2))
    x31 = x16*x2
    M = np.empty(_shape + (2, 2))
    M[..., 0, 0] = 2*J - 4*m2**2*x18*x19 + x2
    M[..., 0, 1] = x27
    M[..., 1, 0] = x27
    M[..., 1, 1] = J - 1/2*m1*x0*x30 + x0*x14*x9 + x1*x13*x16 + (1/8)*x1*(1 - np.cos(2*theta2)) + x12**4*x28 + x12**3*x2*x4 + x12*x31*x4 + x13*x2*x5 + x15**4*x28 - x18*x26**2 + x19*x7 + x21*x29 + x23*x29 + x28*x30 + x28*x4**4 + x28*x8**4 + x31*x9
    return M
